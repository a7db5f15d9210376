//! Surface queries, written as an app would from the README: what the
//! water says its surface is, against the surface its depth buffer shows.

mod common;

use common::*;
use glam::{Vec2, Vec3, Vec4};
use water_core::{
    Camera, DebugView, DepthConvention, Disturbance, Frame, MeshScene, WaterParams, WaterRendererDescriptor,
    error::QueryError, headless::GpuContext, interact::SurfaceQuery, low_level::WaterRenderer,
};

const W: u32 = 320;
const H: u32 = 240;

/// An app's own colour and depth targets (depth readable), the water and its scene.
struct App {
    water: WaterRenderer,
    scene: MeshScene,
    color: wgpu::Texture,
    depth: wgpu::Texture,
}

impl App {
    fn new(ctx: &GpuContext) -> Self {
        let descriptor = WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, (W, H))
            .with_depth(wgpu::TextureFormat::Depth32Float, DepthConvention::Forward);
        let water = WaterRenderer::new(&ctx.device, &ctx.queue, &descriptor).unwrap();
        let scene = box_scene(&[], true);
        let scene = MeshScene::new(&ctx.device, &ctx.queue, &water, &scene).unwrap();
        let texture = |format, usage| {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: None,
                size: wgpu::Extent3d {
                    width: W,
                    height: H,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        Self {
            water,
            scene,
            color: texture(water_core::headless::HEADLESS_FORMAT, usage),
            depth: texture(wgpu::TextureFormat::Depth32Float, usage),
        }
    }

    /// Prepares and records the frame into `encoder` (not submitted).
    fn record(&mut self, ctx: &GpuContext, frame: &Frame, encoder: &mut wgpu::CommandEncoder) {
        self.water
            .prepare(&ctx.device, &ctx.queue, frame, &mut self.scene)
            .unwrap();
        let (c, d) = (
            self.color.create_view(&Default::default()),
            self.depth.create_view(&Default::default()),
        );
        self.water.render_to(encoder, &self.scene, &c, &d).unwrap();
    }

    /// The depth buffer, one f32 per pixel, row by row.
    fn read_depth(&self, ctx: &GpuContext) -> Vec<f32> {
        let row = (W * 4).div_ceil(256) * 256;
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: (row * H) as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.depth,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::DepthOnly,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(H),
                },
            },
            self.depth.size(),
        );
        ctx.queue.submit([encoder.finish()]);
        buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        ctx.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
        let data = buffer.slice(..).get_mapped_range().unwrap();
        let mut out = Vec::with_capacity((W * H) as usize);
        for y in 0..H {
            let start = (y * row) as usize;
            out.extend_from_slice(bytemuck::cast_slice(&data[start..start + (W * 4) as usize]));
        }
        out
    }
}

/// Close over the water: the drawn surface is a grid of 24 columns across
/// the screen (`WAVE_GRID_COLUMNS`), here about 0.3 m a cell, fine enough
/// for the waves and rings below to be drawn within millimetres of their
/// true shape (farther, larger cells cut across short waves: the depth
/// buffer then departs from the true surface by up to `a (k cell)^2 / 8`).
fn camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 5.0, 2.5),
        target: Vec3::new(0.0, 0.0, -1.0),
        fov_y_degrees: 50.0,
        near: 0.5,
        far: 200.0,
    }
}

fn waves() -> WaterParams {
    WaterParams {
        water_height: 0.5,
        wave_amplitude: 0.25,
        wave_length: 30.0,
        wave_steepness: 0.6,
        sim_area: water_core::params::SimArea::Rect([-30.0, -30.0, 30.0, 30.0]),
        ..calm_params()
    }
}

/// A small deterministic generator (no dependency for it).
fn random(seed: &mut u64) -> f32 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 40) as f32) / (1u64 << 24) as f32
}

/// At 100 random pixels showing water, the world point the depth buffer
/// holds against the height the query answers for its x, z.
fn drawn_against_queried(ctx: &GpuContext, app: &mut App, frame: &Frame) -> f32 {
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    app.record(ctx, frame, &mut encoder);
    ctx.queue.submit([encoder.finish()]);
    let depth = app.read_depth(ctx);
    let world_from_clip = app.water.main_view().clip_from_world.inverse();
    let mut seed = 7;
    let mut points = Vec::new();
    let mut drawn = Vec::new();
    while points.len() < 100 {
        let (x, y) = (
            (random(&mut seed) * W as f32) as u32,
            (random(&mut seed) * H as f32) as u32,
        );
        let d = depth[(y * W + x) as usize];
        if d >= 1.0 {
            continue;
        }
        let ndc = Vec2::new(
            (x as f32 + 0.5) / W as f32 * 2.0 - 1.0,
            1.0 - (y as f32 + 0.5) / H as f32 * 2.0,
        );
        let p = world_from_clip * Vec4::new(ndc.x, ndc.y, d, 1.0);
        let p = p.truncate() / p.w;
        points.push(Vec2::new(p.x, p.z));
        drawn.push(p.y);
    }
    let mut query = SurfaceQuery::new(&ctx.device);
    let samples: Vec<_> = query
        .query_blocking(&ctx.device, &ctx.queue, &app.water, frame, &points)
        .unwrap()
        .into_iter()
        .map(|s| s.expect("water under every pixel asked"))
        .collect();
    let mut e: Vec<(f32, Vec2)> = samples
        .iter()
        .zip(&drawn)
        .zip(&points)
        .map(|((s, &y), &p)| ((s.height - y), p))
        .collect();
    e.sort_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
    e.iter().map(|x| x.0.abs()).fold(0.0, f32::max)
}

#[test]
fn queried_heights_are_the_drawn_surface_with_waves_and_ripples() {
    let Some(ctx) = gpu() else { return };
    let mut app = App::new(&ctx);
    // Gerstner waves alone.
    let f = Frame {
        time_seconds: 2.3,
        ..frame(camera(), waves(), DebugView::Final)
    };
    let worst = drawn_against_queried(&ctx, &mut app, &f);
    println!("waves: worst {worst:.4} m");
    assert!(worst < 0.01, "waves: {worst} m from the drawn surface");
    // With ripples of the simulation too (two pushes of the default size, a
    // second before).
    for (x, z) in [(-2.0, -3.0), (3.0, 1.0)] {
        app.water.push_disturbance(Disturbance::at(x, z, 1.3)).unwrap();
    }
    let worst = drawn_against_queried(&ctx, &mut app, &f);
    assert!(app.water.simulation().moved(), "the pushes moved nothing");
    println!("waves and ripples: worst {worst:.4} m");
    assert!(worst < 0.01, "ripples: {worst} m from the drawn surface");
}

/// The ripples' part: where a push rang the water, the answer holds its
/// rings (so the test above is not passing on the waves alone), and their
/// vertical velocity is how fast the answered height moves.
#[test]
fn the_answer_holds_the_ripples_and_their_motion() {
    let Some(ctx) = gpu() else { return };
    let mut app = App::new(&ctx);
    let params = WaterParams {
        wave_amplitude: 0.0,
        ..waves()
    };
    app.water.push_disturbance(Disturbance::at(0.0, 0.0, 0.2)).unwrap();
    let mut query = SurfaceQuery::new(&ctx.device);
    let ring = [
        Vec2::ZERO,
        Vec2::new(2.0, 0.0),
        Vec2::new(0.0, -3.5),
        Vec2::new(25.0, 25.0),
    ];
    let mut at = |app: &mut App, t: f32| {
        let f = Frame {
            time_seconds: t,
            ..frame(camera(), params, DebugView::Final)
        };
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        app.record(&ctx, &f, &mut encoder);
        ctx.queue.submit([encoder.finish()]);
        query
            .query_blocking(&ctx.device, &ctx.queue, &app.water, &f, &ring)
            .unwrap()
            .into_iter()
            .map(|s| s.expect("water on the ring"))
            .collect::<Vec<_>>()
    };
    at(&mut app, 0.5);
    // Two frames one step of the simulation apart: its heights move by
    // that step's velocity.
    let step = 1.0 / app.water.simulation().steps_per_second() as f32;
    let (a, b) = (at(&mut app, 0.6 + 0.5 * step), at(&mut app, 0.6 + 1.5 * step));
    let moved = a.iter().take(3).map(|s| (s.height - 0.5).abs()).fold(0.0, f32::max);
    assert!(moved > 0.01, "no ripple in the answer: {a:?}");
    for (i, (s, t)) in a.iter().zip(&b).enumerate().take(3) {
        let rate = (t.height - s.height) / step;
        assert!(
            (rate - t.vertical_velocity).abs() < 0.05 * rate.abs().max(0.1),
            "point {i}: the height moves at {rate} m/s, the answer says {}",
            t.vertical_velocity
        );
        assert!(s.normal.is_normalized());
    }
    // Far from the push: the level, flat and still.
    assert!((a[3].height - 0.5).abs() < 1e-4 && a[3].normal.y > 0.9999, "{:?}", a[3]);
    assert!(a[3].vertical_velocity.abs() < 1e-4);
}

/// Asked each frame and never waited for, every answer comes back within
/// two frames, and equals the blocking answer to the same question.
#[test]
fn asynchronous_answers_come_within_two_frames() {
    let Some(ctx) = gpu() else { return };
    let mut app = App::new(&ctx);
    app.water.push_disturbance(Disturbance::at(1.0, -1.0, 0.1)).unwrap();
    let mut query = SurfaceQuery::new(&ctx.device);
    let points: Vec<Vec2> = (0..1024)
        .map(|i| Vec2::new((i % 32) as f32 - 16.0, (i / 32) as f32 - 16.0))
        .collect();
    let mut asked = Vec::new();
    let mut answered = Vec::new();
    for n in 0..8u64 {
        let f = Frame {
            time_seconds: 0.5 + n as f32 / 60.0,
            ..frame(camera(), waves(), DebugView::Final)
        };
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        app.record(&ctx, &f, &mut encoder);
        let request = query
            .request(&ctx.device, &ctx.queue, &mut encoder, &app.water, &f, &points)
            .unwrap();
        asked.push((n, request, f));
        ctx.queue.submit([encoder.finish()]);
        // As an app's next frame begins: the answers so far.
        for a in query.poll(&ctx.device) {
            answered.push((n, a));
        }
        ctx.wait().unwrap();
    }
    for (n, request, _) in asked.iter().take(6) {
        let (when, _) = answered
            .iter()
            .find(|(_, a)| a.request == *request)
            .unwrap_or_else(|| panic!("request {request} never answered"));
        assert!(when - n <= 2, "request {request} of frame {n} answered in frame {when}");
    }
    let (_, last) = answered.last().unwrap();
    let (_, _, f) = asked.iter().find(|(_, r, _)| *r == last.request).unwrap();
    assert_eq!(last.time_seconds, f.time_seconds);
    assert_eq!(last.samples.len(), 1024);
    // One more frame, asked both ways: the same answer.
    let f = Frame {
        time_seconds: 0.7,
        ..frame(camera(), waves(), DebugView::Final)
    };
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    app.record(&ctx, &f, &mut encoder);
    let request = query
        .request(&ctx.device, &ctx.queue, &mut encoder, &app.water, &f, &points)
        .unwrap();
    ctx.queue.submit([encoder.finish()]);
    ctx.wait().unwrap();
    let answer = query
        .poll(&ctx.device)
        .into_iter()
        .find(|a| a.request == request)
        .expect("no answer after a wait");
    let blocking = query
        .query_blocking(&ctx.device, &ctx.queue, &app.water, &f, &points)
        .unwrap();
    assert_eq!(answer.samples, blocking);
    assert!(
        blocking.iter().flatten().any(|s| (s.height - 0.5).abs() > 0.01),
        "no waves in the answer"
    );
    // Too many points, or one not finite: refused by name.
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let f = asked[0].2;
    let e = query
        .request(
            &ctx.device,
            &ctx.queue,
            &mut encoder,
            &app.water,
            &f,
            &vec![Vec2::ZERO; 1025],
        )
        .unwrap_err();
    assert_eq!(e, QueryError::TooMany { count: 1025 });
    assert!(e.to_string().contains("at most 1024"), "{e}");
    let e = query
        .request(
            &ctx.device,
            &ctx.queue,
            &mut encoder,
            &app.water,
            &f,
            &[Vec2::new(0.0, f32::NAN)],
        )
        .unwrap_err();
    assert!(matches!(e, QueryError::NotFinite { index: 0, .. }), "{e}");
}

/// A sample can say "no water here": beyond the water's extent, and, with
/// the simulation running, inside a pillar that stands through the surface
/// (a wall of the simulation); beside it the water answers as before.
#[test]
fn a_point_off_the_water_or_inside_a_pillar_has_no_water() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[(Vec3::new(-1.0, -4.0, -1.0), Vec3::new(1.0, 4.0, 1.0), RED)], true);
    let mut r = water_core::headless::HeadlessRenderer::new(&ctx, &scene, 96, 72).unwrap();
    let params = WaterParams {
        water_height: 0.0,
        water_extent: water_core::params::WaterExtent::Rect([-10.0, -10.0, 10.0, 10.0]),
        ..calm_params()
    };
    let f = Frame {
        time_seconds: 0.5,
        ..frame(camera(), params, DebugView::Final)
    };
    let points = [Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.0), Vec2::new(30.0, 0.0)];
    let mut query = SurfaceQuery::new(&ctx.device);
    let ask = |r: &water_core::headless::HeadlessRenderer, query: &mut SurfaceQuery| {
        query
            .query_blocking(&ctx.device, &ctx.queue, r.water.main_renderer(), &f, &points)
            .unwrap()
    };
    // Calm: the extent alone says where the water is.
    r.render(&ctx, &f).unwrap();
    let calm = ask(&r, &mut query);
    println!("calm: {calm:?}");
    assert!(calm[1].is_some_and(|s| s.height.abs() < 1e-4), "{:?}", calm[1]);
    assert_eq!(calm[2], None, "30 m out, beyond the 10 m water");
    // A push far from the pillar: the simulation runs, its walls are known.
    r.water.push_disturbance(Disturbance::at(6.0, 6.0, 0.0)).unwrap();
    r.render(&ctx, &f).unwrap();
    let moving = ask(&r, &mut query);
    println!("simulated: {moving:?}");
    assert_eq!(moving[0], None, "inside the pillar");
    assert!(moving[1].is_some_and(|s| s.height.abs() < 0.2), "{:?}", moving[1]);
    assert_eq!(moving[2], None);
    // Open water reaches every point, however far past what is drawn.
    let open = Frame {
        params: WaterParams {
            water_extent: water_core::params::WaterExtent::Horizon,
            ..f.params
        },
        ..f
    };
    r.render(&ctx, &open).unwrap();
    let far = [Vec2::new(5000.0, -3000.0)];
    let answer = query
        .query_blocking(&ctx.device, &ctx.queue, r.water.main_renderer(), &open, &far)
        .unwrap();
    assert!(answer[0].is_some(), "open water 5 km out: {answer:?}");
}
