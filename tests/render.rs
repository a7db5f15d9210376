//! Offscreen render tests through a real Vulkan device (lavapipe in CI).
//! Each asserts what a pixel means; reference images add regression cover.

mod common;

use common::*;
use glam::Vec3;
use water_core::low_level::mirror::projective_uv;
use water_core::{
    Camera, DebugView, WaterParams, WaterRendererDescriptor, headless::HeadlessRenderer, params::ClipMode,
    scene::builtin_scene,
};

const W: u32 = 256;
const H: u32 = 192;

fn lake_camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 4.0, 12.0),
        target: Vec3::new(0.0, 0.0, -10.0),
        fov_y_degrees: 60.0,
        near: 0.1,
        far: 500.0,
    }
}

/// A red box standing out of the water and a green one fully under it.
fn above_and_below() -> water_core::Scene {
    box_scene(
        &[
            (Vec3::new(-2.0, 0.5, -12.0), Vec3::new(2.0, 4.0, -8.0), RED),
            (Vec3::new(-2.0, -3.0, -6.0), Vec3::new(2.0, -0.5, -3.0), GREEN),
        ],
        false,
    )
}

#[test]
fn reflection_holds_what_is_above_the_water_and_nothing_below() {
    let Some(ctx) = gpu() else { return };
    let scene = above_and_below();
    for mode in [ClipMode::Hardware, ClipMode::Discard, ClipMode::Oblique] {
        if mode == ClipMode::Hardware && !ctx.device.features().contains(wgpu::Features::CLIP_DISTANCES) {
            assert!(!is_llvmpipe(&ctx), "lavapipe must offer CLIP_DISTANCES");
            continue;
        }
        let params = WaterParams {
            clip_mode: mode,
            ..calm_params()
        };
        let img = render(&ctx, &scene, &frame(lake_camera(), params, DebugView::Reflection), W, H);
        img.save(out_dir().join(format!("reflection-{}.png", mode.name()))).ok();
        let red = count(&img, is_red);
        let green = count(&img, is_green);
        assert!(
            red > 200,
            "{mode:?}: the box above the water is mirrored ({red} red pixels)"
        );
        assert_eq!(green, 0, "{mode:?}: the box under the water leaks into the reflection");
        // The mirrored red box lies below the horizon (it is seen in the water).
        let red_rows: Vec<u32> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| is_red([p[0], p[1], p[2]]))
            .map(|(_, y, _)| y)
            .collect();
        let mean_row = red_rows.iter().sum::<u32>() as f32 / red_rows.len() as f32;
        let horizon =
            projective_uv(lake_camera().clip_from_world(W as f32 / H as f32) * glam::Vec4::new(0.0, 0.0, -1e4, 1.0)).y
                * H as f32;
        assert!(mean_row > horizon, "mirrored box at row {mean_row}, horizon {horizon}");
    }
}

#[test]
fn refraction_holds_what_is_below_the_water_and_nothing_above() {
    let Some(ctx) = gpu() else { return };
    let scene = above_and_below();
    for mode in [ClipMode::Auto, ClipMode::Discard, ClipMode::Oblique] {
        let params = WaterParams {
            clip_mode: mode,
            ..calm_params()
        };
        let img = render(&ctx, &scene, &frame(lake_camera(), params, DebugView::Refraction), W, H);
        let red = count(&img, is_red);
        let green = count(&img, is_green);
        assert!(
            green > 200,
            "{mode:?}: the box under the water is seen ({green} green pixels)"
        );
        assert_eq!(red, 0, "{mode:?}: the box above the water leaks into the refraction");
    }
}

/// The three clip modes cut the scene at the same plane: the same reflection,
/// refraction and final frame, within a mean of 0.25 / 255 per channel and
/// fewer than 0.2% of the pixels differing by more than 24 (pixels where the
/// plane cuts a triangle can round either way, and oblique clipping's bent
/// depth orders coplanar terrain slightly differently).
#[test]
fn every_clip_mode_gives_the_same_image() {
    let Some(ctx) = gpu() else { return };
    if !ctx.device.features().contains(wgpu::Features::CLIP_DISTANCES) {
        assert!(!is_llvmpipe(&ctx), "lavapipe must offer CLIP_DISTANCES");
        eprintln!("skipping: adapter without CLIP_DISTANCES");
        return;
    }
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    let mut images = Vec::new();
    let modes = [ClipMode::Hardware, ClipMode::Discard, ClipMode::Oblique];
    for mode in modes {
        let mut r = HeadlessRenderer::new(&ctx, &scene, W, H).unwrap();
        for view in [DebugView::Reflection, DebugView::Refraction, DebugView::Final] {
            let params = WaterParams {
                clip_mode: mode,
                ..Default::default()
            };
            r.render(&ctx, &frame(camera, params, view)).unwrap();
            assert_eq!(r.water.main_renderer().active_clip_mode(), mode);
            images.push(r.read_image(&ctx).unwrap());
        }
    }
    for m in 1..modes.len() {
        for i in 0..3 {
            let (a, b) = (&images[i], &images[3 * m + i]);
            let d = mean_diff(a, b, 0, 0, W, H);
            let differing = a
                .pixels()
                .zip(b.pixels())
                .filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 24))
                .count();
            println!(
                "{:?} against hardware, view {i}: mean {d:.3}, {differing} pixels differ",
                modes[m]
            );
            assert!(
                d < 0.25 && differing < (W * H / 500) as usize,
                "{:?}, view {i}: mean diff {d}, {differing} pixels differ",
                modes[m]
            );
        }
    }
}

/// Dark floor under the water, bright sky above: the reflection and the
/// refraction are far apart, so the final image says which one it shows.
fn reflection_or_refraction(ctx: &water_core::headless::GpuContext, camera: Camera, params: WaterParams) -> (f64, f64) {
    let scene = box_scene(&[], true);
    let imgs: Vec<_> = [DebugView::Final, DebugView::Reflection, DebugView::Refraction]
        .into_iter()
        .map(|v| render(ctx, &scene, &frame(camera, params, v), W, H))
        .collect();
    // The centre of the screen, which is water in both cameras.
    let (x0, y0, x1, y1) = (W / 2 - 20, H / 2 + 10, W / 2 + 20, H / 2 + 40);
    (
        mean_diff(&imgs[0], &imgs[1], x0, y0, x1, y1),
        mean_diff(&imgs[0], &imgs[2], x0, y0, x1, y1),
    )
}

#[test]
fn straight_down_shows_the_refraction_and_grazing_the_reflection() {
    let Some(ctx) = gpu() else { return };
    let down = Camera {
        eye: Vec3::new(0.0, 10.0, 0.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        ..lake_camera()
    };
    let grazing = Camera {
        eye: Vec3::new(0.0, 1.0, 30.0),
        target: Vec3::new(0.0, 0.0, -30.0),
        ..lake_camera()
    };
    let params = calm_params();
    let (to_reflection, to_refraction) = reflection_or_refraction(&ctx, down, params);
    assert!(
        to_refraction * 3.0 < to_reflection,
        "straight down: {to_refraction} from refraction, {to_reflection} from reflection"
    );
    let (to_reflection, to_refraction) = reflection_or_refraction(&ctx, grazing, params);
    assert!(
        to_reflection * 2.0 < to_refraction,
        "grazing: {to_reflection} from reflection, {to_refraction} from refraction"
    );
}

#[test]
fn larger_fresnel_power_moves_towards_the_reflection() {
    let Some(ctx) = gpu() else { return };
    let camera = Camera {
        eye: Vec3::new(0.0, 6.0, 12.0),
        target: Vec3::new(0.0, 0.0, -4.0),
        ..lake_camera()
    };
    let mut last = f64::INFINITY;
    for r in [0.2, 1.0, 4.0] {
        let params = WaterParams {
            fresnel_power: r,
            ..calm_params()
        };
        let (to_reflection, _) = reflection_or_refraction(&ctx, camera, params);
        assert!(
            to_reflection < last,
            "r = {r}: {to_reflection} from the reflection, was {last}"
        );
        last = to_reflection;
    }
    // The Fresnel view agrees: mean F falls as r grows.
    let scene = box_scene(&[], true);
    let mean_f = |r: f32| {
        let p = WaterParams {
            fresnel_power: r,
            ..calm_params()
        };
        let img = render(&ctx, &scene, &frame(camera, p, DebugView::Fresnel), W, H);
        img.pixels()
            .skip((W * H / 2) as usize)
            .map(|p| p[0] as f64)
            .sum::<f64>()
    };
    assert!(mean_f(3.0) < mean_f(0.5));
}

#[test]
fn time_moves_the_ripples_but_not_the_scene() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    let mut r = HeadlessRenderer::new(&ctx, &scene, W, H).unwrap();
    // The paper's water: its only animation is the ripples (caustics, which
    // move the lake bed too, have their own test).
    let mut shot = |t: f32, view: DebugView| {
        let mut f = frame(camera, WaterParams::paper(), view);
        f.time_seconds = t;
        r.render(&ctx, &f).unwrap();
        r.read_image(&ctx).unwrap()
    };
    let a = shot(0.0, DebugView::Final);
    let b = shot(3.0, DebugView::Final);
    let a_again = shot(0.0, DebugView::Final);
    assert_eq!(a, a_again, "a frame is reproducible from its time");
    // Water fills the lower half of the default view; the sky the top.
    let water = mean_diff(&a, &b, 0, H * 3 / 4, W, H);
    let sky = mean_diff(&a, &b, 0, 0, W, H / 6);
    assert!(water > 2.0, "ripples moved: {water}");
    assert_eq!(sky, 0.0, "the sky did not move");
    let s0 = shot(0.0, DebugView::Scene);
    let s1 = shot(3.0, DebugView::Scene);
    assert_eq!(s0, s1, "the scene does not depend on time");
}

#[test]
fn specular_highlight_sits_where_the_sun_is_mirrored() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let camera = Camera {
        eye: Vec3::new(0.0, 5.0, 10.0),
        target: Vec3::new(0.0, 0.0, -10.0),
        ..lake_camera()
    };
    let sun = Vec3::new(0.3, 0.35, -1.0).normalize();
    let params = |strength: f32| WaterParams {
        specular_strength: strength,
        specular_shininess: 400.0,
        normal_flatness: 50.0,
        sun_direction: sun.to_array(),
        ..calm_params()
    };
    let with = render(&ctx, &scene, &frame(camera, params(2.0), DebugView::Final), W, H);
    let without = render(&ctx, &scene, &frame(camera, params(0.0), DebugView::Final), W, H);
    with.save(out_dir().join("specular.png")).ok();
    // Where a flat mirror would show the sun: from the eye along the sun
    // direction mirrored down, to the water.
    let t = camera.eye.y / sun.y;
    let glint = camera.eye + Vec3::new(sun.x, -sun.y, sun.z) * t;
    let uv = projective_uv(camera.clip_from_world(W as f32 / H as f32) * glint.extend(1.0));
    let (gx, gy) = (uv.x * W as f32, uv.y * H as f32);
    let mut sum = (0.0, 0.0, 0.0);
    for (x, y, p) in with.enumerate_pixels() {
        let q = without.get_pixel(x, y);
        let d = (0..3).map(|c| p[c] as f32 - q[c] as f32).sum::<f32>();
        if d > 60.0 {
            sum = (sum.0 + x as f32, sum.1 + y as f32, sum.2 + 1.0);
        }
    }
    assert!(sum.2 > 10.0, "a highlight appears ({} bright pixels)", sum.2);
    let (cx, cy) = (sum.0 / sum.2, sum.1 / sum.2);
    assert!(
        (cx - gx).abs() < 12.0 && (cy - gy).abs() < 12.0,
        "highlight at ({cx}, {cy}), sun mirrored at ({gx}, {gy})"
    );
    let off = WaterParams {
        specular_strength: 0.0,
        ..params(0.0)
    };
    let again = render(&ctx, &scene, &frame(camera, off, DebugView::Final), W, H);
    assert_eq!(again, without, "no highlight with specular_strength 0");
}

#[test]
fn an_obj_scene_loads_and_renders() {
    let Some(ctx) = gpu() else { return };
    let dir = out_dir().join("obj-scene");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("pier.mtl"),
        "newmtl post\nKd 0.9 0.05 0.05\nnewmtl floor\nKd 0.1 0.1 0.1\n",
    )
    .unwrap();
    // A floor below the water, and a red post through it (a quad with no normals).
    std::fs::write(
        dir.join("pier.obj"),
        "mtllib pier.mtl\n\
         o floor\nusemtl floor\nv -10 0 -10\nv 10 0 -10\nv 10 0 10\nv -10 0 10\nf 1 2 3 4\n\
         o post\nusemtl post\nv -1 0 0\nv 1 0 0\nv 1 10 0\nv -1 10 0\nf 5 6 7 8\n",
    )
    .unwrap();
    let scene = water_core::scene::load_obj(&dir.join("pier.obj")).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert_eq!(scene.triangle_count(), 4);
    // Water 40% up the box: 4 m.
    assert!((scene.default_water_height() - 4.0).abs() < 1e-5);
    let params = WaterParams {
        water_height: scene.default_water_height(),
        ..calm_params()
    };
    let img = render(
        &ctx,
        &scene,
        &frame(scene.default_camera(50.0), params, DebugView::Final),
        W,
        H,
    );
    img.save(dir.join("render.png")).ok();
    assert!(count(&img, is_red) > 300, "the red post is drawn");
    let refl = render(
        &ctx,
        &scene,
        &frame(scene.default_camera(50.0), params, DebugView::Reflection),
        W,
        H,
    );
    assert!(count(&refl, is_red) > 100, "and mirrored");
}

#[test]
fn offscreen_targets_follow_their_scales() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let mut r = HeadlessRenderer::new(&ctx, &scene, 200, 100).unwrap();
    let camera = scene.default_camera(55.0);
    r.render(&ctx, &frame(camera, WaterParams::default(), DebugView::Final))
        .unwrap();
    assert_eq!(r.water.main_renderer().offscreen_sizes(), ((100, 50), (100, 50)));
    let params = WaterParams {
        reflection_scale: 0.25,
        refraction_scale: 1.0,
        ..Default::default()
    };
    r.render(&ctx, &frame(camera, params, DebugView::Final)).unwrap();
    assert_eq!(r.water.main_renderer().offscreen_sizes(), ((50, 25), (200, 100)));
}

#[test]
fn bad_parameters_are_errors_not_panics() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let mut r = HeadlessRenderer::new(&ctx, &scene, 64, 64).unwrap();
    let bad = WaterParams {
        fresnel_power: f32::NAN,
        ..Default::default()
    };
    let e = r
        .render(&ctx, &frame(scene.default_camera(55.0), bad, DebugView::Final))
        .unwrap_err();
    assert!(e.to_string().contains("fresnel_power"), "{e}");
    let e = HeadlessRenderer::new(&ctx, &scene, 0, 10).err().unwrap();
    assert!(e.to_string().contains("at least 1x1"), "{e}");
    let huge = ctx.device.limits().max_texture_dimension_2d + 1;
    let e = HeadlessRenderer::new(&ctx, &scene, huge, 10).err().unwrap();
    assert!(e.to_string().contains("max_texture_dimension_2d"), "{e}");
}

#[test]
fn gpu_timings_cover_the_passes_that_ran() {
    let Some(ctx) = gpu() else { return };
    if !ctx.device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
        assert!(!is_llvmpipe(&ctx), "lavapipe must offer TIMESTAMP_QUERY");
        eprintln!("skipping: adapter without TIMESTAMP_QUERY");
        return;
    }
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    let mut r = HeadlessRenderer::new(&ctx, &scene, W, H).unwrap();
    // Off by default: no queries, no timings.
    for _ in 0..4 {
        r.render(&ctx, &frame(camera, WaterParams::default(), DebugView::Final))
            .unwrap();
    }
    assert_eq!(r.water.main_renderer().pass_timings(), None);
    r.water.set_tuning(water_core::RenderTuning {
        gpu_timestamps: true,
        ..Default::default()
    });
    let mut run = |view: DebugView| {
        for _ in 0..4 {
            r.render(&ctx, &frame(camera, WaterParams::default(), view)).unwrap();
        }
        r.water
            .main_renderer()
            .pass_timings()
            .expect("timings arrive within a few frames")
    };
    let full = run(DebugView::Final);
    for (name, ms) in [
        ("reflection", full.reflection_ms),
        ("refraction", full.refraction_ms),
        ("main", full.main_ms),
        ("water", full.water_ms),
    ] {
        let ms = ms.unwrap_or_else(|| panic!("{name} was timed"));
        assert!(ms > 0.0 && ms < 10_000.0, "{name}: {ms} ms");
    }
    let scene_only = run(DebugView::Scene);
    assert!(scene_only.main_ms.is_some());
    assert_eq!(
        (scene_only.reflection_ms, scene_only.water_ms),
        (None, None),
        "no water passes in the scene view"
    );
}

#[test]
fn replacing_the_maps_replaces_the_ripples() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    let mut r = HeadlessRenderer::new(&ctx, &scene, W, H).unwrap();
    let shot = |r: &mut HeadlessRenderer, t: f32| {
        let mut f = frame(camera, WaterParams::paper(), DebugView::Final);
        f.time_seconds = t;
        r.render(&ctx, &f).unwrap();
        r.read_image(&ctx).unwrap()
    };
    let procedural = shot(&mut r, 1.0);
    assert_ne!(procedural, shot(&mut r, 2.0), "procedural ripples move");
    // Uniform maps: a constant offset and a constant normal, so nothing moves.
    let dudv = image::RgbaImage::from_pixel(8, 8, image::Rgba([160, 100, 0, 255]));
    let normal = image::RgbaImage::from_pixel(8, 8, image::Rgba([128, 128, 255, 255]));
    r.water.set_dudv_map(&ctx.device, &ctx.queue, &dudv);
    r.water.set_normal_map(&ctx.device, &ctx.queue, &normal);
    let flat = shot(&mut r, 1.0);
    assert!(mean_diff(&flat, &procedural, 0, H / 2, W, H) > 1.0, "the maps are used");
    assert_eq!(
        flat,
        shot(&mut r, 2.0),
        "constant maps: the water no longer changes with time"
    );
}

/// The crate's own mesh scene through `render` (the renderer's own depth and,
/// with MSAA, its own multisampled colour resolved into the target) at the
/// default look, with every depth effect on, on a scene the defaults were
/// not made for: a 120 m floor with small props, a 10 cm pole through the
/// waterline, a box under water; seen from above and from under the water.
/// Each target gives the frame of the 8-bit forward single-sample one: a
/// mean difference under 0.05 of 255 and under 0.1% of pixels off by more
/// than 24 for another depth format or direction alone; under 1.5 and 2%
/// with MSAA or a float target.
#[test]
fn the_mesh_scene_draws_the_same_water_into_every_target() {
    use water_core::DepthConvention::{Forward, Reversed};
    use wgpu::TextureFormat as F;
    let Some(ctx) = gpu() else { return };
    let (w, h) = (256, 144);
    let scene = box_scene(
        &[
            (Vec3::new(-0.05, -3.0, -0.05), Vec3::new(0.05, 2.5, 0.05), RED),
            (Vec3::new(1.0, 0.0, -2.0), Vec3::new(1.6, 0.6, -1.4), GREEN),
            (Vec3::new(-2.0, -1.5, 1.0), Vec3::new(-1.0, -0.5, 2.0), [0.9, 0.8, 0.2]),
        ],
        true,
    );
    let above = Camera {
        eye: Vec3::new(0.5, 1.8, 6.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        fov_y_degrees: 55.0,
        near: 0.05,
        far: 400.0,
    };
    let below = Camera {
        eye: Vec3::new(0.5, -1.0, 5.0),
        target: Vec3::new(0.0, 0.5, 0.0),
        ..above
    };
    let terrain = builtin_scene();
    let base = WaterRendererDescriptor::new(F::Rgba8UnormSrgb, (w, h));
    let targets = [
        ("reversed Depth32Float", base.with_depth(F::Depth32Float, Reversed)),
        ("Depth24Plus", base.with_depth(F::Depth24Plus, Forward)),
        (
            "4x MSAA, reversed",
            base.with_depth(F::Depth32Float, Reversed).with_sample_count(4),
        ),
        ("Rgba32Float", WaterRendererDescriptor::new(F::Rgba32Float, (w, h))),
    ];
    // "rings": a push beside the props, 1.5 s later, in the height view: the
    // simulation reads the ground (its walls at the props) through the
    // scene's own depth, in the frame's convention.
    let shot = |descriptor: &WaterRendererDescriptor, side: &str, camera: Camera| {
        // "terrain": the built-in lake, its shore where the refraction is
        // empty above the water.
        let (scene, camera) = match side {
            "terrain" => (&terrain, terrain.default_camera(55.0)),
            _ => (&scene, camera),
        };
        let mut r = HeadlessRenderer::with_descriptor(&ctx, scene, descriptor).unwrap();
        let mut f = frame(camera, WaterParams::default(), DebugView::Final);
        if side == "rings" {
            let push = water_core::Disturbance {
                x: 0.0,
                z: -1.0,
                radius: 3.0,
                strength: 0.5,
                time_seconds: 0.0,
            };
            r.water.push_disturbance(push).unwrap();
            f.time_seconds = 1.0;
            f.view = DebugView::Height;
            // Cells of 6 cm: the pole and the green box are walls.
            f.params.sim_area = water_core::params::SimArea::Rect([-8.0, -8.0, 8.0, 8.0]);
        }
        r.render(&ctx, &f).unwrap();
        if descriptor.color_format == F::Rgba32Float {
            encode_srgb8(&r.read_floats(&ctx).unwrap(), w, h)
        } else {
            r.read_image(&ctx).unwrap()
        }
    };
    for (side, camera) in [("above", above), ("below", below), ("rings", above), ("terrain", above)] {
        let reference = shot(&base, side, camera);
        reference.save(out_dir().join(format!("targets-mesh-{side}.png"))).ok();
        for (name, descriptor) in &targets {
            let img = shot(descriptor, side, camera);
            let (mean, off) = difference(&reference, &img);
            println!("{side}, {name}: mean {mean:.3}, {:.2}% off by > 24", off * 100.0);
            // Another depth format or direction alone changes almost nothing
            // (what reads depth must agree); MSAA moves edges and float
            // colour rounds otherwise.
            let same_colour = descriptor.sample_count == 1 && descriptor.color_format == base.color_format;
            let (max_mean, max_off) = if same_colour { (0.05, 0.001) } else { (1.5, 0.02) };
            assert!(
                mean < max_mean && off < max_off,
                "{side}, {name}: mean {mean}, {off} of pixels"
            );
        }
    }
}

/// Props (boxes and balls an app moves, drawn beside the mesh scene with
/// `SceneLayers`) are drawn on every target the water supports, whichever
/// renderer they were made with (one set of props for several targets): a
/// red box above the water, in the final frame and in the reflection, with
/// the red pixels of the 8-bit forward single-sample frame within 10% on
/// reversed depth, `Depth24Plus`, 4x MSAA and HDR `Rgba16Float` with 4x
/// MSAA and reversed depth.
#[test]
fn props_are_drawn_on_every_target() {
    use water_core::DepthConvention::{Forward, Reversed};
    use water_core::{
        MeshScene, Water, headless::create_target, headless::render_scene, low_level::WaterRenderer, scene::Prop,
        scene::PropShape, scene::Props, scene::SceneLayers,
    };
    use wgpu::TextureFormat as F;
    let Some(ctx) = gpu() else { return };
    let (w, h) = (256, 144);
    let scene = box_scene(&[], true);
    let camera = Camera {
        eye: Vec3::new(0.5, 1.8, 6.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        fov_y_degrees: 55.0,
        near: 0.05,
        far: 400.0,
    };
    let red_box = Prop {
        shape: PropShape::Box,
        world_from_local: glam::Mat4::from_translation(Vec3::new(0.0, 0.9, -1.0)),
        color: [0.9, 0.03, 0.03],
        checker: 0.0,
    };
    let base = WaterRendererDescriptor::new(F::Rgba8UnormSrgb, (w, h));
    let targets = [
        ("8-bit sRGB, forward", base),
        ("reversed Depth32Float", base.with_depth(F::Depth32Float, Reversed)),
        ("Depth24Plus", base.with_depth(F::Depth24Plus, Forward)),
        ("4x MSAA", base.with_sample_count(4)),
        (
            "Rgba16Float, 4x MSAA, reversed",
            WaterRendererDescriptor::new(F::Rgba16Float, (w, h))
                .with_depth(F::Depth32Float, Reversed)
                .with_sample_count(4),
        ),
    ];
    let mut counts = Vec::new();
    // Made with the plain renderer, drawn on every target.
    let plain = WaterRenderer::new(&ctx.device, &ctx.queue, &base).unwrap();
    let mut props = Props::new(&ctx.device, &plain);
    props.set(&ctx.queue, &[red_box]);
    for (name, descriptor) in &targets {
        let mut water = Water::new(&ctx.device, &ctx.queue, descriptor).unwrap();
        let mesh = MeshScene::new(&ctx.device, &ctx.queue, water.main_renderer(), &scene).unwrap();
        let mut layers = SceneLayers {
            base: mesh,
            over: props,
        };
        let target = create_target(&ctx.device, descriptor.color_format, (w, h));
        let view = target.create_view(&Default::default());
        let mut shot = |debug: DebugView| {
            let f = frame(camera, calm_params(), debug);
            render_scene(&ctx, &mut water, &mut layers, &f, &view).unwrap();
            if descriptor.color_format == F::Rgba16Float {
                encode_srgb8(
                    &water_core::headless::read_texture_floats(&ctx.device, &ctx.queue, &target).unwrap(),
                    w,
                    h,
                )
            } else {
                water_core::headless::read_texture(&ctx.device, &ctx.queue, &target).unwrap()
            }
        };
        let (final_frame, reflection) = (shot(DebugView::Final), shot(DebugView::Reflection));
        final_frame
            .save(out_dir().join(format!("props-{}.png", counts.len())))
            .ok();
        let (in_frame, in_mirror) = (count(&final_frame, is_red), count(&reflection, is_red));
        println!("{name}: {in_frame} red pixels in the frame, {in_mirror} in the reflection");
        assert!(
            in_frame > 500 && in_mirror > 200,
            "{name}: the props are drawn ({in_frame}, {in_mirror})"
        );
        counts.push((in_frame, in_mirror));
        props = layers.over;
    }
    let (frame0, mirror0) = counts[0];
    for ((name, _), (in_frame, in_mirror)) in targets.iter().zip(&counts) {
        let near = |a: usize, b: usize| (a as f64 / b as f64 - 1.0).abs() < 0.1;
        assert!(
            near(*in_frame, frame0) && near(*in_mirror, mirror0),
            "{name}: {in_frame} and {in_mirror} red pixels against {frame0} and {mirror0}"
        );
    }
}
