//! Foam, written as an app would from the README: where two rings meet and
//! where a ring strikes an island's shore, none on calm water, gone within
//! its decay time, drawn white; and with `foam_strength` 0 no change at all.

mod common;

use common::*;
use glam::Vec3;
use water_core::{
    Camera, DebugView, Disturbance, WaterParams, headless::GpuContext, headless::HeadlessRenderer, params::SimArea,
};

const SIZE: f32 = 40.0;

fn params() -> WaterParams {
    WaterParams {
        sim_area: SimArea::Rect([-SIZE / 2.0, -SIZE / 2.0, SIZE / 2.0, SIZE / 2.0]),
        sim_wave_speed: 6.0,
        sim_damping: 0.3,
        sim_resolution: 256,
        foam_strength: 1.0,
        // Between one ring's crest 6 m out (3 cm) and two meeting (6 cm).
        foam_threshold: 0.04,
        foam_decay: 2.0,
        ..calm_params()
    }
}

fn camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 30.0, 16.0),
        target: Vec3::ZERO,
        fov_y_degrees: 55.0,
        near: 0.1,
        far: 200.0,
    }
}

/// Deep water over a dark floor at -4 m, and an island (a block from the
/// floor to 1 m up) at x 8..12.
fn island() -> water_core::Scene {
    box_scene(&[(Vec3::new(8.0, -4.0, -6.0), Vec3::new(12.0, 1.0, 6.0), SAND)], true)
}

struct Run {
    r: HeadlessRenderer,
    p: WaterParams,
}

impl Run {
    fn new(ctx: &GpuContext, pushes: &[(f32, f32)]) -> Self {
        let mut r = HeadlessRenderer::new(ctx, &island(), 160, 120).unwrap();
        for &(x, z) in pushes {
            r.water
                .push_disturbance(Disturbance {
                    radius: 1.5,
                    strength: 0.5,
                    ..Disturbance::at(x, z, 0.1)
                })
                .unwrap();
        }
        Self { r, p: params() }
    }

    /// The foam per cell at `t`, and its cell size.
    fn foam_at(&mut self, ctx: &GpuContext, t: f32) -> Vec<f32> {
        let f = water_core::Frame {
            time_seconds: t,
            ..frame(camera(), self.p, DebugView::Final)
        };
        self.r.render(ctx, &f).unwrap();
        let sim = self.r.water.main_renderer().simulation();
        assert_eq!(sim.resolution(), 256);
        sim.read_foam(&ctx.device, &ctx.queue).unwrap()
    }
}

/// The most foam within `r` metres of (x, z).
fn near(foam: &[f32], x: f32, z: f32, r: f32) -> f32 {
    let n = 256;
    let cell = SIZE / n as f32;
    let mut most = 0.0f32;
    for j in 0..n {
        for i in 0..n {
            let (cx, cz) = (
                -SIZE / 2.0 + (i as f32 + 0.5) * cell,
                -SIZE / 2.0 + (j as f32 + 0.5) * cell,
            );
            if (cx - x).hypot(cz - z) <= r {
                most = most.max(foam[j * n + i]);
            }
        }
    }
    most
}

#[test]
fn foam_where_rings_meet_and_strike_the_shore_and_none_on_calm_water() {
    let Some(ctx) = gpu() else { return };
    // Calm water: no foam anywhere, however long.
    let mut calm = Run::new(&ctx, &[]);
    let foam = calm.foam_at(&ctx, 3.0);
    assert!(foam.iter().all(|&f| f == 0.0), "foam on calm water");

    // Two rings from pushes 12 m apart meet half-way, 1 s later.
    let mut two = Run::new(&ctx, &[(-10.0, -12.0), (2.0, -12.0)]);
    let mut one = Run::new(&ctx, &[(-10.0, -12.0)]);
    let (mut met, mut alone) = (0.0f32, 0.0f32);
    for k in 0..14 {
        let t = 0.9 + k as f32 * 0.05;
        met = met.max(near(&two.foam_at(&ctx, t), -4.0, -12.0, 1.0));
        alone = alone.max(near(&one.foam_at(&ctx, t), -4.0, -12.0, 1.0));
    }
    println!("where the rings meet: {met:.3}; one ring alone there: {alone:.3}");
    assert!(met > 0.1, "no foam where the rings meet: {met}");
    assert!(alone < 0.2 * met, "a single ring foams as much: {alone} / {met}");

    // A ring striking the island's shore (x = 8) foams there, and not as
    // far out on the open side (x = -4 from the push at x = 2).
    let mut shore = Run::new(&ctx, &[(2.0, 0.0)]);
    let (mut at_shore, mut open) = (0.0f32, 0.0f32);
    for k in 0..12 {
        let t = 0.9 + k as f32 * 0.05;
        let foam = shore.foam_at(&ctx, t);
        at_shore = at_shore.max(near(&foam, 7.7, 0.0, 0.6));
        open = open.max(near(&foam, -4.0, 0.0, 0.6));
    }
    println!("at the island's shore: {at_shore:.3}; as far out on open water: {open:.3}");
    assert!(at_shore > 0.1, "no foam where the ring strikes the shore: {at_shore}");
    assert!(open < 0.2 * at_shore, "{open} / {at_shore}");
}

#[test]
fn foam_falls_below_a_tenth_within_its_decay_time() {
    let Some(ctx) = gpu() else { return };
    let mut run = Run::new(&ctx, &[(-10.0, -12.0), (2.0, -12.0)]);
    let decay = run.p.foam_decay;
    let mut series = Vec::new();
    let dt = 0.1;
    for k in 0..60 {
        let t = 0.5 + k as f32 * dt;
        series.push((t, near(&run.foam_at(&ctx, t), -4.0, -12.0, 0.5)));
    }
    let (peak_t, peak) = series
        .iter()
        .copied()
        .fold((0.0, 0.0f32), |a, s| if s.1 > a.1 { s } else { a });
    let gone = series
        .iter()
        .find(|s| s.0 > peak_t && s.1 < 0.1 * peak)
        .map(|s| s.0)
        .expect("the foam never fell below a tenth");
    println!("peak {peak:.3} at {peak_t:.2} s, under a tenth at {gone:.2} s (decay {decay} s)");
    assert!(peak > 0.1);
    assert!(gone - peak_t <= decay + dt, "{} s", gone - peak_t);
    assert!(gone - peak_t > 0.5 * decay, "it went too soon: {} s", gone - peak_t);
}

#[test]
fn foam_is_drawn_white_and_zero_strength_changes_nothing() {
    let Some(ctx) = gpu() else { return };
    // Over where two rings meet.
    let near_camera = Camera {
        eye: Vec3::new(-4.0, 9.0, -4.0),
        target: Vec3::new(-4.0, 0.0, -12.0),
        ..camera()
    };
    let draw = |p: WaterParams, view| {
        let mut r = HeadlessRenderer::new(&ctx, &island(), 240, 160).unwrap();
        for x in [-10.0, 2.0] {
            r.water
                .push_disturbance(Disturbance {
                    radius: 1.5,
                    strength: 0.5,
                    ..Disturbance::at(x, -12.0, 0.1)
                })
                .unwrap();
        }
        let f = water_core::Frame {
            time_seconds: 1.5,
            ..frame(near_camera, p, view)
        };
        r.render(&ctx, &f).unwrap();
        r.read_image(&ctx).unwrap()
    };
    let off = WaterParams {
        foam_strength: 0.0,
        ..params()
    };
    // At strength 0 the foam's shader code is compiled out; compiled in
    // (every feature in one shader, `specialize_shaders: false`) it adds
    // nothing either, whatever the other foam fields say.
    let plain = draw(calm_params_in_rect(), DebugView::Final);
    let zero = draw(off, DebugView::Final);
    let (mean, px) = difference(&plain, &zero);
    assert!(
        mean == 0.0 && px == 0.0,
        "foam_strength 0 changed the frame: {mean} {px}"
    );
    let generic = {
        let mut r = HeadlessRenderer::new(&ctx, &island(), 240, 160).unwrap();
        r.water.set_tuning(water_core::RenderTuning {
            specialize_shaders: false,
            ..Default::default()
        });
        for x in [-10.0, 2.0] {
            r.water
                .push_disturbance(Disturbance {
                    radius: 1.5,
                    strength: 0.5,
                    ..Disturbance::at(x, -12.0, 0.1)
                })
                .unwrap();
        }
        let f = water_core::Frame {
            time_seconds: 1.5,
            ..frame(near_camera, off, DebugView::Final)
        };
        r.render(&ctx, &f).unwrap();
        r.read_image(&ctx).unwrap()
    };
    let (mean, px) = difference(&zero, &generic);
    println!("foam compiled in at strength 0: mean difference {mean}, {px} of pixels");
    assert!(
        mean < 0.05,
        "the foam code at strength 0 changes the frame: {mean} {px}"
    );
    let foamy = draw(params(), DebugView::Final);
    let view = draw(params(), DebugView::Foam);
    foamy.save(out_dir().join("foam-final.png")).unwrap();
    view.save(out_dir().join("foam-view.png")).unwrap();
    // Where the foam view is white, the frame is whiter than without foam.
    let mut n = 0;
    let mut brighter = 0;
    for (x, y, p) in view.enumerate_pixels() {
        if p[0] > 120 {
            n += 1;
            let (a, b) = (foamy.get_pixel(x, y), zero.get_pixel(x, y));
            if luma(a) > luma(b) + 15.0 && a[0] > 100 {
                brighter += 1;
            }
        }
    }
    println!("{n} pixels of foam, {brighter} of them white in the frame");
    assert!(n > 20, "no foam drawn: {n}");
    assert!(brighter as f32 > 0.8 * n as f32, "{brighter} of {n}");
}

/// The same as `params` with every foam field at its default and no foam.
fn calm_params_in_rect() -> WaterParams {
    WaterParams {
        foam_strength: 0.0,
        foam_threshold: WaterParams::default().foam_threshold,
        foam_decay: WaterParams::default().foam_decay,
        foam_fold: WaterParams::default().foam_fold,
        foam_shore: WaterParams::default().foam_shore,
        ..params()
    }
}

/// Gerstner waves foam where steep crests fold the surface, and not where
/// they are gentle.
#[test]
fn steep_gerstner_crests_foam_and_gentle_ones_do_not() {
    let Some(ctx) = gpu() else { return };
    let foam_pixels = |steepness: f32| {
        let mut r = HeadlessRenderer::new(&ctx, &island(), 200, 120).unwrap();
        let p = WaterParams {
            wave_amplitude: 0.4,
            wave_length: 10.0,
            wave_steepness: steepness,
            foam_shore: 0.0,
            ..params()
        };
        let f = water_core::Frame {
            time_seconds: 2.0,
            ..frame(camera(), p, DebugView::Foam)
        };
        r.render(&ctx, &f).unwrap();
        let img = r.read_image(&ctx).unwrap();
        count(&img, |p| p[0] > 120 && p[0] == p[1] && p[1] == p[2])
    };
    let (steep, gentle) = (foam_pixels(1.0), foam_pixels(0.2));
    println!("foam pixels: steep {steep}, gentle {gentle}");
    assert!(steep > 100, "{steep}");
    assert_eq!(gentle, 0);
}

/// On a river the foam is carried downstream with the water: a push's foam
/// lies 6 m further down a river at 3 m/s after 2 s than on still water.
#[test]
fn a_rivers_foam_drifts_downstream_with_it() {
    use water_core::{
        MeshScene, WaterBody, WaterRendererDescriptor, WaterShape, bodies::RiverPoint, low_level::WaterBodies,
    };
    let Some(ctx) = gpu() else { return };
    let mut scene = box_scene(&[], true);
    scene.water_height = None;
    let p = |x: f32, speed: f32| RiverPoint {
        position: [x, 0.0],
        width: 60.0,
        speed,
    };
    let params = WaterParams {
        foam_strength: 1.0,
        foam_threshold: 0.05,
        foam_decay: 20.0,
        ..calm_params()
    };
    let mut centres = Vec::new();
    for speed in [3.0, 0.0] {
        let descriptor = WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, (96, 64));
        let mut water = WaterBodies::new(&ctx.device, &ctx.queue, &descriptor).unwrap();
        let mut mesh = MeshScene::new(&ctx.device, &ctx.queue, water.main_renderer(), &scene).unwrap();
        let target = water_core::headless::create_target(&ctx.device, descriptor.color_format, (96, 64));
        let view = target.create_view(&Default::default());
        let river = WaterBody::new("river", 0.0, WaterShape::River(vec![p(-60.0, speed), p(60.0, speed)]));
        water.set_bodies(&ctx.device, &ctx.queue, vec![river]).unwrap();
        water.push_disturbance(Disturbance::at(-10.0, 0.0, 0.0)).unwrap();
        let f = water_core::Frame {
            time_seconds: 2.0,
            ..frame(camera(), params, DebugView::Final)
        };
        ctx.checked(|| {
            water.prepare(&ctx.device, &ctx.queue, &f, &mut mesh)?;
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            water.render(&mut encoder, &mesh, &view)?;
            ctx.queue.submit([encoder.finish()]);
            ctx.wait()
        })
        .unwrap();
        let sim = water.renderer(0).unwrap().simulation();
        let foam = sim.read_foam(&ctx.device, &ctx.queue).unwrap();
        let n = sim.resolution() as usize;
        let [x0, _, x1, _] = sim.rect();
        let (mut sum, mut weight) = (0.0f64, 0.0f64);
        for j in 0..n {
            for i in 0..n {
                let f = f64::from(foam[j * n + i]);
                sum += f * f64::from(x0 + (i as f32 + 0.5) / n as f32 * (x1 - x0));
                weight += f;
            }
        }
        assert!(weight > 1.0, "no foam at {speed} m/s: {weight}");
        centres.push(sum / weight);
    }
    let drift = centres[0] - centres[1];
    println!("the foam's centre drifted {drift:.2} m (centres {centres:?})");
    assert!(
        (drift - 6.0).abs() < 0.6,
        "the foam drifted {drift:.2} m, the river carries it 6 m"
    );
}
