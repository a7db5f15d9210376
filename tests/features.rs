//! Features the other tests leave uncovered, each checked so that taking its
//! line out of the shader fails here: edge fade, the Blinn-Phong highlight,
//! Schlick's Fresnel, total internal reflection from below, the fog on
//! the surface seen from below, the sun disc.

mod common;

use common::*;
use glam::Vec3;
use water_core::{Camera, DebugView, WaterParams, params::FresnelModel, params::SpecularModel, scene::builtin_scene};

const W: u32 = 256;
const H: u32 = 144;

/// Mean absolute difference per channel over the outer band of the image.
fn border_diff(a: &image::RgbaImage, b: &image::RgbaImage, band: u32) -> f64 {
    let (mut sum, mut n) = (0.0, 0.0);
    for (x, y, p) in a.enumerate_pixels() {
        if x < band || y < band || x >= W - band || y >= H - band {
            let q = b.get_pixel(x, y);
            sum += (0..3).map(|c| (p[c] as f64 - q[c] as f64).abs()).sum::<f64>();
            n += 3.0;
        }
    }
    sum / n
}

/// Near the edges of the offscreen textures distortion fades out, so the
/// image there is closer to the undistorted one than without the fade.
#[test]
fn edge_fade_calms_the_lookups_at_the_texture_edges() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    let shot = |distortion: f32, fade: f32| {
        let p = WaterParams {
            distortion_strength: distortion,
            edge_fade: fade,
            ..WaterParams::default()
        };
        let mut f = frame(camera, p, DebugView::Final);
        f.time_seconds = 1.25;
        render(&ctx, &scene, &f, W, H)
    };
    let still = shot(0.0, 0.0);
    let faded = border_diff(&shot(0.2, 0.3), &still, 8);
    let sharp = border_diff(&shot(0.2, 0.0), &still, 8);
    println!("distortion at the border: {faded:.3} with edge fade, {sharp:.3} without");
    assert!(
        sharp > 0.5 && faded * 2.0 < sharp,
        "faded {faded}, without fade {sharp}"
    );
}

/// Blinn-Phong is a highlight of its own: there, bright, and not Phong's.
#[test]
fn blinn_phong_gives_its_own_highlight() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let camera = Camera {
        eye: Vec3::new(0.0, 5.0, 10.0),
        target: Vec3::new(0.0, 0.0, -10.0),
        fov_y_degrees: 60.0,
        near: 0.1,
        far: 500.0,
    };
    let shot = |model: SpecularModel, strength: f32| {
        let p = WaterParams {
            specular_model: model,
            specular_strength: strength,
            specular_shininess: 100.0,
            sun_direction: [0.3, 0.35, -1.0],
            ..calm_params()
        };
        render(&ctx, &scene, &frame(camera, p, DebugView::Final), W, H)
    };
    let dark = shot(SpecularModel::Blinn, 0.0);
    let blinn = shot(SpecularModel::Blinn, 2.0);
    let phong = shot(SpecularModel::Phong, 2.0);
    let lit = |img: &image::RgbaImage| {
        img.pixels()
            .zip(dark.pixels())
            .filter(|(p, q)| (0..3).map(|c| p[c] as i32 - q[c] as i32).sum::<i32>() > 60)
            .count()
    };
    let (b, p) = (lit(&blinn), lit(&phong));
    let differ = blinn.pixels().zip(phong.pixels()).filter(|(a, b)| a != b).count();
    println!("bright pixels: Blinn {b}, Phong {p}; {differ} pixels differ");
    assert!(b > 10 && p > 10, "both highlights show");
    assert!(differ > 50, "Blinn's highlight is not Phong's");
}

/// From under the water, beyond the critical angle the surface mirrors the
/// water below (total internal reflection): looking along it shows no sky,
/// looking up through Snell's window does.
#[test]
fn beyond_the_critical_angle_the_surface_mirrors_the_deep() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let p = WaterParams {
        underwater_fog: 0.02,
        ..WaterParams::default()
    };
    // 3 m under, looking 15 degrees up: the surface ahead meets the view
    // ray at 75 degrees from its normal, past the critical 48.6.
    let grazing = Camera {
        eye: Vec3::new(0.0, -3.0, 20.0),
        target: Vec3::new(0.0, -3.0 + 10.0 * 15f32.to_radians().tan(), 10.0),
        fov_y_degrees: 40.0,
        near: 0.1,
        far: 500.0,
    };
    let img = render(&ctx, &scene, &frame(grazing, p, DebugView::Final), W, H);
    img.save(out_dir().join("underwater-grazing.png")).ok();
    let top = mean_color(&img, 0, 0, W, H / 4);
    println!("the surface at a grazing angle from below: {top:?}");
    // The mirrored deep is dark; the sky through it would be bright blue.
    assert!(top[2] < 120.0 && top[0] + top[1] + top[2] < 300.0, "{top:?}");
}

/// Schlick's reflectance with water's F0 = 0.02 lets much more of the
/// refraction through at middle angles than the paper's `(N·V)^0.5`:
/// at N·V = 0.5, 95% against 71%. The Fresnel view shows F as grey.
#[test]
fn schlick_lets_more_refraction_through_than_the_power_law() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let camera = Camera {
        eye: Vec3::new(0.0, 6.0, 12.0),
        target: Vec3::new(0.0, 0.0, -4.0),
        fov_y_degrees: 55.0,
        near: 0.1,
        far: 500.0,
    };
    let grey = |model: FresnelModel| {
        let p = WaterParams {
            fresnel_model: model,
            ..calm_params()
        };
        let img = render(&ctx, &scene, &frame(camera, p, DebugView::Fresnel), W, H);
        mean_color(&img, 0, H / 2, W, H)[0]
    };
    let (schlick, power) = (grey(FresnelModel::Schlick), grey(FresnelModel::Power));
    println!("F on the near water: Schlick {schlick:.1}, (N.V)^0.5 {power:.1} (of 255)");
    assert!(schlick > power + 15.0, "Schlick {schlick}, power {power}");
}

/// From under the water the surface itself is fogged with distance: with
/// dense fog, the sky seen through Snell's window turns towards the water's
/// colour.
#[test]
fn the_surface_seen_from_below_is_fogged() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let up = Camera {
        eye: Vec3::new(0.0, -2.0, 0.0),
        target: Vec3::new(0.0, 10.0, -3.0),
        fov_y_degrees: 50.0,
        near: 0.1,
        far: 500.0,
    };
    let shot = |fog: f32| {
        let p = WaterParams {
            underwater_fog: fog,
            ..WaterParams::default()
        };
        let img = render(&ctx, &scene, &frame(up, p, DebugView::Final), W, H);
        mean_color(&img, W / 4, H / 4, 3 * W / 4, 3 * H / 4)
    };
    let (clear, dense) = (shot(0.0), shot(1.0));
    println!("the surface from below: {clear:?} without fog, {dense:?} with 1/m");
    // Dense fog turns the blue sky towards the dark blue-green deep colour.
    let sum = |c: [f32; 3]| c[0] + c[1] + c[2];
    assert!(
        sum(dense) < sum(clear) * 0.8 && dense[2] + 40.0 < clear[2],
        "{dense:?} vs {clear:?}"
    );
}

/// The sun is a disc in the sky where its direction points: looking at it
/// (in linear colour, unclamped), the sky at its direction is several times
/// brighter than 2.5 degrees away, just past the disc's 1.2 degrees; with
/// the sun below the horizon there is no disc.
#[test]
fn the_sun_is_a_disc_where_it_points() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let sun = Vec3::new(0.3, 0.6, -0.74).normalize();
    let camera = Camera {
        eye: Vec3::new(0.0, 2.0, 0.0),
        target: Vec3::new(0.0, 2.0, 0.0) + sun,
        fov_y_degrees: 30.0,
        near: 0.1,
        far: 500.0,
    };
    let mut r =
        water_core::headless::HeadlessRenderer::with_format(&ctx, &scene, W, H, wgpu::TextureFormat::Rgba32Float)
            .unwrap();
    let mut shot = |dir: Vec3| {
        let p = WaterParams {
            sun_direction: dir.to_array(),
            ..WaterParams::default()
        };
        r.render(&ctx, &frame(camera, p, DebugView::Final)).unwrap();
        r.read_floats(&ctx).unwrap()
    };
    let luminance = |px: &[[f32; 4]], x: u32, y: u32| {
        let p = px[(y * W + x) as usize];
        0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]
    };
    // The sun is at the centre of the view; 2.5 degrees is 12 px at 30 degrees over 144.
    let (cx, cy) = (W / 2, H / 2);
    let up = shot(sun);
    let (at, beside) = (luminance(&up, cx, cy), luminance(&up, cx, cy - 12));
    let set = shot(Vec3::new(0.3, -0.3, -0.74).normalize());
    let gone = luminance(&set, cx, cy);
    println!("sky luminance at the sun {at:.2}, 2.5 degrees away {beside:.2}; with the sun set {gone:.2}");
    assert!(at > 3.0 * beside, "a bright disc, not the whole sky: {at} vs {beside}");
    assert!(gone < at / 3.0, "no disc where the sun is not: {gone}");
}
