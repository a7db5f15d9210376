//! The displaced surface's grid (projected from the screen onto the water
//! plane, cells of a set size on screen) covers exactly the pixels the flat
//! surface covers: near and far, to the horizon, around a small pond, seen
//! grazing, from below, under reversed depth with MSAA.

mod common;

use common::*;
use glam::{Vec3, Vec3Swizzles};
use water_core::wgpu::TextureFormat;
use water_core::{
    Camera, DebugView, DepthConvention, Frame, Scene, WaterParams, WaterRendererDescriptor, headless::HeadlessRenderer,
    low_level::WAVE_GRID_COLUMNS, params::WaterExtent, scene::builtin_scene,
};

const W: u32 = 320;
const H: u32 = 180;

fn camera(eye: Vec3, target: Vec3) -> Camera {
    Camera {
        eye,
        target,
        ..builtin_scene().default_camera(55.0)
    }
}

/// The Fresnel view of the water at `amplitude` (0: the flat quad; tiny:
/// the grid, displaced by nothing visible) and the water pass's triangles.
fn fresnel(
    r: &mut HeadlessRenderer,
    ctx: &water_core::headless::GpuContext,
    camera: Camera,
    p: WaterParams,
    amplitude: f32,
) -> (image::RgbaImage, u64) {
    let frame = Frame {
        camera,
        params: WaterParams {
            wave_amplitude: amplitude,
            ..p
        },
        time_seconds: 0.5,
        view: DebugView::Final,
    };
    r.render(ctx, &frame).expect("frame");
    (r.read_image(ctx).expect("readback"), r.frame_stats().water.triangles)
}

#[test]
fn the_grid_covers_what_the_flat_surface_covers() {
    let Some(ctx) = gpu() else { return };
    let terrain = builtin_scene();
    let mut model = box_scene(&[(Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, 2.0, 1.0), RED)], false);
    model.water_height = None;
    let d = WaterParams::default();
    let pond = WaterParams {
        water_extent: WaterExtent::Rect([-6.0, -40.0, 2.0, -34.0]),
        ..d
    };
    let horizon = WaterParams {
        water_extent: WaterExtent::Horizon,
        ..d
    };
    let plain = WaterRendererDescriptor::new(TextureFormat::Rgba8UnormSrgb, (W, H));
    let reversed = plain
        .with_depth(TextureFormat::Depth32Float, DepthConvention::Reversed)
        .with_sample_count(4);
    let default_camera = terrain.default_camera(55.0);
    let cases: [(&str, &Scene, Camera, WaterParams, WaterRendererDescriptor); 6] = [
        ("the built-in lake", &terrain, default_camera, d, plain),
        ("reversed depth, 4x MSAA", &terrain, default_camera, d, reversed),
        (
            "a small far pond",
            &terrain,
            camera(Vec3::new(0.0, 12.0, 30.0), Vec3::new(-2.0, 0.0, -37.0)),
            pond,
            plain,
        ),
        (
            "grazing, 0.3 m up",
            &terrain,
            camera(Vec3::new(5.0, 0.3, 20.0), Vec3::new(0.0, 0.2, -50.0)),
            d,
            plain,
        ),
        (
            "from under the water",
            &terrain,
            camera(Vec3::new(0.0, -2.0, 10.0), Vec3::new(0.0, 3.0, -30.0)),
            d,
            plain,
        ),
        (
            "open water to the horizon",
            &model,
            model.default_camera(55.0),
            horizon,
            plain,
        ),
    ];
    for (name, scene, cam, p, descriptor) in cases {
        let mut r = HeadlessRenderer::with_descriptor(&ctx, scene, &descriptor).expect("renderer");
        let (flat, flat_triangles) = fresnel(&mut r, &ctx, cam, p, 0.0);
        let (grid, grid_triangles) = fresnel(&mut r, &ctx, cam, p, 1e-5);
        assert_eq!(flat_triangles, 2, "{name}");
        // Square cells, WAVE_GRID_COLUMNS across, one more past each edge.
        let cell = W as f32 / WAVE_GRID_COLUMNS as f32;
        let (cols, rows) = (WAVE_GRID_COLUMNS + 2, (H as f32 / cell).ceil() as u32 + 2);
        assert_eq!(grid_triangles, u64::from(2 * cols * rows), "{name}");
        let (mean, off) = difference(&flat, &grid);
        let water = count(&flat, |p| p[0] == p[1] && p[1] == p[2]);
        eprintln!(
            "{name}: mean difference {mean:.4}, {:.4}% of pixels off, water-grey pixels {water}",
            off * 100.0
        );
        if off > 0.0005 {
            flat.save(out_dir().join("grid_flat.png")).unwrap();
            grid.save(out_dir().join("grid_displaced.png")).unwrap();
        }
        assert!(
            off <= 0.0005,
            "{name}: {:.3}% of pixels differ (grid_*.png)",
            off * 100.0
        );
    }
}

/// The sum of Gerstner waves at the plane point `xz` (GPU Gems 1, ch. 1), as
/// `water.wgsl` computes it: the displaced point and the unit normal.
fn gerstner(p: &WaterParams, xz: glam::Vec2, t: f32) -> (Vec3, Vec3) {
    let mut pos = Vec3::new(xz.x, p.water_height, xz.y);
    let mut n = Vec3::Y;
    for w in water_core::params::WAVES {
        let d = glam::Vec2::new(w[0], w[1]).normalize();
        let k = std::f32::consts::TAU / (p.wave_length * w[2]);
        let a = p.wave_amplitude * w[3];
        let omega = (9.81 * k).sqrt();
        let phase = k * d.dot(xz) - omega * t;
        let q = p.wave_steepness / (k * a * 4.0).max(1e-6);
        let (s, c) = phase.sin_cos();
        pos += Vec3::new(q * a * d.x * c, a * s, q * a * d.y * c);
        n -= Vec3::new(d.x * k * a * c, q * k * a * s, d.y * k * a * c);
    }
    (pos, n.normalize())
}

/// The waves' normal is shaded per pixel: over a flat normal map, the
/// normals view matches the Gerstner normal computed here at the point each
/// pixel sees, for waves far shorter than the grid's cells on screen (a
/// normal blended from the cells' corners misses them).
#[test]
fn the_waves_are_shaded_per_pixel_not_per_cell() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let p = WaterParams {
        wave_amplitude: 0.03,
        // Waves of 2.5 m down to 0.58 m: 8 to 35 pixels on screen, where a cell is 13.
        wave_length: 2.5,
        normal_map_strength: 0.0,
        water_height: 0.0,
        ..WaterParams::default()
    };
    let camera = camera(Vec3::new(0.0, 12.0, 0.5), Vec3::ZERO);
    let t = 0.5;
    let mut r = HeadlessRenderer::new(&ctx, &scene, W, H).expect("renderer");
    let flat = image::RgbaImage::from_pixel(8, 8, image::Rgba([128, 128, 255, 255]));
    r.water.set_normal_map(&ctx.device, &ctx.queue, &flat);
    r.render(
        &ctx,
        &Frame {
            camera,
            params: p,
            time_seconds: t,
            view: DebugView::Normals,
        },
    )
    .expect("frame");
    let img = r.read_image(&ctx).expect("readback");
    img.save(out_dir().join("grid_wave_normals.png")).ok();
    let world_from_clip = camera.clip_from_world(W as f32 / H as f32).inverse();
    let (mut worst, mut spread) = (0.0f32, 0.0f32);
    for py in (20..H - 20).step_by(7) {
        for px in (20..W - 20).step_by(7) {
            let ndc = glam::Vec2::new(
                (px as f32 + 0.5) / W as f32 * 2.0 - 1.0,
                1.0 - (py as f32 + 0.5) / H as f32 * 2.0,
            );
            let a = world_from_clip.project_point3(ndc.extend(0.0));
            let b = world_from_clip.project_point3(ndc.extend(0.5));
            let hit = a + (b - a) * ((p.water_height - a.y) / (b - a).y);
            // The plane point the waves move onto this one (as the grid inverts them).
            let mut xz = hit.xz();
            for _ in 0..4 {
                xz = hit.xz() - (gerstner(&p, xz, t).0.xz() - xz);
            }
            let g = gerstner(&p, xz, t).1;
            // The normals view: the map's normal (flat: up) tilted by the waves'.
            let m = 128.0 / 255.0 * 2.0 - 1.0;
            let map = Vec3::new(m, (0.5 + 0.5 * (1.0 - 2.0 * m * m).sqrt()) * p.normal_flatness, m).normalize();
            let n = (map + (g - Vec3::Y) * 2.0 * p.normal_flatness).normalize();
            let want = (n * 0.5 + 0.5).to_array().map(srgb_encode_255);
            let got = img.get_pixel(px, py);
            for c in [0, 2] {
                worst = worst.max((f32::from(got[c]) - want[c]).abs());
                spread = spread.max((want[c] - 188.0).abs());
            }
        }
    }
    eprintln!("per-pixel wave normals: worst channel difference {worst:.1}, the normals' own spread {spread:.1}");
    assert!(spread > 40.0, "the waves tilt the normal visibly: {spread}");
    assert!(
        worst < 16.0,
        "the normals view differs from the Gerstner normal by {worst} (grid_wave_normals.png)"
    );
}
