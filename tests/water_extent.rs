//! The area the water covers: open water to the horizon around a model
//! (its far end fading into the sky, no hard edge, no empty band), the
//! built-in terrain's lake kept as it was, a rectangle, the scene's bounds.

mod common;

use common::*;
use glam::Vec3;
use water_core::{
    DebugView, Scene, WaterParams, headless::HeadlessRenderer, params::WaterExtent, scene::builtin_scene,
};

const W: u32 = 256;
const H: u32 = 160;

/// A 2 m red box on a 6 m pad, as an OBJ from elsewhere would load (no water height of its own).
fn model() -> Scene {
    let mut s = box_scene(
        &[
            (Vec3::new(-3.0, -1.0, -3.0), Vec3::new(3.0, -0.5, 3.0), SAND),
            (Vec3::new(-1.0, -0.5, -1.0), Vec3::new(1.0, 1.5, 1.0), RED),
        ],
        false,
    );
    s.water_height = None;
    s
}

fn render_extent(
    ctx: &water_core::headless::GpuContext,
    scene: &Scene,
    extent: WaterExtent,
) -> (image::RgbaImage, [f32; 4]) {
    render_from(ctx, scene, extent, scene.default_camera(55.0))
}

fn render_from(
    ctx: &water_core::headless::GpuContext,
    scene: &Scene,
    extent: WaterExtent,
    camera: water_core::Camera,
) -> (image::RgbaImage, [f32; 4]) {
    let mut r = HeadlessRenderer::new(ctx, scene, W, H).unwrap();
    // Calm water: no ripples or glints between one row and the next.
    let params = WaterParams {
        water_extent: extent,
        water_height: 0.0,
        distortion_strength: 0.0,
        specular_strength: 0.0,
        normal_map_strength: 0.0,
        ..WaterParams::default()
    };
    r.render(ctx, &frame(camera, params, DebugView::Final)).unwrap();
    (r.read_image(ctx).unwrap(), r.water.main_renderer().water_extent())
}

/// The largest change between the mean colours of adjacent rows from `y0`
/// to `y1`, over the left quarter of the image (away from the model).
fn largest_row_step(img: &image::RgbaImage, y0: u32, y1: u32) -> f32 {
    (y0..y1)
        .map(|y| {
            let row = |y| mean_color(img, 0, y, W / 4, y + 1);
            let (a, b) = (row(y), row(y + 1));
            (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0, f32::max)
        })
        .fold(0.0, f32::max)
}

#[test]
fn a_model_floats_in_open_water_that_fades_into_the_horizon() {
    let Some(ctx) = gpu() else { return };
    let scene = model();
    // Framed as usual, from lower down, so the horizon is in view.
    let mut camera = scene.default_camera(55.0);
    camera.eye.y = 2.5;
    camera.target.y = 0.8;
    let (img, extent) = render_from(&ctx, &scene, WaterExtent::Auto, camera);
    img.save(out_dir().join("extent-horizon.png")).ok();
    // Auto for a model is the horizon: water far beyond the model's bounds.
    assert!(extent[2] - extent[0] > 5.0 * scene.bounds.size().x, "{extent:?}");
    // Where the plane meets the sky on screen.
    let horizon = water_core::low_level::mirror::projective_uv(
        camera.clip_from_world(W as f32 / H as f32) * (camera.eye + Vec3::new(0.0, 0.0, -1e4)).with_y(0.0).extend(1.0),
    )
    .y * H as f32;
    let horizon = horizon as u32;
    assert!(horizon > 10 && horizon < H - 40, "horizon at row {horizon}");
    // No hard edge and no empty band where the water surface ends: from
    // just below the horizon line (distant water, the sky's lower half)
    // down into the surface the rows change smoothly...
    let step = largest_row_step(&img, horizon + 3, horizon + 30);
    // The same water ending at the same square without the fade: a hard edge.
    let hard_square = WaterExtent::Rect(extent);
    let (hard, _) = render_from(&ctx, &scene, hard_square, camera);
    hard.save(out_dir().join("extent-hard.png")).ok();
    let hard_step = largest_row_step(&hard, horizon + 3, horizon + 30);
    println!("largest row step below the horizon: {step} fading, {hard_step} with a hard edge");
    assert!(
        step < 8.0 && step * 3.0 < hard_step,
        "a step of {step} (hard edge: {hard_step})"
    );
    // ... and the far water is neither the refraction's empty colour nor black.
    let far = mean_color(&img, 0, horizon + 4, W / 4, horizon + 8);
    assert!(far.iter().all(|&c| c > 90.0), "far water {far:?}");
    // The same scene with the water cut at its bounds: beyond the edge, the sky's ground.
    let (cut, extent) = render_from(&ctx, &scene, WaterExtent::Scene, camera);
    cut.save(out_dir().join("extent-scene.png")).ok();
    // Some 10 degrees under the horizon: open water mirrors the blue sky;
    // where the water ends short of it (cut at the model's bounds) the sky's
    // lower half is grey ground.
    let (open, ground) = (
        mean_color(&img, 0, horizon + 30, W / 4, horizon + 34),
        mean_color(&cut, 0, horizon + 30, W / 4, horizon + 34),
    );
    println!("under the horizon: {open:?} with open water, {ground:?} cut at the bounds");
    assert!(open[2] > open[0] + 30.0, "distant water is blue: {open:?}");
    assert!(ground[2] < ground[0] + 12.0, "ground is grey: {ground:?}");
    // Between the surface's faded end and the horizon line the sky itself
    // shows distant water (the sky mirrored), not the ground of a cut lake.
    let band = |i: &image::RgbaImage| image::imageops::crop_imm(i, 0, horizon + 6, W / 4, 6).to_image();
    let between = mean_diff(&band(&img), &band(&cut), 0, 0, W / 4, 6);
    println!("just under the horizon, open water against ground: {between:.2}");
    assert!(between > 5.0, "{between}");
    assert!(extent[2] - extent[0] < 2.0 * scene.bounds.size().x, "{extent:?}");
    let differing = img.pixels().zip(cut.pixels()).filter(|(a, b)| a != b).count();
    assert!(
        differing > (W * H / 10) as usize,
        "the open water covers more: {differing} pixels differ"
    );
}

#[test]
fn the_built_in_lake_keeps_its_shore_and_a_rectangle_is_a_rectangle() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let (auto, auto_extent) = render_extent(&ctx, &scene, WaterExtent::Auto);
    let (bounds, scene_extent) = render_extent(&ctx, &scene, WaterExtent::Scene);
    assert_eq!(
        auto_extent, scene_extent,
        "auto is the scene's bounds on the built-in terrain"
    );
    assert!(auto.pixels().zip(bounds.pixels()).all(|(a, b)| a == b));
    let b = scene.bounds;
    let margin = b.size().max_element() * 0.05;
    assert_eq!(
        scene_extent,
        [b.min.x - margin, b.min.z - margin, b.max.x + margin, b.max.z + margin]
    );
    let rect = [-5.0, -30.0, 5.0, -10.0];
    let (small, extent) = render_extent(&ctx, &scene, WaterExtent::Rect(rect));
    assert_eq!(extent, rect);
    // Less water: the lake bed shows where the rectangle does not reach.
    let differing = small.pixels().zip(bounds.pixels()).filter(|(a, b)| a != b).count();
    assert!(differing > (W * H / 20) as usize, "{differing}");
}
