//! What the performance work must not change: culling, ordering and
//! shader specialisation change no pixel. (The levels of detail have their
//! own tests in `tests/lod.rs`.)

mod common;

use common::*;
use water_core::{
    DebugView, Frame, RenderTuning, WaterParams, headless::HeadlessRenderer, scene::MeshTuning, scene::builtin_scene,
};

fn at(params: WaterParams, view: DebugView) -> Frame {
    let scene = builtin_scene();
    Frame {
        time_seconds: 1.25,
        ..frame(scene.default_camera(55.0), params, view)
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
    let render_with = |tuning: (RenderTuning, MeshTuning), params: WaterParams, view: DebugView| {
        let mut r = HeadlessRenderer::new(&ctx, &scene, w, h).unwrap();
        r.water.set_tuning(tuning.0);
        r.scene.set_tuning(tuning.1);
        r.render(&ctx, &at(params, view)).unwrap();
        r.read_image(&ctx).unwrap()
    };
    // Every switch the other way from its default.
    let (defaults, mesh) = (RenderTuning::default(), MeshTuning::default());
    let none = (
        RenderTuning {
            water_first: !defaults.water_first,
            specialize_shaders: !defaults.specialize_shaders,
            gpu_timestamps: !defaults.gpu_timestamps,
        },
        MeshTuning {
            cull_chunks: !mesh.cull_chunks,
            front_to_back: !mesh.front_to_back,
            specialize_shaders: !mesh.specialize_shaders,
        },
    );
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
        let on = render_with((defaults, mesh), params, view);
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
    let mut stats = |tuning: MeshTuning| {
        r.scene.set_tuning(tuning);
        r.render(&ctx, &at(WaterParams::default(), DebugView::Final)).unwrap();
        r.frame_stats()
    };
    let merged = stats(MeshTuning::default());
    let sorted = stats(MeshTuning {
        front_to_back: true,
        ..MeshTuning::default()
    });
    let all = stats(MeshTuning {
        cull_chunks: false,
        ..MeshTuning::default()
    });
    println!("merged {merged:?}\nsorted {sorted:?}\nunculled {all:?}");
    for (m, s, a) in [
        (merged.reflection, sorted.reflection, all.reflection),
        (merged.refraction, sorted.refraction, all.refraction),
        (merged.main, sorted.main, all.main),
    ] {
        assert!(m.recorded && m.triangles > 0);
        // The same triangles in fewer calls (chunks drawn at different
        // levels of detail cannot share one).
        assert_eq!(m.triangles, s.triangles);
        assert!(m.draws < s.draws, "merged {} draws, sorted {}", m.draws, s.draws);
        // Culling leaves out a good part of the terrain in every pass.
        assert!(
            m.triangles * 10 < a.triangles * 9,
            "culled {} of {}",
            m.triangles,
            a.triangles
        );
    }
    // The offscreen passes draw the coarser mesh where it is far: fewer triangles unculled.
    assert!(
        all.reflection.triangles * 4 < all.main.triangles * 3,
        "{} {}",
        all.reflection.triangles,
        all.main.triangles
    );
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
        r.water.main_renderer().pipeline_variants() + r.scene.pipeline_count()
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
        specular_model: water_core::params::SpecularModel::Blinn,
        ..WaterParams::default()
    };
    assert_eq!(render(blinn, above, 3), 5);
    // Under water: the swapped passes with fog, and the water seen from below.
    let n = render(WaterParams::default(), -2.0, 3);
    assert!(n > 5 && n <= 9, "{n} variants");
    assert_eq!(render(WaterParams::default(), -2.0, 10), n);
}
