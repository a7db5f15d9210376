//! The "engine": its camera, its light, its meshes and instances, its
//! camera uniforms (one slot per view), its own culling, its pipelines
//! keyed by target, its HDR + MSAA targets and its tonemapping. It renders
//! the water's reflection and refraction itself, from the views water-core
//! hands out ([`WaterRenderer::pass_view`]); water-core never calls it.

use glam::{Mat4, Quat, Vec3, Vec4};
use std::collections::HashMap;
use water_core::{PassView, ScenePass, TargetKey, low_level::WaterRenderer, scene::Aabb};
use wgpu::util::DeviceExt;

/// The engine's HDR colour format (its main pass and, through the
/// renderer's descriptor, the water's offscreen passes).
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The engine's depth: reversed (cleared to 0, tested `Greater`).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Samples per pixel of the engine's main pass.
pub const SAMPLES: u32 = 4;

/// The engine's camera, as engines keep one: a position and two angles.
#[derive(Clone, Copy, Debug)]
pub struct EngineCamera {
    pub position: Vec3,
    /// Radians about +Y; 0 looks along -Z, positive turns left (towards -X).
    pub yaw: f32,
    /// Radians above the horizon.
    pub pitch: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    pub near: f32,
    pub far: f32,
}

impl EngineCamera {
    pub fn forward(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(-sy * cp, sp, -cy * cp)
    }

    /// What the water's `Frame` needs of it.
    pub fn water_camera(&self) -> water_core::Camera {
        water_core::Camera {
            eye: self.position,
            target: self.position + self.forward(),
            fov_y_degrees: self.fov_y.to_degrees(),
            near: self.near,
            far: self.far,
        }
    }
}

/// The engine's directional light and ambient terms (linear HDR).
#[derive(Clone, Copy, Debug)]
pub struct DirectionalLight {
    /// Towards the light.
    pub direction: Vec3,
    pub color: Vec3,
    pub intensity: f32,
    pub sky_ambient: Vec3,
    pub ground_ambient: Vec3,
}

/// Twin of `EngineCamera` in own_views.wgsl: one 256-byte slot per view.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct GpuCamera {
    clip_from_view: [[f32; 4]; 4],
    view_from_world: [[f32; 4]; 4],
    eye: [f32; 4],
    light_direction: [f32; 4],
    light_color: [f32; 4],
    sky_ambient: [f32; 4],
    ground_ambient: [f32; 4],
    _pad: [f32; 12],
}

const CAMERA_SLOT: u64 = std::mem::size_of::<GpuCamera>() as u64;
/// One slot per view: reflection, refraction, main (by `ScenePass::index`).
const VIEWS: usize = 3;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    normal: [f32; 3],
}

/// Per-instance data (vertex buffer 1, step mode `Instance`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct GpuInstance {
    world_from_local: [[f32; 4]; 4],
    /// rgb: albedo; w: pattern (0 plain, 1 checker, 2 bands).
    albedo_pattern: [f32; 4],
}

const INSTANCE_STRIDE: u64 = std::mem::size_of::<GpuInstance>() as u64;

/// Which of the engine's meshes an instance draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mesh {
    /// A unit cube, -0.5..0.5.
    Cube = 0,
    /// A capped cylinder of radius 1 from y = 0 to y = 1.
    Cylinder = 1,
}
const MESHES: [Mesh; 2] = [Mesh::Cube, Mesh::Cylinder];

/// A mesh's range of the shared index buffer, and its local bounds.
#[derive(Clone, Debug)]
struct MeshRange {
    indices: std::ops::Range<u32>,
    base_vertex: i32,
    local: Aabb,
}

/// An instance of a mesh in the world.
#[derive(Clone, Copy, Debug)]
struct Instance {
    mesh: Mesh,
    world_from_local: Mat4,
    albedo: Vec3,
    pattern: f32,
    /// Its world bounds (what culling tests).
    bounds: Aabb,
}

/// What one view drew, for the report line.
#[derive(Clone, Copy, Debug, Default)]
pub struct ViewStats {
    pub drawn: usize,
    pub total: usize,
}

/// What a frame drew: instances per view (`None`: the view did not run).
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameReport {
    pub reflection: Option<ViewStats>,
    pub refraction: Option<ViewStats>,
    pub main: ViewStats,
}

/// The engine's size-dependent targets.
struct Targets {
    size: (u32, u32),
    /// Multisampled HDR colour and depth of the main pass.
    msaa_color: wgpu::TextureView,
    msaa_depth: wgpu::TextureView,
    /// The single-sample HDR texture the main pass resolves into and the
    /// tonemap pass reads.
    resolved: wgpu::TextureView,
    tonemap_group: wgpu::BindGroup,
}

/// The engine.
pub struct Engine {
    pub camera: EngineCamera,
    pub light: DirectionalLight,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    meshes: Vec<MeshRange>,
    instances: Vec<Instance>,
    /// Scene bounds, for the water's `SceneInfo`.
    bounds: Aabb,
    /// `VIEWS` regions of `instances.len()` instances each: each view's
    /// culled instances, grouped by mesh.
    instance_buffer: wgpu::Buffer,
    camera_buffer: wgpu::Buffer,
    camera_group: wgpu::BindGroup,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// (what the pass's targets are, front face) -> pipeline, made on first use.
    pipelines: HashMap<(TargetKey, wgpu::FrontFace), wgpu::RenderPipeline>,
    tonemap_layout: wgpu::BindGroupLayout,
    tonemap: wgpu::RenderPipeline,
    targets: Targets,
    /// Scratch, kept between frames.
    staging: Vec<GpuInstance>,
}

impl Engine {
    /// The engine for an output of `output_format` (the 8-bit texture or
    /// the surface the tonemap pass writes) and `size`.
    pub fn new(device: &wgpu::Device, output_format: wgpu::TextureFormat, size: (u32, u32)) -> Self {
        let (vertices, indices, meshes) = build_meshes(device);
        let instances = scene_instances(&meshes);
        let bounds = instances.iter().fold(Aabb::EMPTY, |acc, i| acc.union(&i.bounds));
        let instance_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("own_views instances"),
            size: INSTANCE_STRIDE * (instances.len() * VIEWS) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("own_views cameras"),
            size: CAMERA_SLOT * VIEWS as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("own_views camera layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(CAMERA_SLOT),
                },
                count: None,
            }],
        });
        let camera_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("own_views cameras"),
            layout: &camera_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &camera_buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(CAMERA_SLOT),
                }),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("own_views mesh layout"),
            bind_group_layouts: &[Some(&camera_layout)],
            immediate_size: 0,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("own_views material"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/examples/own_views.wgsl").into()),
        });

        let tonemap_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("own_views tonemap layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }],
        });
        let tonemap = tonemap_pipeline(device, &tonemap_layout, output_format);
        let targets = Targets::new(device, &tonemap_layout, size);
        let light = DirectionalLight {
            // The water's default sun (`WaterParams::sun_direction`), so the
            // engine's shading and the water's highlight agree.
            direction: Vec3::from(water_core::WaterParams::default().sun_direction).normalize(),
            color: Vec3::new(1.0, 0.93, 0.80),
            intensity: 2.6,
            sky_ambient: Vec3::new(0.30, 0.38, 0.50),
            ground_ambient: Vec3::new(0.16, 0.14, 0.12),
        };
        Self {
            camera: default_camera(),
            light,
            vertices,
            indices,
            meshes,
            staging: Vec::with_capacity(instances.len()),
            instances,
            bounds,
            instance_buffer,
            camera_buffer,
            camera_group,
            pipeline_layout,
            module,
            pipelines: HashMap::new(),
            tonemap_layout,
            tonemap,
            targets,
        }
    }

    /// The bounds of everything the engine draws.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Resizes the engine's own targets (the renderer resizes its own).
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if size != self.targets.size {
            self.targets = Targets::new(device, &self.tonemap_layout, size);
        }
    }

    /// The pipeline for a view's targets and winding, made the first time.
    fn ensure_pipeline(&mut self, device: &wgpu::Device, key: TargetKey, front: wgpu::FrontFace) {
        if self.pipelines.contains_key(&(key, front)) {
            return;
        }
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let instance_attributes = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4
        ];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("own_views mesh pipeline"),
            layout: Some(&self.pipeline_layout),
            vertex: wgpu::VertexState {
                module: &self.module,
                entry_point: Some("vs_mesh"),
                compilation_options: Default::default(),
                buffers: &[
                    Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &attributes,
                    }),
                    Some(wgpu::VertexBufferLayout {
                        array_stride: INSTANCE_STRIDE,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: &instance_attributes,
                    }),
                ],
            },
            primitive: wgpu::PrimitiveState {
                front_face: front,
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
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
                module: &self.module,
                entry_point: Some("fs_mesh"),
                compilation_options: Default::default(),
                targets: &[Some(key.color_format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        self.pipelines.insert((key, front), pipeline);
    }

    /// Writes a view's camera slot and its culled instances; returns the
    /// instance ranges to draw per mesh (absolute instance indices).
    fn prepare_view(
        &mut self,
        queue: &wgpu::Queue,
        slot: usize,
        v: &PassView<'_>,
    ) -> ([std::ops::Range<u32>; 2], ViewStats) {
        let light = &self.light;
        let gpu = GpuCamera {
            clip_from_view: v.clip_from_view.to_cols_array_2d(),
            view_from_world: v.view_from_world.to_cols_array_2d(),
            eye: v.eye.extend(1.0).to_array(),
            light_direction: light.direction.extend(0.0).to_array(),
            light_color: (light.color * light.intensity).extend(1.0).to_array(),
            sky_ambient: light.sky_ambient.extend(1.0).to_array(),
            ground_ambient: light.ground_ambient.extend(1.0).to_array(),
            _pad: [0.0; 12],
        };
        queue.write_buffer(&self.camera_buffer, slot as u64 * CAMERA_SLOT, bytemuck::bytes_of(&gpu));

        // The engine's own culling: the side of the water this view keeps
        // (`clip_plane`: everything for the main view), then the frustum of
        // its matrices (with the oblique projection, the near plane is the
        // water plane itself, so this culls by side too).
        let clip_from_world = v.clip_from_view * v.view_from_world;
        let base = slot * self.instances.len();
        let mut ranges: [std::ops::Range<u32>; 2] = [0..0, 0..0];
        self.staging.clear();
        for mesh in MESHES {
            let start = (base + self.staging.len()) as u32;
            for i in self.instances.iter().filter(|i| i.mesh == mesh) {
                if !reaches_positive_side(v.clip_plane, &i.bounds) || !in_frustum(&clip_from_world, &i.bounds) {
                    continue;
                }
                self.staging.push(GpuInstance {
                    world_from_local: i.world_from_local.to_cols_array_2d(),
                    albedo_pattern: i.albedo.extend(i.pattern).to_array(),
                });
            }
            ranges[mesh as usize] = start..(base + self.staging.len()) as u32;
        }
        if !self.staging.is_empty() {
            queue.write_buffer(
                &self.instance_buffer,
                base as u64 * INSTANCE_STRIDE,
                bytemuck::cast_slice(&self.staging),
            );
        }
        let stats = ViewStats {
            drawn: self.staging.len(),
            total: self.instances.len(),
        };
        (ranges, stats)
    }

    /// Records one view's draws into a pass whose targets match `v`.
    fn draw_view(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        slot: usize,
        v: &PassView<'_>,
        ranges: &[std::ops::Range<u32>; 2],
    ) {
        let Some(pipeline) = self
            .pipelines
            .get(&(v.target_key(), v.front_face(wgpu::FrontFace::Ccw)))
        else {
            return;
        };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.camera_group, &[(slot as u64 * CAMERA_SLOT) as u32]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_vertex_buffer(1, self.instance_buffer.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        for mesh in MESHES {
            let range = &ranges[mesh as usize];
            if !range.is_empty() {
                let m = &self.meshes[mesh as usize];
                pass.draw_indexed(m.indices.clone(), m.base_vertex, range.clone());
            }
        }
    }

    /// One frame of the engine's graph, after `renderer.prepare`:
    /// reflection and refraction (the engine's views of water-core's
    /// offscreen passes), the main pass (HDR, MSAA, reversed depth) with the
    /// water and the sky, the tonemap into `output`. Submits.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        renderer: &WaterRenderer,
        output: &wgpu::TextureView,
    ) -> FrameReport {
        let mut report = FrameReport::default();

        // Graph setup: every view of the frame gets its pipeline, its camera
        // slot and its culled instances, written before the submit.
        let offscreen: Vec<ScenePass> = renderer.offscreen_passes().collect();
        let mut offscreen_draws = Vec::with_capacity(offscreen.len());
        for &pass in &offscreen {
            let v = renderer.pass_view(pass);
            self.ensure_pipeline(device, v.target_key(), v.front_face(wgpu::FrontFace::Ccw));
            let (ranges, stats) = self.prepare_view(queue, pass.index(), &v);
            match pass {
                ScenePass::Reflection => report.reflection = Some(stats),
                _ => report.refraction = Some(stats),
            }
            offscreen_draws.push((pass, ranges));
        }
        // The main camera: the very matrices the water is drawn with, so the
        // water's depth and the engine's agree.
        let main = renderer.main_view();
        debug_assert_eq!(main.sample_count, SAMPLES);
        self.ensure_pipeline(device, main.target_key(), main.front_face(wgpu::FrontFace::Ccw));
        let (main_ranges, main_stats) = self.prepare_view(queue, ScenePass::Main.index(), &main);
        report.main = main_stats;

        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("own_views frame"),
        });
        // Nodes 1 and 2: the engine's own passes on water-core's offscreen
        // targets (`begin_offscreen_pass` would begin the same pass for us).
        for (pass, ranges) in &offscreen_draws {
            let (Some(target), v) = (renderer.offscreen_target(*pass), renderer.pass_view(*pass)) else {
                continue;
            };
            let mut rpass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(if *pass == ScenePass::Reflection {
                    "own_views reflection"
                } else {
                    "own_views refraction"
                }),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target.color,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(target.clear_color),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: target.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(target.clear_depth),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.draw_view(&mut rpass, pass.index(), &v, ranges);
            renderer.draw_offscreen_sky(&mut rpass, *pass);
        }
        // Node 3: the main pass, multisampled HDR resolved into one sample.
        {
            let mut rpass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("own_views main"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.targets.msaa_color,
                    depth_slice: None,
                    resolve_target: Some(&self.targets.resolved),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Discard,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.targets.msaa_depth,
                    depth_ops: Some(wgpu::Operations {
                        // Reversed depth: the far plane is 0.
                        load: wgpu::LoadOp::Clear(0.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            // Opaque objects, then the water tested against them (writing
            // depth), then the sky where nothing was drawn.
            self.draw_view(&mut rpass, ScenePass::Main.index(), &main, &main_ranges);
            renderer.draw_water(&mut rpass);
            renderer.draw_sky(&mut rpass);
        }
        // Node 4: tonemap the resolved HDR into the output.
        {
            let mut rpass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("own_views tonemap"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: output,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            rpass.set_pipeline(&self.tonemap);
            rpass.set_bind_group(0, &self.targets.tonemap_group, &[]);
            rpass.draw(0..3, 0..1);
        }
        queue.submit([encoder.finish()]);
        report
    }
}

impl Targets {
    fn new(device: &wgpu::Device, tonemap_layout: &wgpu::BindGroupLayout, size: (u32, u32)) -> Self {
        let texture = |label: &str, format, samples, usage| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size.0,
                        height: size.1,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let msaa_color = texture("own_views hdr msaa", HDR_FORMAT, SAMPLES, attach);
        let msaa_depth = texture("own_views depth msaa", DEPTH_FORMAT, SAMPLES, attach);
        let resolved = texture(
            "own_views hdr resolved",
            HDR_FORMAT,
            1,
            attach | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let tonemap_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("own_views tonemap input"),
            layout: tonemap_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&resolved),
            }],
        });
        Self {
            size,
            msaa_color,
            msaa_depth,
            resolved,
            tonemap_group,
        }
    }
}

fn tonemap_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("own_views tonemap"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/examples/own_views_tonemap.wgsl").into()),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("own_views tonemap layout"),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    // A plain (non-sRGB) output, e.g. a `Bgra8Unorm` swapchain: the shader encodes.
    let constants = [
        ("ENCODE_SRGB", f64::from(u8::from(!format.is_srgb()))),
        ("EXPOSURE", 1.0),
    ];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("own_views tonemap"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_tonemap"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_tonemap"),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants: &constants,
                ..Default::default()
            },
            targets: &[Some(format.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Whether any point of the box has `dot(plane, (p, 1)) >= 0`.
fn reaches_positive_side(plane: Vec4, b: &Aabb) -> bool {
    let p = Vec3::new(
        if plane.x >= 0.0 { b.max.x } else { b.min.x },
        if plane.y >= 0.0 { b.max.y } else { b.min.y },
        if plane.z >= 0.0 { b.max.z } else { b.min.z },
    );
    plane.dot(p.extend(1.0)) >= 0.0
}

/// False only when the box is certainly outside the clip volume
/// (-w..w, -w..w, 0..w: forward or reversed depth alike).
fn in_frustum(clip_from_world: &Mat4, b: &Aabb) -> bool {
    let corners = b.corners().map(|c| *clip_from_world * c.extend(1.0));
    let outside = |f: &dyn Fn(&Vec4) -> bool| corners.iter().all(f);
    !(outside(&|p| p.x < -p.w)
        || outside(&|p| p.x > p.w)
        || outside(&|p| p.y < -p.w)
        || outside(&|p| p.y > p.w)
        || outside(&|p| p.z < 0.0)
        || outside(&|p| p.z > p.w))
}

fn default_camera() -> EngineCamera {
    EngineCamera {
        position: Vec3::new(9.0, 4.6, 15.0),
        yaw: 0.42,
        pitch: -0.19,
        fov_y: 52f32.to_radians(),
        near: 0.1,
        far: 500.0,
    }
}

/// The engine's meshes in one vertex and one index buffer.
fn build_meshes(device: &wgpu::Device) -> (wgpu::Buffer, wgpu::Buffer, Vec<MeshRange>) {
    let mut vertices: Vec<Vertex> = Vec::new();
    let mut indices: Vec<u32> = Vec::new();
    let mut meshes = Vec::new();
    for mesh in MESHES {
        let (base, first) = (vertices.len(), indices.len() as u32);
        let mut add = |p: Vec3, n: Vec3| {
            vertices.push(Vertex {
                position: p.to_array(),
                normal: n.to_array(),
            });
            (vertices.len() - 1 - base) as u32
        };
        let local = match mesh {
            Mesh::Cube => {
                // Counter-clockwise seen from outside (back faces are culled).
                for axis in 0..3 {
                    for sign in [-1.0f32, 1.0] {
                        let mut n = Vec3::ZERO;
                        n[axis] = sign;
                        let (mut u, mut v) = (Vec3::ZERO, Vec3::ZERO);
                        u[(axis + 1) % 3] = 0.5;
                        v[(axis + 2) % 3] = 0.5;
                        let c = n * 0.5;
                        let q = [c - u - v, c + u - v, c + u + v, c - u + v].map(|p| add(p, n));
                        if sign > 0.0 {
                            indices.extend_from_slice(&[q[0], q[1], q[2], q[0], q[2], q[3]]);
                        } else {
                            indices.extend_from_slice(&[q[0], q[2], q[1], q[0], q[3], q[2]]);
                        }
                    }
                }
                Aabb::new(Vec3::splat(-0.5), Vec3::splat(0.5))
            }
            Mesh::Cylinder => {
                let sides = 24u32;
                let ring = |s: u32| {
                    let a = std::f32::consts::TAU * s as f32 / sides as f32;
                    Vec3::new(a.cos(), 0.0, a.sin())
                };
                // The side, counter-clockwise seen from outside.
                let mut side = 0;
                for s in 0..=sides {
                    let n = ring(s);
                    let bottom = add(n, n);
                    add(n + Vec3::Y, n);
                    if s == 0 {
                        side = bottom;
                    }
                }
                for s in 0..sides {
                    let a = side + 2 * s;
                    let (top, next, next_top) = (a + 1, a + 2, a + 3);
                    indices.extend_from_slice(&[a, top, next, next, top, next_top]);
                }
                // The caps.
                for (y, n) in [(0.0, Vec3::NEG_Y), (1.0, Vec3::Y)] {
                    let centre = add(Vec3::Y * y, n);
                    let first_ring = centre + 1;
                    for s in 0..=sides {
                        add(ring(s) + Vec3::Y * y, n);
                    }
                    for s in 0..sides {
                        let (a, b) = (first_ring + s, first_ring + s + 1);
                        if n.y > 0.0 {
                            indices.extend_from_slice(&[centre, b, a]);
                        } else {
                            indices.extend_from_slice(&[centre, a, b]);
                        }
                    }
                }
                Aabb::new(Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 1.0, 1.0))
            }
        };
        meshes.push(MeshRange {
            indices: first..indices.len() as u32,
            base_vertex: base as i32,
            local,
        });
    }
    let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("own_views vertices"),
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("own_views indices"),
        contents: bytemuck::cast_slice(&indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    (vertex_buffer, index_buffer, meshes)
}

/// The engine's level: a checkered sea floor 2.5 m under the water, a gate
/// of two striped pillars through the waterline with a beam across their
/// tops, mooring posts, a pedestal carrying a crate above the water, and an
/// orange box on the floor below it.
fn scene_instances(meshes: &[MeshRange]) -> Vec<Instance> {
    const FLOOR: f32 = -2.5;
    let mut out = Vec::new();
    let mut push = |mesh: Mesh, world_from_local: Mat4, albedo: [f32; 3], pattern: f32| {
        let local = meshes[mesh as usize].local;
        let mut bounds = Aabb::EMPTY;
        for c in local.corners() {
            bounds.include(world_from_local.transform_point3(c));
        }
        out.push(Instance {
            mesh,
            world_from_local,
            albedo: Vec3::from(albedo),
            pattern,
            bounds,
        });
    };
    let cube = |centre: Vec3, size: Vec3, yaw: f32| {
        Mat4::from_scale_rotation_translation(size, Quat::from_rotation_y(yaw), centre)
    };
    let post = |x: f32, z: f32, radius: f32, top: f32| {
        Mat4::from_scale_rotation_translation(
            Vec3::new(radius, top - FLOOR, radius),
            Quat::IDENTITY,
            Vec3::new(x, FLOOR, z),
        )
    };
    // The sea floor: below the water only (the reflection never draws it).
    push(
        Mesh::Cube,
        cube(Vec3::new(0.0, FLOOR - 0.5, -20.0), Vec3::new(240.0, 1.0, 240.0), 0.0),
        [0.55, 0.50, 0.38],
        1.0,
    );
    // The gate: two striped pillars and a beam (above the water only).
    push(Mesh::Cylinder, post(-4.0, -12.0, 0.7, 6.0), [0.92, 0.90, 0.86], 2.0);
    push(Mesh::Cylinder, post(4.0, -12.0, 0.7, 6.0), [0.92, 0.90, 0.86], 2.0);
    push(
        Mesh::Cube,
        cube(Vec3::new(0.0, 6.45, -12.0), Vec3::new(10.5, 0.9, 1.4), 0.0),
        [0.70, 0.12, 0.08],
        0.0,
    );
    // Mooring posts.
    for (i, (x, z)) in [(7.0, -4.0), (8.5, -8.0), (10.0, -12.0), (11.5, -16.0)]
        .into_iter()
        .enumerate()
    {
        push(
            Mesh::Cylinder,
            post(x, z, 0.28, 1.4 + 0.3 * i as f32),
            [0.42, 0.30, 0.20],
            0.0,
        );
    }
    // A pedestal through the waterline and a crate on it (above the water only).
    push(Mesh::Cylinder, post(-7.0, -4.0, 1.3, 0.8), [0.55, 0.55, 0.58], 0.0);
    push(
        Mesh::Cube,
        cube(Vec3::new(-7.0, 1.7, -4.0), Vec3::splat(1.8), 0.6),
        [0.80, 0.55, 0.25],
        0.0,
    );
    // A box on the sea floor, below the water only (the reflection never draws it).
    push(
        Mesh::Cube,
        cube(Vec3::new(0.5, FLOOR + 1.0, 6.5), Vec3::new(2.4, 2.0, 2.4), 0.4),
        [1.0, 0.45, 0.08],
        0.0,
    );
    out
}
