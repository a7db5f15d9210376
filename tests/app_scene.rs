//! The scene interface driven from test code, as an app would: a
//! test-owned vertex format, shader (`shaders/tests/app_scene.wgsl`) and
//! pipelines, the app's own depth buffer and main pass, and the water from
//! water-core in between. In every clip mode.

mod common;

use common::*;
use glam::{Vec3, Vec4};
use image::RgbaImage;
use water_core::gpu_util::{pipeline_layout, shader_module};
use water_core::headless::{create_target, read_texture};
use water_core::{
    Camera, ClipMethod, ClipMode, ClipSupport, DebugView, Frame, FrameViews, GpuContext, PassView, RenderError,
    SceneDrawer, ScenePass, WaterParams, WaterRenderer, WaterRendererDescriptor,
};

const W: u32 = 256;
const H: u32 = 192;

/// The test app's vertex: position and a flat colour, 24 bytes.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct TestVertex {
    position: [f32; 3],
    color: [f32; 3],
}

const YELLOW: [f32; 3] = [1.0, 1.0, 0.0];
const CYAN: [f32; 3] = [0.0, 1.0, 1.0];
const MAGENTA: [f32; 3] = [1.0, 0.0, 1.0];
const GREY: [f32; 3] = [0.25, 0.25, 0.25];

fn is(c: [f32; 3]) -> impl Fn([u8; 3]) -> bool {
    move |p| (0..3).all(|i| if c[i] > 0.5 { p[i] > 180 } else { p[i] < 70 })
}

/// A box as 36 vertices wound counter-clockwise seen from outside, its top,
/// bottom and sides coloured apart.
fn cuboid(lo: Vec3, hi: Vec3, top: [f32; 3], bottom: [f32; 3], sides: [f32; 3]) -> Vec<TestVertex> {
    let c = |x: usize, y: usize, z: usize| Vec3::new([lo.x, hi.x][x], [lo.y, hi.y][y], [lo.z, hi.z][z]);
    // Each face as four corners counter-clockwise from outside.
    let faces = [
        ([c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)], top),
        ([c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)], bottom),
        ([c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)], sides),
        ([c(1, 0, 0), c(0, 0, 0), c(0, 1, 0), c(1, 1, 0)], sides),
        ([c(1, 0, 1), c(1, 0, 0), c(1, 1, 0), c(1, 1, 1)], sides),
        ([c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)], sides),
    ];
    let mut out = Vec::new();
    for (q, color) in faces {
        for i in [0, 1, 2, 0, 2, 3] {
            out.push(TestVertex {
                position: q[i].to_array(),
                color,
            });
        }
    }
    out
}

/// One object of the test scene.
struct Object {
    range: std::ops::Range<u32>,
    /// Drawn with back faces culled (one-sided).
    culled: bool,
    /// In the app's main pass, drawn after the water (so the surface hides it).
    after_water: bool,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Plain,
    Discard,
    Hardware,
}

/// The test app's scene and its pipelines, built once from the renderer's
/// view layout and formats before the first frame.
struct TestScene {
    vertices: wgpu::Buffer,
    objects: Vec<Object>,
    support: ClipSupport,
    /// A deliberately wrong app: it ignores `view.mirrored`.
    ignore_mirror: bool,
    /// Leave the objects drawn after the water out of the main pass.
    skip_after_water: bool,
    /// (colour format, front face, culled, kind) -> pipeline.
    pipelines: Vec<((wgpu::TextureFormat, wgpu::FrontFace, bool, Kind), wgpu::RenderPipeline)>,
}

/// Above the water a one-sided box (yellow top, cyan bottom, green sides);
/// below it a red box; a magenta pillar through the waterline in front of
/// the camera; a grey floor 4 m down. Water at y = 0.
fn test_scene(ctx: &GpuContext, renderer: &WaterRenderer, support: ClipSupport) -> TestScene {
    let mut v = Vec::new();
    let mut objects = Vec::new();
    let mut add = |verts: Vec<TestVertex>, culled: bool, after_water: bool| {
        let start = v.len() as u32;
        v.extend(verts);
        objects.push(Object {
            range: start..v.len() as u32,
            culled,
            after_water,
        });
    };
    add(
        cuboid(
            Vec3::new(-40.0, -5.0, -40.0),
            Vec3::new(40.0, -4.0, 40.0),
            GREY,
            GREY,
            GREY,
        ),
        false,
        false,
    );
    add(
        cuboid(
            Vec3::new(-4.0, 1.0, -3.0),
            Vec3::new(-1.0, 3.0, 0.0),
            YELLOW,
            CYAN,
            GREEN,
        ),
        true,
        false,
    );
    add(
        cuboid(Vec3::new(1.0, -3.0, -3.0), Vec3::new(4.0, -1.0, 0.0), RED, RED, RED),
        false,
        true,
    );
    add(
        cuboid(
            Vec3::new(-0.4, -4.0, 3.0),
            Vec3::new(0.4, 4.0, 3.8),
            MAGENTA,
            MAGENTA,
            MAGENTA,
        ),
        true,
        false,
    );
    let device = &ctx.device;
    let vertices = wgpu::util::DeviceExt::create_buffer_init(
        device,
        &wgpu::util::BufferInitDescriptor {
            label: Some("test app vertices"),
            contents: bytemuck::cast_slice(&v),
            usage: wgpu::BufferUsages::VERTEX,
        },
    );
    let app_wgsl = include_str!("../shaders/tests/app_scene.wgsl");
    let plain = shader_module(
        device,
        "test app shader",
        &format!("{}\n{}", water_core::shaders::WATER_VIEW, app_wgsl),
    );
    let hardware = device.features().contains(wgpu::Features::CLIP_DISTANCES).then(|| {
        shader_module(
            device,
            "test app clipped shader",
            &format!(
                "{}\n{}\n{}\n{}",
                water_core::shaders::ENABLE_CLIP_DISTANCES,
                water_core::shaders::WATER_VIEW,
                app_wgsl,
                include_str!("../shaders/tests/app_scene_clip_hw.wgsl")
            ),
        )
    });
    let layout = pipeline_layout(device, "test app layout", &[renderer.view_layout()]);
    let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
    let mut pipelines = Vec::new();
    let (offscreen, offscreen_depth) = renderer.offscreen_formats();
    for (format, depth) in [
        (offscreen, offscreen_depth),
        (renderer.output_format(), renderer.depth_format()),
    ] {
        for front in [wgpu::FrontFace::Ccw, wgpu::FrontFace::Cw] {
            for culled in [false, true] {
                for kind in [Kind::Plain, Kind::Discard, Kind::Hardware] {
                    let (module, vs, fs) = match kind {
                        Kind::Plain => (&plain, "vs", "fs"),
                        Kind::Discard => (&plain, "vs", "fs_discard"),
                        Kind::Hardware => match &hardware {
                            Some(m) => (m, "vs_clipped", "fs"),
                            None => continue,
                        },
                    };
                    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some("test app pipeline"),
                        layout: Some(&layout),
                        vertex: wgpu::VertexState {
                            module,
                            entry_point: Some(vs),
                            compilation_options: Default::default(),
                            buffers: &[Some(wgpu::VertexBufferLayout {
                                array_stride: std::mem::size_of::<TestVertex>() as u64,
                                step_mode: wgpu::VertexStepMode::Vertex,
                                attributes: &attributes,
                            })],
                        },
                        primitive: wgpu::PrimitiveState {
                            front_face: front,
                            cull_mode: culled.then_some(wgpu::Face::Back),
                            ..Default::default()
                        },
                        depth_stencil: Some(wgpu::DepthStencilState {
                            format: depth,
                            depth_write_enabled: Some(true),
                            depth_compare: Some(wgpu::CompareFunction::Less),
                            stencil: Default::default(),
                            bias: Default::default(),
                        }),
                        multisample: Default::default(),
                        fragment: Some(wgpu::FragmentState {
                            module,
                            entry_point: Some(fs),
                            compilation_options: Default::default(),
                            targets: &[Some(format.into())],
                        }),
                        multiview_mask: None,
                        cache: None,
                    });
                    pipelines.push(((format, front, culled, kind), pipeline));
                }
            }
        }
    }
    TestScene {
        vertices,
        objects,
        support,
        ignore_mirror: false,
        skip_after_water: false,
        pipelines,
    }
}

impl TestScene {
    fn record(&self, pass: &mut wgpu::RenderPass<'_>, view: &PassView<'_>, after_water: bool) {
        let kind = match view.clip {
            ClipMethod::Hardware => Kind::Hardware,
            ClipMethod::Discard => Kind::Discard,
            ClipMethod::Oblique | ClipMethod::None => Kind::Plain,
        };
        let front = if self.ignore_mirror {
            wgpu::FrontFace::Ccw
        } else {
            view.front_face(wgpu::FrontFace::Ccw)
        };
        pass.set_bind_group(0, view.bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        for o in &self.objects {
            let main = view.pass == ScenePass::Main;
            if main && (o.after_water != after_water || (o.after_water && self.skip_after_water)) {
                continue;
            }
            let key = (view.color_format, front, o.culled, kind);
            let Some((_, p)) = self.pipelines.iter().find(|(k, _)| *k == key) else {
                panic!("no pipeline for {:?} {:?} {:?}", view.color_format, front, view.clip);
            };
            pass.set_pipeline(p);
            pass.draw(o.range.clone(), 0..1);
        }
    }
}

impl SceneDrawer for TestScene {
    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, view: &PassView<'_>) {
        self.record(pass, view, false);
        if view.pass != ScenePass::Main {
            self.record(pass, view, true);
        }
    }

    fn clip_support(&self) -> ClipSupport {
        self.support
    }

    fn prepare(&mut self, _: &wgpu::Device, _: &wgpu::Queue, frame: &FrameViews<'_>) {
        // What the crate hands over for each pass.
        for v in frame.passes() {
            assert!(v.bind_group.is_none(), "prepare gets views without bind groups");
            assert_eq!(v.mirrored, v.pass == ScenePass::Reflection);
            assert!(v.clip_from_world.is_finite() && v.projection_scale_px > 0.0);
        }
    }
}

fn camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 6.0, 12.0),
        target: Vec3::new(0.0, 0.0, -2.0),
        fov_y_degrees: 55.0,
        near: 0.1,
        far: 200.0,
    }
}

fn params(mode: ClipMode) -> WaterParams {
    WaterParams {
        clip_mode: mode,
        water_height: 0.0,
        ..calm_params()
    }
}

/// The app's frame: its own target and depth buffer; the crate's offscreen
/// passes; then the app's main pass: its opaque objects, the water, the
/// objects drawn after the water, the sky.
struct App {
    renderer: WaterRenderer,
    target: wgpu::Texture,
    view: wgpu::TextureView,
    depth: wgpu::TextureView,
}

impl App {
    fn new(ctx: &GpuContext) -> App {
        let renderer = WaterRenderer::new(
            &ctx.device,
            &ctx.queue,
            &WaterRendererDescriptor::new(wgpu::TextureFormat::Rgba8UnormSrgb, (W, H)),
        )
        .unwrap();
        let target = create_target(&ctx.device, wgpu::TextureFormat::Rgba8UnormSrgb, (W, H));
        let depth = ctx
            .device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("test app depth"),
                size: wgpu::Extent3d {
                    width: W,
                    height: H,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: renderer.depth_format(),
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default());
        App {
            view: target.create_view(&Default::default()),
            renderer,
            target,
            depth,
        }
    }

    /// One frame through the split API, as an app with its own main pass records it.
    fn frame(&mut self, ctx: &GpuContext, scene: &mut TestScene, f: &Frame) -> Result<RgbaImage, RenderError> {
        self.renderer.prepare(&ctx.device, &ctx.queue, f, scene)?;
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        self.renderer.render_offscreen(&mut encoder, scene);
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("test app main pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let main = self.renderer.main_view();
            scene.record(&mut pass, &main, false);
            self.renderer.draw_water(&mut pass);
            scene.record(&mut pass, &main, true);
            self.renderer.draw_sky(&mut pass);
        }
        ctx.queue.submit([encoder.finish()]);
        ctx.wait().unwrap();
        Ok(read_texture(&ctx.device, &ctx.queue, &self.target).unwrap())
    }

    /// A debug view (reflection, refraction) through the convenience path, into the app's depth.
    fn debug(&mut self, ctx: &GpuContext, scene: &mut TestScene, f: &Frame) -> RgbaImage {
        self.renderer.prepare(&ctx.device, &ctx.queue, f, scene).unwrap();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        self.renderer.render_to(&mut encoder, scene, &self.view, &self.depth);
        ctx.queue.submit([encoder.finish()]);
        ctx.wait().unwrap();
        read_texture(&ctx.device, &ctx.queue, &self.target).unwrap()
    }
}

/// The clip modes, with what the test app's pipelines must implement for each.
fn modes(ctx: &GpuContext) -> Vec<(ClipMode, ClipSupport, water_core::ClipMode)> {
    let mut m = vec![
        (ClipMode::Auto, ClipSupport::OBLIQUE_ONLY, ClipMode::Oblique),
        (ClipMode::Oblique, ClipSupport::ALL, ClipMode::Oblique),
        (ClipMode::Discard, ClipSupport::ALL, ClipMode::Discard),
    ];
    if ctx.device.features().contains(wgpu::Features::CLIP_DISTANCES) {
        m.push((ClipMode::Hardware, ClipSupport::ALL, ClipMode::Hardware));
        m.push((ClipMode::Auto, ClipSupport::ALL, ClipMode::Hardware));
    } else {
        assert!(!is_llvmpipe(ctx), "lavapipe must offer CLIP_DISTANCES");
    }
    m
}

#[test]
fn the_apps_objects_land_on_their_side_of_the_water_in_every_clip_mode() {
    let Some(ctx) = gpu() else { return };
    let dir = out_dir().join("app-scene");
    std::fs::create_dir_all(&dir).unwrap();
    for (mode, support, active) in modes(&ctx) {
        let mut app = App::new(&ctx);
        let mut scene = test_scene(&ctx, &app.renderer, support);
        let reflection = app.debug(&ctx, &mut scene, &frame(camera(), params(mode), DebugView::Reflection));
        assert_eq!(app.renderer.active_clip_mode(), active, "{mode:?} with {support:?}");
        let refraction = app.debug(&ctx, &mut scene, &frame(camera(), params(mode), DebugView::Refraction));
        let name = format!("{}-{}", mode.name(), active.name());
        reflection.save(dir.join(format!("reflection-{name}.png"))).unwrap();
        refraction.save(dir.join(format!("refraction-{name}.png"))).unwrap();
        let n = |img: &RgbaImage, c| count(img, is(c));
        // Above the water: in the mirror, none of what lies below.
        assert!(n(&reflection, GREEN) > 100, "{name}: the box above is mirrored");
        assert_eq!(n(&reflection, RED), 0, "{name}: the box below is not in the mirror");
        // Below: in the refraction, none of what lies above.
        assert!(n(&refraction, RED) > 100, "{name}: the box below is refracted");
        assert_eq!(
            n(&refraction, GREEN) + n(&refraction, YELLOW) + n(&refraction, CYAN),
            0,
            "{name}"
        );
        // The one-sided box shows its outside in the mirror: from below the
        // water the mirrored eye sees its bottom, never the inside of its top.
        assert!(n(&reflection, CYAN) > 20, "{name}: the bottom face in the mirror");
        assert_eq!(n(&reflection, YELLOW), 0, "{name}: the inside of the top in the mirror");
    }
}

#[test]
fn an_app_that_ignores_the_mirrored_winding_shows_the_inside() {
    // What the winding check above guards against: culling with the
    // unmirrored front face in the reflection culls the outside away.
    let Some(ctx) = gpu() else { return };
    let mut app = App::new(&ctx);
    let mut scene = test_scene(&ctx, &app.renderer, ClipSupport::OBLIQUE_ONLY);
    scene.ignore_mirror = true;
    let reflection = app.debug(
        &ctx,
        &mut scene,
        &frame(camera(), params(ClipMode::Auto), DebugView::Reflection),
    );
    assert_eq!(count(&reflection, is(CYAN)), 0);
    assert!(count(&reflection, is(YELLOW)) > 20);
}

/// Where a world point lands on the app's screen.
fn pixel(p: Vec3) -> (u32, u32) {
    let uv = water_core::mirror::projective_uv(camera().clip_from_world(W as f32 / H as f32) * p.extend(1.0));
    ((uv.x * W as f32) as u32, (uv.y * H as f32) as u32)
}

#[test]
fn the_water_is_depth_tested_against_the_apps_depth_and_hides_what_follows_it() {
    let Some(ctx) = gpu() else { return };
    for (mode, support, _) in modes(&ctx) {
        let mut app = App::new(&ctx);
        let mut scene = test_scene(&ctx, &app.renderer, support);
        let f = frame(camera(), params(mode), DebugView::Final);
        let with = app.frame(&ctx, &mut scene, &f).unwrap();
        with.save(out_dir().join(format!("app-scene-final-{}.png", mode.name())))
            .ok();
        // The pillar stands in front of the water: where it is drawn, the
        // water behind it is not.
        for y in [0.5, 2.0, 3.5] {
            let (x, py) = pixel(Vec3::new(0.0, y, 3.8));
            let p = with.get_pixel(x, py);
            assert!(
                is(MAGENTA)([p[0], p[1], p[2]]),
                "{mode:?}: the pillar at y = {y} shows {p:?}"
            );
        }
        // Beside it, the water.
        let (x, py) = pixel(Vec3::new(2.5, 0.0, 3.4));
        let beside = with.get_pixel(x, py);
        assert!(!is(MAGENTA)([beside[0], beside[1], beside[2]]), "{mode:?}: {beside:?}");
        // The red box under the water, drawn by the app after the water,
        // fails the depth test everywhere: the frame equals one without that draw.
        scene.skip_after_water = true;
        let without = app.frame(&ctx, &mut scene, &f).unwrap();
        let differing = with.pixels().zip(without.pixels()).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "{mode:?}: the surface hides what is drawn after it");
        // And the box is there to be hidden: seen through the surface, in the refraction.
        let refraction = app.debug(&ctx, &mut scene, &frame(camera(), params(mode), DebugView::Refraction));
        assert!(count(&refraction, is(RED)) > 100);
    }
}

#[test]
fn a_clip_mode_the_app_does_not_implement_is_refused() {
    let Some(ctx) = gpu() else { return };
    let mut app = App::new(&ctx);
    let mut scene = test_scene(&ctx, &app.renderer, ClipSupport::OBLIQUE_ONLY);
    for mode in [ClipMode::Discard, ClipMode::Hardware] {
        let e = app
            .frame(&ctx, &mut scene, &frame(camera(), params(mode), DebugView::Final))
            .unwrap_err()
            .to_string();
        assert!(e.contains(mode.name()) && e.contains("oblique"), "{e}");
    }
}

#[test]
fn the_view_uniform_is_what_the_pass_view_says() {
    // The bind group handed to the app holds the view the app is told about.
    let Some(ctx) = gpu() else { return };
    let mut app = App::new(&ctx);
    let mut scene = test_scene(&ctx, &app.renderer, ClipSupport::ALL);
    app.frame(
        &ctx,
        &mut scene,
        &frame(camera(), params(ClipMode::Discard), DebugView::Final),
    )
    .unwrap();
    let r = app.renderer.pass_view(ScenePass::Reflection);
    let m = app.renderer.main_view();
    assert_eq!(r.size, app.renderer.offscreen_sizes().0);
    assert_eq!(
        (m.color_format, m.depth_format),
        (app.renderer.output_format(), app.renderer.depth_format())
    );
    // The reflection's plane keeps what is above the water, the eye is mirrored.
    assert!(r.clip_plane.dot(Vec4::new(0.0, 1.0, 0.0, 1.0)) > 0.0);
    assert!((r.eye.y + camera().eye.y).abs() < 1e-4);
    assert!(r.bind_group.is_some() && m.bind_group.is_some());
}
