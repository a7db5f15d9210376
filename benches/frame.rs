//! Frame time of the full water frame and of the scene alone, same run.
//!
//! `cargo bench -p water-core --bench frame [-- --frames N --size WxH]`
//! Each frame is prepared, encoded, submitted and waited for; the two views
//! alternate frame by frame so machine noise hits both alike.

use std::time::Instant;
use water_core::{DebugView, Frame, GpuContext, HeadlessOptions, HeadlessRenderer, WaterParams, builtin_scene};

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let frames: usize = arg("--frames").and_then(|s| s.parse().ok()).unwrap_or(40);
    let (w, h) = arg("--size")
        .and_then(|s| {
            s.split_once('x')
                .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
        })
        .unwrap_or((1280u32, 720u32));
    let ctx = match GpuContext::new(&HeadlessOptions::default()) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("no GPU adapter, nothing to measure: {e}");
            return;
        }
    };
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    let mut r = HeadlessRenderer::new(&ctx, &scene, w, h).expect("renderer");
    let views = [DebugView::Final, DebugView::Scene];
    let mut times = [Vec::new(), Vec::new()];
    for i in 0..frames + 4 {
        for (k, view) in views.into_iter().enumerate() {
            let frame = Frame {
                camera,
                params: WaterParams::default(),
                time_seconds: i as f32 / 60.0,
                view,
            };
            let start = Instant::now();
            r.render(&ctx, &frame).expect("frame");
            if i >= 4 {
                times[k].push(start.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    // GPU time per pass of the full frame, from the renderer's timestamp queries.
    let mut gpu = None;
    for i in 0..4 {
        let frame = Frame {
            camera,
            params: WaterParams::default(),
            time_seconds: i as f32 / 60.0,
            view: DebugView::Final,
        };
        r.render(&ctx, &frame).expect("frame");
        gpu = r.renderer.pass_timings();
    }
    let full = median(&mut times[0]);
    let scene_only = median(&mut times[1]);
    println!("adapter: {}", ctx.adapter_description());
    println!("{w}x{h}, {} triangles, {frames} frames each", scene.triangle_count());
    println!("| frame | median ms |");
    println!("|---|---|");
    println!("| full water frame | {full:.2} |");
    println!("| scene only | {scene_only:.2} |");
    println!("ratio full / scene: {:.2}x", full / scene_only);
    if let Some(g) = gpu {
        let ms = |v: Option<f32>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
        println!(
            "GPU ms per pass (full frame): reflection {}, refraction {}, scene {}, water {}",
            ms(g.reflection_ms),
            ms(g.refraction_ms),
            ms(g.scene_ms),
            ms(g.water_ms)
        );
    }
}
