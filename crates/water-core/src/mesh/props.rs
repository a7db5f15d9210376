//! Props: boxes and balls an app moves each frame (floaters, crates, buoys),
//! drawn into the water's reflection, refraction and main pass, and not into
//! the wave simulation's ground pass (a floating crate is no wall). Drawn
//! beside another scene with [`SceneLayers`].

use crate::gpu::limits::MAX_PROPS;
use crate::interact::floater::{Floater, Hull};
use crate::renderer::WaterRenderer;
use crate::technique::bounds::Aabb;
use crate::technique::params::WaterExtent;
use crate::technique::view::{ClipSupport, FrameViews, PassView, SceneDrawer, ScenePass, TargetKey};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt;

/// What a prop is drawn as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PropShape {
    /// A box: the unit cube centred on the origin, scaled by the transform.
    Box,
    /// A ball: the ball of diameter 1 at the origin, scaled by the transform.
    Ball,
}

/// One prop of a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prop {
    /// Its shape.
    pub shape: PropShape,
    /// Where it is, with its size as a scale.
    pub world_from_local: Mat4,
    /// Its colour (linear RGB).
    pub color: [f32; 3],
    /// How strongly a checker of planks marks it (0..1).
    pub checker: f32,
}

impl Prop {
    /// The props showing `floater` where it is: its box or ball, or a ball
    /// per probe.
    pub fn of_floater(floater: &Floater, color: [f32; 3], checker: f32, out: &mut Vec<Prop>) {
        let pose = floater.pose();
        let at = Mat4::from_rotation_translation(pose.orientation, pose.position);
        let prop = |shape, m: Mat4| Prop {
            shape,
            world_from_local: m,
            color,
            checker,
        };
        match &floater.desc().hull {
            Hull::Box { half_extents } => {
                out.push(prop(PropShape::Box, at * Mat4::from_scale(*half_extents * 2.0)));
            }
            Hull::Sphere { radius } => {
                out.push(prop(PropShape::Ball, at * Mat4::from_scale(Vec3::splat(radius * 2.0))))
            }
            Hull::Probes { points, radius } => {
                // The probes about their centre, as the floater holds them.
                let centre = points.iter().copied().sum::<Vec3>() / points.len().max(1) as f32;
                for &p in points {
                    out.push(prop(
                        PropShape::Ball,
                        at * Mat4::from_scale_rotation_translation(
                            Vec3::splat(radius * 2.0),
                            glam::Quat::IDENTITY,
                            p - centre,
                        ),
                    ));
                }
            }
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct GpuPropVertex {
    position: [f32; 3],
    normal: [f32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct GpuProp {
    world_from_local: [[f32; 4]; 4],
    /// rgb: colour, a: checker strength.
    color: [f32; 4],
}

/// The unit cube's 36 vertices, then a ball's.
fn meshes() -> (Vec<GpuPropVertex>, u32, u32) {
    let mut v = Vec::new();
    let faces: [(Vec3, Vec3, Vec3); 6] = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (-Vec3::X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (-Vec3::Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (-Vec3::Z, Vec3::Y, Vec3::X),
    ];
    for (n, a, b) in faces {
        let c = n * 0.5;
        let corner = |s: f32, t: f32| c + a * (0.5 * s) + b * (0.5 * t);
        for (s, t) in [
            (-1.0, -1.0),
            (1.0, -1.0),
            (1.0, 1.0),
            (-1.0, -1.0),
            (1.0, 1.0),
            (-1.0, 1.0),
        ] {
            v.push(GpuPropVertex {
                position: corner(s, t).to_array(),
                normal: n.to_array(),
            });
        }
    }
    let cube = v.len() as u32;
    let (rings, segments) = (10, 16);
    let point = |i: u32, j: u32| {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        let phi = std::f32::consts::TAU * j as f32 / segments as f32;
        Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin())
    };
    for i in 0..rings {
        for j in 0..segments {
            let [a, b, c, d] = [point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)];
            for p in [a, b, c, a, c, d] {
                v.push(GpuPropVertex {
                    position: (p * 0.5).to_array(),
                    normal: p.to_array(),
                });
            }
        }
    }
    let ball = v.len() as u32 - cube;
    (v, cube, ball)
}

/// Boxes and balls drawn where the app puts them each frame
/// ([`Props::set`]), in every pass of the water but the ground pass.
pub struct Props {
    vertices: wgpu::Buffer,
    cube: u32,
    ball: u32,
    instances: wgpu::Buffer,
    /// Boxes first, then balls.
    counts: (u32, u32),
    /// One per target the passes have had: the renderer's own at first,
    /// any other a frame's pass has made in `prepare`.
    pipelines: Vec<(TargetKey, wgpu::RenderPipeline)>,
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    staging: Vec<GpuProp>,
}

impl Props {
    /// Props for the passes of `renderer` (its offscreen targets and its
    /// main pass's format, depth and sample count are made at once; a pass
    /// on any other target, an HDR or multisampled one, an engine's own
    /// depth format or direction, gets its pipeline in the frame's
    /// [`SceneDrawer::prepare`]).
    pub fn new(device: &wgpu::Device, renderer: &WaterRenderer) -> Self {
        let (mesh, cube, ball) = meshes();
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("water::props vertices"),
            contents: bytemuck::cast_slice(&mesh),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let instances = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::props instances"),
            size: (MAX_PROPS * std::mem::size_of::<GpuProp>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let module = crate::gpu::gpu_util::shader_module(device, "water::props", crate::shaders::PROPS);
        let layout = crate::gpu::gpu_util::pipeline_layout(device, "water::props", &[renderer.view_layout()]);
        let convention = renderer.depth_convention();
        let (offscreen, depth) = renderer.offscreen_formats();
        let keys = [
            TargetKey {
                color_format: offscreen,
                depth_format: depth,
                depth_compare: convention.compare(),
                sample_count: 1,
            },
            TargetKey {
                color_format: renderer.output_format(),
                depth_format: renderer.depth_format(),
                depth_compare: convention.compare(),
                sample_count: renderer.sample_count(),
            },
        ];
        let mut pipelines: Vec<(TargetKey, wgpu::RenderPipeline)> = Vec::new();
        for key in keys {
            if pipelines.iter().any(|(k, _)| *k == key) {
                continue;
            }
            pipelines.push((key, pipeline(device, &layout, &module, key)));
        }
        Self {
            vertices,
            cube,
            ball,
            instances,
            counts: (0, 0),
            pipelines,
            module,
            layout,
            staging: Vec::with_capacity(MAX_PROPS),
        }
    }

    /// This frame's props (beyond [`MAX_PROPS`] are not drawn).
    pub fn set(&mut self, queue: &wgpu::Queue, props: &[Prop]) {
        self.staging.clear();
        for shape in [PropShape::Box, PropShape::Ball] {
            self.staging.extend(
                props
                    .iter()
                    .filter(|p| p.shape == shape && p.world_from_local.is_finite())
                    .map(|p| GpuProp {
                        world_from_local: p.world_from_local.to_cols_array_2d(),
                        color: [p.color[0], p.color[1], p.color[2], p.checker],
                    }),
            );
        }
        self.staging.truncate(MAX_PROPS);
        let boxes = props
            .iter()
            .filter(|p| p.shape == PropShape::Box)
            .count()
            .min(MAX_PROPS) as u32;
        self.counts = (boxes, self.staging.len() as u32 - boxes);
        if !self.staging.is_empty() {
            queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&self.staging));
        }
    }

    /// How many boxes and balls the frame draws.
    pub fn counts(&self) -> (u32, u32) {
        self.counts
    }
}

fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    key: TargetKey,
) -> wgpu::RenderPipeline {
    let vertex_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
    let instance_attributes =
        wgpu::vertex_attr_array![2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4];
    // (No overrides: the view's uniform says how to encode colour.)
    let options = wgpu::PipelineCompilationOptions::default();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("water::props"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_prop"),
            compilation_options: options.clone(),
            buffers: &[
                Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<GpuPropVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &vertex_attributes,
                }),
                Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<GpuProp>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &instance_attributes,
                }),
            ],
        },
        // Both faces: the mirror flips the winding.
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: key.depth_format,
            depth_write_enabled: Some(true),
            depth_compare: Some(key.depth_compare),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: key.sample_count,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_prop"),
            compilation_options: options,
            targets: &[Some(key.color_format.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

impl SceneDrawer for Props {
    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, view: &PassView<'_>) {
        let (boxes, balls) = self.counts;
        if view.pass == ScenePass::Ground || boxes + balls == 0 {
            return;
        }
        let Some(bind_group) = view.bind_group else { return };
        let key = view.target_key();
        let Some((_, pipeline)) = self.pipelines.iter().find(|(k, _)| *k == key) else {
            return;
        };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_vertex_buffer(1, self.instances.slice(..));
        if boxes > 0 {
            pass.draw(0..self.cube, 0..boxes);
        }
        if balls > 0 {
            pass.draw(self.cube..self.cube + self.ball, boxes..boxes + balls);
        }
    }

    /// Makes the pipeline of each of the frame's passes that has none yet.
    fn prepare(&mut self, device: &wgpu::Device, _queue: &wgpu::Queue, frame: &FrameViews<'_>) {
        for view in frame.passes().filter(|v| v.pass != ScenePass::Ground) {
            let key = view.target_key();
            if !self.pipelines.iter().any(|(k, _)| *k == key) {
                let made = pipeline(device, &self.layout, &self.module, key);
                self.pipelines.push((key, made));
            }
        }
    }

    /// Clipped by discarding in every pass: right under any clip method.
    fn clip_support(&self) -> ClipSupport {
        ClipSupport::ALL
    }
}

/// Two scenes drawn as one: `base` (the ground, whose bounds, extent and
/// revision are the scene's) and `over` (props, or an app's moving things).
pub struct SceneLayers<A, B> {
    /// The scene the water lies in.
    pub base: A,
    /// What is drawn with it.
    pub over: B,
}

impl<A: SceneDrawer, B: SceneDrawer> SceneDrawer for SceneLayers<A, B> {
    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, view: &PassView<'_>) {
        self.base.draw(pass, view);
        self.over.draw(pass, view);
    }

    fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &FrameViews<'_>) {
        self.base.prepare(device, queue, frame);
        self.over.prepare(device, queue, frame);
    }

    fn clip_support(&self) -> ClipSupport {
        let (a, b) = (self.base.clip_support(), self.over.clip_support());
        ClipSupport {
            hardware: a.hardware && b.hardware,
            discard: a.discard && b.discard,
        }
    }

    fn bounds(&self) -> Option<Aabb> {
        self.base.bounds()
    }

    fn auto_water_extent(&self) -> WaterExtent {
        self.base.auto_water_extent()
    }

    fn revision(&self) -> u64 {
        self.base.revision()
    }
}
