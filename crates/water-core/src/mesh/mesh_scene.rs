//! The crate's own scene: a [`Scene`] (the built-in terrain, an OBJ or a
//! glTF model) uploaded to the GPU and drawn through the same interface an
//! app's scene uses ([`SceneDrawer`]). It owns what the water technique
//! does not know about: chunks, culling per pass, levels of detail chosen
//! per chunk and pass from their projected error, materials and its own
//! pipelines.

use crate::error::RenderError;
use crate::gpu::gpu_types::GpuMeshShading;
use crate::gpu::gpu_util::{buffer_binding, sampler_entry, texture_entry, texture_from_image, uniform_entry};
use crate::mesh::lod::{ChunkLevels, LOD_LEVELS, level_for};
use crate::mesh::mesh_pipelines::{MeshPipelines, PipelineKey, SceneVariant};
use crate::mesh::scene::{Chunk, Scene, WrapMode};
use crate::technique::bounds::Aabb;
use crate::technique::culling::{Frustum, reaches_positive_side};
use crate::technique::params::WaterExtent;
use crate::technique::stats::PassStats;
use crate::technique::view::{ClipMethod, ClipSupport, FrameViews, PassView, SceneDrawer, ScenePass};
use glam::{Mat4, Vec3, Vec4};
use wgpu::util::DeviceExt;

/// Switches for the mesh scene's optimisations, so benchmarks and tests can
/// compare a frame with and without each. None changes the picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshTuning {
    /// Draw only the chunks each pass can see (its frustum, its side of the plane). Default on.
    pub cull_chunks: bool,
    /// Draw each pass's chunks nearest first, so hidden terrain fails the
    /// depth test before it is shaded. Default off: it splits the draw calls
    /// that adjacent chunks otherwise share, and bought nothing measurable
    /// on lavapipe; try it on a GPU with early depth rejection and overdraw.
    pub front_to_back: bool,
    /// Compile caustics out of the passes that cannot show them. Default on.
    pub specialize_shaders: bool,
}

impl Default for MeshTuning {
    fn default() -> Self {
        Self {
            cull_chunks: true,
            front_to_back: false,
            specialize_shaders: true,
        }
    }
}

/// Checks that a scene's buffers fit the device.
pub fn check_scene(device: &wgpu::Device, scene: &Scene) -> Result<(), RenderError> {
    let limit = device.limits().max_buffer_size;
    let vertex_bytes = std::mem::size_of_val(scene.vertices.as_slice()) as u64;
    let index_bytes = ((scene.indices.len() + scene.lods.indices.len()) * std::mem::size_of::<u32>()) as u64;
    if scene.indices.is_empty() || scene.vertices.is_empty() {
        return Err(RenderError::EmptyScene);
    }
    for (what, bytes) in [("vertices", vertex_bytes), ("indices", index_bytes)] {
        if bytes > limit {
            return Err(RenderError::SceneTooLarge { what, bytes, limit });
        }
    }
    Ok(())
}

/// The share of the error budget a chunk gets where the pass's clip plane
/// cuts it: the waterline is a contour of the terrain, and an error of e in
/// height moves it sideways by e / slope, more than e on a gentle beach.
pub const SHORE_BUDGET: f32 = 0.5;

/// Whether a horizontal clip plane passes through the box.
fn crosses_plane(plane: glam::Vec4, b: &Aabb) -> bool {
    reaches_positive_side(plane, b) && reaches_positive_side(-plane, b)
}

/// One visible chunk of a pass and the level it is drawn at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Visible {
    chunk: u32,
    level: u8,
}

/// One draw call: consecutive visible chunks whose index ranges touch and
/// whose material is the same are drawn together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct DrawRun {
    material: u32,
    first: u32,
    count: u32,
}

/// A scene uploaded to the GPU, drawn into the water's passes.
pub struct MeshScene {
    vertex_buffer: wgpu::Buffer,
    index_buffer: wgpu::Buffer,
    chunks: Vec<Chunk>,
    levels: Vec<ChunkLevels>,
    materials: Vec<wgpu::BindGroup>,
    shading: wgpu::Buffer,
    pipelines: MeshPipelines,
    bounds: Aabb,
    auto_extent: WaterExtent,
    tuning: MeshTuning,
    /// Per pass (by [`ScenePass::index`]): the visible chunks and the shader variant.
    visible: [Vec<Visible>; 4],
    variants: [SceneVariant; 4],
    revision: u64,
    /// Where the model is drawn, when it floats (`set_pose`).
    world_from_model: Option<Mat4>,
}

/// Each mesh scene's own revision, so the simulation knows a new one.
static NEXT_REVISION: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

fn address_mode(w: WrapMode) -> wgpu::AddressMode {
    match w {
        WrapMode::Repeat => wgpu::AddressMode::Repeat,
        WrapMode::ClampToEdge => wgpu::AddressMode::ClampToEdge,
        WrapMode::MirrorRepeat => wgpu::AddressMode::MirrorRepeat,
    }
}

impl MeshScene {
    /// Uploads `scene` for `renderer` (its view and simulation layouts).
    /// Textures larger than the device allows are downscaled.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        renderer: &crate::renderer::WaterRenderer,
        scene: &Scene,
    ) -> Result<Self, RenderError> {
        check_scene(device, scene)?;
        let indices = crate::mesh::lod::concatenated(&scene.indices, &scene.lods);
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("water::mesh vertices"),
            contents: bytemuck::cast_slice(&scene.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("water::mesh indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let shading = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::mesh shading"),
            size: std::mem::size_of::<GpuMeshShading>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water::material layout"),
            entries: &[
                uniform_entry(0, std::mem::size_of::<GpuMeshShading>()),
                texture_entry(1),
                sampler_entry(2, true),
            ],
        });
        let white = image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4]));
        let materials = scene
            .materials
            .iter()
            .map(|m| {
                let label = format!("water::material {}", m.name);
                let texture = texture_from_image(
                    device,
                    queue,
                    &label,
                    m.texture.as_ref().unwrap_or(&white),
                    wgpu::TextureFormat::Rgba8UnormSrgb,
                );
                let view = texture.create_view(&Default::default());
                let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
                    label: Some(&label),
                    address_mode_u: address_mode(m.wrap[0]),
                    address_mode_v: address_mode(m.wrap[1]),
                    mag_filter: wgpu::FilterMode::Linear,
                    min_filter: wgpu::FilterMode::Linear,
                    mipmap_filter: wgpu::MipmapFilterMode::Linear,
                    ..Default::default()
                });
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(&label),
                    layout: &material_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: buffer_binding(&shading, 0, std::mem::size_of::<GpuMeshShading>()),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(&view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: wgpu::BindingResource::Sampler(&sampler),
                        },
                    ],
                })
            })
            .collect();
        // Keep chunks whose material exists; others fall back to material 0.
        let chunks: Vec<Chunk> = scene
            .chunks
            .iter()
            .map(|c| Chunk {
                material: if (c.material as usize) < scene.materials.len() {
                    c.material
                } else {
                    0
                },
                ..*c
            })
            .collect();
        let levels = chunks
            .iter()
            .enumerate()
            .map(|(i, c)| {
                scene.lods.chunks.get(i).copied().unwrap_or(ChunkLevels {
                    ranges: [(c.first_index, c.index_count); LOD_LEVELS],
                    errors: [0.0; LOD_LEVELS],
                })
            })
            .collect();
        Ok(Self {
            vertex_buffer,
            index_buffer,
            chunks,
            levels,
            materials,
            shading,
            pipelines: MeshPipelines::new(
                device,
                renderer.view_layout(),
                &material_layout,
                renderer.simulation_layout(),
            ),
            bounds: scene.bounds,
            auto_extent: scene.auto_water_extent,
            tuning: MeshTuning::default(),
            visible: Default::default(),
            variants: Default::default(),
            revision: NEXT_REVISION.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            world_from_model: None,
        })
    }

    /// Chunks the scene is drawn, culled and levelled in.
    pub fn chunk_count(&self) -> usize {
        self.chunks.len()
    }

    /// Triangles of the whole scene if every chunk drew `level` (0: full).
    pub fn triangles_at_level(&self, level: usize) -> u64 {
        let level = level.min(LOD_LEVELS - 1);
        self.levels.iter().map(|c| u64::from(c.ranges[level].1 / 3)).sum()
    }

    /// The optimisations in use.
    pub fn tuning(&self) -> MeshTuning {
        self.tuning
    }

    /// Switches optimisations on or off (from the next `prepare`).
    pub fn set_tuning(&mut self, tuning: MeshTuning) {
        self.tuning = tuning;
    }

    /// Pipelines made so far (each is made once, the first time a frame needs it).
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.count()
    }

    /// How many chunks of a pass are drawn at each level this frame.
    pub fn chunks_per_level(&self, pass: ScenePass) -> [usize; LOD_LEVELS] {
        let mut n = [0; LOD_LEVELS];
        if let Some(v) = self.visible.get(pass.index()) {
            for c in v {
                n[c.level as usize] += 1;
            }
        }
        n
    }

    /// Draws the whole model moved by `world_from_model` (a loaded model
    /// floating: `Floaters` gives its pose), or where it is (`None`, the
    /// default). A moved model is no ground: the wave simulation's ground
    /// pass leaves it out (its walls are read again when this switches).
    /// Its bounds, which place the water, stay those it was loaded with.
    pub fn set_pose(&mut self, world_from_model: Option<Mat4>) {
        let world_from_model = world_from_model.filter(|m| m.is_finite());
        if world_from_model.is_some() != self.world_from_model.is_some() {
            self.revision = NEXT_REVISION.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        self.world_from_model = world_from_model;
    }

    /// The pose `set_pose` gave, if the model floats.
    pub fn pose(&self) -> Option<Mat4> {
        self.world_from_model
    }

    /// Culls and picks levels for one pass into its reused list.
    /// The chunks `view` sees, each at the coarsest level within `budget_px`
    /// (half of it where the plane `shore` cuts the chunk).
    fn choose_chunks(&mut self, view: &PassView<'_>, budget_px: f32, shore: Vec4) {
        let i = view.pass.index();
        let mut list = std::mem::take(&mut self.visible[i]);
        list.clear();
        let frustum = Frustum::from_clip_from_world(&view.clip_from_world);
        let cull = self.tuning.cull_chunks;
        let moved = self.world_from_model;
        for (c, (chunk, levels)) in self.chunks.iter().zip(&self.levels).enumerate() {
            // A floating model's chunks where they are drawn.
            let bounds = match moved {
                Some(m) => chunk.bounds.transformed(&m),
                None => chunk.bounds,
            };
            if cull && !(reaches_positive_side(view.clip_plane, &bounds) && frustum.intersects(&bounds)) {
                continue;
            }
            let distance = bounds.distance_to(view.eye);
            let budget = if crosses_plane(shore, &bounds) {
                budget_px * SHORE_BUDGET
            } else {
                budget_px
            };
            let level = level_for(levels, distance, view.projection_scale_px, budget);
            list.push(Visible {
                chunk: c as u32,
                level: level as u8,
            });
        }
        if self.tuning.front_to_back {
            let eye = view.eye;
            let chunks = &self.chunks;
            list.sort_unstable_by(|a, b| {
                let d = |v: &Visible| chunks[v.chunk as usize].bounds.center().distance_squared(eye);
                d(a).total_cmp(&d(b))
            });
        }
        self.visible[i] = list;
    }

    fn draw_runs<'a>(&'a self, visible: &'a [Visible]) -> impl Iterator<Item = DrawRun> + 'a {
        let mut runs = visible.iter().filter_map(move |v| {
            let c = self.chunks.get(v.chunk as usize)?;
            let (first, count) = self.levels.get(v.chunk as usize)?.ranges[v.level as usize];
            (count > 0).then_some(DrawRun {
                material: c.material,
                first,
                count,
            })
        });
        let mut pending = runs.next();
        std::iter::from_fn(move || {
            let mut run = pending?;
            pending = None;
            for next in runs.by_ref() {
                if next.material == run.material && next.first == run.first + run.count {
                    run.count += next.count;
                } else {
                    pending = Some(next);
                    break;
                }
            }
            Some(run)
        })
    }

    /// What this scene records into a pass of the prepared frame (its own
    /// draws: no sky, no water).
    pub fn pass_stats(&self, pass: ScenePass) -> PassStats {
        let Some(visible) = self.visible.get(pass.index()) else {
            return PassStats::default();
        };
        let mut s = PassStats {
            recorded: true,
            pipelines: 1,
            // The view and the simulation's heights.
            bind_groups: 2,
            simulation: true,
            scene_buffers: true,
            ..Default::default()
        };
        let mut bound = u32::MAX;
        for run in self.draw_runs(visible) {
            s.draws += 1;
            s.triangles += u64::from(run.count / 3);
            if run.material != bound && (run.material as usize) < self.materials.len() {
                s.bind_groups += 1;
            }
            bound = run.material;
        }
        s
    }
}

impl SceneDrawer for MeshScene {
    fn clip_support(&self) -> ClipSupport {
        ClipSupport::ALL
    }

    fn bounds(&self) -> Option<Aabb> {
        Some(self.bounds)
    }

    fn auto_water_extent(&self) -> WaterExtent {
        self.auto_extent
    }

    fn revision(&self) -> u64 {
        self.revision
    }

    fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &FrameViews<'_>) {
        let p = frame.params;
        let fog = Vec3::from(p.deep_color) + Vec3::from(p.water_tint) * 0.15;
        let shading = GpuMeshShading {
            deep_color_caustics: Vec3::from(p.deep_color).extend(p.caustic_strength).to_array(),
            fog: fog.extend(p.underwater_fog).to_array(),
            world_from_model: self.world_from_model.unwrap_or(Mat4::IDENTITY).to_cols_array_2d(),
        };
        queue.write_buffer(&self.shading, 0, bytemuck::bytes_of(&shading));
        let caustics = p.caustic_strength > 0.0 || !self.tuning.specialize_shaders;
        let generic = !self.tuning.specialize_shaders;
        let below = frame.eye_below_water;
        // Caustics light the terrain under the water: from above only the
        // refraction shows it (the reflection's band below the plane, kept
        // to hide the seam, gets none), and the main pass only where no
        // water covers it (generic shaders compile them in there, hidden).
        let caustics_in = |pass: ScenePass| match pass {
            ScenePass::Reflection => below,
            ScenePass::Refraction => !below,
            _ => below || !frame.water_drawn || generic,
        };
        for list in &mut self.visible {
            list.clear();
        }
        for view in frame.passes() {
            let variant = SceneVariant {
                caustics: caustics && caustics_in(view.pass) && view.pass != ScenePass::Ground,
                underwater: below,
                simulation: frame.simulation_moved,
            };
            self.variants[view.pass.index()] = variant;
            self.pipelines.ensure(
                device,
                PipelineKey {
                    target: view.target_key(),
                    convention: view.depth,
                    clip: view.clip,
                    variant,
                },
            );
            // The ground pass (the simulation's walls) always reads the full mesh.
            let budget = match view.pass {
                ScenePass::Main => p.main_detail,
                pass if pass.is_clipped() => p.offscreen_detail.error_texels,
                _ => 0.0,
            };
            // The waterline is where the water plane cuts the terrain: in the
            // offscreen passes their clip plane, in the main pass the plane itself.
            let shore = match view.pass {
                ScenePass::Main => Vec4::new(0.0, 1.0, 0.0, -p.water_height),
                _ => view.clip_plane,
            };
            self.choose_chunks(view, budget, shore);
        }
    }

    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, view: &PassView<'_>) {
        // A floating model is no wall of the simulation.
        if self.world_from_model.is_some() && view.pass == ScenePass::Ground {
            return;
        }
        let i = view.pass.index();
        let (Some(visible), Some(&variant), Some(view_group)) =
            (self.visible.get(i), self.variants.get(i), view.bind_group)
        else {
            return;
        };
        let key = PipelineKey {
            target: view.target_key(),
            convention: view.depth,
            clip: if view.pass.is_clipped() {
                view.clip
            } else {
                ClipMethod::None
            },
            variant,
        };
        // Made in `prepare`; nothing to draw if `draw` came without it.
        let Some(pipeline) = self.pipelines.get(key) else {
            return;
        };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, view_group, &[]);
        if let Some(sim) = view.simulation {
            pass.set_bind_group(2, sim, &[]);
        }
        pass.set_vertex_buffer(0, self.vertex_buffer.slice(..));
        pass.set_index_buffer(self.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
        let mut bound = u32::MAX;
        for run in self.draw_runs(visible) {
            if run.material != bound {
                if let Some(bg) = self.materials.get(run.material as usize) {
                    pass.set_bind_group(1, bg, &[]);
                }
                bound = run.material;
            }
            pass.draw_indexed(run.first..run.first + run.count, 0, 0..1);
        }
    }
}
