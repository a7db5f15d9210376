//! Long runs stay flat: resident memory does not grow with frames.
//!
//! Its own test binary, its tests one at a time (a lock), so no other
//! test's allocations move the process's resident memory while it is
//! measured.

mod common;

use common::*;
use glam::Vec3;
use water_core::{
    Camera, DebugView, Disturbance, Frame, WaterParams, headless::GpuContext, headless::HeadlessRenderer,
    scene::builtin_scene,
};

/// Resident memory in bytes, from /proc.
fn rss_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

/// Frame `i` of a run: time advancing, parameters and the eye changing every
/// frame, waves switched on and off, rain on the simulated water, the final
/// and the Fresnel view in turns.
fn frame_at(i: u32, base: Camera, view_period: u32) -> Frame {
    let t = i as f32 / 60.0;
    let params = WaterParams {
        fresnel_power: 0.3 + (t * 0.7).sin().abs() * 3.0,
        distortion_strength: 0.01 + 0.02 * (t * 1.3).cos().abs(),
        wave_amplitude: if i % 500 < 250 { 0.0 } else { 0.3 },
        sun_direction: [(t * 0.1).cos(), 0.3, (t * 0.1).sin()],
        rain_rate: 0.02,
        ..WaterParams::default()
    };
    let camera = Camera {
        eye: base.eye + Vec3::new((t * 0.2).sin() * 10.0, (t * 0.3).sin() * 6.0, 0.0),
        ..base
    };
    let view = [DebugView::Final, DebugView::Fresnel][(i / view_period) as usize % 2];
    Frame {
        time_seconds: t,
        ..frame(camera, params, view)
    }
}

/// Renders `frames` frames at 64x64; resident memory after `warmup` of them and at the end.
fn run(ctx: &GpuContext, frames: u32, warmup: u32, view_period: u32) -> (u64, u64) {
    let scene = builtin_scene();
    let base = scene.default_camera(55.0);
    let mut r = HeadlessRenderer::new(ctx, &scene, 64, 64).unwrap();
    let (mut after_warmup, mut steps) = (0, 0);
    for i in 0..frames {
        let frame = frame_at(i, base, view_period);
        // A push every 100 frames, where the frame is: the simulation's
        // inputs grow by one each time (a few bytes), its GPU state not at all.
        if i % 100 == 0 {
            let at = (i / 100) as f32;
            r.water
                .push_disturbance(Disturbance::at(at.sin() * 20.0, at.cos() * 20.0, frame.time_seconds))
                .unwrap();
        }
        r.render(ctx, &frame).unwrap();
        steps += r.water.main_renderer().simulation_steps_last_frame();
        if i + 1 == warmup {
            after_warmup = rss_bytes().expect("/proc/self/statm");
        }
    }
    // The simulation ran: a step a frame at 60 steps a second (where a
    // frame's time rounds down to the step before, the next takes two).
    assert!(
        steps + 2 >= u64::from(frames),
        "the simulation took {steps} steps in {frames} frames"
    );
    (after_warmup, rss_bytes().expect("/proc/self/statm"))
}

const MIB: f64 = 1048576.0;

/// The tests of this binary measure the process's memory: one at a time.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A short run that catches a per-frame leak: lavapipe 22.x recompiling the
/// water shader at every bind (its uniform inlining) grew 1.6 MiB a frame.
#[test]
fn three_hundred_frames_do_not_grow_resident_memory() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(ctx) = gpu() else { return };
    let (start, end) = run(&ctx, 300, 50, 50);
    let growth = (end as f64 - start as f64) / MIB;
    println!(
        "RSS after 50 frames {:.1} MiB, after 300 {:.1} MiB",
        start as f64 / MIB,
        end as f64 / MIB
    );
    assert!(growth < 12.0, "resident memory grew {growth:.1} MiB over 250 frames");
}

/// `cargo test --release -p water-core --test memory soak_ten_thousand_frames_stays_flat -- --ignored --exact --nocapture`
#[test]
#[ignore = "a 10,000-frame soak; run by hand, figures in docs/testing.md"]
fn soak_ten_thousand_frames_stays_flat() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(ctx) = gpu() else { return };
    let start = std::time::Instant::now();
    let (after_100, end) = run(&ctx, 10_000, 100, 1000);
    let growth = end as f64 / after_100 as f64 - 1.0;
    println!(
        "soak: 10000 frames in {:.1} s; RSS after 100 frames {:.1} MiB, at the end {:.1} MiB ({:+.2}%)",
        start.elapsed().as_secs_f64(),
        after_100 as f64 / MIB,
        end as f64 / MIB,
        growth * 100.0
    );
    assert!(growth.abs() <= 0.05, "resident memory grew {:.2}%", growth * 100.0);
}

/// The whole world, frame after frame: a lake and a pond at two levels and a
/// river (bodies, their own looks and simulations), four crates dropped in
/// one after another and a hull driven to and fro, their wakes pushed into
/// the water, foam and rain on, drawn as props beside the built-in terrain;
/// the eye and the time moving, waves switched on and off. Resident memory
/// after `warmup` frames and at the end, the wake pushes made, the most
/// pushes the water kept as inputs at once, and when its shader variants
/// were all made.
fn run_world(ctx: &GpuContext, frames: u32, warmup: u32) -> World {
    use water_core::bodies::RiverPoint;
    use water_core::interact::{FloaterDesc, Pose};
    use water_core::{MeshScene, Water, WaterBody, WaterRendererDescriptor, WaterShape};
    let scene = builtin_scene();
    let base = scene.default_camera(55.0);
    let descriptor = WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, (64, 64));
    let mut water = Water::new(&ctx.device, &ctx.queue, &descriptor).unwrap();
    let river = |x: f32, z: f32| RiverPoint {
        position: [x, z],
        width: 4.0,
        speed: 1.5,
    };
    let bodies = vec![
        WaterBody::new("lake", 0.0, WaterShape::Rect([-40.0, -40.0, 40.0, 40.0])),
        WaterBody::new(
            "pond",
            3.0,
            WaterShape::Circle {
                center: [30.0, -30.0],
                radius: 6.0,
            },
        ),
        WaterBody::new(
            "river",
            1.0,
            WaterShape::River(vec![river(-40.0, 30.0), river(-10.0, 36.0), river(20.0, 30.0)]),
        ),
    ];
    water.set_bodies(&ctx.device, &ctx.queue, bodies).unwrap();
    let mut mesh = MeshScene::new(&ctx.device, &ctx.queue, water.main_renderer(), &scene).unwrap();
    let floaters = water.floaters_mut();
    for k in 0..4 {
        let at = Vec3::new(-12.0 + 8.0 * k as f32, 1.5, 4.0 * k as f32);
        floaters
            .add_released(FloaterDesc::cube(Vec3::splat(1.2), 0.5), Pose::at(at), 0.5 + k as f32)
            .unwrap();
    }
    floaters
        .add_moving(FloaterDesc::cube(Vec3::new(3.0, 0.8, 1.2), 0.5), |t| {
            Pose::at(Vec3::new(-30.0 + (t * 0.4).sin() * 25.0, 0.0, -10.0))
        })
        .unwrap();
    let texture = water_core::headless::create_target(&ctx.device, descriptor.color_format, (64, 64));
    let target = texture.create_view(&Default::default());
    let (mut after_warmup, mut pushed, mut most_kept) = (0, 0, 0);
    // The last frame a body's renderer made a new water shader variant (a
    // compile that lavapipe's LLVM keeps in resident memory: a few MiB each,
    // a bounded number), and resident memory right after it.
    let variants = |w: &Water| -> usize {
        (0..w.bodies().len())
            .filter_map(|i| w.renderer(i))
            .map(|r| r.pipeline_variants())
            .sum()
    };
    let (mut made, mut settled) = (variants(&water), (0u32, 0u64));
    for i in 0..frames {
        let mut frame = frame_at(i, base, 1000);
        frame.params.foam_strength = 1.0;
        frame.params.foam_threshold = 0.05;
        frame.view = DebugView::Final;
        let kept = water.disturbance_count();
        water_core::headless::render_scene(ctx, &mut water, &mut mesh, &frame, &target).unwrap();
        // The water steps its floaters in the frame and keeps their wakes
        // (at least this many new: it forgets spent ones as it goes).
        pushed += water.disturbance_count().saturating_sub(kept) as u64;
        most_kept = most_kept.max(water.disturbance_count());
        if i + 1 == warmup {
            after_warmup = rss_bytes().expect("/proc/self/statm");
        }
        if variants(&water) != made {
            made = variants(&water);
            settled = (i, rss_bytes().expect("/proc/self/statm"));
        }
    }
    let end = rss_bytes().expect("/proc/self/statm");
    World {
        after_warmup,
        end,
        pushed,
        most_kept,
        variants: made,
        settled,
    }
}

/// What a run of the whole world measured.
struct World {
    /// Resident memory after the warm-up and at the end.
    after_warmup: u64,
    end: u64,
    /// Wake pushes made (at least), and the most kept as inputs at once.
    pushed: u64,
    most_kept: usize,
    /// Water shader variants made, and the frame the last was made in with
    /// resident memory right after it.
    variants: usize,
    settled: (u32, u64),
}

/// The whole world for 550 frames (run by `cargo test`): bodies, a river,
/// floaters and their wakes, foam and rain do not grow resident memory once
/// every floater is in the water and the waves have come on (frame 250: each
/// body's renderer makes its waves' shader variant then).
#[test]
fn the_whole_world_does_not_grow_resident_memory() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(ctx) = gpu() else { return };
    let World {
        after_warmup: start,
        end,
        pushed,
        ..
    } = run_world(&ctx, 550, 260);
    let growth = (end as f64 - start as f64) / MIB;
    println!(
        "the world: RSS after 260 frames {:.1} MiB, after 550 {:.1} MiB; {pushed} wake pushes",
        start as f64 / MIB,
        end as f64 / MIB
    );
    assert!(pushed > 10, "the floaters pushed the water: {pushed} wake pushes");
    assert!(growth < 12.0, "resident memory grew {growth:.1} MiB over 290 frames");
}

/// `cargo test --release -p water-core --test memory world_soak_ten_thousand_frames_stays_flat -- --ignored --exact --nocapture`
#[test]
#[ignore = "a 10,000-frame soak of the whole world; run by hand, figures in docs/testing.md"]
fn world_soak_ten_thousand_frames_stays_flat() {
    let _alone = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(ctx) = gpu() else { return };
    let start = std::time::Instant::now();
    let w = run_world(&ctx, 10_000, 600);
    let (last_variant, at_last_variant) = w.settled;
    let from = if last_variant >= 600 {
        at_last_variant
    } else {
        w.after_warmup
    };
    let growth = w.end as f64 / from as f64 - 1.0;
    println!(
        "world soak: 10000 frames in {:.1} s, {} wake pushes, at most {} kept at once; RSS after 600 frames {:.1} MiB; \
         the last of {} shader variants made at frame {last_variant} ({:.1} MiB after it); at the end {:.1} MiB \
         ({:+.2}% since the last variant, {:+.2}% since frame 600)",
        start.elapsed().as_secs_f64(),
        w.pushed,
        w.most_kept,
        w.after_warmup as f64 / MIB,
        w.variants,
        at_last_variant as f64 / MIB,
        w.end as f64 / MIB,
        growth * 100.0,
        (w.end as f64 / w.after_warmup as f64 - 1.0) * 100.0
    );
    // The inputs stay bounded: the pushes spent are forgotten (the 55 s of
    // history at the default damping hold about 33,000 of this world's wakes).
    assert!(w.most_kept < 40_000, "{} pushes kept as inputs at once", w.most_kept);
    // Flat once every variant is made (each a compile kept by lavapipe, a
    // bounded number), over at least the last 3,000 frames.
    assert!(
        last_variant <= 7_000,
        "a shader variant was still new at frame {last_variant}"
    );
    assert!(growth.abs() <= 0.05, "resident memory grew {:.2}%", growth * 100.0);
}
