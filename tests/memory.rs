//! Long runs stay flat: resident memory does not grow with frames.
//!
//! Its own test binary, one test at a time, so no other test's allocations
//! move the process's resident memory while it is measured.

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
            r.renderer
                .push_disturbance(Disturbance::at(at.sin() * 20.0, at.cos() * 20.0, frame.time_seconds))
                .unwrap();
        }
        r.render(ctx, &frame).unwrap();
        steps += r.renderer.simulation_steps_last_frame();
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

/// A short run that catches a per-frame leak: lavapipe 22.x recompiling the
/// water shader at every bind (its uniform inlining) grew 1.6 MiB a frame.
#[test]
fn three_hundred_frames_do_not_grow_resident_memory() {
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

/// `cargo test --release -p water-core --test memory soak -- --ignored --nocapture`
#[test]
#[ignore = "a 10,000-frame soak; run by hand, figures in the README"]
fn soak_ten_thousand_frames_stays_flat() {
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
