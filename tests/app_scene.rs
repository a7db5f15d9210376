//! The scene interface driven from test code, as an app would: a
//! test-owned vertex format, shader (`shaders/tests/app_scene.wgsl`) and
//! pipelines, the app's own depth buffer and main pass, and the water from
//! water-core in between. In every clip mode.

mod common;

use common::*;
use glam::{Vec3, Vec4};
use image::RgbaImage;
use water_core::internals::{pipeline_layout, shader_module};
use water_core::{
    Camera, ClipMethod, ClipSupport, DebugView, DepthConvention, Frame, FrameViews, PassView, SceneDrawer, ScenePass,
    TargetKey, WaterParams, WaterRendererDescriptor, error::RenderError, headless::GpuContext,
    low_level::WaterRenderer, params::ClipMode,
};
use water_core::{headless::create_target, headless::read_texture};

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
/// Linear; sRGB-encoded about (255, 137, 63).
const ORANGE: [f32; 3] = [1.0, 0.25, 0.05];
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

/// The test app's scene and its pipelines, made in `prepare` for each
/// pass's target (formats, depth test, sample count) and front face, the
/// first time a frame needs them, as the README tells an app to.
struct TestScene {
    vertices: wgpu::Buffer,
    objects: Vec<Object>,
    support: ClipSupport,
    /// A deliberately wrong app: it ignores `view.mirrored`.
    ignore_mirror: bool,
    /// Leave the objects drawn after the water out of the main pass.
    skip_after_water: bool,
    layout: wgpu::PipelineLayout,
    plain: wgpu::ShaderModule,
    hardware: Option<wgpu::ShaderModule>,
    pipelines: Vec<(PipelineKey, wgpu::RenderPipeline)>,
}

/// (target, front face, culled, clip kind)
type PipelineKey = (TargetKey, wgpu::FrontFace, bool, Kind);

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
    // A mid-tone box above the water: its colour shows whether each pass
    // encodes the app's linear colour as its target wants.
    add(
        cuboid(
            Vec3::new(3.0, 0.0, 2.0),
            Vec3::new(4.0, 1.5, 3.0),
            ORANGE,
            ORANGE,
            ORANGE,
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
    TestScene {
        vertices,
        objects,
        support,
        ignore_mirror: false,
        skip_after_water: false,
        layout: pipeline_layout(device, "test app layout", &[renderer.view_layout()]),
        plain,
        hardware,
        pipelines: Vec::new(),
    }
}

impl TestScene {
    /// The pipelines a pass's view needs: both front faces, culled or not, every clip kind.
    fn ensure_pipelines(&mut self, device: &wgpu::Device, view: &PassView<'_>) {
        let target = view.target_key();
        if self.pipelines.iter().any(|((t, ..), _)| *t == target) {
            return;
        }
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        for front in [wgpu::FrontFace::Ccw, wgpu::FrontFace::Cw] {
            for culled in [false, true] {
                for kind in [Kind::Plain, Kind::Discard, Kind::Hardware] {
                    let (module, vs, fs) = match kind {
                        Kind::Plain => (&self.plain, "vs", "fs"),
                        Kind::Discard => (&self.plain, "vs", "fs_discard"),
                        Kind::Hardware => match &self.hardware {
                            Some(m) => (m, "vs_clipped", "fs"),
                            None => continue,
                        },
                    };
                    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some("test app pipeline"),
                        layout: Some(&self.layout),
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
                            format: target.depth_format,
                            depth_write_enabled: Some(true),
                            depth_compare: Some(target.depth_compare),
                            stencil: Default::default(),
                            bias: Default::default(),
                        }),
                        multisample: wgpu::MultisampleState {
                            count: target.sample_count,
                            ..Default::default()
                        },
                        fragment: Some(wgpu::FragmentState {
                            module,
                            entry_point: Some(fs),
                            compilation_options: Default::default(),
                            targets: &[Some(target.color_format.into())],
                        }),
                        multiview_mask: None,
                        cache: None,
                    });
                    self.pipelines.push(((target, front, culled, kind), pipeline));
                }
            }
        }
    }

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
            let key = (view.target_key(), front, o.culled, kind);
            let Some((_, p)) = self.pipelines.iter().find(|(k, _)| *k == key) else {
                panic!("no pipeline for {:?} {:?} {:?}", view.target_key(), front, view.clip);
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

    fn prepare(&mut self, device: &wgpu::Device, _: &wgpu::Queue, frame: &FrameViews<'_>) {
        // What the crate hands over for each pass.
        for v in frame.passes() {
            assert!(v.bind_group.is_none(), "prepare gets views without bind groups");
            assert_eq!(v.mirrored, v.pass == ScenePass::Reflection);
            assert!(v.clip_from_world.is_finite() && v.projection_scale_px > 0.0);
            assert!(
                v.clip_from_world
                    .abs_diff_eq(v.clip_from_view * v.view_from_world, 1e-3)
            );
            self.ensure_pipelines(device, v);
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

/// The app's frame: its own target and depth buffer (multisampled, with a
/// single-sample texture it resolves into, when the descriptor asks for
/// MSAA); the crate's offscreen passes; then the app's main pass: its
/// opaque objects, the water, the objects drawn after the water, the sky.
struct App {
    renderer: WaterRenderer,
    /// What is read back: the resolved (or only) colour.
    target: wgpu::Texture,
    view: wgpu::TextureView,
    /// The multisampled colour, with MSAA.
    multisampled: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

fn srgb_descriptor() -> WaterRendererDescriptor {
    WaterRendererDescriptor::new(wgpu::TextureFormat::Rgba8UnormSrgb, (W, H))
}

impl App {
    fn new(ctx: &GpuContext) -> App {
        App::with(ctx, &srgb_descriptor())
    }

    fn with(ctx: &GpuContext, descriptor: &WaterRendererDescriptor) -> App {
        let renderer = WaterRenderer::new(&ctx.device, &ctx.queue, descriptor).unwrap();
        let target = create_target(&ctx.device, descriptor.color_format, (W, H));
        let texture = |label, format, sample_count| {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: W,
                    height: H,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
        };
        let samples = descriptor.sample_count;
        let depth = texture("test app depth", descriptor.depth_format, samples).create_view(&Default::default());
        let multisampled = (samples > 1).then(|| {
            texture("test app colour (multisampled)", descriptor.color_format, samples).create_view(&Default::default())
        });
        App {
            view: target.create_view(&Default::default()),
            renderer,
            target,
            multisampled,
            depth,
        }
    }

    /// The frame's pixels as 8-bit sRGB RGBA, whatever the target's format.
    fn read(&self, ctx: &GpuContext) -> RgbaImage {
        read_srgb8(ctx, &self.target)
    }

    /// One frame through the split API, as an app with its own main pass records it.
    fn frame(&mut self, ctx: &GpuContext, scene: &mut TestScene, f: &Frame) -> Result<RgbaImage, RenderError> {
        self.renderer.prepare(&ctx.device, &ctx.queue, f, scene)?;
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        self.renderer.render_offscreen(&mut encoder, scene);
        {
            let (view, resolve_target) = match &self.multisampled {
                Some(m) => (m, Some(&self.view)),
                None => (&self.view, None),
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("test app main pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(self.renderer.depth_convention().far()),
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
        Ok(self.read(ctx))
    }

    /// A debug view (reflection, refraction) through the convenience path, into the app's depth.
    fn debug(&mut self, ctx: &GpuContext, scene: &mut TestScene, f: &Frame) -> RgbaImage {
        assert!(self.multisampled.is_none(), "render_to does not resolve");
        self.renderer.prepare(&ctx.device, &ctx.queue, f, scene).unwrap();
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        self.renderer
            .render_to(&mut encoder, scene, &self.view, &self.depth)
            .expect("render_to");
        ctx.queue.submit([encoder.finish()]);
        ctx.wait().unwrap();
        self.read(ctx)
    }
}

/// A target's pixels as 8-bit sRGB RGBA: `read_texture` for 8-bit targets
/// (which swaps BGRA back itself), float (linear HDR) encoded.
fn read_srgb8(ctx: &GpuContext, texture: &wgpu::Texture) -> RgbaImage {
    use wgpu::TextureFormat as F;
    match texture.format() {
        F::Rgba16Float | F::Rgba32Float => encode_srgb8(
            &water_core::headless::read_texture_floats(&ctx.device, &ctx.queue, texture).unwrap(),
            W,
            H,
        ),
        _ => read_texture(&ctx.device, &ctx.queue, texture).unwrap(),
    }
}

/// The clip modes, with what the test app's pipelines must implement for each.
fn modes(ctx: &GpuContext) -> Vec<(ClipMode, ClipSupport, water_core::params::ClipMode)> {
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
    let uv =
        water_core::low_level::mirror::projective_uv(camera().clip_from_world(W as f32 / H as f32) * p.extend(1.0));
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

/// The targets real apps render to: (name, descriptor).
fn targets() -> Vec<(&'static str, WaterRendererDescriptor)> {
    use water_core::DepthConvention::{Forward, Reversed};
    use wgpu::TextureFormat as F;
    let d = srgb_descriptor();
    vec![
        ("Depth24Plus", d.with_depth(F::Depth24Plus, Forward)),
        ("Depth24PlusStencil8", d.with_depth(F::Depth24PlusStencil8, Forward)),
        ("Depth16Unorm", d.with_depth(F::Depth16Unorm, Forward)),
        ("reversed Depth32Float", d.with_depth(F::Depth32Float, Reversed)),
        ("Bgra8Unorm", WaterRendererDescriptor::new(F::Bgra8Unorm, (W, H))),
        ("Rgba8Unorm", WaterRendererDescriptor::new(F::Rgba8Unorm, (W, H))),
        ("Rgba16Float", WaterRendererDescriptor::new(F::Rgba16Float, (W, H))),
        ("4x MSAA", d.with_sample_count(4)),
        (
            "HDR, 4x MSAA, reversed",
            WaterRendererDescriptor::new(F::Rgba16Float, (W, H))
                .with_depth(F::Depth32Float, Reversed)
                .with_sample_count(4),
        ),
    ]
}

/// Every target an app may render to composites the same water as the
/// 8-bit sRGB, forward-depth, single-sample one: the same scene, the same
/// camera, the app's shader writing the same linear colour in every pass.
/// Bound: a mean difference of 1.5 of 255 and at most 2% of pixels off by
/// more than 24 (MSAA moves edges by a fraction of a pixel; 16-bit depth
/// and 8-bit storage round differently).
#[test]
fn every_target_composites_the_same_water() {
    let Some(ctx) = gpu() else { return };
    let f = frame(camera(), params(ClipMode::Auto), DebugView::Final);
    let mut base_app = App::new(&ctx);
    let mut scene = test_scene(&ctx, &base_app.renderer, ClipSupport::ALL);
    let base = base_app.frame(&ctx, &mut scene, &f).unwrap();
    let dir = out_dir().join("targets");
    std::fs::create_dir_all(&dir).unwrap();
    base.save(dir.join("base.png")).unwrap();
    let pillar = |img: &RgbaImage| count(img, is(MAGENTA));
    for (name, descriptor) in targets() {
        let mut app = App::with(&ctx, &descriptor);
        let mut scene = test_scene(&ctx, &app.renderer, ClipSupport::ALL);
        let img = app.frame(&ctx, &mut scene, &f).unwrap();
        img.save(dir.join(format!("{}.png", name.replace(' ', "-")))).unwrap();
        let (mean, off) = difference(&base, &img);
        println!(
            "{name}: mean difference {mean:.3}, {:.2}% of pixels off by > 24",
            off * 100.0
        );
        assert!(mean < 1.5 && off < 0.02, "{name}: mean {mean}, {off} of pixels differ");
        // The app's mid-tone box reads the same on every target (an sRGB
        // encoding missing or doubled moves it by 60 or more).
        let (x, y) = pixel(Vec3::new(3.5, 0.9, 3.0));
        let (want, got) = (base.get_pixel(x, y), img.get_pixel(x, y));
        assert!(
            (0..3).all(|c| want[c].abs_diff(got[c]) <= 6),
            "{name}: the orange box reads {got:?}, {want:?} on the sRGB target"
        );
        // The app's colour is the same in its main pass and in the mirror.
        let (b, i) = (pillar(&base), pillar(&img));
        assert!(
            i.abs_diff(b) * 10 < b,
            "{name}: {i} magenta pixels, {b} in the sRGB frame"
        );
        // The same frame through the split API and through `render_to`, debug views included.
        if descriptor.sample_count == 1 {
            for view in [DebugView::Final, DebugView::Reflection, DebugView::Refraction] {
                let f = frame(camera(), params(ClipMode::Auto), view);
                let split = app.frame(&ctx, &mut scene, &f).unwrap();
                let whole = app.debug(&ctx, &mut scene, &f);
                let (mean, _) = difference(&split, &whole);
                assert!(mean < 0.5, "{name} {view:?}: split API and render_to differ by {mean}");
                assert!(
                    count(&split, is(GREEN)) + count(&split, is(RED)) > 50,
                    "{name} {view:?}"
                );
            }
        }
    }
}

#[test]
fn hdr_keeps_the_mirrored_sun_above_one() {
    let Some(ctx) = gpu() else { return };
    // Looking along the sun's azimuth at its reflection in calm water.
    let sun = Vec3::new(0.0, 0.25, -1.0).normalize();
    let camera = Camera {
        // Beside the app's objects, so nothing stands between the water and the sun.
        eye: Vec3::new(12.0, 2.0, 20.0),
        target: Vec3::new(12.0, 2.0, 20.0) + Vec3::new(sun.x, -sun.y, sun.z),
        fov_y_degrees: 40.0,
        near: 0.1,
        far: 500.0,
    };
    let p = WaterParams {
        sun_direction: sun.to_array(),
        ..params(ClipMode::Auto)
    };
    let brightest = |format| {
        let mut app = App::with(&ctx, &WaterRendererDescriptor::new(format, (W, H)));
        let mut scene = test_scene(&ctx, &app.renderer, ClipSupport::ALL);
        app.frame(&ctx, &mut scene, &frame(camera, p, DebugView::Final))
            .unwrap();
        let px = water_core::headless::read_texture_floats(&ctx.device, &ctx.queue, &app.target).unwrap();
        let water = px[(H as usize / 2 - 20) * W as usize..].iter();
        water
            .map(|p| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2])
            .fold(0.0, f32::max)
    };
    let hdr = brightest(wgpu::TextureFormat::Rgba16Float);
    println!("brightest mirrored pixel: {hdr:.2}");
    assert!(hdr > 1.5, "the sun's mirror image stays above 1 in HDR: {hdr}");
}

#[test]
fn msaa_antialiases_the_waters_edge_against_an_apps_object() {
    let Some(ctx) = gpu() else { return };
    let f = frame(camera(), params(ClipMode::Auto), DebugView::Final);
    // Along rows crossing the pillar's left edge above the water: a pixel
    // at the edge (its neighbours far apart in colour) that is neither its
    // left (water) neighbour's colour nor its right (pillar) neighbour's.
    let blended = |img: &RgbaImage| {
        let mut n = 0;
        let (cx, top) = pixel(Vec3::new(0.0, 3.5, 3.8));
        let (left, bottom) = pixel(Vec3::new(-1.5, 0.3, 3.8));
        for py in top..bottom {
            for x in left + 1..cx {
                let (a, p, b) = (img.get_pixel(x - 1, py), img.get_pixel(x, py), img.get_pixel(x + 1, py));
                let c = (0..3).max_by_key(|&i| a[i].abs_diff(b[i])).unwrap();
                if a[c].abs_diff(b[c]) < 60 {
                    continue;
                }
                let t = (f32::from(p[c]) - f32::from(a[c])) / (f32::from(b[c]) - f32::from(a[c]));
                n += usize::from(t > 0.15 && t < 0.85);
            }
        }
        n
    };
    let mut one = App::new(&ctx);
    let mut scene = test_scene(&ctx, &one.renderer, ClipSupport::ALL);
    let single = blended(&one.frame(&ctx, &mut scene, &f).unwrap());
    let mut four = App::with(&ctx, &srgb_descriptor().with_sample_count(4));
    let mut scene = test_scene(&ctx, &four.renderer, ClipSupport::ALL);
    let img = four.frame(&ctx, &mut scene, &f).unwrap();
    img.save(out_dir().join("msaa-edge.png")).ok();
    let multi = blended(&img);
    println!("edge pixels between water and pillar: {single} with one sample, {multi} with 4x MSAA");
    assert!(multi >= 20 && single * 5 < multi, "{multi} with MSAA, {single} without");
}

#[test]
fn targets_that_do_not_match_the_descriptor_are_refused_by_name() {
    let Some(ctx) = gpu() else { return };
    let mut app = App::new(&ctx);
    let mut scene = test_scene(&ctx, &app.renderer, ClipSupport::ALL);
    let f = frame(camera(), params(ClipMode::Auto), DebugView::Final);
    app.renderer.prepare(&ctx.device, &ctx.queue, &f, &mut scene).unwrap();
    let other = App::with(
        &ctx,
        &srgb_descriptor().with_depth(wgpu::TextureFormat::Depth24Plus, Default::default()),
    );
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let e = app
        .renderer
        .render_to(&mut encoder, &scene, &app.view, &other.depth)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("Depth24Plus") && e.contains("Depth32Float") && e.contains("depth"),
        "{e}"
    );
    let msaa = App::with(&ctx, &srgb_descriptor().with_sample_count(4));
    let e = app
        .renderer
        .render_to(&mut encoder, &scene, msaa.multisampled.as_ref().unwrap(), &app.depth)
        .unwrap_err()
        .to_string();
    assert!(e.contains("4 sample") && e.contains("1 sample"), "{e}");
    let hdr = create_target(&ctx.device, wgpu::TextureFormat::Rgba16Float, (W, H));
    let e = app
        .renderer
        .render(&mut encoder, &scene, &hdr.create_view(&Default::default()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("Rgba16Float") && e.contains("Rgba8UnormSrgb"), "{e}");
    let e = WaterRenderer::new(&ctx.device, &ctx.queue, &srgb_descriptor().with_sample_count(3))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("sample count 3"), "{e}");
    let e = WaterRenderer::new(
        &ctx.device,
        &ctx.queue,
        &srgb_descriptor().with_depth(wgpu::TextureFormat::Rgba8Unorm, Default::default()),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("Rgba8Unorm") && e.contains("depth"), "{e}");
    // The app's own pass, its formats stated: a pass the water does not fit
    // is refused by what differs, before anything is recorded into it.
    let fits = app.renderer.main_view().target_key();
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("the app's main pass"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &app.view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations::default(),
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &app.depth,
            depth_ops: Some(wgpu::Operations::default()),
            stencil_ops: None,
        }),
        ..Default::default()
    });
    let refused = |key: TargetKey, pass: &mut wgpu::RenderPass<'_>| {
        app.renderer.draw_water_checked(pass, &key).unwrap_err().to_string()
    };
    let e = refused(
        TargetKey {
            depth_format: wgpu::TextureFormat::Depth24Plus,
            ..fits
        },
        &mut pass,
    );
    assert!(
        e.contains("depth format") && e.contains("Depth24Plus") && e.contains("Depth32Float"),
        "{e}"
    );
    let e = refused(
        TargetKey {
            sample_count: 4,
            ..fits
        },
        &mut pass,
    );
    assert!(
        e.contains("sample count") && e.contains("4 sample(s)") && e.contains("1 sample(s)"),
        "{e}"
    );
    let e = refused(
        TargetKey {
            color_format: wgpu::TextureFormat::Rgba16Float,
            ..fits
        },
        &mut pass,
    );
    assert!(e.contains("Rgba16Float") && e.contains("Rgba8UnormSrgb"), "{e}");
    let e = refused(
        TargetKey {
            depth_compare: wgpu::CompareFunction::Greater,
            ..fits
        },
        &mut pass,
    );
    assert!(e.contains("depth test") && e.contains("Greater"), "{e}");
    app.renderer.draw_water_checked(&mut pass, &fits).unwrap();
    drop(pass);
    ctx.queue.submit([encoder.finish()]);
    ctx.wait().unwrap();
}

/// An engine that renders the reflection and the refraction itself: its own
/// shader and camera uniform (no `WATER_VIEW`), fed with the crate's
/// offscreen views' matrices, its own culling, into the crate's targets.
struct Engine {
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// One camera uniform and bind group per view: reflection and
    /// refraction of up to two levels, then main.
    cameras: Vec<(wgpu::Buffer, wgpu::BindGroup)>,
    pipelines: Vec<((TargetKey, wgpu::FrontFace, bool), wgpu::RenderPipeline)>,
    /// The heights each object spans: what the engine culls with.
    bounds: Vec<(f32, f32)>,
}

impl Engine {
    fn new(ctx: &GpuContext, bounds: &[(f32, f32)]) -> Engine {
        let device = &ctx.device;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("engine camera layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let cameras = (0..5)
            .map(|_| {
                let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("engine camera"),
                    size: 64,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("engine camera"),
                    layout: &layout,
                    entries: &[wgpu::BindGroupEntry {
                        binding: 0,
                        resource: buffer.as_entire_binding(),
                    }],
                });
                (buffer, group)
            })
            .collect();
        Engine {
            pipeline_layout: pipeline_layout(device, "engine layout", &[&layout]),
            module: shader_module(
                device,
                "engine shader",
                include_str!("../shaders/tests/engine_views.wgsl"),
            ),
            cameras,
            pipelines: Vec::new(),
            bounds: bounds.to_vec(),
        }
    }

    fn pipeline(&mut self, device: &wgpu::Device, view: &PassView<'_>, culled: bool) -> wgpu::RenderPipeline {
        let key = (view.target_key(), view.front_face(wgpu::FrontFace::Ccw), culled);
        if let Some((_, p)) = self.pipelines.iter().find(|(k, _)| *k == key) {
            return p.clone();
        }
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let p = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("engine pipeline"),
            layout: Some(&self.pipeline_layout),
            vertex: wgpu::VertexState {
                module: &self.module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<TestVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                front_face: key.1,
                cull_mode: culled.then_some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: key.0.depth_format,
                depth_write_enabled: Some(true),
                depth_compare: Some(key.0.depth_compare),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: key.0.sample_count,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &self.module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(key.0.color_format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        self.pipelines.push((key, p.clone()));
        p
    }

    /// Draws the scene's objects seen from `view` with camera slot `slot`,
    /// culling those wholly on the side of the water the pass does not keep.
    fn draw(
        &mut self,
        ctx: &GpuContext,
        pass: &mut wgpu::RenderPass<'_>,
        scene: &TestScene,
        view: &PassView<'_>,
        slot: usize,
        after_water: Option<bool>,
    ) {
        let (buffer, group) = &self.cameras[slot];
        let m = view.clip_from_view * view.view_from_world;
        ctx.queue
            .write_buffer(buffer, 0, bytemuck::cast_slice(&m.to_cols_array()));
        pass.set_bind_group(0, group, &[]);
        pass.set_vertex_buffer(0, scene.vertices.slice(..));
        for (o, (lo, hi)) in scene.objects.iter().zip(self.bounds.clone()) {
            let kept = |y: f32| view.clip_plane.dot(Vec4::new(0.0, y, 0.0, 1.0)) >= 0.0;
            if !kept(lo) && !kept(hi) || after_water.is_some_and(|a| a != o.after_water) {
                continue;
            }
            let pipeline = self.pipeline(&ctx.device, view, o.culled);
            pass.set_pipeline(&pipeline);
            pass.draw(o.range.clone(), 0..1);
        }
    }
}

#[test]
fn an_engine_rendering_its_own_views_gets_the_same_frame_as_a_scene_drawer() {
    let Some(ctx) = gpu() else { return };
    let f = frame(camera(), params(ClipMode::Oblique), DebugView::Final);
    let mut app = App::new(&ctx);
    let mut scene = test_scene(&ctx, &app.renderer, ClipSupport::OBLIQUE_ONLY);
    let drawer = app.frame(&ctx, &mut scene, &f).unwrap();
    // The heights each object spans: the engine's own culling per pass.
    let bounds = [(-5.0, -4.0), (1.0, 3.0), (-3.0, -1.0), (-4.0, 4.0), (0.0, 1.5)];
    let mut engine = Engine::new(&ctx, &bounds);
    let mut info = water_core::SceneInfo::default();
    app.renderer.prepare(&ctx.device, &ctx.queue, &f, &mut info).unwrap();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let passes: Vec<ScenePass> = app.renderer.offscreen_passes().collect();
    assert_eq!(passes, [ScenePass::Reflection, ScenePass::Refraction]);
    for (slot, pass) in passes.into_iter().enumerate() {
        let view = app.renderer.pass_view(pass);
        let mut rpass = app.renderer.begin_offscreen_pass(&mut encoder, pass).unwrap();
        engine.draw(&ctx, &mut rpass, &scene, &view, slot, None);
        app.renderer.draw_offscreen_sky(&mut rpass, pass);
    }
    main_pass(&mut encoder, &app, |pass| {
        let main = app.renderer.main_view();
        engine.draw(&ctx, pass, &scene, &main, 2, Some(false));
        app.renderer.draw_water(pass);
        app.renderer.draw_sky(pass);
    });
    ctx.queue.submit([encoder.finish()]);
    ctx.wait().unwrap();
    let own = app.read(&ctx);
    own.save(out_dir().join("engine-views.png")).ok();
    let (mean, off) = difference(&drawer, &own);
    println!(
        "engine views against the SceneDrawer path: mean {mean:.4}, {:.3}% off by > 24",
        off * 100.0
    );
    assert!(mean < 0.05 && off < 0.001, "mean {mean}, {off}");
    assert!(
        count(&own, is(GREEN)) > 100,
        "the engine's box is in the frame and the mirror"
    );
}

/// The app's main pass on its own targets, cleared: the objects drawn
/// before the water, the water (`draw`), the sky.
fn main_pass(encoder: &mut wgpu::CommandEncoder, app: &App, draw: impl FnOnce(&mut wgpu::RenderPass<'_>)) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("app main pass"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &app.view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &app.depth,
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
    draw(&mut pass);
}

/// The app's main pass with `water` in it: the objects before the water,
/// the water, those after (hidden under it), the sky; submitted.
fn water_in_apps_pass(ctx: &GpuContext, app: &App, water: &water_core::Water, scene: &TestScene) {
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    main_pass(&mut encoder, app, |pass| {
        let main = water.main_view();
        scene.record(pass, &main, false);
        water.draw_water(pass);
        scene.record(pass, &main, true);
        water.draw_sky(pass);
    });
    ctx.queue.submit([encoder.finish()]);
    ctx.wait().unwrap();
}

/// A frame through the engine path: `prepare_views`, the engine drawing the
/// first `levels` of `water.levels()` with its own cameras (the others only
/// cleared, with their sky), then its main pass with the water; read back.
fn engine_frame(
    ctx: &GpuContext,
    app: &App,
    water: &mut water_core::Water,
    engine: &mut Engine,
    scene: &TestScene,
    f: &Frame,
    levels: usize,
) -> RgbaImage {
    water
        .prepare_views(&ctx.device, &ctx.queue, f, water_core::SceneInfo::default())
        .unwrap();
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let mut slot = 0;
    for (k, level) in water.levels().enumerate() {
        for pass in level.passes() {
            let view = level.pass_view(pass);
            let mut rpass = level.begin_pass(&mut encoder, pass).unwrap();
            if k < levels {
                engine.draw(ctx, &mut rpass, scene, &view, slot, None);
            }
            level.draw_offscreen_sky(&mut rpass, pass);
            slot += 1;
        }
    }
    assert_eq!(slot, 4, "each level's reflection and refraction");
    main_pass(&mut encoder, app, |pass| {
        let main = water.main_view();
        engine.draw(ctx, pass, scene, &main, 4, Some(false));
        water.draw_water(pass);
        water.draw_sky(pass);
    });
    ctx.queue.submit([encoder.finish()]);
    ctx.wait().unwrap();
    app.read(ctx)
}

/// One plane of `Water` (no bodies) under the app's own main pass: its
/// `prepare` renders the offscreen passes, as for bodies, so `draw_water`
/// in the app's pass shows the mirror and what lies under the water: the
/// frame is the one the split API of the technique for one level gives.
#[test]
fn one_plane_of_water_in_the_apps_own_main_pass_is_the_split_apis_frame() {
    let Some(ctx) = gpu() else { return };
    let f = frame(camera(), params(ClipMode::Oblique), DebugView::Final);
    let mut app = App::new(&ctx);
    let mut scene = test_scene(&ctx, &app.renderer, ClipSupport::OBLIQUE_ONLY);
    let split = app.frame(&ctx, &mut scene, &f).unwrap();
    let mut water = water_core::Water::new(&ctx.device, &ctx.queue, &srgb_descriptor()).unwrap();
    water.prepare(&ctx.device, &ctx.queue, &f, &mut scene).unwrap();
    water_in_apps_pass(&ctx, &app, &water, &scene);
    let own = app.read(&ctx);
    let (mean, off) = difference(&split, &own);
    println!(
        "one plane of Water in the app's pass against the split API: mean {mean:.4}, {:.3}% off",
        off * 100.0
    );
    assert!(mean < 0.05 && off < 0.001, "mean {mean}, {off}");
    assert!(count(&own, is(GREEN)) > 100, "the box above the water and its mirror");
}

/// Bodies at two levels through the engine path: `Water::prepare_views`
/// hands out every visible level's offscreen views, the engine renders
/// each with its own cameras, and the frame is the one the crate draws
/// through the scene (`Water::prepare`). Before, an engine could draw one
/// level only.
#[test]
fn an_engine_draws_bodies_at_two_levels_from_the_waters_views() {
    use water_core::{Water, WaterBody, WaterShape};
    let Some(ctx) = gpu() else { return };
    let f = frame(camera(), params(ClipMode::Oblique), DebugView::Final);
    let app = App::new(&ctx);
    let mut scene = test_scene(&ctx, &app.renderer, ClipSupport::OBLIQUE_ONLY);
    let mut water = Water::new(&ctx.device, &ctx.queue, &srgb_descriptor()).unwrap();
    let bodies = vec![
        WaterBody::new("west", 0.0, WaterShape::Rect([-40.0, -40.0, 0.5, 40.0])),
        WaterBody::new("east", 0.6, WaterShape::Rect([0.5, -40.0, 40.0, 40.0])),
    ];
    water.set_bodies(&ctx.device, &ctx.queue, bodies).unwrap();
    // The crate's path: the scene drawn through `SceneDrawer`.
    water.prepare(&ctx.device, &ctx.queue, &f, &mut scene).unwrap();
    water_in_apps_pass(&ctx, &app, &water, &scene);
    let drawer = app.read(&ctx);
    // The engine's: every level's views, its own cameras and culling.
    let bounds = [(-5.0, -4.0), (1.0, 3.0), (-3.0, -1.0), (-4.0, 4.0), (0.0, 1.5)];
    let mut engine = Engine::new(&ctx, &bounds);
    let own = engine_frame(&ctx, &app, &mut water, &mut engine, &scene, &f, 2);
    let levels: Vec<f32> = water.levels().map(|l| l.level()).collect();
    assert_eq!(levels.len(), 2, "two levels in view: {levels:?}");
    assert!(levels.contains(&0.0) && levels.contains(&0.6), "{levels:?}");
    own.save(out_dir().join("engine-two-levels.png")).ok();
    drawer.save(out_dir().join("engine-two-levels-drawer.png")).ok();
    let (mean, off) = difference(&drawer, &own);
    println!(
        "two levels, engine views against the SceneDrawer path: mean {mean:.4}, {:.3}% off by > 24",
        off * 100.0
    );
    assert!(mean < 0.05 && off < 0.001, "mean {mean}, {off}");
    // Without the second level's passes rendered, its water shows cleared
    // targets: the engine's views of that level are what the frame shows.
    let first_only = engine_frame(&ctx, &app, &mut water, &mut engine, &scene, &f, 1);
    let (mean, _) = difference(&drawer, &first_only);
    println!("without the second level's views: mean {mean:.3}");
    assert!(mean > 1.0, "the second level's views change the frame (mean {mean})");
}

/// What an engine's main world computes before any renderer exists
/// (`WaterRendererDescriptor::pass_views`: water-bevy places its Bevy
/// cameras with it) is what the renderer itself computes: above and below
/// the water, forward and reversed depth, a finite and an infinite far
/// plane (Bevy's perspective), with water to the horizon and in a rectangle.
#[test]
fn the_descriptors_views_are_the_renderers() {
    let Some(ctx) = gpu() else { return };
    let max = ctx.device.limits().max_texture_dimension_2d;
    let mut compared = 0;
    for (depth, format, samples) in [
        (DepthConvention::Forward, wgpu::TextureFormat::Rgba8UnormSrgb, 1),
        (DepthConvention::Reversed, wgpu::TextureFormat::Rgba16Float, 4),
    ] {
        let descriptor = WaterRendererDescriptor::new(format, (W, H))
            .with_depth(wgpu::TextureFormat::Depth32Float, depth)
            .with_sample_count(samples);
        let mut renderer = WaterRenderer::new(&ctx.device, &ctx.queue, &descriptor).unwrap();
        for (eye_y, far, extent) in [
            (6.0, 200.0, water_core::params::WaterExtent::Horizon),
            (
                6.0,
                f32::INFINITY,
                water_core::params::WaterExtent::Rect([-8.0, -8.0, 8.0, 8.0]),
            ),
            (-2.0, f32::INFINITY, water_core::params::WaterExtent::Horizon),
        ] {
            let mut f = frame(
                Camera {
                    eye: Vec3::new(0.0, eye_y, 12.0),
                    far,
                    ..camera()
                },
                params(ClipMode::Oblique),
                DebugView::Final,
            );
            f.params.water_extent = extent;
            f.params.reflection_scale = 0.5;
            let mut info = water_core::SceneInfo {
                clip_support: ClipSupport::OBLIQUE_ONLY,
                ..Default::default()
            };
            renderer.prepare(&ctx.device, &ctx.queue, &f, &mut info).unwrap();
            let views = descriptor.pass_views(&f, ClipMethod::Oblique, max).unwrap();
            for pass in [ScenePass::Reflection, ScenePass::Refraction, ScenePass::Main] {
                let (a, b) = (&views[pass.index()], renderer.pass_view(pass));
                let close = |x: glam::Mat4, y: glam::Mat4| {
                    let scale = y.to_cols_array().iter().fold(1.0f32, |m, v| m.max(v.abs()));
                    x.abs_diff_eq(y, 1e-5 * scale)
                };
                let what = format!("{pass:?}, eye at {eye_y} m, far {far}, {depth:?}");
                assert!(close(a.clip_from_world, b.clip_from_world), "{what}: clip_from_world");
                assert!(close(a.view_from_world, b.view_from_world), "{what}: view_from_world");
                assert!(close(a.clip_from_view, b.clip_from_view), "{what}: clip_from_view");
                assert_eq!(
                    (
                        a.size,
                        a.color_format,
                        a.depth_format,
                        a.sample_count,
                        a.mirrored,
                        a.clip
                    ),
                    (
                        b.size,
                        b.color_format,
                        b.depth_format,
                        b.sample_count,
                        b.mirrored,
                        b.clip
                    ),
                    "{what}"
                );
                compared += 1;
            }
            assert_eq!(views[ScenePass::Reflection.index()].size, (W / 2, H / 2));
        }
    }
    assert_eq!(compared, 18);
}

/// An infinite far plane (Bevy's perspective) renders the same water as a
/// far plane beyond everything in view.
#[test]
fn an_infinite_far_plane_renders_the_same_water() {
    let Some(ctx) = gpu() else { return };
    let shot = |far: f32| {
        let mut f = frame(Camera { far, ..camera() }, params(ClipMode::Oblique), DebugView::Final);
        f.params.water_extent = water_core::params::WaterExtent::Rect([-20.0, -30.0, 20.0, 10.0]);
        let mut water = water_core::Water::new(
            &ctx.device,
            &ctx.queue,
            &WaterRendererDescriptor::new(wgpu::TextureFormat::Rgba8UnormSrgb, (W, H))
                .with_depth(wgpu::TextureFormat::Depth32Float, DepthConvention::Reversed),
        )
        .unwrap();
        let target = create_target(&ctx.device, wgpu::TextureFormat::Rgba8UnormSrgb, (W, H));
        let view = target.create_view(&Default::default());
        water_core::headless::render_scene(&ctx, &mut water, &mut water_core::SceneInfo::default(), &f, &view).unwrap();
        read_texture(&ctx.device, &ctx.queue, &target).unwrap()
    };
    let (finite, infinite) = (shot(1e5), shot(f32::INFINITY));
    let water = |img: &RgbaImage| img.pixels().filter(|p| p[2] as i32 > p[0] as i32 + 20).count();
    let (mean, off) = difference(&finite, &infinite);
    println!(
        "infinite against a far plane at 100 km: mean {mean:.4}, {:.3}% off by > 24; {} water pixels",
        off * 100.0,
        water(&infinite)
    );
    assert!(water(&infinite) > (W * H / 4) as usize, "the water is drawn");
    assert!(mean < 0.2 && off < 0.002, "mean {mean}, {off}");
}
