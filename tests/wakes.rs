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
    floaters.push_wakes(&mut r.renderer).unwrap();
    let f = water_core::Frame {
        time_seconds: t,
        ..frame(camera(), *p, DebugView::Final)
    };
    r.render(ctx, &f).unwrap();
}

/// The simulation's heights, row by row along +z, and its cell size.
fn heights(ctx: &water_core::headless::GpuContext, r: &HeadlessRenderer) -> (Vec<f32>, usize, f32) {
    let sim = r.renderer.simulation();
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
    let forward = r.renderer.disturbances().to_vec();
    assert!(!forward.is_empty(), "no wake");
    run_to(&ctx, &mut r, &mut floaters, &p, 0.5);
    let back = r.renderer.disturbances().to_vec();
    assert!(
        back.len() < forward.len() && back.iter().all(|d| d.time_seconds <= 0.5),
        "{} pushes",
        back.len()
    );
    run_to(&ctx, &mut r, &mut floaters, &p, 1.0);
    assert_eq!(r.renderer.disturbances(), &forward[..], "not the same wake again");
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
            .renderer
            .simulation()
            .read_speeds(&ctx.device, &ctx.queue)
            .map_or(0, |s| s.iter().filter(|c| c[0] == 0.0).count());
        (r.read_image(&ctx).unwrap(), walls)
    };
    // A push, so the simulation runs and reads its ground.
    r.renderer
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
