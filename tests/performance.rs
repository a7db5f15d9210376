//! What the performance work must not change: the coarser offscreen mesh
//! stays close to the full one, culling and ordering change no pixel.

mod common;

use common::*;
use water_core::{DebugView, Frame, HeadlessRenderer, OffscreenDetail, RenderTuning, WaterParams, builtin_scene};

fn at(params: WaterParams, view: DebugView) -> Frame {
    let scene = builtin_scene();
    Frame {
        time_seconds: 1.25,
        ..frame(scene.default_camera(55.0), params, view)
    }
}

#[test]
fn coarser_offscreen_detail_stays_close_to_full_detail() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let (w, h) = (320, 180);
    let d = out_dir().join("lod");
    std::fs::create_dir_all(&d).unwrap();
    // (view, bound on the mean absolute difference per channel, 0..255, for half and quarter detail)
    for (view, half_bound, quarter_bound) in [
        (DebugView::Reflection, 1.5, 3.0),
        (DebugView::Refraction, 1.5, 3.0),
        (DebugView::Final, 0.75, 1.5),
    ] {
        let image = |detail| {
            let params = WaterParams {
                offscreen_detail: detail,
                ..WaterParams::default()
            };
            render(&ctx, &scene, &at(params, view), w, h)
        };
        let full = image(OffscreenDetail::Full);
        let half = image(OffscreenDetail::Half);
        let quarter = image(OffscreenDetail::Quarter);
        for (name, img) in [("full", &full), ("half", &half), ("quarter", &quarter)] {
            img.save(d.join(format!("{}-{name}.png", view.name()))).unwrap();
        }
        let dh = mean_diff(&full, &half, 0, 0, w, h);
        let dq = mean_diff(&full, &quarter, 0, 0, w, h);
        println!("{}: full vs half {dh:.2}, vs quarter {dq:.2}", view.name());
        // The coarser mesh is really drawn, and stays close.
        assert!(dh > 0.0 && dq > dh, "{}: half {dh}, quarter {dq}", view.name());
        assert!(
            dh <= half_bound,
            "{}: half detail differs by {dh:.2} > {half_bound}",
            view.name()
        );
        assert!(
            dq <= quarter_bound,
            "{}: quarter detail differs by {dq:.2} > {quarter_bound}",
            view.name()
        );
    }
}

#[test]
fn the_optimisations_change_no_pixel_away_from_the_shore() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let (w, h) = (320, 180);
    let waves = WaterParams {
        wave_amplitude: 0.4,
        ..WaterParams::default()
    };
    let render_with = |tuning: RenderTuning, params: WaterParams, view: DebugView| {
        let mut r = HeadlessRenderer::new(&ctx, &scene, w, h).unwrap();
        r.renderer.set_tuning(tuning);
        r.render(&ctx, &at(params, view)).unwrap();
        r.read_image(&ctx).unwrap()
    };
    // Every switch the other way from its default.
    let defaults = RenderTuning::default();
    let none = RenderTuning {
        cull_chunks: !defaults.cull_chunks,
        front_to_back: !defaults.front_to_back,
        water_first: !defaults.water_first,
        specialize_shaders: !defaults.specialize_shaders,
        gpu_timestamps: !defaults.gpu_timestamps,
    };
    // The paper's look compiles most of the water shader out; its zero
    // weights must give the same picture when compiled in.
    let paper = WaterParams::paper();
    for (params, view) in [
        (waves, DebugView::Final),
        (waves, DebugView::Reflection),
        (waves, DebugView::Refraction),
        (waves, DebugView::Scene),
        (paper, DebugView::Final),
        (paper, DebugView::Depth),
    ] {
        let on = render_with(RenderTuning::default(), params, view);
        let off = render_with(none, params, view);
        let differing = on.pixels().zip(off.pixels()).filter(|(a, b)| a != b).count();
        println!("{}: {differing} of {} pixels differ", view.name(), w * h);
        // Only where the water meets the terrain may they differ: at equal depth
        // the two orders can pick differently, and terrain below the mean plane
        // that a wave trough uncovers gets caustics only from the generic shader.
        assert!(
            differing * 1000 <= (w * h) as usize,
            "{}: {differing} pixels differ with the optimisations off",
            view.name()
        );
    }
}

#[test]
fn adjacent_chunks_share_draw_calls_and_culling_keeps_what_each_pass_sees() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let mut r = HeadlessRenderer::new(&ctx, &scene, 64, 64).unwrap();
    let mut stats = |tuning: RenderTuning| {
        r.renderer.set_tuning(tuning);
        r.render(&ctx, &at(WaterParams::default(), DebugView::Final)).unwrap();
        r.renderer.frame_stats(&r.scene)
    };
    let merged = stats(RenderTuning::default());
    let sorted = stats(RenderTuning {
        front_to_back: true,
        ..RenderTuning::default()
    });
    let all = stats(RenderTuning {
        cull_chunks: false,
        ..RenderTuning::default()
    });
    println!("merged {merged:?}\nsorted {sorted:?}\nunculled {all:?}");
    for (m, s, a) in [
        (merged.reflection, sorted.reflection, all.reflection),
        (merged.refraction, sorted.refraction, all.refraction),
        (merged.scene, sorted.scene, all.scene),
    ] {
        assert!(m.recorded && m.triangles > 0);
        // The same triangles in fewer calls.
        assert_eq!(m.triangles, s.triangles);
        assert!(m.draws * 2 <= s.draws, "merged {} draws, sorted {}", m.draws, s.draws);
        // Culling leaves out a good part of the terrain in every pass.
        assert!(
            m.triangles * 10 < a.triangles * 9,
            "culled {} of {}",
            m.triangles,
            a.triangles
        );
    }
    // The offscreen passes draw the coarser mesh: unculled, a quarter or so of the full one.
    assert!(all.reflection.triangles * 2 < all.scene.triangles);
    assert_eq!(merged.water.draws, 1);
}

#[test]
fn shader_variants_are_made_once_each_and_only_when_needed() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let mut r = HeadlessRenderer::new(&ctx, &scene, 64, 64).unwrap();
    let mut render = |params: WaterParams, eye_y: f32, frames: u32| {
        let mut f = at(params, DebugView::Final);
        f.camera.eye.y = eye_y;
        for i in 0..frames {
            f.time_seconds = i as f32 / 60.0;
            r.render(&ctx, &f).unwrap();
        }
        r.renderer.pipeline_variants()
    };
    let above = scene.default_camera(55.0).eye.y;
    // Reflection without caustics, refraction with, main without (the water
    // covers the bed), one water shader.
    assert_eq!(render(WaterParams::default(), above, 20), 4);
    // Frames that need nothing new make nothing new.
    assert_eq!(render(WaterParams::default(), above, 20), 4);
    // No caustics at all: the refraction's caustic-free variant exists
    // (the reflection's), so nothing new.
    let plain = WaterParams {
        caustic_strength: 0.0,
        ..WaterParams::default()
    };
    assert_eq!(render(plain, above, 3), 4);
    // Blinn: one more water shader.
    let blinn = WaterParams {
        specular_model: water_core::SpecularModel::Blinn,
        ..WaterParams::default()
    };
    assert_eq!(render(blinn, above, 3), 5);
    // Under water: the swapped passes with fog, and the water seen from below.
    let n = render(WaterParams::default(), -2.0, 3);
    assert!(n > 5 && n <= 9, "{n} variants");
    assert_eq!(render(WaterParams::default(), -2.0, 10), n);
}
