//! Bodies of water at their own levels, written as an app would from the
//! README: a pond above a lake, two bodies sharing a level, one out of view,
//! a river that flows, pushes landing on the body under them, bad bodies.

mod common;

use common::*;
use glam::{Vec2, Vec3};
use image::RgbaImage;
use water_core::{
    Camera, DebugView, Disturbance, Frame, MeshScene, Scene, ScenePass, WaterBody, WaterParams,
    WaterRendererDescriptor, WaterShape, bodies::RiverPoint, headless::GpuContext, headless::create_target,
    headless::read_texture, low_level::WaterBodies, scene::builtin_scene, stats::BodyDraw,
};

const W: u32 = 256;
const H: u32 = 160;

/// What an app holds: the bodies' water, its scene, a target.
struct App {
    water: WaterBodies,
    scene: MeshScene,
    target: wgpu::Texture,
}

impl App {
    fn new(ctx: &GpuContext, scene: &Scene, size: (u32, u32)) -> Self {
        Self::with_descriptor(
            ctx,
            scene,
            &WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, size),
        )
    }

    /// Through the app's own target of `descriptor`'s format (resolved by the
    /// renderer when multisampled).
    fn with_descriptor(ctx: &GpuContext, scene: &Scene, descriptor: &WaterRendererDescriptor) -> Self {
        let (descriptor, size) = (*descriptor, descriptor.size);
        let water = WaterBodies::new(&ctx.device, &ctx.queue, &descriptor).unwrap();
        let mesh = MeshScene::new(&ctx.device, &ctx.queue, water.main_renderer(), scene).unwrap();
        Self {
            water,
            scene: mesh,
            target: create_target(&ctx.device, descriptor.color_format, size),
        }
    }

    fn render(&mut self, ctx: &GpuContext, frame: &Frame) -> RgbaImage {
        ctx.checked(|| {
            self.water.prepare(&ctx.device, &ctx.queue, frame, &mut self.scene)?;
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            let view = self.target.create_view(&Default::default());
            self.water.render(&mut encoder, &self.scene, &view)?;
            ctx.queue.submit([encoder.finish()]);
            ctx.wait()
        })
        .unwrap();
        read_texture(&ctx.device, &ctx.queue, &self.target).unwrap()
    }

    /// Body `i`'s offscreen target, read back.
    fn offscreen(&self, ctx: &GpuContext, i: usize, pass: ScenePass) -> RgbaImage {
        let r = self.water.renderer(i).unwrap();
        ctx.checked(|| read_texture(&ctx.device, &ctx.queue, r.offscreen_target(pass).unwrap().color_texture))
            .unwrap()
    }
}

const YELLOW: [f32; 3] = [0.9, 0.8, 0.0];
const BLUE: [f32; 3] = [0.0, 0.1, 1.0];

fn is_yellow(p: [u8; 3]) -> bool {
    p[0] > 80 && p[1] > 70 && (p[2] as u32) * 3 < p[1] as u32
}

fn is_dark(p: [u8; 3]) -> bool {
    p.iter().all(|&c| c < 40)
}

/// A lake at 0 m over a dark bed, a raised plateau whose top (yellow, at
/// 8 m) holds a pond at 10 m, and a tower between them: red below 9 m,
/// green above.
fn pond_and_lake() -> (Scene, Vec<WaterBody>) {
    let mut s = box_scene(
        &[
            (Vec3::new(16.0, -4.0, -20.0), Vec3::new(50.0, 8.0, 20.0), YELLOW),
            (Vec3::new(11.0, -4.0, -2.0), Vec3::new(15.0, 9.0, 2.0), RED),
            (Vec3::new(11.0, 9.0, -2.0), Vec3::new(15.0, 24.0, 2.0), GREEN),
        ],
        true,
    );
    s.water_height = None;
    let lake = WaterBody::new("lake", 0.0, WaterShape::Rect([-60.0, -40.0, 10.0, 40.0])).with_look(WaterParams {
        water_tint: BLUE,
        tint_strength: 0.6,
        ..calm_params()
    });
    let pond = WaterBody::new(
        "pond",
        10.0,
        WaterShape::Circle {
            center: [33.0, 0.0],
            radius: 12.0,
        },
    )
    .with_look(WaterParams {
        water_tint: [0.0, 0.9, 0.3],
        tint_strength: 0.6,
        ..calm_params()
    });
    (s, vec![lake, pond])
}

/// From the lake's far side, above both, looking past the tower at the pond.
fn overview() -> Camera {
    Camera {
        eye: Vec3::new(-30.0, 28.0, -30.0),
        target: Vec3::new(20.0, 4.0, 0.0),
        fov_y_degrees: 60.0,
        near: 0.5,
        far: 400.0,
    }
}

/// Where a world point lands on a `w` x `h` image seen from `camera`.
fn pixel(camera: &Camera, p: Vec3, (w, h): (u32, u32)) -> (u32, u32) {
    let c = camera.clip_from_world(w as f32 / h as f32) * p.extend(1.0);
    let ndc = c.truncate() / c.w;
    (
        ((ndc.x * 0.5 + 0.5) * w as f32) as u32,
        ((0.5 - ndc.y * 0.5) * h as f32) as u32,
    )
}

#[test]
fn a_pond_above_a_lake_mirrors_and_shows_only_its_own_side() {
    let Some(ctx) = gpu() else { return };
    let (scene, bodies) = pond_and_lake();
    let mut app = App::new(&ctx, &scene, (W, H));
    app.water.set_bodies(&ctx.device, &ctx.queue, bodies).unwrap();
    let camera = overview();
    let frame = frame(camera, calm_params(), DebugView::Final);
    let img = app.render(&ctx, &frame);
    img.save(out_dir().join("bodies-pond-and-lake.png")).unwrap();
    let stats = app.water.stats().clone();
    assert_eq!(stats.bodies, vec![BodyDraw::Passes, BodyDraw::Passes], "{stats:?}");
    assert_eq!(stats.offscreen_pairs, 2);

    // The lake's mirror holds the tower from 0 m up: its red foot and its green top.
    let lake_mirror = app.offscreen(&ctx, 0, ScenePass::Reflection);
    let pond_mirror = app.offscreen(&ctx, 1, ScenePass::Reflection);
    lake_mirror.save(out_dir().join("bodies-lake-reflection.png")).unwrap();
    pond_mirror.save(out_dir().join("bodies-pond-reflection.png")).unwrap();
    let (lake_red, lake_green) = (count(&lake_mirror, is_red), count(&lake_mirror, is_green));
    assert!(
        lake_red > 30 && lake_green > 30,
        "lake mirror: red {lake_red}, green {lake_green}"
    );
    // The pond's only from 10 m up: green, no red (below 9 m), no yellow
    // plateau (its top at 8 m).
    let (pond_red, pond_green) = (count(&pond_mirror, is_red), count(&pond_mirror, is_green));
    assert!(pond_green > 30, "pond mirror: green {pond_green}");
    assert_eq!(pond_red, 0, "the pond's mirror shows the tower below its level");
    assert_eq!(
        count(&pond_mirror, is_yellow),
        0,
        "the pond's mirror shows the plateau under it"
    );

    // Through the pond, its own floor (the plateau's top at 8 m): the
    // pond's refraction holds it where the pond is; the lake's (cut at 0 m)
    // holds the dark bed there instead, so a pond drawn from it would show that.
    let pond_under = app.offscreen(&ctx, 1, ScenePass::Refraction);
    let lake_under = app.offscreen(&ctx, 0, ScenePass::Refraction);
    pond_under.save(out_dir().join("bodies-pond-refraction.png")).unwrap();
    let (w, h) = pond_under.dimensions();
    let centre = pixel(&camera, Vec3::new(33.0, 10.0, 0.0), (w, h));
    let p = pond_under.get_pixel(centre.0, centre.1);
    assert!(is_yellow([p[0], p[1], p[2]]), "pond refraction at its centre: {p:?}");
    let q = lake_under.get_pixel(centre.0, centre.1);
    assert!(
        !is_yellow([q[0], q[1], q[2]]),
        "the lake's refraction at the pond: {q:?}"
    );
    let lake_px = pixel(&camera, Vec3::new(-10.0, 0.0, 0.0), (w, h));
    let q = lake_under.get_pixel(lake_px.0, lake_px.1);
    assert!(is_dark([q[0], q[1], q[2]]), "the lake's refraction at the lake: {q:?}");

    // Each body shows the colour of its own look: the pond green, the lake blue.
    let at = |x: f32, y: f32, z: f32| {
        let (px, py) = pixel(&camera, Vec3::new(x, y, z), (W, H));
        let p = img.get_pixel(px, py);
        [p[0], p[1], p[2]]
    };
    let pond_px = at(33.0, 10.0, 4.0);
    let lake_px = at(-15.0, 0.0, 10.0);
    assert!(
        pond_px[1] > pond_px[2] + 10 && pond_px[1] > pond_px[0] + 20,
        "pond {pond_px:?}"
    );
    assert!(
        lake_px[2] > lake_px[1] + 20 && lake_px[2] > lake_px[0] + 20,
        "lake {lake_px:?}"
    );
    // Outside the pond's circle, inside its bounding square, no water: the plateau.
    let corner = at(25.0, 9.0, -9.5);
    assert!(is_yellow(corner), "plateau corner outside the pond: {corner:?}");
}

#[test]
fn bodies_out_of_view_cost_no_pass_and_one_level_renders_one_pair() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[(Vec3::new(-2.0, -1.0, -2.0), Vec3::new(2.0, 3.0, 2.0), RED)], true);
    let camera = Camera {
        eye: Vec3::new(0.0, 12.0, 30.0),
        target: Vec3::ZERO,
        fov_y_degrees: 50.0,
        near: 0.5,
        far: 300.0,
    };
    let params = calm_params();
    let f = frame(camera, params, DebugView::Final);
    // One rectangle, then the same water as two halves at one level.
    let whole = vec![WaterBody::new(
        "whole",
        0.0,
        WaterShape::Rect([-30.0, -30.0, 30.0, 30.0]),
    )];
    let halves = vec![
        WaterBody::new("west", 0.0, WaterShape::Rect([-30.0, -30.0, 0.0, 30.0])),
        WaterBody::new("east", 0.0, WaterShape::Rect([0.0, -30.0, 30.0, 30.0])),
        // Behind the camera, and another level: no pass.
        WaterBody::new("behind", 3.0, WaterShape::Rect([-10.0, 60.0, 10.0, 80.0])),
    ];
    let mut app = App::new(&ctx, &scene, (W, H));
    app.water.set_bodies(&ctx.device, &ctx.queue, whole).unwrap();
    let one = app.render(&ctx, &f);
    app.water.set_bodies(&ctx.device, &ctx.queue, halves).unwrap();
    let two = app.render(&ctx, &f);
    two.save(out_dir().join("bodies-halves.png")).unwrap();
    let stats = app.water.stats().clone();
    assert_eq!(
        stats.bodies,
        vec![BodyDraw::Passes, BodyDraw::Passes, BodyDraw::Culled],
        "{stats:?}"
    );
    assert_eq!(stats.offscreen_pairs, 1, "{stats:?}");
    assert_eq!(stats.levels.len(), 1);
    assert_eq!(stats.levels[0].bodies, vec![0, 1]);
    let east = app.water.renderer(1).unwrap();
    assert_eq!(
        east.offscreen_passes().count(),
        0,
        "the second body at a level renders its own passes"
    );
    assert!(!app.water.renderer(2).unwrap().water_drawn());
    // The halves draw exactly the whole: no seam, the same mirror.
    let (mean, off) = difference(&one, &two);
    assert!(
        mean < 0.05 && off == 0.0,
        "halves differ from the whole: mean {mean}, {off} of pixels"
    );

    // Beyond the budget: the farther level falls back (no pass), said by the stats.
    let mut bodies = app.water.bodies().to_vec();
    bodies[2] = WaterBody::new("far", 2.0, WaterShape::Rect([-30.0, -80.0, 30.0, -40.0]));
    app.water.set_bodies(&ctx.device, &ctx.queue, bodies).unwrap();
    app.water.set_level_budget(1);
    let fallback = app.render(&ctx, &f);
    let stats = app.water.stats().clone();
    assert_eq!(
        stats.bodies,
        vec![BodyDraw::Passes, BodyDraw::Passes, BodyDraw::Fallback],
        "{stats:?}"
    );
    assert_eq!(stats.offscreen_pairs, 1);
    // The far body is drawn: it covers ground the two-body frame showed.
    let (far_x, far_y) = pixel(&camera, Vec3::new(0.0, 2.0, -60.0), (W, H));
    let (a, b) = (two.get_pixel(far_x, far_y), fallback.get_pixel(far_x, far_y));
    assert_ne!(a, b, "the fallback body is not drawn");
    app.water.set_level_budget(2);
    app.render(&ctx, &f);
    assert_eq!(app.water.stats().offscreen_pairs, 2);
}

#[test]
fn one_body_is_todays_frame_pixel_for_pixel() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let params = WaterParams::default();
    let f = Frame {
        time_seconds: 1.5,
        ..frame(scene.default_camera(55.0), params, DebugView::Final)
    };
    let today = render(&ctx, &scene, &f, W, H);
    let mut app = App::new(&ctx, &scene, (W, H));
    assert_eq!(app.render(&ctx, &f), today, "no bodies: not today's frame");
    // Today's water as a body: the same level and extent.
    let extent = app.water.main_renderer().water_extent();
    let body = WaterBody::new("lake", params.water_height, WaterShape::Rect(extent));
    app.water.set_bodies(&ctx.device, &ctx.queue, vec![body]).unwrap();
    let as_body = app.render(&ctx, &f);
    as_body.save(out_dir().join("bodies-one.png")).unwrap();
    assert_eq!(as_body, today, "one body: not today's frame");
}

#[test]
fn bad_bodies_are_refused_and_change_nothing() {
    let Some(ctx) = gpu() else { return };
    let (scene, bodies) = pond_and_lake();
    let mut app = App::new(&ctx, &scene, (W, H));
    app.water.set_bodies(&ctx.device, &ctx.queue, bodies.clone()).unwrap();
    let mut bad = bodies.clone();
    bad.push(WaterBody::new(
        "creek",
        1.0,
        WaterShape::River(vec![RiverPoint {
            position: [0.0, 0.0],
            width: 3.0,
            speed: 1.0,
        }]),
    ));
    let e = app.water.set_bodies(&ctx.device, &ctx.queue, bad).unwrap_err();
    assert_eq!(
        e.to_string(),
        "water body `creek`: `shape.river` needs at least 2 points, got 1"
    );
    assert_eq!(app.water.bodies(), &bodies[..]);
}

#[test]
fn a_push_on_the_pond_rings_the_pond_and_not_the_lake() {
    let Some(ctx) = gpu() else { return };
    let (scene, bodies) = pond_and_lake();
    let mut app = App::new(&ctx, &scene, (W, H));
    app.water.set_bodies(&ctx.device, &ctx.queue, bodies).unwrap();
    let camera = overview();
    let f = |t: f32| Frame {
        time_seconds: t,
        ..frame(camera, calm_params(), DebugView::Final)
    };
    let calm = app.render(&ctx, &f(1.0));
    let pushed = app.water.push_disturbance(Disturbance::at(33.0, 0.0, 0.2)).unwrap();
    assert_eq!(pushed, Some(1), "the push did not land on the pond");
    assert_eq!(
        app.water.push_disturbance(Disturbance::at(200.0, 0.0, 0.2)).unwrap(),
        None
    );
    let rings = app.render(&ctx, &f(1.0));
    rings.save(out_dir().join("bodies-pond-rings.png")).unwrap();
    assert_eq!(app.water.renderer(0).unwrap().disturbances().len(), 0);
    let region = |x: f32, y: f32, z: f32, r: u32| {
        let (px, py) = pixel(&camera, Vec3::new(x, y, z), (W, H));
        (
            px.saturating_sub(r),
            py.saturating_sub(r),
            (px + r).min(W),
            (py + r).min(H),
        )
    };
    let (x0, y0, x1, y1) = region(33.0, 10.0, 0.0, 12);
    let pond_change = mean_diff(&calm, &rings, x0, y0, x1, y1);
    let (x0, y0, x1, y1) = region(-15.0, 0.0, 0.0, 12);
    let lake_change = mean_diff(&calm, &rings, x0, y0, x1, y1);
    assert!(pond_change > 2.0, "no rings on the pond: {pond_change}");
    assert_eq!(lake_change, 0.0, "the lake moved with the pond's push");
}

/// A river along +x, then bending to run along -z, seen from straight above.
fn river() -> (Scene, WaterBody, Camera) {
    let mut scene = box_scene(&[], true);
    scene.water_height = None;
    let p = |x: f32, z: f32| RiverPoint {
        position: [x, z],
        width: 10.0,
        speed: 4.0,
    };
    let body = WaterBody::new(
        "river",
        0.0,
        WaterShape::River(vec![p(-60.0, 6.0), p(6.0, 6.0), p(6.0, -60.0)]),
    );
    let camera = Camera {
        eye: Vec3::new(0.0, 30.0, 0.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        fov_y_degrees: 50.0,
        near: 0.5,
        far: 200.0,
    };
    (scene, body, camera)
}

fn river_params() -> WaterParams {
    WaterParams {
        wave_speed: 0.0,
        ..WaterParams::default()
    }
}

/// The shift (pixels, x and y) that best carries the `n` x `n` window at
/// `(cx, cy)` of `a` onto `b`, to a fraction of a pixel.
fn best_shift(a: &RgbaImage, b: &RgbaImage, (cx, cy): (u32, u32), n: i32, search: i32) -> Vec2 {
    let sad = |dx: i32, dy: i32| {
        let mut s = 0.0f64;
        for y in -n / 2..n / 2 {
            for x in -n / 2..n / 2 {
                let p = a.get_pixel((cx as i32 + x) as u32, (cy as i32 + y) as u32);
                let q = b.get_pixel((cx as i32 + x + dx) as u32, (cy as i32 + y + dy) as u32);
                s += (0..3).map(|c| (p[c] as f64 - q[c] as f64).abs()).sum::<f64>();
            }
        }
        s
    };
    let mut best = (f64::MAX, 0, 0);
    for dy in -search..=search {
        for dx in -search..=search {
            let s = sad(dx, dy);
            if s < best.0 {
                best = (s, dx, dy);
            }
        }
    }
    let (s0, dx, dy) = best;
    let refine = |m: f64, p: f64| {
        let d = m - 2.0 * s0 + p;
        if d > 0.0 { (0.5 * (m - p) / d) as f32 } else { 0.0 }
    };
    Vec2::new(
        dx as f32 + refine(sad(dx - 1, dy), sad(dx + 1, dy)),
        dy as f32 + refine(sad(dx, dy - 1), sad(dx, dy + 1)),
    )
}

#[test]
fn a_river_carries_its_ripples_downstream_at_its_speed_without_a_jump() {
    let Some(ctx) = gpu() else { return };
    let (scene, body, camera) = river();
    let size = (256, 256);
    let mut app = App::new(&ctx, &scene, size);
    app.water
        .set_bodies(&ctx.device, &ctx.queue, vec![body.clone()])
        .unwrap();
    let at = |app: &mut App, t: f32| {
        app.render(
            &ctx,
            &Frame {
                time_seconds: t,
                ..frame(camera, river_params(), DebugView::Normals)
            },
        )
    };
    // Half a period apart around the middle of a phase, where one layer
    // carries nearly all the weight.
    let (t0, t1) = (0.875, 1.125);
    let (a, b) = (at(&mut app, t0), at(&mut app, t1));
    a.save(out_dir().join("bodies-river-normals.png")).unwrap();
    // Pixels per metre along x and z, from the camera.
    let origin = Vec3::ZERO;
    let px = |p: Vec3| {
        let c = camera.clip_from_world(1.0) * p.extend(1.0);
        Vec2::new(c.x / c.w * 128.0, -c.y / c.w * 128.0)
    };
    let per_x = px(Vec3::X) - px(origin);
    let per_z = px(Vec3::Z) - px(origin);
    for (name, point) in [
        ("upstream leg", Vec3::new(-8.0, 0.0, 6.0)),
        ("after the bend", Vec3::new(6.0, 0.0, -8.0)),
    ] {
        let flow = body.flow(Vec2::new(point.x, point.z));
        let expected = (per_x * flow.x + per_z * flow.y) * (t1 - t0);
        let c = px(point) + Vec2::splat(128.0);
        let shift = best_shift(&a, &b, (c.x as u32, c.y as u32), 24, 13);
        let along = shift.dot(expected.normalize());
        let across = shift.perp_dot(expected.normalize());
        assert!(
            (along / expected.length() - 1.0).abs() < 0.1 && across.abs() < 0.1 * expected.length(),
            "{name}: pattern moved {shift} px, the flow says {expected} px"
        );
    }
    // No reset jump: around a phase's end (t = 2 s), no frame differs from
    // the one 1/60 s before by more than twice the median change.
    let (cx, cy) = {
        let c = px(Vec3::new(-8.0, 0.0, 6.0)) + Vec2::splat(128.0);
        (c.x as u32, c.y as u32)
    };
    let window = (cx - 20, cy - 10, cx + 20, cy + 10);
    let mut prev = at(&mut app, 1.75);
    let mut changes = Vec::new();
    for k in 1..=30 {
        let next = at(&mut app, 1.75 + k as f32 / 60.0);
        changes.push(mean_diff(&prev, &next, window.0, window.1, window.2, window.3));
        prev = next;
    }
    let mut sorted = changes.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let largest = sorted[sorted.len() - 1];
    assert!(median > 0.2, "the river does not move: {changes:?}");
    assert!(
        largest <= 2.0 * median,
        "a jump: {largest} against a median {median}: {changes:?}"
    );
    // Outside the river: no water (the floor).
    let out = px(Vec3::new(-8.0, -4.0, -8.0)) + Vec2::splat(128.0);
    let p = a.get_pixel(out.x as u32, out.y as u32);
    // (The normals view shows the water's up-pointing normal as bright green.)
    assert!(p[1] < 120, "water outside the river's banks: {p:?}");
}

/// An OBJ as a level editor writes one: a low-poly ground of a few big
/// triangles with a raised block, a `Water` plane over the low ground
/// (subdivided, at 0.5 m) and a `water_basin` quad on the block (at 4.2 m).
const LEVEL_OBJ: &str = "\
o Ground
v -40 0 -40
v 40 0 -40
v 40 0 40
v -40 0 40
f 1 4 3
f 1 3 2
o Block
v 10 0 -10
v 20 0 -10
v 20 4 -10
v 10 4 -10
v 10 0 0
v 20 0 0
v 20 4 0
v 10 4 0
f 5 8 7
f 5 7 6
f 9 10 11
f 9 11 12
f 8 12 11
f 8 11 7
f 5 6 10
f 5 10 9
f 6 7 11
f 6 11 10
f 5 9 12
f 5 12 8
o Water
v -30 0.5 -30
v 0 0.5 -30
v 5 0.5 -30
v -30 0.5 30
v 0 0.5 30
v 5 0.5 30
f 13 16 17
f 13 17 14
f 14 17 18
f 14 18 15
o water_basin
v 12 4.2 -8
v 18 4.2 -8
v 18 4.2 -2
v 12 4.2 -2
f 19 22 21
f 19 21 20
";

#[test]
fn meshes_named_water_in_a_users_obj_become_bodies() {
    let Some(ctx) = gpu() else { return };
    let scene =
        water_core::scene::load_obj_bytes(LEVEL_OBJ.as_bytes(), "level.obj", std::path::Path::new(".")).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert_eq!(scene.triangle_count(), 2 + 12, "a water plane was drawn as ground");
    let names: Vec<(&str, f32)> = scene.water_bodies.iter().map(|b| (b.name.as_str(), b.level)).collect();
    assert_eq!(names, vec![("Water", 0.5), ("water_basin", 4.2)]);
    assert_eq!(scene.water_bodies[0].shape, WaterShape::Rect([-30.0, -30.0, 5.0, 30.0]));
    let mut app = App::new(&ctx, &scene, (W, H));
    app.water
        .set_bodies(&ctx.device, &ctx.queue, scene.water_bodies.clone())
        .unwrap();
    let camera = Camera {
        eye: Vec3::new(-10.0, 30.0, 35.0),
        target: Vec3::new(5.0, 0.0, -5.0),
        fov_y_degrees: 55.0,
        near: 0.5,
        far: 300.0,
    };
    let img = app.render(&ctx, &frame(camera, calm_params(), DebugView::Normals));
    img.save(out_dir().join("bodies-level-obj.png")).unwrap();
    assert_eq!(app.water.stats().offscreen_pairs, 2);
    let water = |x: f32, y: f32, z: f32| {
        let (px, py) = pixel(&camera, Vec3::new(x, y, z), (W, H));
        img.get_pixel(px, py)[1] > 200
    };
    // (The normals view shows water's upward normal as bright green.)
    assert!(water(-15.0, 0.5, 0.0), "no water on the low ground");
    assert!(water(15.0, 4.2, -5.0), "no water in the basin on the block");
    assert!(!water(25.0, 0.0, 20.0), "water beyond the plane's outline");
}

#[test]
fn a_round_ponds_simulation_has_walls_at_its_outline() {
    let Some(ctx) = gpu() else { return };
    let (scene, bodies) = pond_and_lake();
    let mut app = App::new(&ctx, &scene, (W, H));
    app.water.set_bodies(&ctx.device, &ctx.queue, bodies).unwrap();
    app.water.push_disturbance(Disturbance::at(36.0, 3.0, 0.1)).unwrap();
    app.render(&ctx, &frame(overview(), calm_params(), DebugView::Final));
    let sim = app.water.renderer(1).unwrap().simulation();
    let speeds = sim.read_speeds(&ctx.device, &ctx.queue).expect("the pond simulates");
    let n = sim.resolution() as usize;
    let [x0, z0, x1, z1] = sim.rect();
    let cell = |i: usize, j: usize| {
        Vec2::new(
            x0 + (i as f32 + 0.5) / n as f32 * (x1 - x0),
            z0 + (j as f32 + 0.5) / n as f32 * (z1 - z0),
        )
    };
    let (mut walls_out, mut out, mut open_in, mut inside) = (0, 0, 0, 0);
    for j in 0..n {
        for i in 0..n {
            let d = cell(i, j).distance(Vec2::new(33.0, 0.0));
            let wall = speeds[j * n + i][0] == 0.0;
            if d > 12.5 {
                out += 1;
                walls_out += usize::from(wall);
            } else if d < 11.5 {
                inside += 1;
                open_in += usize::from(!wall);
            }
        }
    }
    assert_eq!(walls_out, out, "cells outside the pond's circle that are not walls");
    assert_eq!(open_in, inside, "cells inside the pond that are walls");
    // The rings stay inside: nothing moves outside the circle.
    for t in [0.5, 1.5, 3.0] {
        app.render(
            &ctx,
            &Frame {
                time_seconds: t,
                ..frame(overview(), calm_params(), DebugView::Final)
            },
        );
    }
    let sim = app.water.renderer(1).unwrap().simulation();
    let state = sim.read_state(&ctx.device, &ctx.queue).unwrap();
    let (mut moved_in, mut moved_out) = (0.0f32, 0.0f32);
    for j in 0..n {
        for i in 0..n {
            let d = cell(i, j).distance(Vec2::new(33.0, 0.0));
            let h = state[j * n + i][0].abs();
            if d > 12.5 {
                moved_out = moved_out.max(h);
            } else {
                moved_in = moved_in.max(h);
            }
        }
    }
    assert!(
        moved_in > 1e-3 && moved_out == 0.0,
        "inside {moved_in}, outside {moved_out}"
    );
}

#[test]
fn a_push_on_a_river_drifts_downstream_with_it() {
    let Some(ctx) = gpu() else { return };
    let mut scene = box_scene(&[], true);
    scene.water_height = None;
    let p = |x: f32, speed: f32| RiverPoint {
        position: [x, 0.0],
        width: 60.0,
        speed,
    };
    let camera = Camera {
        eye: Vec3::new(0.0, 40.0, 30.0),
        target: Vec3::ZERO,
        fov_y_degrees: 50.0,
        near: 0.5,
        far: 300.0,
    };
    // The same wide river flowing at 3 m/s and standing still, a push on each.
    let mut centres = Vec::new();
    for speed in [3.0, 0.0] {
        let mut app = App::new(&ctx, &scene, (W, H));
        let river = WaterBody::new("river", 0.0, WaterShape::River(vec![p(-60.0, speed), p(60.0, speed)]));
        app.water.set_bodies(&ctx.device, &ctx.queue, vec![river]).unwrap();
        app.water.push_disturbance(Disturbance::at(-10.0, 0.0, 0.0)).unwrap();
        let t = 2.0;
        app.render(
            &ctx,
            &Frame {
                time_seconds: t,
                ..frame(camera, calm_params(), DebugView::Final)
            },
        );
        let sim = app.water.renderer(0).unwrap().simulation();
        let state = sim.read_state(&ctx.device, &ctx.queue).unwrap();
        let n = sim.resolution() as usize;
        let [x0, _, x1, _] = sim.rect();
        // Where the rings' energy lies along the river: the mean x weighted by h^2.
        let (mut sum, mut weight) = (0.0f64, 0.0f64);
        for j in 0..n {
            for i in 0..n {
                let h = f64::from(state[j * n + i][0]);
                let x = f64::from(x0 + (i as f32 + 0.5) / n as f32 * (x1 - x0));
                sum += x * h * h;
                weight += h * h;
            }
        }
        assert!(weight > 0.0, "no rings at {speed} m/s");
        centres.push(sum / weight);
    }
    let drift = centres[0] - centres[1];
    // 2 s at 3 m/s: 6 m, within 10% (the rings spread 12 m across a river
    // 60 m wide, where the water runs at 97% of its middle's speed or more).
    assert!(
        (drift - 6.0).abs() < 0.6,
        "the rings drifted {drift:.2} m (centres {centres:?}), the river carries them 6 m"
    );
}

/// Two levels through 4x MSAA and reversed depth (the renderers of the
/// bodies after the first have no main targets of their own: the first's
/// are used) give the single-sample forward frame.
#[test]
fn bodies_render_the_same_through_msaa_and_reversed_depth() {
    let Some(ctx) = gpu() else { return };
    let (scene, bodies) = pond_and_lake();
    let f = frame(overview(), calm_params(), DebugView::Final);
    let mut plain = App::new(&ctx, &scene, (W, H));
    plain.water.set_bodies(&ctx.device, &ctx.queue, bodies.clone()).unwrap();
    let a = plain.render(&ctx, &f);
    let descriptor = WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, (W, H))
        .with_depth(wgpu::TextureFormat::Depth32Float, water_core::DepthConvention::Reversed)
        .with_sample_count(4);
    let mut msaa = App::with_descriptor(&ctx, &scene, &descriptor);
    msaa.water.set_bodies(&ctx.device, &ctx.queue, bodies).unwrap();
    let b = msaa.render(&ctx, &f);
    b.save(out_dir().join("bodies-msaa-reversed.png")).unwrap();
    assert_eq!(msaa.water.stats().offscreen_pairs, 2);
    let (mean, off) = difference(&a, &b);
    assert!(mean < 1.5 && off < 0.02, "mean {mean}, {off} of pixels off");
}

/// A flow-map image on a rectangle of still water (as three.js `Water2`'s
/// `flowMap`): its ripples move as the map says.
#[test]
fn a_flow_map_moves_a_ponds_ripples_as_it_says() {
    let Some(ctx) = gpu() else { return };
    let mut scene = box_scene(&[], true);
    scene.water_height = None;
    let camera = Camera {
        eye: Vec3::new(0.0, 30.0, 0.0),
        target: Vec3::ZERO,
        fov_y_degrees: 50.0,
        near: 0.5,
        far: 200.0,
    };
    let size = (256, 256);
    let mut app = App::new(&ctx, &scene, size);
    let pond = WaterBody::new("pond", 0.0, WaterShape::Rect([-40.0, -40.0, 40.0, 40.0]));
    app.water.set_bodies(&ctx.device, &ctx.queue, vec![pond]).unwrap();
    // Everywhere: full speed along +x and half speed up the image (-z).
    let map = image::RgbaImage::from_pixel(8, 8, image::Rgba([255, 192, 128, 255]));
    app.water
        .set_flow_map(&ctx.device, &ctx.queue, 0, Some((&map, 4.0)))
        .unwrap();
    let at = |app: &mut App, t: f32| {
        app.render(
            &ctx,
            &Frame {
                time_seconds: t,
                ..frame(camera, river_params(), DebugView::Normals)
            },
        )
    };
    let (t0, t1) = (0.875, 1.125);
    let (a, b) = (at(&mut app, t0), at(&mut app, t1));
    let px = |p: Vec3| {
        let c = camera.clip_from_world(1.0) * p.extend(1.0);
        Vec2::new(c.x / c.w * 128.0, -c.y / c.w * 128.0)
    };
    let flow = Vec2::new(4.0, -4.0 * (192.0 / 255.0 * 2.0 - 1.0));
    let expected = ((px(Vec3::X) - px(Vec3::ZERO)) * flow.x + (px(Vec3::Z) - px(Vec3::ZERO)) * flow.y) * (t1 - t0);
    let shift = best_shift(&a, &b, (128, 128), 32, 14);
    assert!(
        (shift - expected).length() < 0.1 * expected.length(),
        "the pattern moved {shift} px, the flow map says {expected} px"
    );
    // Open water has no rectangle to lay a map over: refused by name.
    app.water
        .set_bodies(&ctx.device, &ctx.queue, vec![WaterBody::horizon("sea", 0.0)])
        .unwrap();
    let e = app
        .water
        .set_flow_map(&ctx.device, &ctx.queue, 0, Some((&map, 4.0)))
        .unwrap_err();
    assert_eq!((e.body.as_str(), e.field.as_str()), ("sea", "flow_map"), "{e}");
}

/// The views a level's bodies share are the same when their looks' waves
/// differ; under a pond looking down (its surface out of view) the scene is
/// still drawn with the pond's underwater view; and a shorter list of
/// bodies, set after such a frame, leaves nothing pointing past its end.
#[test]
fn shared_levels_share_views_and_the_eye_keeps_its_pond() {
    let Some(ctx) = gpu() else { return };
    let (scene, mut bodies) = pond_and_lake();
    // A second body at the lake's level, with waves of its own look.
    bodies.push(
        WaterBody::new("bay", 0.0, WaterShape::Rect([-60.0, 40.0, 10.0, 60.0])).with_look(WaterParams {
            wave_amplitude: 0.3,
            ..calm_params()
        }),
    );
    let mut app = App::new(&ctx, &scene, (W, H));
    app.water.set_bodies(&ctx.device, &ctx.queue, bodies.clone()).unwrap();
    let far_view = Camera {
        eye: Vec3::new(-20.0, 40.0, 110.0),
        target: Vec3::new(-20.0, 0.0, 20.0),
        fov_y_degrees: 60.0,
        near: 0.5,
        far: 400.0,
    };
    app.render(&ctx, &frame(far_view, calm_params(), DebugView::Final));
    let s = app.water.stats().clone();
    assert_eq!(s.bodies[0], BodyDraw::Passes);
    assert_eq!(s.bodies[2], BodyDraw::Passes, "{s:?}");
    let (lake, bay) = (app.water.renderer(0).unwrap(), app.water.renderer(2).unwrap());
    for pass in [ScenePass::Reflection, ScenePass::Refraction] {
        let (a, b) = (lake.pass_view(pass), bay.pass_view(pass));
        assert_eq!(
            (a.clip_from_world, a.clip_plane),
            (b.clip_from_world, b.clip_plane),
            "{pass:?}: the bay reads the lake's targets through another view"
        );
    }
    // Under the pond, looking down at its floor.
    let under = Camera {
        eye: Vec3::new(33.0, 9.5, 0.0),
        target: Vec3::new(33.0, 8.0, 0.0),
        fov_y_degrees: 60.0,
        near: 0.1,
        far: 400.0,
    };
    app.render(&ctx, &frame(under, calm_params(), DebugView::Final));
    assert_eq!(
        app.water.stats().bodies[1],
        BodyDraw::Culled,
        "the pond's surface is in view"
    );
    assert!(
        std::ptr::eq(app.water.main_renderer(), app.water.renderer(1).unwrap()),
        "the scene is not drawn with the pond's view from under the pond"
    );
    // The pond goes: nothing points past the two bodies left.
    bodies.remove(1);
    app.water.set_bodies(&ctx.device, &ctx.queue, bodies).unwrap();
    let _ = app.water.main_renderer().size();
    app.render(&ctx, &frame(far_view, calm_params(), DebugView::Final));
}

/// A lake in front of a ridge, and a pond on a shelf behind it at 3 m.
fn pond_behind_a_ridge() -> (Scene, Vec<WaterBody>) {
    let mut s = box_scene(
        &[
            (Vec3::new(-40.0, -4.0, -2.0), Vec3::new(40.0, 14.0, 2.0), YELLOW),
            (Vec3::new(-20.0, -4.0, -40.0), Vec3::new(20.0, 2.0, -5.0), GREEN),
        ],
        true,
    );
    s.water_height = None;
    let lake = WaterBody::new("lake", 0.0, WaterShape::Rect([-40.0, 5.0, 40.0, 50.0]));
    let pond = WaterBody::new("pond", 3.0, WaterShape::Rect([-10.0, -30.0, 10.0, -10.0])).with_look(WaterParams {
        water_tint: BLUE,
        tint_strength: 0.6,
        ..calm_params()
    });
    (s, vec![lake, pond])
}

/// With occlusion culling on, a pond behind a ridge runs no pass once its
/// query answers (two frames later when each frame is waited for), and the
/// frame is still the one without culling; seen over the ridge, it has its
/// passes again within two frames, and the frame is again the same.
#[test]
fn a_pond_hidden_behind_a_ridge_runs_no_pass() {
    let Some(ctx) = gpu() else { return };
    let (scene, bodies) = pond_behind_a_ridge();
    let low = Camera {
        eye: Vec3::new(0.0, 5.0, 30.0),
        target: Vec3::new(0.0, 3.0, -20.0),
        fov_y_degrees: 60.0,
        near: 0.5,
        far: 300.0,
    };
    let high = Camera {
        eye: Vec3::new(0.0, 40.0, 40.0),
        target: Vec3::new(0.0, 0.0, -20.0),
        ..low
    };
    for descriptor in [
        WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, (W, H)),
        WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, (W, H))
            .with_depth(wgpu::TextureFormat::Depth32Float, water_core::DepthConvention::Reversed)
            .with_sample_count(4),
    ] {
        let mut plain = App::with_descriptor(&ctx, &scene, &descriptor);
        plain.water.set_bodies(&ctx.device, &ctx.queue, bodies.clone()).unwrap();
        let mut culled = App::with_descriptor(&ctx, &scene, &descriptor);
        culled
            .water
            .set_bodies(&ctx.device, &ctx.queue, bodies.clone())
            .unwrap();
        assert!(!culled.water.occlusion_culling(), "on by default");
        culled.water.set_occlusion_culling(&ctx.device, true);
        let f = frame(low, calm_params(), DebugView::Final);
        let expected = plain.render(&ctx, &f);
        assert_eq!(plain.water.stats().offscreen_pairs, 2, "without culling");
        expected.save(out_dir().join("bodies-behind-the-ridge.png")).unwrap();
        let mut got = Vec::new();
        for _ in 0..3 {
            let image = culled.render(&ctx, &f);
            got.push((culled.water.stats().clone(), image));
        }
        for (s, _) in &got[..2] {
            assert_eq!(
                s.bodies,
                vec![BodyDraw::Passes, BodyDraw::Passes],
                "before the answer: {s:?}"
            );
        }
        let (s, image) = &got[2];
        assert_eq!(s.bodies, vec![BodyDraw::Passes, BodyDraw::Occluded], "{s:?}");
        assert_eq!(s.offscreen_pairs, 1, "{s:?}");
        assert_eq!(s.levels.len(), 1, "{s:?}");
        assert!(culled.water.renderer(1).unwrap().offscreen_passes().next().is_none());
        let (mean, off) = difference(&expected, image);
        assert!(
            mean == 0.0 && off == 0.0,
            "the hidden pond changed the frame: {mean}, {off}"
        );

        // Over the ridge: the first frame still has the old answer; its
        // own query brings the pond's passes back.
        let f = frame(high, calm_params(), DebugView::Final);
        let expected = plain.render(&ctx, &f);
        let (px, py) = pixel(&high, Vec3::new(0.0, 3.0, -25.0), (W, H));
        assert!(
            expected.get_pixel(px, py)[2] > expected.get_pixel(px, py)[1],
            "the pond is not in view from above"
        );
        let first = culled.render(&ctx, &f);
        assert_eq!(culled.water.stats().bodies[1], BodyDraw::Occluded);
        assert_ne!(
            first.get_pixel(px, py),
            expected.get_pixel(px, py),
            "drawn with its passes"
        );
        let mut frames = 1;
        let image = loop {
            let image = culled.render(&ctx, &f);
            frames += 1;
            if culled.water.stats().bodies[1] == BodyDraw::Passes || frames > 3 {
                break image;
            }
        };
        image.save(out_dir().join("bodies-over-the-ridge.png")).unwrap();
        assert_eq!(
            culled.water.stats().bodies[1],
            BodyDraw::Passes,
            "after {frames} frames"
        );
        assert!(frames <= 3, "{frames} frames to come back");
        assert_eq!(culled.water.stats().offscreen_pairs, 2);
        let (mean, off) = difference(&expected, &image);
        assert!(mean == 0.0 && off == 0.0, "{mean}, {off}");
    }
}
