//! Frame times of the water renderer, printed as tables with ratios from one run.
//!
//! `cargo bench -p water-core --bench frame [-- --frames N --size WxH --series-frames N --no-series --levels-only]`
//!
//! 1. At 1280x720 and 640x360 (or `--size`): the full water frame, the scene
//!    alone, and the full frame with each optimisation switched off, one
//!    frame of each in turn so machine noise hits all alike. Each frame is
//!    prepared, encoded, submitted and waited for.
//! 2. The CPU side of a frame: `prepare` + recording the passes + `finish`.
//! 3. The built-in terrain at 64k, 256k, 1M and 4M triangles.
//! 4. The wave simulation at 256² and 512² cells: the frame with ripples
//!    running (a step per frame) against the calm frame, in turns, and the
//!    wall time of a step (frames of 60 steps against frames of one).
//! 5. Bodies of water (`WaterBodies`) on the built-in terrain at 1280x720:
//!    the frame with 1, 2 and 4 visible levels, and today's one plane.

use std::time::Instant;
use water_core::{
    DebugView, Frame, RenderTuning, Scene, WaterParams, headless::GpuContext, headless::HeadlessOptions,
    headless::HeadlessRenderer, params::OffscreenDetail, scene::MeshTuning, scene::builtin_scene,
};
use water_core::{MeshScene, WaterBody, WaterRendererDescriptor, WaterShape, low_level::WaterBodies};
use water_core::{scene::TerrainOptions, scene::terrain_scene};

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

struct Variant {
    name: &'static str,
    view: DebugView,
    params: WaterParams,
    tuning: RenderTuning,
    mesh: MeshTuning,
}

fn variants() -> Vec<Variant> {
    let on = RenderTuning::default();
    let mesh = MeshTuning::default();
    let p = WaterParams::default();
    let detail = |d| WaterParams {
        offscreen_detail: d,
        ..p
    };
    let v = |name, view, params, tuning, mesh| Variant {
        name,
        view,
        params,
        tuning,
        mesh,
    };
    vec![
        v("full water frame", DebugView::Final, p, on, mesh),
        v("scene only", DebugView::Scene, p, on, mesh),
        v(
            "  offscreen detail full (no LOD)",
            DebugView::Final,
            detail(OffscreenDetail::FULL),
            on,
            mesh,
        ),
        v(
            "  offscreen detail quarter (2 texels)",
            DebugView::Final,
            detail(OffscreenDetail::QUARTER),
            on,
            mesh,
        ),
        v(
            "  water drawn after the scene",
            DebugView::Final,
            p,
            RenderTuning {
                water_first: false,
                ..on
            },
            mesh,
        ),
        v(
            "  chunks nearest first",
            DebugView::Final,
            p,
            on,
            MeshTuning {
                front_to_back: true,
                ..mesh
            },
        ),
        v(
            "  with GPU timestamps",
            DebugView::Final,
            p,
            RenderTuning {
                gpu_timestamps: true,
                ..on
            },
            mesh,
        ),
        v(
            "  every shader feature compiled in",
            DebugView::Final,
            p,
            RenderTuning {
                specialize_shaders: false,
                ..on
            },
            MeshTuning {
                specialize_shaders: false,
                ..mesh
            },
        ),
        v(
            "  main pass detail 1 px",
            DebugView::Final,
            WaterParams { main_detail: 1.0, ..p },
            on,
            mesh,
        ),
        v(
            "  main pass full mesh (main_detail 0)",
            DebugView::Final,
            WaterParams { main_detail: 0.0, ..p },
            on,
            mesh,
        ),
        v(
            "  Gerstner waves 0.4 m (the projected grid)",
            DebugView::Final,
            WaterParams {
                wave_amplitude: 0.4,
                ..p
            },
            on,
            mesh,
        ),
        v(
            "  Gerstner waves 0.4 m, foam on (strength 1)",
            DebugView::Final,
            WaterParams {
                wave_amplitude: 0.4,
                foam_strength: 1.0,
                ..p
            },
            on,
            mesh,
        ),
        v(
            "  foam on (strength 1: the shallows)",
            DebugView::Final,
            WaterParams {
                foam_strength: 1.0,
                ..p
            },
            on,
            mesh,
        ),
        v("  paper's look", DebugView::Final, WaterParams::paper(), on, mesh),
        v(
            "  paper's look, every feature compiled in",
            DebugView::Final,
            WaterParams::paper(),
            RenderTuning {
                specialize_shaders: false,
                ..on
            },
            MeshTuning {
                specialize_shaders: false,
                ..mesh
            },
        ),
        v(
            "  no chunk culling",
            DebugView::Final,
            p,
            on,
            MeshTuning {
                cull_chunks: false,
                ..mesh
            },
        ),
        v(
            "  no LOD, culling or water first",
            DebugView::Final,
            detail(OffscreenDetail::FULL),
            RenderTuning {
                water_first: false,
                ..on
            },
            MeshTuning {
                cull_chunks: false,
                ..mesh
            },
        ),
    ]
}

/// Median and p95 ms of each variant, rendered in turns.
fn measure(ctx: &GpuContext, scene: &Scene, size: (u32, u32), variants: &[Variant], frames: usize) -> Vec<(f64, f64)> {
    let camera = scene.default_camera(55.0);
    let mut r = HeadlessRenderer::new(ctx, scene, size.0, size.1).expect("renderer");
    let mut times = vec![Vec::new(); variants.len()];
    for i in 0..frames + 3 {
        for (k, v) in variants.iter().enumerate() {
            r.water.set_tuning(v.tuning);
            r.scene.set_tuning(v.mesh);
            let frame = Frame {
                camera,
                params: v.params,
                time_seconds: i as f32 / 60.0,
                view: v.view,
            };
            let start = Instant::now();
            r.render(ctx, &frame).expect("frame");
            if i >= 3 {
                times[k].push(start.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    times
        .iter_mut()
        .map(|t| (percentile(t, 0.5), percentile(t, 0.95)))
        .collect()
}

fn frame_tables(ctx: &GpuContext, sizes: &[(u32, u32)], frames: usize) {
    let scene = builtin_scene();
    let vs = variants();
    for &(w, h) in sizes {
        let m = measure(ctx, &scene, (w, h), &vs, frames);
        let (full, scene_ms) = (m[0].0, m[1].0);
        println!(
            "\n{w}x{h}, built-in scene ({} triangles), {frames} frames each",
            scene.triangle_count()
        );
        println!("| frame | median ms | p95 ms | / scene only | / full frame |");
        println!("|---|---|---|---|---|");
        for (v, (median, p95)) in vs.iter().zip(&m) {
            println!(
                "| {} | {median:.2} | {p95:.2} | {:.2}x | {:.2}x |",
                v.name,
                median / scene_ms,
                median / full
            );
        }
        println!(
            "P1 (full / scene only): {:.2}x; P2 (full frame): {full:.2} ms",
            full / scene_ms
        );
        gpu_passes(ctx, &scene, (w, h));
    }
}

/// GPU time per pass of the default full frame, from the renderer's timestamp queries.
fn gpu_passes(ctx: &GpuContext, scene: &Scene, (w, h): (u32, u32)) {
    let mut r = HeadlessRenderer::new(ctx, scene, w, h).expect("renderer");
    r.water.set_tuning(RenderTuning {
        gpu_timestamps: true,
        ..RenderTuning::default()
    });
    let mut gpu = None;
    for i in 0..6 {
        let frame = Frame {
            camera: scene.default_camera(55.0),
            params: WaterParams::default(),
            time_seconds: i as f32 / 60.0,
            view: DebugView::Final,
        };
        r.render(ctx, &frame).expect("frame");
        gpu = r.water.main_renderer().pass_timings().or(gpu);
    }
    if let Some(g) = gpu {
        let ms = |v: Option<f32>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
        println!(
            "GPU ms per pass: reflection {}, refraction {}, water {}, main {}",
            ms(g.reflection_ms),
            ms(g.refraction_ms),
            ms(g.water_ms),
            ms(g.main_ms)
        );
    }
}

/// CPU time of `prepare` + recording + `finish`, without submitting.
fn cpu_side(ctx: &GpuContext, frames: usize) {
    let scene = builtin_scene();
    let mut r = HeadlessRenderer::new(ctx, &scene, 1280, 720).expect("renderer");
    let mut prepare = Vec::new();
    let mut record = Vec::new();
    let mut finish = Vec::new();
    for i in 0..frames + 10 {
        let frame = Frame {
            camera: scene.default_camera(55.0),
            params: WaterParams::default(),
            time_seconds: i as f32 / 60.0,
            view: DebugView::Final,
        };
        let t0 = Instant::now();
        r.water
            .prepare(&ctx.device, &ctx.queue, &frame, &mut r.scene)
            .expect("prepare");
        let t1 = Instant::now();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        r.water.render(&mut encoder, &r.scene, r.target_view()).expect("render");
        let t2 = Instant::now();
        let commands = encoder.finish();
        let t3 = Instant::now();
        ctx.queue.submit([commands]);
        ctx.wait().expect("wait");
        if i >= 10 {
            prepare.push((t1 - t0).as_secs_f64() * 1e3);
            record.push((t2 - t1).as_secs_f64() * 1e3);
            finish.push((t3 - t2).as_secs_f64() * 1e3);
        }
    }
    let (p, r, f) = (
        percentile(&mut prepare, 0.5),
        percentile(&mut record, 0.5),
        percentile(&mut finish, 0.5),
    );
    println!("\nCPU side of a frame (built-in scene, 1280x720), median of {frames}:");
    println!("| part | ms |");
    println!("|---|---|");
    println!("| prepare (culling, uniforms) | {p:.3} |");
    println!("| recording the passes | {r:.3} |");
    println!("| encoder.finish | {f:.3} |");
    println!("| prepare + encoding | {:.3} |", p + r + f);
}

fn triangle_series(ctx: &GpuContext, frames: usize) {
    println!("\nTerrain triangle series at 1280x720, {frames} frames each:");
    println!("| triangles | chunks | full ms | scene ms | full ms per M triangles | full / first |");
    println!("|---|---|---|---|---|---|");
    let mut first = None;
    for target in [64_000u64, 256_000, 1_000_000, 4_000_000] {
        let cells = ((target / 2) as f64).sqrt().round() as u32;
        let scene = terrain_scene(&TerrainOptions {
            cells,
            chunk_cells: cells.div_ceil(12),
            ..TerrainOptions::default()
        });
        let vs = variants();
        let m = measure(ctx, &scene, (1280, 720), &vs[..2], frames);
        let tris = scene.triangle_count() as f64;
        let full = m[0].0;
        let base = *first.get_or_insert((tris, full));
        println!(
            "| {} | {} | {full:.1} | {:.1} | {:.1} | {:.2}x for {:.1}x the triangles |",
            scene.triangle_count(),
            scene.chunks.len(),
            m[1].0,
            full / (tris / 1e6),
            full / base.1,
            tris / base.0
        );
    }
}

/// The frame with the simulation moving (a push at the start, then a step
/// or more per frame) against the calm frame, and the steps' GPU time.
fn simulation(ctx: &GpuContext, frames: usize) {
    use water_core::Disturbance;
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    println!("\nWave simulation, built-in scene, 1280x720, {frames} frames each:");
    println!(
        "| cells | steps per frame | calm ms | simulating ms | simulating / calm | one step, wall ms | simulation GPU ms (timestamps) |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut pass_lines = Vec::new();
    for cells in [256u32, 512] {
        let params = WaterParams {
            sim_resolution: cells,
            ..WaterParams::default()
        };
        let mut calm = HeadlessRenderer::new(ctx, &scene, 1280, 720).expect("renderer");
        let mut moving = HeadlessRenderer::new(ctx, &scene, 1280, 720).expect("renderer");
        for r in [&mut calm, &mut moving] {
            r.water.set_tuning(RenderTuning {
                gpu_timestamps: true,
                ..RenderTuning::default()
            });
        }
        // `burst` takes a second of simulated time per frame (60 steps at
        // the default rate): against `moving` (one step per frame) it gives
        // the wall time of a step, which lavapipe's compute timestamps do not.
        let mut burst = HeadlessRenderer::new(ctx, &scene, 1280, 720).expect("renderer");
        for r in [&mut moving, &mut burst] {
            r.water
                .push_disturbance(Disturbance::at(0.0, -12.0, 0.0))
                .expect("push");
        }
        let (mut t_calm, mut t_moving, mut t_burst, mut gpu) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut steps, mut burst_steps) = (0, 0);
        let (mut calm_passes, mut moving_passes): ([Vec<f64>; 4], [Vec<f64>; 4]) = Default::default();
        for i in 0..frames + 3 {
            let frame = Frame {
                camera,
                params,
                time_seconds: 1.0 + i as f32 / 60.0,
                view: DebugView::Final,
            };
            let burst_frame = Frame {
                time_seconds: 1.0 + i as f32,
                ..frame
            };
            for (r, f, times) in [
                (&mut calm, &frame, &mut t_calm),
                (&mut moving, &frame, &mut t_moving),
                (&mut burst, &burst_frame, &mut t_burst),
            ] {
                let start = Instant::now();
                r.render(ctx, f).expect("frame");
                if i >= 3 {
                    times.push(start.elapsed().as_secs_f64() * 1e3);
                }
            }
            steps = moving.water.main_renderer().simulation_steps_last_frame();
            burst_steps = burst.water.main_renderer().simulation_steps_last_frame();
            if i >= 3
                && let Some(ms) = moving
                    .water
                    .main_renderer()
                    .pass_timings()
                    .and_then(|t| t.simulation_ms)
            {
                gpu.push(f64::from(ms));
            }
            if i >= 3 {
                for (r, passes) in [(&calm, &mut calm_passes), (&moving, &mut moving_passes)] {
                    if let Some(t) = r.water.main_renderer().pass_timings() {
                        for (k, v) in [t.reflection_ms, t.refraction_ms, t.water_ms, t.main_ms]
                            .into_iter()
                            .enumerate()
                        {
                            if let Some(v) = v {
                                passes[k].push(f64::from(v));
                            }
                        }
                    }
                }
            }
        }
        let (c, m) = (percentile(&mut t_calm, 0.5), percentile(&mut t_moving, 0.5));
        let g = if gpu.is_empty() {
            "-".to_string()
        } else {
            format!("{:.2}", percentile(&mut gpu, 0.5))
        };
        let b = percentile(&mut t_burst, 0.5);
        let per_step = (b - m) / burst_steps.saturating_sub(steps).max(1) as f64;
        println!(
            "| {cells}² | {steps} | {c:.2} | {m:.2} | {:.2}x | {per_step:.2} ({burst_steps} steps in {b:.1} ms) | {g} |",
            m / c
        );
        let pass = |v: &mut Vec<f64>| if v.is_empty() { f64::NAN } else { percentile(v, 0.5) };
        pass_lines.push(format!(
            "{cells}²: GPU ms per pass, calm / simulating: {}",
            ["reflection", "refraction", "water", "main"]
                .iter()
                .enumerate()
                .map(|(k, name)| {
                    let (a, b) = (pass(&mut calm_passes[k]), pass(&mut moving_passes[k]));
                    format!("{name} {a:.2} / {b:.2} ({:.2}x)", b / a)
                })
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    for line in pass_lines {
        println!("{line}");
    }
}

/// The frame with bodies at 1, 2 and 4 distinct levels, all in view, in turns.
fn levels(ctx: &GpuContext, frames: usize) {
    let scene = builtin_scene();
    let size = (1280, 720);
    let camera = scene.default_camera(55.0);
    let b = scene.bounds;
    let h = scene.default_water_height();
    let (c, e) = (b.center(), b.size());
    // The lake over the terrain, and round pools above it, each in view.
    let lake = WaterBody::new("lake", h, WaterShape::Rect([b.min.x, b.min.z, b.max.x, b.max.z]));
    let pool = |name: &str, dx: f32, dz: f32, dy: f32| {
        WaterBody::new(
            name,
            h + dy * e.y,
            WaterShape::Circle {
                center: [c.x + dx * e.x, c.z + dz * e.z],
                radius: 0.08 * e.x,
            },
        )
    };
    let four = vec![
        lake.clone(),
        pool("pool a", -0.2, 0.1, 0.15),
        pool("pool b", 0.2, 0.1, 0.25),
        pool("pool c", 0.0, -0.15, 0.35),
    ];
    // A pool sunk into the ground at the terrain's centre (a cave's): in
    // the frustum, hidden by the terrain and the lake over it.
    let sunk = pool("sunk pool", 0.0, 0.0, -0.3);
    let sets: Vec<(&str, Vec<WaterBody>)> = vec![
        ("today's one plane (no bodies)", vec![]),
        ("1 level (the lake as a body)", vec![lake.clone()]),
        ("2 levels", vec![lake.clone(), pool("pool a", -0.2, 0.1, 0.15)]),
        ("4 levels", four.clone()),
        ("4 levels, occlusion culling on", four),
        ("2 levels, one sunk into the ground", vec![lake.clone(), sunk.clone()]),
        ("the same, occlusion culling on", vec![lake.clone(), sunk]),
    ];
    let descriptor = WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, size);
    let target = water_core::headless::create_target(&ctx.device, descriptor.color_format, size);
    let view = target.create_view(&Default::default());
    let mut runs: Vec<(WaterBodies, MeshScene)> = sets
        .iter()
        .map(|(name, bodies)| {
            let mut w = WaterBodies::new(&ctx.device, &ctx.queue, &descriptor).expect("bodies");
            w.set_bodies(&ctx.device, &ctx.queue, bodies.clone()).expect("bodies");
            w.set_occlusion_culling(&ctx.device, name.contains("occlusion culling on"));
            let m = MeshScene::new(&ctx.device, &ctx.queue, w.main_renderer(), &scene).expect("scene");
            (w, m)
        })
        .collect();
    let mut times = vec![Vec::new(); runs.len()];
    let mut pairs = vec![0; runs.len()];
    for i in 0..frames + 3 {
        for (k, (w, m)) in runs.iter_mut().enumerate() {
            let frame = Frame {
                camera,
                params: WaterParams::default(),
                time_seconds: i as f32 / 60.0,
                view: DebugView::Final,
            };
            let start = Instant::now();
            w.prepare(&ctx.device, &ctx.queue, &frame, m).expect("prepare");
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            w.render(&mut encoder, m, &view).expect("render");
            ctx.queue.submit([encoder.finish()]);
            ctx.wait().expect("wait");
            if i >= 3 {
                times[k].push(start.elapsed().as_secs_f64() * 1e3);
            }
            pairs[k] = w.stats().offscreen_pairs.max(1);
        }
    }
    let medians: Vec<f64> = times.iter_mut().map(|t| percentile(t, 0.5)).collect();
    println!("\nBodies of water, built-in scene, 1280x720, {frames} frames each, in turns:");
    println!("| frame | offscreen pairs | median ms | / one plane |");
    println!("|---|---|---|---|");
    for (k, (name, _)) in sets.iter().enumerate() {
        println!(
            "| {name} | {} | {:.2} | {:.2}x |",
            pairs[k],
            medians[k],
            medians[k] / medians[0]
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let frames: usize = arg("--frames").and_then(|s| s.parse().ok()).unwrap_or(20);
    let series_frames: usize = arg("--series-frames").and_then(|s| s.parse().ok()).unwrap_or(4);
    let sizes: Vec<(u32, u32)> = match arg("--size").and_then(|s| {
        s.split_once('x')
            .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
    }) {
        Some(size) => vec![size],
        None => vec![(1280, 720), (640, 360)],
    };
    let ctx = match GpuContext::new(&HeadlessOptions::default()) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("no GPU adapter, nothing to measure: {e}");
            return;
        }
    };
    println!("adapter: {}", ctx.adapter_description());
    if args.iter().any(|a| a == "--levels-only") {
        levels(&ctx, frames);
        return;
    }
    frame_tables(&ctx, &sizes, frames);
    cpu_side(&ctx, frames.max(50));
    simulation(&ctx, frames);
    levels(&ctx, frames);
    if !args.iter().any(|a| a == "--no-series") {
        triangle_series(&ctx, series_frames);
    }
}
