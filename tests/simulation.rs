//! The wave simulation's physics, read back from the GPU on lavapipe: rings
//! that spread at the wave speed, volume that stays, energy that damping
//! takes away, walls that reflect and hold nothing, shallow water that
//! slows waves, stability at the limits, and frames that are the same
//! whatever way they were reached.

mod common;

use common::*;
use glam::Vec3;
use water_core::{
    Camera, DebugView, Disturbance, Scene, WaterParams, headless::GpuContext, headless::HeadlessRenderer,
    low_level::WaterRenderer, params::SimArea,
};

/// A square of water `size` metres wide over a floor `depth` metres down,
/// with optional extra boxes (walls rising out of the water).
fn pool(size: f32, depth: f32, walls: &[(Vec3, Vec3)]) -> Scene {
    let h = size / 2.0;
    let mut boxes = vec![(Vec3::new(-h, -depth - 1.0, -h), Vec3::new(h, -depth, h), SAND)];
    boxes.extend(walls.iter().map(|&(a, b)| (a, b, DARK)));
    let mut s = box_scene(&boxes, false);
    s.water_height = Some(0.0);
    // A pool: the water (and the simulation) ends at its bounds.
    s.auto_water_extent = water_core::params::WaterExtent::Scene;
    s
}

fn params(speed: f32, damping: f32) -> WaterParams {
    WaterParams {
        water_height: 0.0,
        sim_wave_speed: speed,
        sim_damping: damping,
        sim_resolution: 256,
        ..WaterParams::default()
    }
}

fn looking_down(size: f32) -> Camera {
    Camera {
        eye: Vec3::new(0.0, size * 0.9, size * 0.35),
        target: Vec3::ZERO,
        fov_y_degrees: 55.0,
        near: 0.1,
        far: size * 4.0,
    }
}

/// Steps the simulation to `t` through a frame and reads its state back.
struct Sim {
    r: HeadlessRenderer,
    camera: Camera,
}

impl Sim {
    fn new(ctx: &GpuContext, scene: &Scene, size: f32) -> Sim {
        Sim {
            r: HeadlessRenderer::new(ctx, scene, 64, 64).unwrap(),
            camera: looking_down(size),
        }
    }

    fn push(&mut self, d: Disturbance) {
        self.r.water.push_disturbance(d).unwrap();
    }

    fn at(&mut self, ctx: &GpuContext, p: WaterParams, t: f32) -> Field {
        let mut f = frame(self.camera, p, DebugView::Final);
        f.time_seconds = t;
        self.r.render(ctx, &f).unwrap();
        let sim = self.r.water.main_renderer().simulation();
        let n = sim.resolution() as usize;
        let state = sim.read_state(&ctx.device, &ctx.queue).expect("state");
        let speeds = sim.read_speeds(&ctx.device, &ctx.queue).expect("speeds");
        Field {
            n,
            rect: sim.rect(),
            h: state.iter().map(|s| s[0]).collect(),
            v: state.iter().map(|s| s[1]).collect(),
            c2: speeds.iter().map(|s| s[0]).collect(),
            dt: 1.0 / sim.steps_per_second() as f32,
        }
    }

    fn renderer(&self) -> &WaterRenderer {
        self.r.water.main_renderer()
    }
}

struct Field {
    n: usize,
    rect: [f32; 4],
    h: Vec<f32>,
    v: Vec<f32>,
    c2: Vec<f32>,
    dt: f32,
}

impl Field {
    fn cell(&self) -> f32 {
        (self.rect[2] - self.rect[0]) / self.n as f32
    }

    fn centre(&self, i: usize, j: usize) -> (f32, f32) {
        let d = self.cell();
        (self.rect[0] + (i as f32 + 0.5) * d, self.rect[1] + (j as f32 + 0.5) * d)
    }

    fn at(&self, x: f32, z: f32) -> f32 {
        let d = self.cell();
        let i = (((x - self.rect[0]) / d) as usize).min(self.n - 1);
        let j = (((z - self.rect[1]) / d) as usize).min(self.n - 1);
        self.h[j * self.n + i]
    }

    fn volume(&self) -> f64 {
        self.h.iter().map(|&h| f64::from(h)).sum::<f64>()
    }

    /// Kinetic plus potential energy (per unit density), over water cells.
    fn energy(&self) -> f64 {
        let (n, d) = (self.n, f64::from(self.cell()));
        let mut e = 0.0;
        for j in 0..n {
            for i in 0..n {
                let k = j * n + i;
                if self.c2[k] == 0.0 {
                    continue;
                }
                e += 0.5 * f64::from(self.v[k]).powi(2);
                for (ni, nj) in [(i + 1, j), (i, j + 1)] {
                    if ni < n && nj < n && self.c2[nj * n + ni] > 0.0 {
                        let g = f64::from(self.h[nj * n + ni] - self.h[k]) / d;
                        e += 0.5 * f64::from(self.c2[k]) * g * g;
                    }
                }
            }
        }
        e * d * d
    }

    /// The ring's front: the furthest radius from `(x, z)` at which the mean
    /// |h| over a ring one cell wide still reaches a tenth of its peak.
    fn front_radius(&self, x: f32, z: f32) -> f32 {
        let (sum, count) = self.rings(x, z);
        let mean: Vec<f64> = sum
            .iter()
            .zip(&count)
            .map(|(s, &c)| if c > 0 { s / f64::from(c) } else { 0.0 })
            .collect();
        let peak = mean.iter().copied().fold(0.0, f64::max);
        let last = mean.iter().rposition(|&m| m >= 0.1 * peak).unwrap_or(0);
        (last as f32 + 0.5) * self.cell()
    }

    /// Sums and counts of |h| over rings one cell wide around `(x, z)`.
    fn rings(&self, x: f32, z: f32) -> (Vec<f64>, Vec<u32>) {
        let d = self.cell();
        let bins = self.n;
        let (mut sum, mut count) = (vec![0.0f64; bins], vec![0u32; bins]);
        for j in 0..self.n {
            for i in 0..self.n {
                let (cx, cz) = self.centre(i, j);
                let r = ((cx - x).powi(2) + (cz - z).powi(2)).sqrt();
                let b = (r / d) as usize;
                if b < bins {
                    sum[b] += f64::from(self.h[j * self.n + i].abs());
                    count[b] += 1;
                }
            }
        }
        (sum, count)
    }

    /// The radius at which the mean |h| over rings one cell wide around
    /// `(x, z)` peaks, beyond `skip` metres.
    fn ring_radius(&self, x: f32, z: f32, skip: f32) -> f32 {
        let d = self.cell();
        let bins = self.n;
        let (mut sum, mut count) = (vec![0.0f64; bins], vec![0u32; bins]);
        for j in 0..self.n {
            for i in 0..self.n {
                let (cx, cz) = self.centre(i, j);
                let r = ((cx - x).powi(2) + (cz - z).powi(2)).sqrt();
                let b = (r / d) as usize;
                if b < bins {
                    sum[b] += f64::from(self.h[j * self.n + i].abs());
                    count[b] += 1;
                }
            }
        }
        let first = (skip / d) as usize;
        let best = (first..bins)
            .filter(|&b| count[b] > 0)
            .max_by(|&a, &b| (sum[a] / f64::from(count[a])).total_cmp(&(sum[b] / f64::from(count[b]))))
            .unwrap();
        (best as f32 + 0.5) * d
    }
}

fn push_at_centre(t: f32) -> Disturbance {
    Disturbance {
        x: 0.0,
        z: 0.0,
        radius: 1.0,
        strength: 0.3,
        time_seconds: t,
    }
}

/// On deep open water (a 64 m pool 40 m deep, 0.25 m cells, 4 m/s) a
/// push's ring grows at the wave speed: its front (the furthest ring still
/// at a tenth of the peak height) moves 4 m/s between 1.5 s and 3 s, within
/// 10%. The tolerance comes from the grid: the front is where the longest
/// waves run, at c, but it is found to within a cell (0.25 m of 6 m each
/// time), and the scheme's waves of 8 cells run 2% (phase) to 7% (group)
/// below c (sin(w dt / 2) = C sin(k dx / 2)), which smears the front.
#[test]
fn a_ring_spreads_at_the_wave_speed() {
    let Some(ctx) = gpu() else { return };
    let scene = pool(64.0, 40.0, &[]);
    let mut s = Sim::new(&ctx, &scene, 64.0);
    s.push(push_at_centre(0.0));
    let p = params(4.0, 0.0);
    let a = s.at(&ctx, p, 1.5);
    let b = s.at(&ctx, p, 3.0);
    assert!((a.cell() - 0.25).abs() < 1e-4, "cell {}", a.cell());
    let (ra, rb) = (a.front_radius(0.0, 0.0), b.front_radius(0.0, 0.0));
    let speed = (rb - ra) / 1.5;
    let (pa, pb) = (a.ring_radius(0.0, 0.0, 2.0), b.ring_radius(0.0, 0.0, 2.0));
    println!("front at {ra} m after 1.5 s, {rb} m after 3 s: {speed} m/s for 4 m/s (the peak: {pa} m, {pb} m)");
    assert!((speed - 4.0).abs() < 0.4, "the ring spreads at {speed} m/s");
    // Twice the speed, twice as far.
    let mut fast = Sim::new(&ctx, &scene, 64.0);
    fast.push(push_at_centre(0.0));
    let f = fast.at(&ctx, params(8.0, 0.0), 1.5);
    let rf = f.front_radius(0.0, 0.0) - 1.0;
    assert!(
        (rf / (ra - 1.0) - 2.0).abs() < 0.25,
        "8 m/s: {rf} m against {ra} m at 4 m/s"
    );
}

/// The sum of heights stays what the push left, with walls and damping,
/// within a relative 1e-4 of that volume (f32 sums of small heights over
/// 65,536 cells and hundreds of steps); with damping the wave energy falls,
/// without it it stays within 10% of where it started.
#[test]
fn volume_stays_and_damping_takes_the_energy() {
    let Some(ctx) = gpu() else { return };
    let island = (Vec3::new(4.0, -41.0, -3.0), Vec3::new(9.0, 3.0, 3.0));
    let scene = pool(64.0, 40.0, &[island]);
    for damping in [0.0, 1.5] {
        let mut s = Sim::new(&ctx, &scene, 64.0);
        s.push(push_at_centre(0.0));
        let p = params(4.0, damping);
        let fields: Vec<Field> = [0.2, 1.0, 2.5, 5.0].iter().map(|&t| s.at(&ctx, p, t)).collect();
        let v0 = fields[0].volume();
        assert!(v0 < -0.1, "the push took water away: {v0}");
        let walls = fields[0].c2.iter().filter(|&&c| c == 0.0).count();
        assert!(walls > 300, "the island is a wall ({walls} cells)");
        let energies: Vec<f64> = fields.iter().map(Field::energy).collect();
        for (f, e) in fields.iter().zip(&energies) {
            let rel = (f.volume() - v0).abs() / v0.abs();
            println!(
                "damping {damping}: volume {:.6} (relative change {rel:.2e}), energy {e:.6}",
                f.volume()
            );
            assert!(rel < 1e-4, "damping {damping}: the volume moved by {rel:.2e}");
        }
        if damping > 0.0 {
            assert!(energies.windows(2).all(|w| w[1] < w[0]), "{energies:?}");
            assert!(
                energies[3] < energies[0] * 0.01,
                "damping 1.5/s over 4.8 s: {energies:?}"
            );
        } else {
            assert!(
                energies.iter().all(|&e| (e - energies[0]).abs() < 0.1 * energies[0]),
                "{energies:?}"
            );
        }
    }
}

/// A straight wall 8 m from a push sends its ring back: 3 s later (8 m out
/// and 4 m back at 4 m/s) the water 4 m from the push, between it and the
/// wall, moves again, where without the wall the ring has long passed. And
/// no wall cell ever holds a height.
#[test]
fn a_wall_reflects_the_ring_and_holds_no_water() {
    let Some(ctx) = gpu() else { return };
    let wall = (Vec3::new(8.0, -41.0, -32.0), Vec3::new(10.0, 3.0, 32.0));
    let walled = pool(64.0, 40.0, &[wall]);
    let open = pool(64.0, 40.0, &[]);
    let p = params(4.0, 0.0);
    let probe = |scene: &Scene| {
        let mut s = Sim::new(&ctx, scene, 64.0);
        s.push(push_at_centre(0.0));
        // And one landing half on the wall: the wall's cells stay dry.
        s.push(Disturbance {
            x: 8.0,
            z: -26.0,
            ..push_at_centre(0.5)
        });
        let mut fields = Vec::new();
        for t in [1.0, 2.0, 3.0] {
            fields.push(s.at(&ctx, p, t));
        }
        fields
    };
    let with = probe(&walled);
    let without = probe(&open);
    // Around x = 4 m on the line to the wall, at 3 s.
    let near = |f: &Field| (-4..=4).map(|k| f.at(4.0, k as f32 * 0.25).abs()).fold(0.0, f32::max);
    let (w, o) = (near(&with[2]), near(&without[2]));
    println!("|h| at x = 4 m after 3 s: {w} with the wall, {o} without");
    assert!(w > 4.0 * o && w > 1e-3, "the reflected ring: {w} against {o}");
    for f in &with {
        let wet_walls = f.h.iter().zip(&f.c2).filter(|(h, c)| **c == 0.0 && **h != 0.0).count();
        assert_eq!(wet_walls, 0, "heights inside wall cells");
        assert!(f.c2.iter().filter(|&&c| c == 0.0).count() > 1000);
    }
}

/// With shallow water on, waves slow to sqrt(g * depth): in a pool 0.2 m
/// deep (1.4 m/s) a ring spreads at a third of its speed in deep water
/// (4 m/s); with the option off, as fast as in deep water.
#[test]
fn shallow_water_slows_waves() {
    let Some(ctx) = gpu() else { return };
    let shallow = pool(64.0, 0.2, &[]);
    let deep = pool(64.0, 40.0, &[]);
    let radius = |scene: &Scene, slow: bool| {
        let mut s = Sim::new(&ctx, scene, 64.0);
        s.push(push_at_centre(0.0));
        let p = WaterParams {
            sim_shallow_water: slow,
            ..params(4.0, 0.0)
        };
        let (a, b) = (s.at(&ctx, p, 1.0), s.at(&ctx, p, 2.0));
        (b.front_radius(0.0, 0.0) - a.front_radius(0.0, 0.0)) / 1.0
    };
    let (slow, fast, off) = (radius(&shallow, true), radius(&deep, true), radius(&shallow, false));
    let expected = (9.81f32 * 0.2).sqrt();
    println!("0.2 m deep: {slow} m/s (sqrt(g d) = {expected}); 40 m deep: {fast} m/s; shallow off: {off} m/s");
    assert!((slow - expected).abs() < 0.35, "{slow}");
    assert!((fast - 4.0).abs() < 0.4 && (off - 4.0).abs() < 0.4, "{fast} {off}");
}

/// The largest wave speed (50 m/s) on the smallest cells that still run at
/// it (Courant 0.5 at the most steps per second), and on cells far smaller
/// (the speed lowered), 10,000 steps in one frame gap: no NaN, and nothing
/// grows past the push.
#[test]
fn the_limits_are_stable() {
    let Some(ctx) = gpu() else { return };
    let steps = water_core::internals::MAX_STEPS_PER_SECOND as f32;
    for cell in [50.0 / (0.5 * steps), 0.001] {
        let size = 64.0 * cell;
        let scene = pool(size, 40.0, &[]);
        let mut s = Sim::new(&ctx, &scene, size);
        s.push(Disturbance {
            x: 0.0,
            z: 0.0,
            radius: 4.0 * cell,
            strength: 0.1,
            time_seconds: 0.0,
        });
        let p = WaterParams {
            sim_resolution: 64,
            sim_area: SimArea::Rect([-size / 2.0, -size / 2.0, size / 2.0, size / 2.0]),
            ..params(50.0, 0.0)
        };
        let f = s.at(&ctx, p, 10_000.5 / steps);
        let sim = s.renderer().simulation();
        println!(
            "cells {cell} m: {} steps/s at {} m/s (Courant {:.3}), {} steps run",
            sim.steps_per_second(),
            sim.wave_speed(),
            sim.wave_speed() * f.dt / cell,
            s.renderer().simulation_steps_last_frame()
        );
        assert!(s.renderer().simulation_steps_last_frame() >= 10_000);
        assert!(sim.wave_speed() * f.dt / cell <= 0.5 + 1e-4);
        assert!(f.h.iter().chain(&f.v).all(|x| x.is_finite()), "NaN or infinity");
        let peak = f.h.iter().map(|h| h.abs()).fold(0.0, f32::max);
        assert!(peak <= 0.1, "grew to {peak}");
    }
}

/// Simulating again long after the first push replays only the history
/// damping leaves visible: with damping 1/s (13.8 s of history) and pushes
/// at 0.2 s and 17 s, a fresh renderer at 20 s runs the 3 s since the
/// second push, not 20 s, and its waves match the water stepped all the way
/// from 0 to within a thousandth of a push (what differs is the mean level
/// the first push lowered, its volume over the pool). With a step budget
/// the water is behind at first and catches up over frames at the same time
/// to the state without one.
#[test]
fn simulating_again_is_bounded_and_a_budget_catches_up() {
    let Some(ctx) = gpu() else { return };
    let scene = pool(64.0, 40.0, &[]);
    let p = params(4.0, 1.0);
    let pushes = [
        push_at_centre(0.2),
        Disturbance {
            x: 8.0,
            ..push_at_centre(17.0)
        },
    ];
    let start = |budget: Option<u32>| {
        let mut s = Sim::new(&ctx, &scene, 64.0);
        s.r.water.set_simulation_step_budget(budget);
        for d in pushes {
            s.push(d);
        }
        s
    };
    let mut all = start(None);
    let mut stepped = None;
    for i in 1..=40 {
        stepped = Some(all.at(&ctx, p, i as f32 * 0.5));
    }
    let stepped = stepped.unwrap();
    let mut fresh = start(None);
    let replayed = fresh.at(&ctx, p, 20.0);
    let f = fresh.renderer().simulation().steps_per_second();
    let ran = fresh.renderer().simulation_steps_last_frame();
    let window = (f64::from(water_core::low_level::history_seconds(1.0)) * f64::from(f)).ceil() as u64;
    let mean = |f: &Field| (f.volume() / f.h.len() as f64) as f32;
    let level = mean(&stepped) - mean(&replayed);
    let diff = stepped
        .h
        .iter()
        .zip(&replayed.h)
        .map(|(a, b)| (a - b - level).abs())
        .fold(0.0, f32::max);
    let peak = stepped.h.iter().map(|h| h.abs()).fold(0.0, f32::max);
    println!(
        "replayed {ran} steps (window {window}, all {}); largest wave difference {diff:.2e} m (ring peak {peak:.3} m), mean level {level:.2e} m",
        20 * f
    );
    assert_eq!(ran, u64::from(3 * f), "from the second push on");
    assert!(ran <= window);
    assert!(peak > 0.002, "the second push's ring is there: {peak}");
    assert!(diff < 1e-3 * 0.3, "{diff}");
    // The first push's volume (a cosine bump 0.3 m deep, 1 m wide) over the 64 m pool.
    let lowered = -0.3 * (0.5 - 2.0 / std::f32::consts::PI.powi(2)) * std::f32::consts::PI / (64.0 * 64.0);
    assert!((level - lowered).abs() < 0.5 * lowered.abs(), "{level} vs {lowered}");

    let mut budgeted = start(Some(50));
    let first = budgeted.at(&ctx, p, 20.0);
    assert_eq!(budgeted.renderer().simulation_steps_last_frame(), 50);
    assert_eq!(budgeted.renderer().simulation().steps_behind(), ran - 50);
    let first_diff = first
        .h
        .iter()
        .zip(&replayed.h)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max);
    assert!(first_diff > 0.001, "behind, the water differs: {first_diff}");
    let mut frames = 1;
    let mut last = first;
    while budgeted.renderer().simulation().steps_behind() > 0 {
        assert!(frames < 10, "catches up");
        last = budgeted.at(&ctx, p, 20.0);
        frames += 1;
    }
    let caught = last
        .h
        .iter()
        .zip(&replayed.h)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max);
    println!("with a budget of 50 steps: caught up in {frames} frames, largest difference {caught:.2e}");
    assert_eq!(frames, ran.div_ceil(50) as usize);
    assert!(caught < 1e-6, "{caught}");
}

#[test]
fn bad_simulation_parameters_name_their_field() {
    for (json, field) in [
        (r#"{"sim_wave_speed": 0}"#, "sim_wave_speed"),
        (r#"{"sim_wave_speed": 51}"#, "sim_wave_speed"),
        (r#"{"sim_damping": -1}"#, "sim_damping"),
        (r#"{"sim_resolution": 32}"#, "sim_resolution"),
        (r#"{"sim_resolution": 4096}"#, "sim_resolution"),
        (r#"{"rain_rate": 100}"#, "rain_rate"),
        (r#"{"sim_area": {"rect": [1, 0, 0, 1]}}"#, "sim_area"),
    ] {
        let e = WaterParams::from_json(json).unwrap_err().to_string();
        assert!(e.contains(field), "{json}: {e}");
    }
    let bad = Disturbance {
        radius: -1.0,
        ..push_at_centre(0.0)
    };
    let Some(ctx) = gpu() else { return };
    let mut r = HeadlessRenderer::new(&ctx, &pool(8.0, 4.0, &[]), 16, 16).unwrap();
    let e = r.water.push_disturbance(bad).unwrap_err().to_string();
    assert!(e.contains("radius"), "{e}");
}

fn final_image(
    ctx: &GpuContext,
    scene: &Scene,
    p: WaterParams,
    pushes: &[Disturbance],
    times: &[f32],
) -> image::RgbaImage {
    let mut r = HeadlessRenderer::new(ctx, scene, 96, 64).unwrap();
    r.water.set_disturbances(pushes).unwrap();
    for &t in times {
        let mut f = frame(looking_down(24.0), p, DebugView::Final);
        f.time_seconds = t;
        r.render(ctx, &f).unwrap();
    }
    r.read_image(ctx).unwrap()
}

/// The same pushes and time give the same pixels, however the frame was
/// reached: directly, frame by frame, or back from a later time.
#[test]
fn the_same_inputs_give_the_same_image() {
    let Some(ctx) = gpu() else { return };
    let scene = pool(24.0, 3.0, &[(Vec3::new(3.0, -4.0, -2.0), Vec3::new(5.0, 2.0, 2.0))]);
    let p = params(4.0, 0.3);
    let pushes = [
        Disturbance::at(-2.0, 1.0, 0.2),
        Disturbance {
            strength: 0.4,
            ..Disturbance::at(1.0, -3.0, 0.9)
        },
    ];
    let direct = final_image(&ctx, &scene, p, &pushes, &[2.0]);
    let again = final_image(&ctx, &scene, p, &pushes, &[2.0]);
    assert!(direct == again, "two renders differ");
    let frames: Vec<f32> = (0..=120).map(|i| i as f32 / 60.0).collect();
    let stepped = final_image(&ctx, &scene, p, &pushes, &frames);
    assert!(direct == stepped, "frame by frame to 2 s differs from 2 s directly");
    let back = final_image(&ctx, &scene, p, &pushes, &[3.5, 2.0]);
    assert!(direct == back, "going back to 2 s differs");
    // The pushes show: without them the frame is different...
    let calm = final_image(&ctx, &scene, p, &[], &[2.0]);
    assert!(direct != calm);
    // ... and before the first push the frame is the calm one, pixel for pixel.
    let before = final_image(&ctx, &scene, p, &pushes, &[0.1]);
    let calm_before = final_image(&ctx, &scene, p, &[], &[0.1]);
    assert!(
        before == calm_before,
        "a push that has not happened yet changes the frame"
    );
    // Rain is seeded: the same seed, the same rain.
    let rain = WaterParams { rain_rate: 0.2, ..p };
    let a = final_image(&ctx, &scene, rain, &[], &[1.0]);
    let b = final_image(&ctx, &scene, rain, &[], &[0.5, 1.0]);
    let other = final_image(&ctx, &scene, WaterParams { rain_seed: 9, ..rain }, &[], &[1.0]);
    assert!(a == b && a != other && a != calm_before);
}

/// The height view shows a push as a dark dip where it landed.
#[test]
fn the_height_view_shows_the_simulated_surface() {
    let Some(ctx) = gpu() else { return };
    let scene = pool(24.0, 3.0, &[]);
    let mut r = HeadlessRenderer::new(&ctx, &scene, 96, 64).unwrap();
    r.water.push_disturbance(Disturbance::at(0.0, 0.0, 0.0)).unwrap();
    let mut f = frame(looking_down(24.0), params(4.0, 0.0), DebugView::Height);
    f.time_seconds = 0.05;
    r.render(&ctx, &f).unwrap();
    let img = r.read_image(&ctx).unwrap();
    img.save(out_dir().join("sim-height.png")).ok();
    let uv = water_core::low_level::mirror::projective_uv(
        looking_down(24.0).clip_from_world(1.5) * glam::Vec4::new(0.0, 0.0, 0.0, 1.0),
    );
    let centre = img.get_pixel((uv.x * 96.0) as u32, (uv.y * 64.0) as u32);
    let far = water_core::low_level::mirror::projective_uv(
        looking_down(24.0).clip_from_world(1.5) * glam::Vec4::new(8.0, 0.0, 6.0, 1.0),
    );
    let corner = img.get_pixel((far.x * 96.0) as u32, (far.y * 64.0) as u32);
    println!("height view: {centre:?} at the push, {corner:?} far from it");
    assert!(centre[0] + 30 < corner[0], "the dip is darker: {centre:?}");
    assert!(
        (corner[0] as i32 - 188).abs() < 12,
        "calm water is mid grey: {corner:?}"
    );
}

/// The simulated slope tilts the surface normal: just after a push (a
/// crater 0.5 m deep and 3 m wide, 0.26 of slope half way out), the
/// normals view leans away from its centre, red (the normal's x) lower on
/// its +x side and higher on its -x side than in the same frame without the
/// push, and the same either way far from it.
#[test]
fn the_simulated_slope_tilts_the_normal() {
    let Some(ctx) = gpu() else { return };
    let scene = pool(24.0, 3.0, &[]);
    let camera = looking_down(24.0);
    let p = WaterParams {
        normal_map_strength: 0.0,
        ..params(4.0, 0.0)
    };
    let normals = |push: bool| {
        let mut r = HeadlessRenderer::new(&ctx, &scene, 192, 128).unwrap();
        if push {
            r.water.push_disturbance(Disturbance::at(0.0, 0.0, 0.0)).unwrap();
        }
        let mut f = frame(camera, p, DebugView::Normals);
        f.time_seconds = 0.05;
        r.render(&ctx, &f).unwrap();
        r.read_image(&ctx).unwrap()
    };
    let (calm, pushed) = (normals(false), normals(true));
    pushed.save(out_dir().join("sim-normals.png")).ok();
    // Mean red over 3 x 3 pixels where the world point (x, 0, z) is seen.
    let red = |img: &image::RgbaImage, x: f32, z: f32| {
        let uv =
            water_core::low_level::mirror::projective_uv(camera.clip_from_world(1.5) * glam::Vec4::new(x, 0.0, z, 1.0));
        let (px, py) = ((uv.x * 192.0) as i32, (uv.y * 128.0) as i32);
        let mut sum = 0.0;
        for dy in -1..=1 {
            for dx in -1..=1 {
                sum += f32::from(img.get_pixel((px + dx) as u32, (py + dy) as u32)[0]);
            }
        }
        sum / 9.0
    };
    let lean = |x: f32, z: f32| red(&pushed, x, z) - red(&calm, x, z);
    let (right, left, far) = (lean(1.5, 0.0), lean(-1.5, 0.0), lean(8.0, 6.0));
    println!("red, pushed minus calm: {right:.1} at +x, {left:.1} at -x, {far:.1} far away");
    assert!(right < -10.0, "the normal leans to -x on the crater's +x side: {right}");
    assert!(left > 10.0, "and to +x on its -x side: {left}");
    assert!(far.abs() < 2.0, "calm far away: {far}");
}

/// The simulated slope is continuous across cells: on coarse cells (64 on
/// a 24 m pool, 0.375 m, about 9 pixels each here), the normals view across
/// a push's crater changes smoothly from pixel to pixel. With the slope of
/// the bilinear height (constant along x within a cell, a jump at each
/// border) the same row is a staircase: flat for a cell, then a jump, which
/// showed as bands one cell wide on near water. No step between
/// neighbouring pixels may exceed a tenth of the whole swing across the row.
#[test]
fn the_simulated_slope_is_smooth_across_cells() {
    let Some(ctx) = gpu() else { return };
    let scene = pool(24.0, 3.0, &[]);
    let camera = looking_down(6.0);
    let p = WaterParams {
        normal_map_strength: 0.0,
        sim_resolution: 64,
        ..params(4.0, 0.0)
    };
    let (w, h) = (256u32, 192u32);
    let mut r = HeadlessRenderer::new(&ctx, &scene, w, h).unwrap();
    r.water
        .push_disturbance(Disturbance {
            radius: 3.0,
            strength: 0.5,
            ..Disturbance::at(0.0, 0.0, 0.0)
        })
        .unwrap();
    let mut f = frame(camera, p, DebugView::Normals);
    f.time_seconds = 0.05;
    r.render(&ctx, &f).unwrap();
    let img = r.read_image(&ctx).unwrap();
    img.save(out_dir().join("sim-normals-coarse.png")).ok();
    let px = |x: f32| {
        let uv = water_core::low_level::mirror::projective_uv(
            camera.clip_from_world(w as f32 / h as f32) * glam::Vec4::new(x, 0.0, 0.0, 1.0),
        );
        ((uv.x * w as f32) as u32, (uv.y * h as f32) as u32)
    };
    let ((x0, y), (x1, _)) = (px(-2.0), px(2.0));
    // Red (the normal's x) along the row, averaged over 3 rows.
    let red: Vec<f32> = (x0..=x1)
        .map(|x| (y - 1..=y + 1).map(|y| f32::from(img.get_pixel(x, y)[0])).sum::<f32>() / 3.0)
        .collect();
    let steps: Vec<f32> = red.windows(2).map(|p| (p[1] - p[0]).abs()).collect();
    let mean = steps.iter().sum::<f32>() / steps.len() as f32;
    let max = steps.iter().cloned().fold(0.0, f32::max);
    let span = red.iter().cloned().fold(f32::MIN, f32::max) - red.iter().cloned().fold(f32::MAX, f32::min);
    println!(
        "{} pixels from x = -2 to 2 m: red spans {span:.1}, steps mean {mean:.2}, largest {max:.2} ({:.1}x the mean)",
        red.len(),
        max / mean
    );
    assert!(span > 40.0, "the crater tilts the normal across the row: {span}");
    // Measured: largest step 8 of a 173 swing (a staircase: 51, 20x the mean step).
    assert!(
        max < span / 10.0,
        "a jump of {max} between neighbouring pixels (mean step {mean}, swing {span})"
    );
}

/// A pool `depth` metres deep whose floor is striped (dark strips 0.5 m wide
/// every 1 m along x), so a shifted lookup shows.
fn striped_pool(depth: f32) -> Scene {
    let strips: Vec<(Vec3, Vec3)> = (-12..12)
        .map(|i| {
            let x = i as f32;
            (
                Vec3::new(x, -depth - 0.5, -12.0),
                Vec3::new(x + 0.5, -depth + 0.02, 12.0),
            )
        })
        .collect();
    // Strips below the water are no walls: the pool's walls() are boxes rising out of it.
    pool(24.0, depth, &strips)
}

/// Renders `view` of `scene` at `t` with or without a push at the centre
/// (`strength` metres; negative: a bump) at time 0.
fn view_at(
    ctx: &GpuContext,
    scene: &Scene,
    p: WaterParams,
    view: DebugView,
    push: Option<f32>,
    t: f32,
) -> image::RgbaImage {
    let mut r = HeadlessRenderer::new(ctx, scene, 192, 128).unwrap();
    if let Some(strength) = push {
        r.water
            .push_disturbance(Disturbance {
                strength,
                ..Disturbance::at(0.0, 0.0, 0.0)
            })
            .unwrap();
    }
    let mut f = frame(looking_down(24.0), p, view);
    f.time_seconds = t;
    r.render(ctx, &f).unwrap();
    r.read_image(ctx).unwrap()
}

/// Mean red over 5 x 5 pixels where the world point (x, 0, z) is seen.
fn red_near(img: &image::RgbaImage, x: f32, z: f32) -> f32 {
    let uv = water_core::low_level::mirror::projective_uv(
        looking_down(24.0).clip_from_world(1.5) * glam::Vec4::new(x, 0.0, z, 1.0),
    );
    let (px, py) = ((uv.x * 192.0) as i32, (uv.y * 128.0) as i32);
    let mut sum = 0.0;
    for dy in -2..=2 {
        for dx in -2..=2 {
            sum += f32::from(img.get_pixel((px + dx) as u32, (py + dy) as u32)[0]);
        }
    }
    sum / 25.0
}

/// The heights displace the surface: just after a push of -1 m (a bump
/// 1 m high), the depth view (the distance the view ray travels under
/// water) is brighter on the bump than in the same frame without it, by
/// about the metre it adds to the 3 m of water, and equal far from it.
#[test]
fn the_simulated_heights_displace_the_surface() {
    let Some(ctx) = gpu() else { return };
    let scene = pool(24.0, 3.0, &[]);
    let p = params(4.0, 0.0);
    let calm = view_at(&ctx, &scene, p, DebugView::Depth, None, 0.05);
    let bump = view_at(&ctx, &scene, p, DebugView::Depth, Some(-1.0), 0.05);
    bump.save(out_dir().join("sim-depth.png")).ok();
    let (on, off) = (red_near(&bump, 0.0, 0.0), red_near(&calm, 0.0, 0.0));
    let far = red_near(&bump, 8.0, 6.0) - red_near(&calm, 8.0, 6.0);
    println!("depth view on the bump {on:.1}, calm {off:.1}, far difference {far:.1}");
    assert!(on > off + 8.0, "the bump lengthens the ray under water: {on} vs {off}");
    assert!(far.abs() < 2.0, "{far}");
}

/// The slope shifts the reflection and refraction lookups: over a striped
/// floor, with no maps, no highlight and nearly all refraction, the crater
/// of a push moves the stripes it covers (many pixels change by a lot),
/// where the tilt alone (Fresnel at r = 0.05) changes them little.
#[test]
fn the_simulated_slope_shifts_the_lookups() {
    let Some(ctx) = gpu() else { return };
    let scene = striped_pool(2.0);
    let p = WaterParams {
        normal_map_strength: 0.0,
        distortion_strength: 0.0,
        specular_strength: 0.0,
        fresnel_power: 0.05,
        caustic_strength: 0.0,
        ..params(4.0, 0.0)
    };
    let calm = view_at(&ctx, &scene, p, DebugView::Final, None, 0.05);
    let pushed = view_at(&ctx, &scene, p, DebugView::Final, Some(0.5), 0.05);
    pushed.save(out_dir().join("sim-stripes.png")).ok();
    calm.save(out_dir().join("sim-stripes-calm.png")).ok();
    let changed = calm
        .pixels()
        .zip(pushed.pixels())
        .filter(|(a, b)| (0..3).any(|c| (i32::from(a[c]) - i32::from(b[c])).abs() > 20))
        .count();
    println!("pixels changed by more than 20: {changed}");
    assert!(changed > 150, "the stripes under the crater move: {changed}");
}

/// The caustics follow the simulated surface: in the refraction view (the
/// pool floor as the water pass samples it, undistorted), a push's crater
/// (curved up: it spreads the sun) darkens the floor under its middle and
/// its rim (curved down: it focuses it) brightens it, where nothing else of
/// the simulation shows; calm far from it.
#[test]
fn the_caustics_follow_the_simulation() {
    let Some(ctx) = gpu() else { return };
    let scene = pool(24.0, 1.5, &[]);
    let p = WaterParams {
        caustic_strength: 2.0,
        ..params(4.0, 0.0)
    };
    let calm = view_at(&ctx, &scene, p, DebugView::Refraction, None, 0.05);
    let ring = view_at(&ctx, &scene, p, DebugView::Refraction, Some(1.0), 0.05);
    ring.save(out_dir().join("sim-caustics.png")).ok();
    let (mut brighter, mut darker) = (0, 0);
    for (a, b) in calm.pixels().zip(ring.pixels()) {
        let d = i32::from(b[0]) - i32::from(a[0]);
        brighter += usize::from(d > 6);
        darker += usize::from(d < -6);
    }
    let far = red_near(&ring, 9.0, 8.0) - red_near(&calm, 9.0, 8.0);
    println!("refraction view: {brighter} pixels brighter, {darker} darker by more than 6; far {far:.1}");
    assert!(brighter > 15 && darker > 15, "{brighter} brighter, {darker} darker");
    assert!(far.abs() < 1.0, "{far}");
}
