//! Depth-aware water beyond the paper: shoreline, absorption, foreground
//! rejection, normal maps, Fresnel models, waves, underwater and caustics.

mod common;

use common::*;
use glam::Vec3;
use water_core::{Camera, DebugView, WaterParams, params::FresnelModel};

const W: u32 = 256;
const H: u32 = 192;

/// Looking down the ramp: the shoreline near the bottom of the screen, deep water higher up.
fn ramp_camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 12.0, 22.0),
        target: Vec3::new(0.0, -2.0, -12.0),
        fov_y_degrees: 50.0,
        near: 0.1,
        far: 500.0,
    }
}

/// Where the shoreline (y = 0 on the ramp, z = 5) appears on screen.
fn shore_row() -> u32 {
    let uv = water_core::low_level::mirror::projective_uv(
        ramp_camera().clip_from_world(W as f32 / H as f32) * glam::Vec4::new(0.0, 0.0, 5.0, 1.0),
    );
    (uv.y * H as f32) as u32
}

/// Depth effects isolated: no ripples, highlight, tint or haze.
fn still(p: WaterParams) -> WaterParams {
    WaterParams {
        distortion_strength: 0.0,
        specular_strength: 0.0,
        tint_strength: 0.0,
        haze_density: 0.0,
        caustic_strength: 0.0,
        normal_map_strength: 0.0,
        normal_flatness: 50.0,
        ..p
    }
}

#[test]
fn shallow_water_is_closer_to_the_refraction_and_the_shore_has_no_step() {
    soft_shore(water_core::params::ClipMode::Auto);
}

/// The same under oblique clipping: the refraction's depth is bent, and
/// read back through the pass's own matrix the shore stays where it is.
#[test]
fn the_soft_shore_holds_under_oblique_clipping() {
    soft_shore(water_core::params::ClipMode::Oblique);
}

fn soft_shore(clip_mode: water_core::params::ClipMode) {
    let Some(ctx) = gpu() else { return };
    let scene = ramp_scene();
    let shore = shore_row();
    assert!(shore > 40 && shore < H - 10, "shore at row {shore}");
    let shot = |p: WaterParams, view| render(&ctx, &scene, &frame(ramp_camera(), p, view), W, H);
    // A strongly reflecting surface, so a hard water edge would be a seam.
    let params = WaterParams {
        fresnel_power: 2.0,
        clip_mode,
        ..still(WaterParams::default())
    };
    let fin = shot(params, DebugView::Final);
    let refr = shot(params, DebugView::Refraction);
    fin.save(out_dir().join("ramp-final.png")).ok();
    let (x0, x1) = (W / 4, 3 * W / 4);
    // Just beyond the shore (shallow) against far out (deep).
    let shallow = mean_diff(&fin, &refr, x0, shore - 6, x1, shore - 2);
    let deep = mean_diff(&fin, &refr, x0, shore - 40, x1, shore - 30);
    assert!(
        shallow * 3.0 < deep,
        "shallow {shallow} vs deep {deep} from the refraction"
    );

    // The largest jump between the mean colours of adjacent rows across the shoreline.
    let max_step = |img: &image::RgbaImage| -> f32 {
        let row = |y: u32| mean_color(img, x0, y, x1, y + 1);
        (shore - 12..shore + 6)
            .map(|y| {
                let (a, b) = (row(y), row(y + 1));
                (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0, f32::max)
            })
            .fold(0.0, f32::max)
    };
    let hard = shot(
        WaterParams {
            shore_softness: 0.0,
            ..params
        },
        DebugView::Final,
    );
    let (soft_step, hard_step) = (max_step(&fin), max_step(&hard));
    // Without softening the water edge is a seam between the bare sand and
    // the reflecting surface.
    assert!(hard_step > 30.0, "the hard shoreline has a seam ({hard_step})");
    // Softened over 1.2 m of water the same change spreads over many rows:
    // no row differs from the next by more than a third of the hard seam.
    assert!(
        soft_step < 16.0 && soft_step * 3.0 < hard_step,
        "soft {soft_step} vs hard {hard_step}"
    );
}

#[test]
fn deeper_water_is_darker_and_bluer_unless_nothing_is_absorbed() {
    let Some(ctx) = gpu() else { return };
    let scene = ramp_scene();
    let shore = shore_row();
    let measure = |p: WaterParams| {
        let img = render(&ctx, &scene, &frame(ramp_camera(), p, DebugView::Final), W, H);
        let shallow = mean_color(&img, W / 4, shore - 8, 3 * W / 4, shore - 4);
        let deep = mean_color(&img, W / 4, shore - 40, 3 * W / 4, shore - 32);
        (shallow, deep)
    };
    let blueness = |c: [f32; 3]| c[2] / (c[0] + c[1] + c[2]);
    let brightness = |c: [f32; 3]| c[0] + c[1] + c[2];
    // Fresnel fixed at "all refraction" so only the water's own colour varies.
    let base = WaterParams {
        fresnel_power: 0.01,
        ..still(WaterParams::default())
    };
    let (shallow, deep) = measure(base);
    assert!(
        brightness(deep) < brightness(shallow) * 0.7,
        "darker: {deep:?} vs {shallow:?}"
    );
    assert!(
        blueness(deep) > blueness(shallow) + 0.05,
        "bluer: {deep:?} vs {shallow:?}"
    );
    let (shallow, deep) = measure(WaterParams {
        absorption: [0.0; 3],
        ..base
    });
    assert!(
        (brightness(deep) - brightness(shallow)).abs() < brightness(shallow) * 0.1,
        "{deep:?} vs {shallow:?}"
    );
    assert!(
        (blueness(deep) - blueness(shallow)).abs() < 0.02,
        "{deep:?} vs {shallow:?}"
    );
}

/// Foreground rejection, refraction half: the water shows only the
/// refraction (F = 1), so only the refraction's lookups can bleed.
#[test]
fn a_bright_pillar_does_not_bleed_into_the_refraction_beside_it() {
    for mode in [
        water_core::params::ClipMode::Auto,
        water_core::params::ClipMode::Oblique,
    ] {
        pillar_bleeding(0.01, mode);
    }
}

/// Foreground rejection, reflection half: the water shows only the
/// reflection (F = 0 but straight down), so only the mirror's lookups can bleed.
#[test]
fn a_bright_pillar_does_not_bleed_into_the_reflection_beside_it() {
    for mode in [
        water_core::params::ClipMode::Auto,
        water_core::params::ClipMode::Oblique,
    ] {
        pillar_bleeding(20.0, mode);
    }
}

fn pillar_bleeding(fresnel_power: f32, clip_mode: water_core::params::ClipMode) {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[(Vec3::new(-0.6, -4.0, -0.6), Vec3::new(0.6, 3.0, 0.6), RED)], true);
    let camera = Camera {
        eye: Vec3::new(0.0, 2.5, 12.0),
        target: Vec3::new(0.0, 0.5, 0.0),
        ..ramp_camera()
    };
    let params = |rejection: bool| WaterParams {
        distortion_strength: 0.2,
        edge_fade: 0.0,
        foreground_rejection: rejection,
        fresnel_power,
        clip_mode,
        ..still(WaterParams::paper())
    };
    // Where the pillar is, above and below the water, seen without water.
    let mask = render(&ctx, &scene, &frame(camera, params(true), DebugView::Scene), W, H);
    let red = |p: &image::Rgba<u8>| is_red([p[0], p[1], p[2]]);
    let near_pillar = |x: u32, y: u32| {
        let (xs, ys) = (x.saturating_sub(2)..(x + 3).min(W), y.saturating_sub(2)..(y + 3).min(H));
        xs.flat_map(|xx| ys.clone().map(move |yy| (xx, yy)))
            .any(|(xx, yy)| red(mask.get_pixel(xx, yy)))
    };
    // The far side of the pillar's waterline on screen: the water in front of
    // it shows its submerged part and its mirror image (true refraction and
    // reflection); the water above that row lies behind the pillar and must
    // show neither.
    let waterline = water_core::low_level::mirror::projective_uv(
        camera.clip_from_world(W as f32 / H as f32) * glam::Vec4::new(0.0, 0.0, -0.6, 1.0),
    )
    .y * H as f32;
    let bleeding = |rejection: bool| {
        let img = render(&ctx, &scene, &frame(camera, params(rejection), DebugView::Final), W, H);
        img.save(out_dir().join(format!("pillar-{fresnel_power}-{}-{rejection}.png", clip_mode.name())))
            .ok();
        img.enumerate_pixels()
            .filter(|(x, y, p)| (*y as f32) < waterline - 2.0 && red(p) && !near_pillar(*x, *y))
            .count()
    };
    let with = bleeding(true);
    let without = bleeding(false);
    eprintln!(
        "r = {fresnel_power}, {}: red water pixels behind the pillar: {with} with rejection, {without} without",
        clip_mode.name()
    );
    assert!(
        without > 10,
        "without rejection the pillar smears into the water ({without} pixels)"
    );
    assert!(
        with * 10 <= without,
        "with rejection {with} red water pixels behind it, without {without}"
    );
}

/// Bright separate segments along the rows of the highlight, and their mean length.
fn glint_segments(img: &image::RgbaImage, off: &image::RgbaImage) -> (usize, f32) {
    let (mut segments, mut lit) = (0, 0);
    for y in 0..H {
        let mut inside = false;
        for x in 0..W {
            let d = luma(img.get_pixel(x, y)) - luma(off.get_pixel(x, y));
            let on = d > 40.0;
            if on && !inside {
                segments += 1;
            }
            lit += on as usize;
            inside = on;
        }
    }
    (segments, lit as f32 / segments.max(1) as f32)
}

#[test]
fn normal_maps_break_the_highlight_into_glints() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let camera = Camera {
        eye: Vec3::new(0.0, 5.0, 10.0),
        target: Vec3::new(0.0, 0.0, -10.0),
        ..ramp_camera()
    };
    let sun = Vec3::new(0.2, 0.3, -1.0).normalize().to_array();
    let p = |strength: f32, specular: f32| WaterParams {
        normal_map_strength: strength,
        normal_flatness: WaterParams::default().normal_flatness,
        specular_strength: specular,
        sun_direction: sun,
        ..still(WaterParams::default())
    };
    let shot = |p| render(&ctx, &scene, &frame(camera, p, DebugView::Final), W, H);
    let dark = shot(p(0.0, 0.0));
    let paper = glint_segments(&shot(p(0.0, 2.0)), &dark);
    let mapped = glint_segments(&shot(p(1.5, 2.0)), &shot(p(1.5, 0.0)));
    assert!(paper.0 > 0, "the paper's highlight is there");
    // More and smaller glints.
    assert!(
        mapped.0 as f32 > paper.0 as f32 * 1.2 && mapped.1 < paper.1,
        "normal maps: {mapped:?} (segments, mean length), paper's normal: {paper:?}"
    );
    // Strength 0 is the paper's single-lookup normal.
    let paper_look = shot(WaterParams {
        specular_strength: 2.0,
        sun_direction: sun,
        normal_flatness: WaterParams::default().normal_flatness,
        ..still(WaterParams::paper())
    });
    let zero = shot(WaterParams {
        specular_strength: 2.0,
        sun_direction: sun,
        shore_softness: 0.0,
        absorption: [0.0; 3],
        foreground_rejection: false,
        edge_fade: 0.0,
        underwater_fog: 0.0,
        normal_map_strength: 0.0,
        normal_flatness: WaterParams::default().normal_flatness,
        offscreen_detail: water_core::params::OffscreenDetail::FULL,
        ..still(WaterParams::default())
    });
    assert_eq!(paper_look, zero);
}

#[test]
fn schlick_and_the_power_law_agree_on_down_and_grazing() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    for model in [FresnelModel::Power, FresnelModel::Schlick] {
        let p = WaterParams {
            fresnel_model: model,
            ..still(WaterParams::paper())
        };
        let center = |camera: Camera| {
            let f = render(&ctx, &scene, &frame(camera, p, DebugView::Fresnel), W, H);
            mean_color(&f, W / 2 - 10, H / 2 + 10, W / 2 + 10, H / 2 + 30)[0]
        };
        let down = center(Camera {
            eye: Vec3::new(0.0, 10.0, 0.0),
            target: Vec3::ZERO,
            ..ramp_camera()
        });
        let grazing = center(Camera {
            eye: Vec3::new(0.0, 1.0, 30.0),
            target: Vec3::new(0.0, 0.0, -30.0),
            ..ramp_camera()
        });
        assert!(down > 200.0, "{model:?}: looking down F = {down}/255 (refraction)");
        assert!(
            grazing < down * 0.75,
            "{model:?}: grazing F = {grazing}/255, down {down}"
        );
    }
}

#[test]
fn waves_move_and_keep_their_crests_and_vanish_at_zero_amplitude() {
    let Some(ctx) = gpu() else { return };
    // A red box in the band the crests reach.
    let scene = box_scene(&[(Vec3::new(-2.0, -0.6, -12.0), Vec3::new(2.0, 0.2, -8.0), RED)], true);
    let camera = Camera {
        eye: Vec3::new(0.0, 4.0, 12.0),
        target: Vec3::new(0.0, 0.0, -10.0),
        ..ramp_camera()
    };
    let waves = WaterParams {
        wave_amplitude: 0.4,
        wave_length: 8.0,
        clip_offset: 0.0,
        ..still(WaterParams::default())
    };
    let at = |p: WaterParams, t: f32, view| {
        let mut f = frame(camera, p, view);
        f.time_seconds = t;
        render(&ctx, &scene, &f, W, H)
    };
    let a = at(waves, 0.0, DebugView::Final);
    let b = at(waves, 1.0, DebugView::Final);
    a.save(out_dir().join("waves.png")).ok();
    assert!(mean_diff(&a, &b, 0, H / 2, W, H) > 2.0, "the surface moves with time");
    // The clip plane reaches below the lowest trough, so the box's part
    // between trough and plane is in the reflection; the flat water cuts it.
    let refl_waves = at(waves, 0.0, DebugView::Reflection);
    let refl_flat = at(
        WaterParams {
            wave_amplitude: 0.0,
            ..waves
        },
        0.0,
        DebugView::Reflection,
    );
    assert!(
        count(&refl_waves, is_red) > count(&refl_flat, is_red),
        "crests are not cut"
    );
    // Amplitude 0 is the flat plane, whatever the other wave settings.
    let flat = at(WaterParams::default(), 0.5, DebugView::Final);
    let zero = at(
        WaterParams {
            wave_amplitude: 0.0,
            wave_length: 40.0,
            wave_steepness: 1.0,
            ..WaterParams::default()
        },
        0.5,
        DebugView::Final,
    );
    assert_eq!(flat, zero);
}

#[test]
fn under_water_the_frame_is_fogged_and_the_surface_shows_the_sky() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let p = WaterParams::default();
    // Looking up steeply from 2 m under: Snell's window shows the sky.
    let up = Camera {
        eye: Vec3::new(0.0, -2.0, 0.0),
        target: Vec3::new(0.0, 10.0, -3.0),
        ..ramp_camera()
    };
    let img = render(&ctx, &scene, &frame(up, p, DebugView::Final), W, H);
    img.save(out_dir().join("underwater-up.png")).ok();
    let sky = count(&img, |c| c[2] > 150 && c[2] > c[0] + 40);
    assert!(
        sky > (W * H / 10) as usize,
        "the sky through the surface ({sky} pixels)"
    );
    // Looking along the floor: fog of the water's colour, no black (NaN) pixels.
    for eye_y in [-2.0, -0.01, 0.0] {
        let along = Camera {
            eye: Vec3::new(0.0, eye_y, 10.0),
            target: Vec3::new(0.0, eye_y - 0.5, -10.0),
            ..ramp_camera()
        };
        let img = render(&ctx, &scene, &frame(along, p, DebugView::Final), W, H);
        assert_eq!(count(&img, |c| c == [0, 0, 0]), 0, "eye at {eye_y}: no black pixels");
        let bottom = mean_color(&img, 0, H - 30, W, H);
        assert!(
            bottom[1] > bottom[0] && bottom[2] > bottom[0],
            "eye at {eye_y}: fogged blue-green {bottom:?}"
        );
    }
}

#[test]
fn caustics_move_with_time_and_vanish_at_zero_strength() {
    let Some(ctx) = gpu() else { return };
    let scene = ramp_scene();
    let at = |strength: f32, t: f32| {
        let p = WaterParams {
            caustic_strength: strength,
            ..WaterParams::default()
        };
        let mut f = frame(ramp_camera(), p, DebugView::Scene);
        f.time_seconds = t;
        render(&ctx, &scene, &f, W, H)
    };
    let none0 = at(0.0, 0.0);
    assert_eq!(none0, at(0.0, 2.0), "no caustics: the bed does not change with time");
    let lit0 = at(2.0, 0.0);
    let lit1 = at(2.0, 2.0);
    lit0.save(out_dir().join("caustics.png")).ok();
    let shore = shore_row();
    // Under the water (above the shoreline on screen) the pattern is there and moves.
    assert!(
        mean_diff(&lit0, &none0, 0, shore - 40, W, shore - 2) > 2.0,
        "caustics light the bed"
    );
    assert!(
        mean_diff(&lit0, &lit1, 0, shore - 40, W, shore - 2) > 1.0,
        "and move with time"
    );
    // Above the water (below the shoreline on screen) there are none.
    assert_eq!(mean_diff(&lit0, &none0, 0, shore + 4, W, H), 0.0);
}
