//! The app's own scene: its vertex format, meshes, material (WGSL in
//! `shaders/examples/own_scene.wgsl`), pipelines and per-object uniforms.
//! water-core knows none of it: it calls `draw` once per pass with the
//! pass's view.

use glam::{Mat4, Quat, Vec3};
use water_core::{ClipSupport, FrameViews, PassView, SceneDrawer, low_level::WaterRenderer};
use wgpu::util::DeviceExt;

/// The app's vertex: 36 bytes, nothing like water-core's own.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct AppVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub color: [f32; 3],
}

/// Per-object uniform (twin of `Object` in own_scene.wgsl), one 256-byte slot each.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct GpuObject {
    world_from_local: [[f32; 4]; 4],
    tint_pattern: [f32; 4],
    _pad: [f32; 44],
}

/// An indexed mesh in the app's buffers.
#[derive(Default)]
struct MeshBuilder {
    vertices: Vec<AppVertex>,
    indices: Vec<u32>,
}

impl MeshBuilder {
    fn add(&mut self, position: Vec3, normal: Vec3, color: [f32; 3]) -> u32 {
        self.vertices.push(AppVertex {
            position: position.to_array(),
            normal: normal.normalize_or(Vec3::Y).to_array(),
            color,
        });
        self.vertices.len() as u32 - 1
    }

    /// A grid of `n` x `n` cells over `size` metres, heights and colours from functions.
    fn terrain(&mut self, size: f32, n: u32, height: impl Fn(f32, f32) -> f32, color: impl Fn(f32) -> [f32; 3]) {
        let base = self.vertices.len() as u32;
        let step = size / n as f32;
        for j in 0..=n {
            for i in 0..=n {
                let (x, z) = (-size / 2.0 + i as f32 * step, -size / 2.0 + j as f32 * step);
                let y = height(x, z);
                let dx = height(x + 0.5, z) - height(x - 0.5, z);
                let dz = height(x, z + 0.5) - height(x, z - 0.5);
                self.add(Vec3::new(x, y, z), Vec3::new(-dx, 1.0, -dz), color(y));
            }
        }
        for j in 0..n {
            for i in 0..n {
                let a = base + j * (n + 1) + i;
                let (b, c, d) = (a + 1, a + n + 1, a + n + 2);
                self.indices.extend_from_slice(&[a, c, b, b, c, d]);
            }
        }
    }

    /// A closed cylinder along y, colour by height (for stripes).
    fn cylinder(&mut self, radius: f32, y0: f32, y1: f32, sides: u32, color: impl Fn(f32) -> [f32; 3]) {
        let rings = 12;
        let base = self.vertices.len() as u32;
        for r in 0..=rings {
            let y = y0 + (y1 - y0) * r as f32 / rings as f32;
            for s in 0..=sides {
                let a = std::f32::consts::TAU * s as f32 / sides as f32;
                let n = Vec3::new(a.cos(), 0.0, a.sin());
                self.add(n * radius + Vec3::Y * y, n, color(y));
            }
        }
        for r in 0..rings {
            for s in 0..sides {
                let a = base + r * (sides + 1) + s;
                let (b, c, d) = (a + 1, a + sides + 1, a + sides + 2);
                self.indices.extend_from_slice(&[a, c, b, b, c, d]);
            }
        }
        // A cone for a roof.
        let tip = self.add(Vec3::Y * (y1 + radius * 1.4), Vec3::Y, [0.25, 0.25, 0.28]);
        let ring = self.vertices.len() as u32;
        for s in 0..=sides {
            let a = std::f32::consts::TAU * s as f32 / sides as f32;
            let d = Vec3::new(a.cos(), 0.0, a.sin());
            self.add(d * radius * 1.3 + Vec3::Y * y1, d + Vec3::Y, [0.25, 0.25, 0.28]);
        }
        for s in 0..sides {
            self.indices.extend_from_slice(&[tip, ring + s + 1, ring + s]);
        }
    }

    /// A low-poly ball: an icosahedron, each face split in four.
    fn ball(&mut self, radius: f32, color: [f32; 3]) {
        let t = (1.0 + 5f32.sqrt()) / 2.0;
        let p = [
            [-1.0, t, 0.0],
            [1.0, t, 0.0],
            [-1.0, -t, 0.0],
            [1.0, -t, 0.0],
            [0.0, -1.0, t],
            [0.0, 1.0, t],
            [0.0, -1.0, -t],
            [0.0, 1.0, -t],
            [t, 0.0, -1.0],
            [t, 0.0, 1.0],
            [-t, 0.0, -1.0],
            [-t, 0.0, 1.0],
        ]
        .map(|v| Vec3::from(v).normalize());
        let faces = [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for [a, b, c] in faces {
            let (a, b, c) = (p[a], p[b], p[c]);
            let (ab, bc, ca) = ((a + b).normalize(), (b + c).normalize(), (c + a).normalize());
            for tri in [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]] {
                // Flat-shaded facets: each triangle its own outward normal.
                let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
                let n = if n.dot(tri[0]) < 0.0 { -n } else { n };
                for v in tri {
                    let i = self.add(v * radius, n, color);
                    self.indices.push(i);
                }
            }
        }
    }

    /// A closed box, counter-clockwise seen from outside (for back-face culling).
    fn cuboid(&mut self, half: Vec3, color: [f32; 3]) {
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let mut n = Vec3::ZERO;
                n[axis] = sign;
                let (u, v) = {
                    let mut u = Vec3::ZERO;
                    let mut v = Vec3::ZERO;
                    u[(axis + 1) % 3] = 1.0;
                    v[(axis + 2) % 3] = 1.0;
                    (u, v)
                };
                let c = n * half;
                let (du, dv) = (u * half, v * half);
                let corners = [c - du - dv, c + du - dv, c + du + dv, c - du + dv];
                let first = self.vertices.len() as u32;
                for p in corners {
                    self.add(p, n, color);
                }
                // u x v = n for the positive face: counter-clockwise from outside.
                if sign > 0.0 {
                    self.indices
                        .extend_from_slice(&[first, first + 1, first + 2, first, first + 2, first + 3]);
                } else {
                    self.indices
                        .extend_from_slice(&[first, first + 2, first + 1, first, first + 3, first + 2]);
                }
            }
        }
    }
}

/// One object: a range of the index buffer, its uniform slot, how it is drawn.
struct Object {
    indices: std::ops::Range<u32>,
    /// One-sided: back faces culled (the winding matters, also in the mirror).
    culled: bool,
    world_from_local: Mat4,
    tint_pattern: [f32; 4],
    /// Floats: placed each frame where its floater is (`floaters`, in order).
    floating: bool,
}

/// The app's scene: a sandy island in a bay, a striped lighthouse and rocks
/// through the waterline, a buoy and a crate that float on the waves (the
/// crate drawn one-sided with back faces culled).
pub struct OwnScene {
    /// Where the buoy and the crate float this frame (their floaters are
    /// the water's: [`OwnScene::floaters`], placed with [`OwnScene::place`]).
    poses: Vec<water_core::interact::Pose>,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    objects: Vec<Object>,
    object_buffer: wgpu::Buffer,
    object_group: wgpu::BindGroup,
    /// (colour format, front face, culled) -> pipeline, built once.
    pipelines: Vec<((wgpu::TextureFormat, wgpu::FrontFace, bool), wgpu::RenderPipeline)>,
    /// Scratch for the per-frame uniform write, kept to avoid allocating.
    staging: Vec<GpuObject>,
}

const SLOT: u64 = std::mem::size_of::<GpuObject>() as u64;

impl OwnScene {
    /// Builds the meshes and the pipelines for every target the renderer
    /// will hand over (its offscreen formats and the app's output format).
    pub fn new(device: &wgpu::Device, renderer: &WaterRenderer) -> Self {
        let mut mesh = MeshBuilder::default();
        let mut objects = Vec::new();
        let mut push = |mesh: &mut MeshBuilder,
                        build: &dyn Fn(&mut MeshBuilder),
                        culled: bool,
                        world_from_local: Mat4,
                        tint_pattern: [f32; 4],
                        floating: bool| {
            let start = mesh.indices.len() as u32;
            build(mesh);
            objects.push(Object {
                indices: start..mesh.indices.len() as u32,
                culled,
                world_from_local,
                tint_pattern,
                floating,
            });
        };
        let island = |x: f32, z: f32| {
            let d = ((x - 10.0).powi(2) + (z + 14.0).powi(2)).sqrt();
            -5.0 + 7.5 * (-(d / 16.0).powi(2)).exp() + 0.6 * (x * 0.21).sin() * (z * 0.17).cos()
        };
        let sand = |y: f32| {
            let wet = [0.55, 0.48, 0.34];
            let dry = [0.86, 0.78, 0.56];
            let grass = [0.36, 0.55, 0.22];
            let t = ((y + 0.5) / 1.5).clamp(0.0, 1.0);
            let c = [0, 1, 2].map(|i| wet[i] + (dry[i] - wet[i]) * t);
            let g = ((y - 1.2) / 0.8).clamp(0.0, 1.0);
            [0, 1, 2].map(|i| c[i] + (grass[i] - c[i]) * g)
        };
        push(
            &mut mesh,
            &|m| m.terrain(160.0, 96, island, sand),
            false,
            Mat4::IDENTITY,
            [1.0, 1.0, 1.0, 0.0],
            false,
        );
        let stripes = |y: f32| {
            if (y / 1.5).floor() as i32 % 2 == 0 {
                [0.85, 0.12, 0.1]
            } else {
                [0.95, 0.95, 0.92]
            }
        };
        push(
            &mut mesh,
            &|m| m.cylinder(1.1, -5.0, 9.0, 20, stripes),
            false,
            Mat4::from_translation(Vec3::new(-8.0, 0.0, -18.0)),
            [1.0, 1.0, 1.0, 0.0],
            false,
        );
        for (x, z, r) in [(-3.0, -8.0, 1.6), (4.0, -4.0, 1.0), (-14.0, -10.0, 2.2)] {
            push(
                &mut mesh,
                &|m| m.ball(1.0, [0.45, 0.44, 0.42]),
                false,
                Mat4::from_scale_rotation_translation(Vec3::splat(r), Quat::from_rotation_y(x), Vec3::new(x, -0.3, z)),
                [1.0; 4],
                false,
            );
        }
        // The buoy: a ball 1.4 m across, floating.
        push(
            &mut mesh,
            &|m| m.ball(0.7, [1.0, 0.42, 0.05]),
            false,
            Mat4::IDENTITY,
            [1.0, 1.0, 1.0, 0.0],
            true,
        );
        // The crate: one-sided, checkered, floating.
        push(
            &mut mesh,
            &|m| m.cuboid(Vec3::new(1.2, 1.0, 1.2), [0.62, 0.42, 0.22]),
            true,
            Mat4::from_rotation_translation(Quat::from_rotation_y(0.5), Vec3::new(3.5, 0.2, 2.0)),
            [1.0, 1.0, 1.0, 1.0],
            false,
        );

        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("own_scene vertices"),
            contents: bytemuck::cast_slice(&mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("own_scene indices"),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let object_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("own_scene objects"),
            size: SLOT * objects.len() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let object_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("own_scene object layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(SLOT),
                },
                count: None,
            }],
        });
        let object_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("own_scene objects"),
            layout: &object_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &object_buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(SLOT),
                }),
            }],
        });

        // The material: water-core's view module in front of our own WGSL.
        let source = format!(
            "{}\n{}",
            water_core::shaders::WATER_VIEW,
            include_str!("../../shaders/examples/own_scene.wgsl")
        );
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("own_scene material"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        // Group 0: the pass's view, from water-core; group 1: our objects.
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("own_scene layout"),
            bind_group_layouts: &[Some(renderer.view_layout()), Some(&object_layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3];
        let (offscreen, offscreen_depth) = renderer.offscreen_formats();
        let mut pipelines = Vec::new();
        for (format, depth) in [
            (offscreen, offscreen_depth),
            (renderer.output_format(), renderer.depth_format()),
        ] {
            // The reflection mirrors the winding: a culled mesh needs both front faces.
            for front in [wgpu::FrontFace::Ccw, wgpu::FrontFace::Cw] {
                for culled in [false, true] {
                    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some("own_scene pipeline"),
                        layout: Some(&layout),
                        vertex: wgpu::VertexState {
                            module: &module,
                            entry_point: Some("vs"),
                            compilation_options: Default::default(),
                            buffers: &[Some(wgpu::VertexBufferLayout {
                                array_stride: std::mem::size_of::<AppVertex>() as u64,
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
                            depth_compare: Some(renderer.depth_convention().compare()),
                            stencil: Default::default(),
                            bias: Default::default(),
                        }),
                        multisample: Default::default(),
                        fragment: Some(wgpu::FragmentState {
                            module: &module,
                            entry_point: Some("fs"),
                            compilation_options: Default::default(),
                            targets: &[Some(format.into())],
                        }),
                        multiview_mask: None,
                        cache: None,
                    });
                    pipelines.push(((format, front, culled), pipeline));
                }
            }
        }
        let staging = vec![bytemuck::Zeroable::zeroed(); objects.len()];
        Self {
            poses: Vec::new(),
            vertices,
            indices,
            objects,
            object_buffer,
            object_group,
            pipelines,
            staging,
        }
    }

    /// The floating objects' floaters, in order: the buoy a third as dense
    /// as water, the crate 0.45 (its 2 m height 0.9 m under).
    pub fn floaters() -> [(water_core::interact::FloaterDesc, water_core::interact::Pose); 2] {
        use water_core::interact::{FloaterDesc, Hull, Pose};
        let ball = FloaterDesc {
            hull: Hull::Sphere { radius: 0.7 },
            ..FloaterDesc::cube(Vec3::splat(1.4), 0.33)
        };
        let turned = Quat::from_rotation_y(0.5);
        let crate_pose = Pose {
            position: Vec3::new(3.5, 0.1, 2.0),
            orientation: turned,
        };
        [
            (ball, Pose::at(Vec3::new(-5.0, 0.0, 3.0))),
            (FloaterDesc::cube(Vec3::new(2.4, 2.0, 2.4), 0.45), crate_pose),
        ]
    }

    /// Places the floating objects where the water's floaters are.
    pub fn place(&mut self, floaters: &[water_core::interact::Floater]) {
        self.poses.clear();
        self.poses.extend(floaters.iter().map(|f| f.pose()));
    }

    fn pipeline(
        &self,
        format: wgpu::TextureFormat,
        front: wgpu::FrontFace,
        culled: bool,
    ) -> Option<&wgpu::RenderPipeline> {
        self.pipelines
            .iter()
            .find(|(k, _)| *k == (format, front, culled))
            .map(|(_, p)| p)
    }
}

impl SceneDrawer for OwnScene {
    /// Our shaders only multiply by `clip_from_world`: oblique clipping
    /// cuts them at the water with nothing else to do.
    fn clip_support(&self) -> ClipSupport {
        ClipSupport::OBLIQUE_ONLY
    }

    /// Once per frame: the floating objects where they were placed, every
    /// object's uniform written.
    fn prepare(&mut self, _device: &wgpu::Device, queue: &wgpu::Queue, _frame: &FrameViews<'_>) {
        let mut poses = self.poses.iter();
        for (slot, o) in self.staging.iter_mut().zip(&self.objects) {
            let world = match (o.floating, o.floating.then(|| poses.next()).flatten()) {
                (true, Some(p)) => Mat4::from_rotation_translation(p.orientation, p.position),
                _ => o.world_from_local,
            };
            slot.world_from_local = world.to_cols_array_2d();
            slot.tint_pattern = o.tint_pattern;
        }
        queue.write_buffer(&self.object_buffer, 0, bytemuck::cast_slice(&self.staging));
    }

    /// Every pass: the reflection (mirrored winding), the refraction and our main pass.
    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, view: &PassView<'_>) {
        pass.set_bind_group(0, view.bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        let front = view.front_face(wgpu::FrontFace::Ccw);
        for (i, o) in self.objects.iter().enumerate() {
            let Some(pipeline) = self.pipeline(view.color_format, front, o.culled) else {
                continue;
            };
            pass.set_pipeline(pipeline);
            pass.set_bind_group(1, &self.object_group, &[(i as u64 * SLOT) as u32]);
            pass.draw_indexed(o.indices.clone(), 0, 0..1);
        }
    }
}
