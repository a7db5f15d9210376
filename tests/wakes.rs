//! Wakes, written as an app would from the README: a box dropped into still
//! water rings it with the volume it holds under; an object faster than the
//! waves leaves a Mach cone of half-angle asin(c / v); time going back
//! takes the wakes back.

mod common;

use common::*;
use glam::{Vec2, Vec3};
use water_core::{
    Camera, DebugView, WaterParams, headless::HeadlessRenderer, interact::FloaterDesc, interact::Floaters,
    interact::Pose, params::SimArea,
};

const SIZE: f32 = 40.0;

fn params(speed: f32) -> WaterParams {
    WaterParams {
        sim_area: SimArea::Rect([-SIZE / 2.0, -SIZE / 2.0, SIZE / 2.0, SIZE / 2.0]),
        water_height: 0.0,
        sim_wave_speed: speed,
        sim_damping: 0.0,
        sim_resolution: 256,
        ..WaterParams::default()
    }
}

fn camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 36.0, 14.0),
        target: Vec3::ZERO,
        fov_y_degrees: 55.0,
        near: 0.1,
        far: 200.0,
    }
}

/// The floaters stepped to `t`, their wakes handed to the water, and a
/// frame at `t` drawn.
fn run_to(
    ctx: &water_core::headless::GpuContext,
    r: &mut HeadlessRenderer,
    floaters: &mut Floaters,
    p: &WaterParams,
    t: f32,
) {
    floaters.advance_to(p, t, |_, _| {});
    floaters.push_wakes(&mut r.water).unwrap();
    let f = water_core::Frame {
        time_seconds: t,
        ..frame(camera(), *p, DebugView::Final)
    };
    r.render(ctx, &f).unwrap();
}

/// The simulation's heights, row by row along +z, and its cell size.
fn heights(ctx: &water_core::headless::GpuContext, r: &HeadlessRenderer) -> (Vec<f32>, usize, f32) {
    let sim = r.water.main_renderer().simulation();
    let n = sim.resolution() as usize;
    let h = sim
        .read_state(&ctx.device, &ctx.queue)
        .unwrap()
        .iter()
        .map(|s| s[0])
        .collect();
    (h, n, SIZE / n as f32)
}

#[test]
fn a_dropped_box_rings_the_water_with_the_volume_it_holds_under() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let mut r = HeadlessRenderer::new(&ctx, &scene, 128, 96).unwrap();
    let p = params(6.0);
    let mut floaters = Floaters::new();
    floaters
        .add(
            FloaterDesc::cube(Vec3::splat(1.0), 0.5),
            Pose::at(Vec3::new(2.0, 1.0, -1.0)),
        )
        .unwrap();
    let mut t = 0.0;
    while t < 1.5 {
        t += 1.0 / 60.0;
        run_to(&ctx, &mut r, &mut floaters, &p, t);
    }
    let under = floaters.list()[0].submerged_volume();
    let (h, n, cell) = heights(&ctx, &r);
    let displaced: f32 = -h.iter().sum::<f32>() * cell * cell;
    println!("under water {under:.4} m3, the water lost {displaced:.4} m3");
    assert!(under > 0.1, "the box is not in the water: {under}");
    assert!((displaced - under).abs() < 0.1 * under, "{displaced} against {under}");
    // A ring: at 1.5 s the water moves most about 6 m/s x 1.2 s from the box.
    let mut by_ring = [0.0f32; 20];
    for j in 0..n {
        for i in 0..n {
            let c = Vec2::new(
                -SIZE / 2.0 + (i as f32 + 0.5) * cell,
                -SIZE / 2.0 + (j as f32 + 0.5) * cell,
            );
            let d = (c - Vec2::new(2.0, -1.0)).length() as usize;
            if d < 20 {
                by_ring[d] = by_ring[d].max(h[j * n + i].abs());
            }
        }
    }
    let peak = (0..20).max_by(|&a, &b| by_ring[a].total_cmp(&by_ring[b])).unwrap();
    println!("largest |h| by metre from the box: {by_ring:.3?}");
    assert!((5..=10).contains(&peak), "the ring's crest is {peak} m out");
    assert!(
        by_ring[15..].iter().all(|&x| x < 1e-3),
        "the water moved before the wave reached it"
    );
}

#[test]
fn an_object_at_twice_the_wave_speed_leaves_a_mach_cone_of_thirty_degrees() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let mut r = HeadlessRenderer::new(&ctx, &scene, 128, 96).unwrap();
    let c = 2.0;
    let p = params(c);
    let v = 2.0 * c;
    let mut floaters = Floaters::new();
    // A hull half under water, driven along x at 2c.
    floaters
        .add_moving(FloaterDesc::cube(Vec3::new(0.8, 0.6, 0.8), 0.5), move |t| {
            Pose::at(Vec3::new(-16.0 + v * t, 0.0, 0.0))
        })
        .unwrap();
    let end = 6.0f32;
    let mut t = 0.0;
    while t < end {
        t = (t + 1.0 / 60.0).min(end);
        run_to(&ctx, &mut r, &mut floaters, &p, t);
    }
    let apex = -16.0 + v * end;
    let (h, n, cell) = heights(&ctx, &r);
    let at = |x: f32, z: f32| {
        let i = ((x + SIZE / 2.0) / cell) as usize;
        let j = ((z + SIZE / 2.0) / cell) as usize;
        h[j.min(n - 1) * n + i.min(n - 1)]
    };
    // Along lines across the course behind the apex: the farthest point
    // either side the wave has reached (a tenth of the line's largest
    // height), against the distance behind.
    let mut pairs = Vec::new();
    for k in 0..12 {
        let behind = 3.0 + k as f32;
        let x = apex - behind;
        let line: Vec<(f32, f32)> = (0..n)
            .map(|j| {
                let z = -SIZE / 2.0 + (j as f32 + 0.5) * cell;
                (z, at(x, z).abs())
            })
            .collect();
        let top = line.iter().map(|l| l.1).fold(0.0, f32::max);
        let reach = line
            .iter()
            .filter(|l| l.1 > 0.1 * top)
            .map(|l| l.0.abs())
            .fold(0.0, f32::max);
        pairs.push((behind, reach));
    }
    // The slope of the reach against the distance behind: tan of the half-angle.
    let m = pairs.len() as f32;
    let (sx, sy) = pairs.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (sxx, sxy) = pairs.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0 * p.0, a.1 + p.0 * p.1));
    let slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    let angle = slope.atan().to_degrees();
    println!("reach by distance behind: {pairs:.2?}; half-angle {angle:.2} deg (asin(c / v) = 30)");
    assert!((angle - 30.0).abs() <= 3.0, "half-angle {angle}");
    // The height view from above, to look at.
    let f = water_core::Frame {
        time_seconds: end,
        ..frame(camera(), p, DebugView::Height)
    };
    r.render(&ctx, &f).unwrap();
    r.read_image(&ctx)
        .unwrap()
        .save(out_dir().join("wake-mach-cone.png"))
        .unwrap();
}

#[test]
fn time_going_back_takes_the_wakes_back_and_makes_them_again() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let mut r = HeadlessRenderer::new(&ctx, &scene, 64, 48).unwrap();
    let p = params(6.0);
    let mut floaters = Floaters::new();
    floaters
        .add(
            FloaterDesc::cube(Vec3::splat(0.8), 0.6),
            Pose::at(Vec3::new(0.0, 0.6, 0.0)),
        )
        .unwrap();
    run_to(&ctx, &mut r, &mut floaters, &p, 1.0);
    let forward = r.water.main_renderer().disturbances().to_vec();
    assert!(!forward.is_empty(), "no wake");
    run_to(&ctx, &mut r, &mut floaters, &p, 0.5);
    let back = r.water.main_renderer().disturbances().to_vec();
    assert!(
        back.len() < forward.len() && back.iter().all(|d| d.time_seconds <= 0.5),
        "{} pushes",
        back.len()
    );
    run_to(&ctx, &mut r, &mut floaters, &p, 1.0);
    assert_eq!(
        r.water.main_renderer().disturbances(),
        &forward[..],
        "not the same wake again"
    );
}

/// A loaded model can float as a whole: `MeshScene::set_pose` draws it
/// where its floater is, and a floating model is no wall of the simulation
/// (its ground pass leaves it out).
#[test]
fn a_floating_model_is_drawn_at_its_pose_and_is_no_wall() {
    let Some(ctx) = gpu() else { return };
    // A red block standing through the water, no floor.
    let scene = box_scene(&[(Vec3::new(-1.5, -1.0, -1.5), Vec3::new(1.5, 1.0, 1.5), RED)], false);
    let mut r = HeadlessRenderer::new(&ctx, &scene, 160, 120).unwrap();
    let p = params(6.0);
    let draw = |r: &mut HeadlessRenderer| {
        let f = water_core::Frame {
            time_seconds: 0.5,
            ..frame(camera(), p, DebugView::Final)
        };
        r.render(&ctx, &f).unwrap();
        let walls = r
            .water
            .main_renderer()
            .simulation()
            .read_speeds(&ctx.device, &ctx.queue)
            .map_or(0, |s| s.iter().filter(|c| c[0] == 0.0).count());
        (r.read_image(&ctx).unwrap(), walls)
    };
    // A push, so the simulation runs and reads its ground.
    r.water
        .push_disturbance(water_core::Disturbance::at(-8.0, 0.0, 0.1))
        .unwrap();
    let (standing, walls_standing) = draw(&mut r);
    r.scene
        .set_pose(Some(glam::Mat4::from_translation(Vec3::new(8.0, 0.0, 0.0))));
    let (moved, walls_moved) = draw(&mut r);
    moved.save(out_dir().join("wake-floating-model.png")).unwrap();
    let red_centre = |img: &image::RgbaImage| {
        let (mut sum, mut n) = (0.0f64, 0.0f64);
        for (x, _, px) in img.enumerate_pixels() {
            if is_red([px[0], px[1], px[2]]) {
                sum += f64::from(x);
                n += 1.0;
            }
        }
        assert!(n > 20.0, "no red block drawn");
        sum / n
    };
    let (a, b) = (red_centre(&standing), red_centre(&moved));
    println!(
        "the block's red centre: x {a:.1} px standing, {b:.1} px moved; wall cells {walls_standing} / {walls_moved}"
    );
    assert!(b > a + 10.0, "the block did not move: {a} -> {b}");
    assert!(walls_standing > 100, "the standing block is no wall: {walls_standing}");
    assert_eq!(walls_moved, 0, "the floating block is a wall");
    r.scene.set_pose(None);
    let (back, _) = draw(&mut r);
    let (mean, _) = difference(&standing, &back);
    assert!(mean < 0.5, "not back where it stood: {mean}");
}

/// `Water` steps its own world: floaters added to it are stepped to each
/// frame's time, their wakes pushed into the body under them and their
/// boxes drawn, and the frames are byte for byte those of the frame script
/// an app wrote before (`advance_to`, `push_wakes`, props, `prepare`,
/// `render` on `WaterBodies`).
#[test]
fn the_water_steps_its_floaters_as_the_frame_script_did() {
    use water_core::scene::{Prop, Props, SceneLayers};
    use water_core::{MeshScene, Water, WaterBody, WaterRendererDescriptor, WaterShape, low_level::WaterBodies};
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let p = WaterParams {
        sim_damping: 0.2,
        ..params(6.0)
    };
    let bodies = || {
        vec![
            WaterBody::new("bay", 0.0, WaterShape::Rect([-20.0, -20.0, 4.0, 20.0])),
            WaterBody::new("pool", 0.4, WaterShape::Rect([4.0, -20.0, 20.0, 20.0])),
        ]
    };
    let descriptor = WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, (160, 120));
    let drops = [(-6.0, 2.0, 0.2), (0.0, -3.0, 0.6), (10.0, 1.0, 1.0)];
    let desc = FloaterDesc::cube(Vec3::splat(1.4), 0.5);
    let target = water_core::headless::create_target(&ctx.device, descriptor.color_format, (160, 120));
    let view = target.create_view(&Default::default());
    let times = [0.3, 0.9, 1.6, 2.4];
    let read = || water_core::headless::read_texture(&ctx.device, &ctx.queue, &target).unwrap();
    let frame_at = |t: f32| water_core::Frame {
        time_seconds: t,
        ..frame(camera(), p, DebugView::Final)
    };

    // The script, as the examples wrote it.
    let mut old = WaterBodies::new(&ctx.device, &ctx.queue, &descriptor).unwrap();
    old.set_bodies(&ctx.device, &ctx.queue, bodies()).unwrap();
    let mesh = MeshScene::new(&ctx.device, &ctx.queue, old.main_renderer(), &scene).unwrap();
    let props = Props::new(&ctx.device, old.main_renderer());
    let mut layers = SceneLayers {
        base: mesh,
        over: props,
    };
    let mut floaters = Floaters::new();
    for (x, z, at) in drops {
        floaters
            .add_released(desc.clone(), Pose::at(Vec3::new(x, 1.2, z)), at)
            .unwrap();
    }
    let mut scripted = Vec::new();
    let mut shown = Vec::new();
    for t in times {
        let f = frame_at(t);
        let list = old.bodies().to_vec();
        let surface = water_core::interact::BodiesSurface {
            bodies: &list,
            frame: &f.params,
        };
        floaters.advance_to(&surface, t, |_, _| {});
        floaters.push_wakes(&mut old).unwrap();
        shown.clear();
        for fl in floaters.list() {
            Prop::of_floater(fl, [0.55, 0.36, 0.18], 1.0, &mut shown);
        }
        layers.over.set(&ctx.queue, &shown);
        old.prepare(&ctx.device, &ctx.queue, &f, &mut layers).unwrap();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        old.render(&mut encoder, &layers, &view).unwrap();
        ctx.queue.submit([encoder.finish()]);
        ctx.wait().unwrap();
        scripted.push(read());
    }

    // The one water: the floaters are its own.
    let mut water = Water::new(&ctx.device, &ctx.queue, &descriptor).unwrap();
    water.set_bodies(&ctx.device, &ctx.queue, bodies()).unwrap();
    let mut mesh = MeshScene::new(&ctx.device, &ctx.queue, water.main_renderer(), &scene).unwrap();
    for (x, z, at) in drops {
        water
            .floaters_mut()
            .add_released(desc.clone(), Pose::at(Vec3::new(x, 1.2, z)), at)
            .unwrap();
    }
    for (k, t) in times.into_iter().enumerate() {
        water.prepare(&ctx.device, &ctx.queue, &frame_at(t), &mut mesh).unwrap();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        water.render(&mut encoder, &mesh, &view).unwrap();
        ctx.queue.submit([encoder.finish()]);
        ctx.wait().unwrap();
        let img = read();
        if k + 1 == times.len() {
            img.save(out_dir().join("water-floaters.png")).unwrap();
        }
        let differ = img
            .as_raw()
            .iter()
            .zip(scripted[k].as_raw())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(differ, 0, "frame at {t} s: {differ} bytes differ from the script's");
    }
    assert_eq!(water.disturbance_count(), old.disturbance_count());
    assert!(water.disturbance_count() > 0, "no wake pushed");
    let last = water
        .floaters()
        .list()
        .iter()
        .map(|f| f.pose().position)
        .collect::<Vec<_>>();
    assert!(
        last.iter().all(|p| p.y < 1.0),
        "every crate dropped onto its body's water: {last:?}"
    );

    // Not drawn: the boxes are gone from the frame, the wakes stay.
    water.set_draw_floaters(false);
    water
        .prepare(&ctx.device, &ctx.queue, &frame_at(2.4), &mut mesh)
        .unwrap();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    water.render(&mut encoder, &mesh, &view).unwrap();
    ctx.queue.submit([encoder.finish()]);
    ctx.wait().unwrap();
    let (mean, off) = difference(&read(), scripted.last().unwrap());
    println!("without the floaters' boxes: mean {mean:.3}, {:.2}% off", off * 100.0);
    // Three boxes 1.4 m wide, about 5 px each seen from 36 m up at 160x120.
    let changed = off * 160.0 * 120.0;
    assert!(changed > 30.0, "the boxes were drawn: {changed:.0} pixels change");
}

/// A push is an input only while it can still move the water: the
/// damping's history (`history_seconds`) after it, it is forgotten, so a
/// long run's pushes stay bounded; by then its waves are damped to a few
/// thousandths of its height (the volume it took stays, spread over the
/// area as a level: the simulation keeps volume), and a later push is
/// kept until its own time comes and goes.
#[test]
fn spent_pushes_are_forgotten_once_their_waves_are_gone() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[], true);
    let p = WaterParams {
        sim_damping: 2.0,
        ..params(6.0)
    };
    let history = water_core::low_level::history_seconds(2.0);
    let at = |t: f32| water_core::Frame {
        time_seconds: t,
        ..frame(camera(), p, DebugView::Final)
    };
    let old = water_core::Disturbance::at(-4.0, 2.0, 0.5);
    let late = water_core::Disturbance::at(3.0, -1.0, history + 1.0);
    let mut r = HeadlessRenderer::new(&ctx, &scene, 64, 48).unwrap();
    r.water.push_disturbance(old).unwrap();
    r.render(&ctx, &at(1.0)).unwrap();
    r.water.push_disturbance(late).unwrap();
    assert_eq!(r.water.disturbance_count(), 2);
    assert!(
        r.water.main_renderer().pushes_kept_since() < 0.0,
        "nothing forgotten yet"
    );
    let state = |r: &HeadlessRenderer| -> Vec<f32> {
        let s = r
            .water
            .main_renderer()
            .simulation()
            .read_state(&ctx.device, &ctx.queue)
            .unwrap();
        s.iter().map(|c| c[0]).collect()
    };
    // Frame by frame, 0.25 s apart, to just before the late push.
    let mut t = 1.0;
    let before_late = history + 0.95;
    while t < before_late {
        t = (t + 0.25).min(before_late);
        r.render(&ctx, &at(t)).unwrap();
    }
    let kept: Vec<f32> = r
        .water
        .main_renderer()
        .disturbances()
        .iter()
        .map(|d| d.time_seconds)
        .collect();
    println!(
        "history {history:.2} s; at {t:.2} s pushes kept since {:.2} s: {kept:?}",
        r.water.main_renderer().pushes_kept_since()
    );
    assert_eq!(
        kept,
        [late.time_seconds],
        "the spent push is forgotten, the late one kept"
    );
    let h = state(&r);
    let level = h.iter().sum::<f32>() / h.len() as f32;
    let waves = h.iter().map(|v| (v - level).abs()).fold(0.0f32, f32::max);
    println!(
        "the forgotten push's waves at most {waves:.2e} m (it was {} m deep); the level its volume left {level:.2e} m",
        old.strength
    );
    // (Damping leaves `HISTORY_FALLOFF`, 1e-3, of a wave's height after the
    // history in theory; the discrete step leaves 2.3e-3 here.)
    assert!(waves < 5e-3 * old.strength, "{waves} m");
    assert!(level < 0.0, "the push's volume is kept as a level");
    // The late push rings the water, and is kept while it can.
    r.render(&ctx, &at(history + 2.0)).unwrap();
    let h = state(&r);
    assert!(
        h.iter().any(|v| (v - level).abs() > 1e-2),
        "the late push rings the water"
    );
    assert_eq!(r.water.disturbance_count(), 1);
}
