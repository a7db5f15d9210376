//! The displaced surface's grid (projected from the screen onto the water
//! plane, cells of a set size on screen) covers exactly the pixels the flat
//! surface covers: near and far, to the horizon, around a small pond, seen
//! grazing, from below, under reversed depth with MSAA.

mod common;

use common::*;
use glam::Vec3;
use water_core::wgpu::TextureFormat;
use water_core::{
    Camera, DebugView, DepthConvention, Frame, HeadlessRenderer, Scene, WAVE_GRID_COLUMNS, WaterExtent, WaterParams,
    WaterRendererDescriptor, builtin_scene,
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
    ctx: &water_core::GpuContext,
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
