//! The water renderer: records the reflection, refraction, main and water
//! passes into a caller's encoder and target view.

use crate::blit::Blitter;
use crate::camera::{Camera, CameraError};
use crate::culling::{Frustum, reaches_positive_side};
use crate::gpu_timer::{GpuTimer, Pass, PassTimings};
use crate::gpu_types::*;
use crate::lod::LOD_LEVELS;
use crate::maps;
use crate::mirror::{NO_CLIP_PLANE, reflection_clip_plane, refraction_clip_plane, world_from_mirror};
use crate::params::{ClipMode, FresnelModel, ParamsError, SpecularModel, WaterParams};
use crate::pipelines::{Pipelines, SceneKind, SceneVariant, WaterVariant};
use crate::scene::{Aabb, Chunk, Scene};
use crate::targets::Targets;
use bytemuck::Zeroable;
use glam::{Mat4, Vec3, Vec4};
use wgpu::util::DeviceExt;

/// What the frame shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DebugView {
    /// The water over the scene (the paper's image).
    #[default]
    Final,
    /// The scene without water (no water passes at all).
    Scene,
    /// The reflection texture as the water pass samples it, undistorted.
    Reflection,
    /// The refraction texture as the water pass samples it, undistorted.
    Refraction,
    /// The Fresnel term F on the water, as grey.
    Fresnel,
    /// Water depth along the view ray, grey from 0 (black) to 10 m (white).
    Depth,
    /// The rippled water normal as RGB (`n * 0.5 + 0.5`).
    Normals,
}

impl DebugView {
    pub const ALL: [DebugView; 7] = [
        DebugView::Final,
        DebugView::Scene,
        DebugView::Reflection,
        DebugView::Refraction,
        DebugView::Fresnel,
        DebugView::Depth,
        DebugView::Normals,
    ];

    pub fn name(self) -> &'static str {
        match self {
            DebugView::Final => "final",
            DebugView::Scene => "scene",
            DebugView::Reflection => "reflection",
            DebugView::Refraction => "refraction",
            DebugView::Fresnel => "fresnel",
            DebugView::Depth => "depth",
            DebugView::Normals => "normals",
        }
    }

    pub fn from_name(name: &str) -> Option<DebugView> {
        DebugView::ALL.into_iter().find(|v| v.name() == name)
    }
}

/// Everything one frame depends on. A frame is reproducible from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub camera: Camera,
    pub params: WaterParams,
    /// Animation time in seconds.
    pub time_seconds: f32,
    pub view: DebugView,
}

/// Why a frame cannot be prepared.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("invalid parameters: {0}")]
    Params(#[from] ParamsError),
    #[error("invalid camera: {0}")]
    Camera(#[from] CameraError),
    #[error(
        "clip_mode \"hardware\" needs the CLIP_DISTANCES feature, which this device lacks; use \"auto\" or \"discard\""
    )]
    HardwareClipUnsupported,
    #[error("output size {width}x{height} must be at least 1x1")]
    ZeroSize { width: u32, height: u32 },
    #[error("output size {width}x{height} exceeds the device's max_texture_dimension_2d of {limit}")]
    TooLarge { width: u32, height: u32, limit: u32 },
    #[error("the scene's {what} need {bytes} bytes, more than the device's max_buffer_size of {limit}")]
    SceneTooLarge { what: &'static str, bytes: u64, limit: u64 },
    #[error("the scene has no triangles")]
    EmptyScene,
}

/// Checks that a scene's buffers fit the device.
pub fn check_scene(device: &wgpu::Device, scene: &Scene) -> Result<(), RenderError> {
    let limit = device.limits().max_buffer_size;
    let vertex_bytes = std::mem::size_of_val(scene.vertices.as_slice()) as u64;
    let lod_indices: usize = scene.lods.iter().map(|l| l.indices.len()).sum();
    let index_bytes = ((scene.indices.len() + lod_indices) * std::mem::size_of::<u32>()) as u64;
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

/// Checks an output size against the device.
pub fn check_size(device: &wgpu::Device, width: u32, height: u32) -> Result<(), RenderError> {
    if width == 0 || height == 0 {
        return Err(RenderError::ZeroSize { width, height });
    }
    let limit = device.limits().max_texture_dimension_2d;
    if width > limit || height > limit {
        return Err(RenderError::TooLarge { width, height, limit });
    }
    Ok(())
}

/// A scene uploaded for one renderer.
pub struct GpuScene {
    vertex_buffer: wgpu::Buffer,
    index_buffer: wgpu::Buffer,
    chunks: Vec<Chunk>,
    /// Each chunk's `(first index, count)` in `index_buffer` at every level of detail.
    chunk_ranges: Vec<[(u32, u32); LOD_LEVELS]>,
    material_bind_groups: Vec<wgpu::BindGroup>,
    bounds: Aabb,
    water_extent: [f32; 4],
}

impl GpuScene {
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    pub fn chunk_count(&self) -> usize {
        self.chunks.len()
    }

    /// Triangles drawn for the whole scene at a level of detail (0: full).
    pub fn triangles_at_level(&self, level: usize) -> u64 {
        let level = level.min(LOD_LEVELS - 1);
        self.chunk_ranges.iter().map(|r| u64::from(r[level].1 / 3)).sum()
    }
}

/// One draw call: consecutive visible chunks whose index ranges touch and
/// whose material is the same are drawn together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct DrawRun {
    material: u32,
    first: u32,
    count: u32,
}

fn draw_runs<'a>(scene: &'a GpuScene, visible: &'a [u32], level: usize) -> impl Iterator<Item = DrawRun> + 'a {
    let mut chunks = visible.iter().filter_map(move |&i| {
        let c = scene.chunks.get(i as usize)?;
        let (first, count) = scene.chunk_ranges.get(i as usize)?[level];
        (count > 0).then_some(DrawRun {
            material: c.material,
            first,
            count,
        })
    });
    let mut pending = chunks.next();
    std::iter::from_fn(move || {
        let mut run = pending?;
        pending = None;
        for next in chunks.by_ref() {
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

/// The scene's index list followed by each coarser level's, and each
/// chunk's range in it per level. A level that is missing or does not match
/// the chunks falls back to the full mesh.
fn concatenated_indices(scene: &Scene) -> (Vec<u32>, Vec<[(u32, u32); LOD_LEVELS]>) {
    let full: Vec<(u32, u32)> = scene.chunks.iter().map(|c| (c.first_index, c.index_count)).collect();
    let mut indices = scene.indices.clone();
    let mut ranges: Vec<[(u32, u32); LOD_LEVELS]> = full.iter().map(|&r| [r; LOD_LEVELS]).collect();
    for level in 1..LOD_LEVELS {
        let Some(lod) = scene.lods.get(level - 1).filter(|l| l.ranges.len() == full.len()) else {
            continue;
        };
        let base = indices.len() as u32;
        indices.extend_from_slice(&lod.indices);
        for (chunk, &(first, count)) in ranges.iter_mut().zip(&lod.ranges) {
            chunk[level] = (base + first, count);
        }
    }
    (indices, ranges)
}

/// Which chunks each pass draws, computed in `prepare` into reused storage.
#[derive(Default)]
struct Visibility {
    reflection: Vec<u32>,
    refraction: Vec<u32>,
    main: Vec<u32>,
    water_in_view: bool,
    eye_below_water: bool,
}

/// What one pass of the prepared frame records.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PassStats {
    pub recorded: bool,
    /// `set_pipeline` calls.
    pub pipelines: u32,
    /// `set_bind_group` calls: the frame's, then the water's or one per
    /// change of material between draws.
    pub bind_groups: u32,
    /// Whether the scene's vertex and index buffers are bound.
    pub scene_buffers: bool,
    /// Draw calls: runs of adjacent chunks, and the sky or the water surface.
    pub draws: u32,
    /// Triangles submitted, the sky's and the water's included.
    pub triangles: u64,
}

/// What the prepared frame records, pass by pass (see [`WaterRenderer::frame_stats`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameStats {
    pub reflection: PassStats,
    pub refraction: PassStats,
    pub water: PassStats,
    pub scene: PassStats,
}

/// Switches for the renderer's optimisations and its GPU timer, so
/// benchmarks and tests can compare a frame with and without each. None
/// changes the picture. The defaults are what measured fastest on lavapipe.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderTuning {
    /// Draw only the chunks each pass can see (its frustum, its side of the plane). Default on.
    pub cull_chunks: bool,
    /// Draw each pass's chunks nearest first, so hidden terrain fails the
    /// depth test before it is shaded. Default off: it splits the draw calls
    /// that adjacent chunks otherwise share (4x as many), and bought nothing
    /// measurable on lavapipe; try it on a GPU with early depth rejection
    /// and much overdraw.
    pub front_to_back: bool,
    /// Draw the water before the scene in the main target, so the lake bed under it is not shaded. Default on.
    pub water_first: bool,
    /// Compile out of each pass's shaders the features its parameters leave
    /// unused (caustics where no terrain under water shows, detail normals
    /// at strength 0, water depth with no shore softness or absorption,
    /// rejection when off). Off: every optional feature is compiled in
    /// and weighted by its parameter. Default on.
    pub specialize_shaders: bool,
    /// Time each pass with timestamp queries, where the device has
    /// `Features::TIMESTAMP_QUERY` ([`WaterRenderer::pass_timings`]). Default
    /// off: it costs queries, a resolve and a readback every frame.
    pub gpu_timestamps: bool,
}

impl Default for RenderTuning {
    fn default() -> Self {
        Self {
            cull_chunks: true,
            front_to_back: false,
            water_first: true,
            specialize_shaders: true,
            gpu_timestamps: false,
        }
    }
}

/// The planar water renderer. See the crate docs for the frame it draws.
pub struct WaterRenderer {
    output_format: wgpu::TextureFormat,
    hardware_clip_available: bool,
    uniform_buffer: wgpu::Buffer,
    uniforms: GpuUniforms,
    frame_bind_group: wgpu::BindGroup,
    material_layout: wgpu::BindGroupLayout,
    water_layout: wgpu::BindGroupLayout,
    blitter: Blitter,
    pipelines: Pipelines,
    samplers: WaterSamplers,
    dudv_view: wgpu::TextureView,
    normal_view: wgpu::TextureView,
    targets: Targets,
    water_bind_group: wgpu::BindGroup,
    blit_reflection: wgpu::BindGroup,
    blit_refraction: wgpu::BindGroup,
    clip_hardware: bool,
    view: DebugView,
    visibility: Visibility,
    timer: Option<GpuTimer>,
    water_grid_cells: u32,
    offscreen_level: usize,
    tuning: RenderTuning,
    /// The scene shader each pass uses this frame, by `VIEW_*` index.
    scene_variants: [SceneVariant; 3],
    water_variant: WaterVariant,
}

/// Cells per side of the water grid when Gerstner waves are on.
pub const WAVE_GRID_CELLS: u32 = 192;

fn uniform_entry(binding: u32, dynamic: bool, size: usize) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: wgpu::BufferSize::new(size as u64),
        },
        count: None,
    }
}

pub(crate) fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn depth_texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Depth,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// The samplers of the water pass, made once.
struct WaterSamplers {
    /// Bilinear, clamped: the reflection and refraction colours.
    screen: wgpu::Sampler,
    /// Trilinear, repeating: the DU/DV and normal maps.
    map: wgpu::Sampler,
    /// Nearest, clamped, for gathering depth texels.
    depth: wgpu::Sampler,
}

impl WaterSamplers {
    fn new(device: &wgpu::Device) -> Self {
        let clamp = wgpu::AddressMode::ClampToEdge;
        Self {
            screen: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("water::screen sampler"),
                address_mode_u: clamp,
                address_mode_v: clamp,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                ..Default::default()
            }),
            map: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("water::map sampler"),
                address_mode_u: wgpu::AddressMode::Repeat,
                address_mode_v: wgpu::AddressMode::Repeat,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Linear,
                ..Default::default()
            }),
            depth: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("water::depth sampler"),
                address_mode_u: clamp,
                address_mode_v: clamp,
                ..Default::default()
            }),
        }
    }
}

pub(crate) fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

/// An RGBA8 texture with its mip chain, downscaled to fit the device.
fn texture_from_image(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    image: &image::RgbaImage,
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    let max = device.limits().max_texture_dimension_2d;
    let (w, h) = image.dimensions();
    let fitted;
    let image = if w > max || h > max {
        let s = max as f32 / w.max(h) as f32;
        let (nw, nh) = (((w as f32 * s) as u32).max(1), ((h as f32 * s) as u32).max(1));
        log::warn!("{label}: {w}x{h} exceeds the device limit {max}; downscaled to {nw}x{nh}");
        fitted = image::imageops::resize(image, nw, nh, image::imageops::FilterType::Triangle);
        &fitted
    } else {
        image
    };
    let levels = maps::mip_chain(image);
    let data: Vec<u8> = levels.iter().flat_map(|l| l.as_raw().iter().copied()).collect();
    device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: image.width(),
                height: image.height(),
                depth_or_array_layers: 1,
            },
            mip_level_count: levels.len() as u32,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &data,
    )
}

impl WaterRenderer {
    /// Creates the renderer for targets of `output_format` and `size`.
    /// Uses hardware clip distances when the device was created with
    /// `Features::CLIP_DISTANCES`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        output_format: wgpu::TextureFormat,
        size: (u32, u32),
    ) -> Result<Self, RenderError> {
        check_size(device, size.0, size.1)?;
        let hardware_clip_available = device.features().contains(wgpu::Features::CLIP_DISTANCES);
        let defaults = WaterParams::default();

        let uniform_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::uniforms"),
            size: std::mem::size_of::<GpuUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water::frame layout"),
            entries: &[
                uniform_entry(0, true, std::mem::size_of::<GpuView>()),
                uniform_entry(1, false, std::mem::size_of::<GpuFrame>()),
            ],
        });
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::frame"),
            layout: &frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &uniform_buffer,
                        offset: 0,
                        size: wgpu::BufferSize::new(std::mem::size_of::<GpuView>() as u64),
                    }),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &uniform_buffer,
                        offset: FRAME_OFFSET,
                        size: wgpu::BufferSize::new(std::mem::size_of::<GpuFrame>() as u64),
                    }),
                },
            ],
        });
        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water::material layout"),
            entries: &[texture_entry(0), sampler_entry(1)],
        });
        let water_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water::water layout"),
            entries: &[
                texture_entry(0),
                texture_entry(1),
                sampler_entry(2),
                texture_entry(3),
                texture_entry(4),
                sampler_entry(5),
                depth_texture_entry(6),
                depth_texture_entry(7),
                wgpu::BindGroupLayoutEntry {
                    binding: 8,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::NonFiltering),
                    count: None,
                },
            ],
        });
        let pipelines = Pipelines::new(
            device,
            output_format,
            &frame_layout,
            &material_layout,
            &water_layout,
            hardware_clip_available,
        );

        let samplers = WaterSamplers::new(device);
        let dudv = texture_from_image(
            device,
            queue,
            "water::dudv map",
            &maps::procedural_dudv(256, 11),
            wgpu::TextureFormat::Rgba8Unorm,
        );
        let normal = texture_from_image(
            device,
            queue,
            "water::normal map",
            &maps::procedural_normal(256, 11),
            wgpu::TextureFormat::Rgba8Unorm,
        );
        let dudv_view = dudv.create_view(&Default::default());
        let normal_view = normal.create_view(&Default::default());
        let targets = Targets::new(device, size, defaults.reflection_scale, defaults.refraction_scale);
        let blitter = Blitter::new(device, output_format);
        let (water_bind_group, blit_reflection, blit_refraction) = Self::size_bind_groups(
            device,
            &water_layout,
            &blitter,
            &targets,
            &samplers,
            &dudv_view,
            &normal_view,
        );
        Ok(Self {
            output_format,
            hardware_clip_available,
            uniform_buffer,
            uniforms: GpuUniforms::zeroed(),
            frame_bind_group,
            material_layout,
            water_layout,
            blitter,
            pipelines,
            samplers,
            dudv_view,
            normal_view,
            targets,
            water_bind_group,
            blit_reflection,
            blit_refraction,
            clip_hardware: hardware_clip_available,
            view: DebugView::Final,
            visibility: Visibility::default(),
            timer: GpuTimer::new(device, queue),
            water_grid_cells: 1,
            offscreen_level: 0,
            tuning: RenderTuning::default(),
            scene_variants: [SceneVariant::default(); 3],
            water_variant: WaterVariant::default(),
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn size_bind_groups(
        device: &wgpu::Device,
        water_layout: &wgpu::BindGroupLayout,
        blitter: &Blitter,
        targets: &Targets,
        samplers: &WaterSamplers,
        dudv: &wgpu::TextureView,
        normal: &wgpu::TextureView,
    ) -> (wgpu::BindGroup, wgpu::BindGroup, wgpu::BindGroup) {
        let water = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::water bind group"),
            layout: water_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&targets.reflection.color_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&targets.refraction.color_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&samplers.screen),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(dudv),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(normal),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::Sampler(&samplers.map),
                },
                // The offscreen passes' own depths, never attachments of the water pass.
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::TextureView(&targets.refraction.depth_view),
                },
                wgpu::BindGroupEntry {
                    binding: 7,
                    resource: wgpu::BindingResource::TextureView(&targets.reflection.depth_view),
                },
                wgpu::BindGroupEntry {
                    binding: 8,
                    resource: wgpu::BindingResource::Sampler(&samplers.depth),
                },
            ],
        });
        (
            water,
            blitter.bind_group(device, "water::blit reflection", &targets.reflection.color_view),
            blitter.bind_group(device, "water::blit refraction", &targets.refraction.color_view),
        )
    }

    fn rebuild_size_dependent(
        &mut self,
        device: &wgpu::Device,
        size: (u32, u32),
        reflection_scale: f32,
        refraction_scale: f32,
    ) {
        self.targets = Targets::new(device, size, reflection_scale, refraction_scale);
        self.rebuild_bind_groups(device);
    }

    /// Rebuilds the bind groups that point at the targets and the maps.
    fn rebuild_bind_groups(&mut self, device: &wgpu::Device) {
        let (w, r, f) = Self::size_bind_groups(
            device,
            &self.water_layout,
            &self.blitter,
            &self.targets,
            &self.samplers,
            &self.dudv_view,
            &self.normal_view,
        );
        self.water_bind_group = w;
        self.blit_reflection = r;
        self.blit_refraction = f;
    }

    /// Output format the renderer draws into.
    pub fn output_format(&self) -> wgpu::TextureFormat {
        self.output_format
    }

    /// Output size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.targets.output_size
    }

    /// Sizes of the reflection and refraction targets.
    pub fn offscreen_sizes(&self) -> ((u32, u32), (u32, u32)) {
        let s = |t: &wgpu::Texture| (t.width(), t.height());
        (s(&self.targets.reflection.color), s(&self.targets.refraction.color))
    }

    /// Whether the device offers hardware clip distances (what `auto` picks).
    pub fn hardware_clip_available(&self) -> bool {
        self.hardware_clip_available
    }

    /// The clip mode the last `prepare` used: `Hardware` or `Discard`.
    pub fn active_clip_mode(&self) -> ClipMode {
        if self.clip_hardware {
            ClipMode::Hardware
        } else {
            ClipMode::Discard
        }
    }

    /// Resizes the output; rebuilds only size-dependent textures and bind groups.
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<(), RenderError> {
        check_size(device, size.0, size.1)?;
        if size != self.targets.output_size {
            let (a, b) = (self.targets.reflection_scale, self.targets.refraction_scale);
            self.rebuild_size_dependent(device, size, a, b);
        }
        Ok(())
    }

    /// Replaces the DU/DV map (RG around 0.5 are the offset; tileable).
    pub fn set_dudv_map(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, image: &image::RgbaImage) {
        let t = texture_from_image(device, queue, "water::dudv map", image, wgpu::TextureFormat::Rgba8Unorm);
        self.dudv_view = t.create_view(&Default::default());
        self.rebuild_bind_groups(device);
    }

    /// Replaces the normal map (tangent-space, B up; tileable).
    pub fn set_normal_map(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, image: &image::RgbaImage) {
        let t = texture_from_image(
            device,
            queue,
            "water::normal map",
            image,
            wgpu::TextureFormat::Rgba8Unorm,
        );
        self.normal_view = t.create_view(&Default::default());
        self.rebuild_bind_groups(device);
    }

    /// Uploads a scene's buffers and material textures for this renderer
    /// (textures larger than the device allows are downscaled).
    pub fn upload_scene(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<GpuScene, RenderError> {
        check_scene(device, scene)?;
        let (indices, chunk_ranges) = concatenated_indices(scene);
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("water::scene vertices"),
            contents: bytemuck::cast_slice(&scene.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("water::scene indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let white = image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4]));
        let material_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("water::material sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let material_bind_groups = scene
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
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(&label),
                    layout: &self.material_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: wgpu::BindingResource::TextureView(&view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::Sampler(&material_sampler),
                        },
                    ],
                })
            })
            .collect();
        // Keep chunks whose material exists; others fall back to material 0.
        let chunks = scene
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
        Ok(GpuScene {
            vertex_buffer,
            index_buffer,
            chunks,
            chunk_ranges,
            material_bind_groups,
            bounds: scene.bounds,
            water_extent: scene.water_extent(),
        })
    }

    /// Writes every uniform of the frame (one buffer write) and decides what
    /// each pass draws. Rebuilds the offscreen targets only when a resolution
    /// scale changed.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &GpuScene,
        frame: &Frame,
    ) -> Result<(), RenderError> {
        let p = &frame.params;
        p.validate()?;
        frame.camera.validate()?;
        self.clip_hardware = match p.clip_mode {
            ClipMode::Auto => self.hardware_clip_available,
            ClipMode::Hardware if self.hardware_clip_available => true,
            ClipMode::Hardware => return Err(RenderError::HardwareClipUnsupported),
            ClipMode::Discard => false,
        };
        if !self
            .targets
            .matches(self.targets.output_size, p.reflection_scale, p.refraction_scale)
        {
            self.rebuild_size_dependent(device, self.targets.output_size, p.reflection_scale, p.refraction_scale);
        }
        self.view = frame.view;
        self.offscreen_level = p.offscreen_detail.level();
        // Flat water is one quad; waves need a grid.
        self.water_grid_cells = if p.wave_amplitude > 0.0 { WAVE_GRID_CELLS } else { 1 };

        let (w, h) = self.targets.output_size;
        let camera = &frame.camera;
        let clip_from_world = camera.clip_from_world(w as f32 / h as f32);
        let water = p.water_height;
        let mirror = world_from_mirror(water);
        // Exactly at the surface counts as below: the half under water is fogged.
        let eye_below = camera.eye.y <= water;
        // Crests must never be cut by the clip planes: reach past the highest.
        let wave_height = p.max_wave_height();
        let clip_offset = p.clip_offset + wave_height;
        // Above water the mirror shows the world above and the window the
        // world below; from below the roles swap.
        let (above, below) = (
            reflection_clip_plane(water, clip_offset),
            refraction_clip_plane(water, clip_offset),
        );
        let (reflect_plane, refract_plane) = if eye_below { (below, above) } else { (above, below) };
        let reflection_matrix = clip_from_world * mirror;
        let view = |m: Mat4, eye: Vec3, plane: Vec4| GpuViewSlot {
            view: GpuView {
                clip_from_world: m.to_cols_array_2d(),
                world_from_clip: m.inverse().to_cols_array_2d(),
                eye: eye.extend(1.0).to_array(),
                clip_plane: plane.to_array(),
            },
            ..Zeroable::zeroed()
        };
        self.uniforms.views[VIEW_REFLECTION] =
            view(reflection_matrix, mirror.transform_point3(camera.eye), reflect_plane);
        self.uniforms.views[VIEW_REFRACTION] = view(clip_from_world, camera.eye, refract_plane);
        self.uniforms.views[VIEW_MAIN] = view(clip_from_world, camera.eye, NO_CLIP_PLANE);
        let sun = p.sun_unit();
        let extent = scene.water_extent;
        self.uniforms.frame = GpuFrame {
            sun_dir_time: sun.extend(frame.time_seconds).to_array(),
            sun_color_specular: Vec3::from(p.sun_color).extend(p.specular_strength).to_array(),
            water_tint: Vec3::from(p.water_tint).extend(p.tint_strength).to_array(),
            water: [water, p.distortion_strength, p.wave_speed, p.dudv_tiling],
            optics: [p.fresnel_power, p.specular_shininess, p.haze_density, p.normal_flatness],
            water_extent: extent,
            mode: [
                match frame.view {
                    DebugView::Fresnel => 1.0,
                    DebugView::Depth => 2.0,
                    DebugView::Normals => 3.0,
                    _ => 0.0,
                },
                if eye_below { 1.0 } else { 0.0 },
                0.0,
                0.0,
            ],
            depth: [
                p.shore_softness,
                camera.near,
                camera.far,
                if p.foreground_rejection { 1.0 } else { 0.0 },
            ],
            absorption: Vec3::from(p.absorption).extend(p.edge_fade).to_array(),
            deep_color: Vec3::from(p.deep_color).extend(p.caustic_strength).to_array(),
            waves: [
                p.wave_amplitude,
                p.wave_length,
                p.wave_steepness,
                self.water_grid_cells as f32,
            ],
            shading: [
                p.normal_map_strength,
                if p.fresnel_model == FresnelModel::Schlick {
                    1.0
                } else {
                    0.0
                },
                if p.specular_model == SpecularModel::Blinn {
                    1.0
                } else {
                    0.0
                },
                p.underwater_fog,
            ],
        };
        queue.write_buffer(&self.uniform_buffer, 0, bytemuck::bytes_of(&self.uniforms));

        // Culling, into storage reused from frame to frame.
        let main_frustum = Frustum::from_clip_from_world(&clip_from_world);
        let mirror_frustum = Frustum::from_clip_from_world(&reflection_matrix);
        let water_box = Aabb::new(
            Vec3::new(extent[0], water - wave_height, extent[1]),
            Vec3::new(extent[2], water + wave_height, extent[3]),
        );
        let vis = &mut self.visibility;
        vis.eye_below_water = eye_below;
        vis.water_in_view = main_frustum.intersects(&water_box);
        vis.reflection.clear();
        vis.refraction.clear();
        vis.main.clear();
        let cull = self.tuning.cull_chunks;
        for (i, c) in scene.chunks.iter().enumerate() {
            let i = i as u32;
            if !cull {
                vis.main.push(i);
                vis.refraction.push(i);
                vis.reflection.push(i);
                continue;
            }
            if main_frustum.intersects(&c.bounds) {
                vis.main.push(i);
                if reaches_positive_side(refract_plane, &c.bounds) {
                    vis.refraction.push(i);
                }
            }
            if reaches_positive_side(reflect_plane, &c.bounds) && mirror_frustum.intersects(&c.bounds) {
                vis.reflection.push(i);
            }
        }
        // Front to back, so the depth test rejects hidden terrain before it is shaded.
        let mirrored_eye = mirror.transform_point3(camera.eye);
        let by_distance = |eye: Vec3| {
            move |a: &u32, b: &u32| {
                let d = |i: &u32| scene.chunks[*i as usize].bounds.center().distance_squared(eye);
                d(a).total_cmp(&d(b))
            }
        };
        if self.tuning.front_to_back {
            vis.main.sort_unstable_by(by_distance(camera.eye));
            vis.refraction.sort_unstable_by(by_distance(camera.eye));
            vis.reflection.sort_unstable_by(by_distance(mirrored_eye));
        }
        let passes = self.passes_to_run();
        self.choose_shaders(device, p, eye_below, passes);
        if let Some(timer) = &mut self.timer {
            if self.tuning.gpu_timestamps {
                timer.begin_frame(device, passes);
            } else {
                timer.pause();
            }
        }
        Ok(())
    }

    /// What `render` will record for the frame last prepared: passes, draw
    /// calls and triangles. Costs a walk over the visible chunks; allocates nothing.
    pub fn frame_stats(&self, scene: &GpuScene) -> FrameStats {
        let [offscreen, _, main, water] = self.passes_to_run();
        let chunks = |visible: &[u32], level: usize, sky: bool, recorded: bool| {
            if !recorded {
                return PassStats::default();
            }
            let mut s = PassStats {
                recorded,
                pipelines: 1,
                bind_groups: 1,
                scene_buffers: true,
                ..Default::default()
            };
            let mut bound = u32::MAX;
            for run in draw_runs(scene, visible, level) {
                s.draws += 1;
                s.triangles += u64::from(run.count / 3);
                if run.material != bound && (run.material as usize) < scene.material_bind_groups.len() {
                    s.bind_groups += 1;
                }
                bound = run.material;
            }
            if sky {
                s.pipelines += 1;
                s.draws += 1;
                s.triangles += 1;
            }
            s
        };
        let v = &self.visibility;
        let level = self.offscreen_level;
        let cells = u64::from(self.water_grid_cells);
        FrameStats {
            reflection: chunks(&v.reflection, level, true, offscreen),
            refraction: chunks(&v.refraction, level, v.eye_below_water, offscreen),
            water: if water {
                PassStats {
                    recorded: true,
                    pipelines: 1,
                    bind_groups: 2,
                    scene_buffers: false,
                    draws: 1,
                    triangles: 2 * cells * cells,
                }
            } else {
                PassStats::default()
            },
            scene: chunks(&v.main, 0, true, main),
        }
    }

    /// The optimisations in use.
    pub fn tuning(&self) -> RenderTuning {
        self.tuning
    }

    /// Switches optimisations on or off (from the next `prepare`).
    pub fn set_tuning(&mut self, tuning: RenderTuning) {
        self.tuning = tuning;
    }

    /// Picks the shader variant of each pass, compiling what this frame
    /// cannot use out of it, and makes any variant not made before.
    fn choose_shaders(&mut self, device: &wgpu::Device, p: &WaterParams, eye_below: bool, passes: [bool; 4]) {
        let [offscreen, _, main, water] = passes;
        let generic = !self.tuning.specialize_shaders;
        let caustics = p.caustic_strength > 0.0 || generic;
        let variant = |caustics| SceneVariant {
            caustics,
            underwater: eye_below,
        };
        // Caustics light the terrain under the water: from above only the
        // refraction shows it (the reflection's band below the plane, kept
        // to hide the seam, gets none), and the main pass only where no
        // water covers it (generic shaders compile them in there, hidden).
        self.scene_variants[VIEW_REFLECTION] = variant(caustics && eye_below);
        self.scene_variants[VIEW_REFRACTION] = variant(caustics && !eye_below);
        self.scene_variants[VIEW_MAIN] = variant(caustics && (eye_below || !water || generic));
        self.water_variant = WaterVariant {
            underwater: eye_below,
            blinn: p.specular_model == SpecularModel::Blinn,
            schlick: p.fresnel_model == FresnelModel::Schlick,
            detail_normals: p.normal_map_strength > 0.0 || generic,
            depth_effects: p.shore_softness > 0.0
                || p.absorption.iter().any(|&a| a > 0.0)
                || self.view == DebugView::Depth
                || generic,
            rejection: p.foreground_rejection || generic,
        };
        let offscreen_kind = if self.clip_hardware {
            SceneKind::Clipped
        } else {
            SceneKind::Discard
        };
        if offscreen {
            self.pipelines
                .ensure_scene(device, offscreen_kind, self.scene_variants[VIEW_REFLECTION]);
            self.pipelines
                .ensure_scene(device, offscreen_kind, self.scene_variants[VIEW_REFRACTION]);
        }
        if main {
            self.pipelines
                .ensure_scene(device, SceneKind::Main, self.scene_variants[VIEW_MAIN]);
        }
        if water {
            self.pipelines.ensure_water(device, self.water_variant);
        }
    }

    /// Shader variants made so far (each is made once, the first time a frame needs it).
    pub fn pipeline_variants(&self) -> usize {
        self.pipelines.variant_count()
    }

    /// Which of (reflection, refraction, scene, water) this frame records.
    fn passes_to_run(&self) -> [bool; 4] {
        let water = self.visibility.water_in_view;
        match self.view {
            DebugView::Reflection | DebugView::Refraction => [true, true, false, false],
            DebugView::Scene => [false, false, true, false],
            DebugView::Final | DebugView::Fresnel | DebugView::Depth | DebugView::Normals => {
                [water, water, true, water]
            }
        }
    }

    /// GPU time of each pass of a recent frame (a frame or two behind), where
    /// the device has `Features::TIMESTAMP_QUERY` and
    /// [`RenderTuning::gpu_timestamps`] is on; `None` otherwise or until the
    /// first results arrive.
    pub fn pass_timings(&self) -> Option<PassTimings> {
        self.timer.as_ref().and_then(GpuTimer::latest)
    }

    fn draw_chunks(&self, pass: &mut wgpu::RenderPass<'_>, scene: &GpuScene, visible: &[u32], level: usize) {
        pass.set_vertex_buffer(0, scene.vertex_buffer.slice(..));
        pass.set_index_buffer(scene.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
        let mut bound = u32::MAX;
        for run in draw_runs(scene, visible, level) {
            if run.material != bound {
                if let Some(bg) = scene.material_bind_groups.get(run.material as usize) {
                    pass.set_bind_group(1, bg, &[]);
                }
                bound = run.material;
            }
            pass.draw_indexed(run.first..run.first + run.count, 0, 0..1);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn scene_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        label: &str,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        view_index: usize,
        scene: &GpuScene,
        offscreen: bool,
        sky: bool,
        keep: bool,
    ) {
        let pass_kind = match view_index {
            VIEW_REFLECTION => Pass::Reflection,
            VIEW_REFRACTION => Pass::Refraction,
            _ => Pass::Scene,
        };
        let (visible, clear) = match view_index {
            VIEW_REFLECTION => (
                &self.visibility.reflection,
                wgpu::Color {
                    r: 0.5,
                    g: 0.6,
                    b: 0.7,
                    a: 1.0,
                },
            ),
            VIEW_REFRACTION => (
                &self.visibility.refraction,
                wgpu::Color {
                    r: 0.02,
                    g: 0.06,
                    b: 0.07,
                    a: 1.0,
                },
            ),
            _ => (&self.visibility.main, wgpu::Color::BLACK),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: if keep {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(clear)
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: if keep {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(1.0)
                    },
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: self.timer.as_ref().and_then(|t| t.pass_writes(pass_kind)),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let kind = match offscreen {
            false => SceneKind::Main,
            true if self.clip_hardware => SceneKind::Clipped,
            true => SceneKind::Discard,
        };
        // Made in `prepare`; nothing to draw if `render` came without it.
        let Some(pipeline) = self.pipelines.scene(kind, self.scene_variants[view_index]) else {
            return;
        };
        let offset = (view_index * UNIFORM_ALIGN) as u32;
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.frame_bind_group, &[offset]);
        let level = if offscreen { self.offscreen_level } else { 0 };
        self.draw_chunks(&mut pass, scene, visible, level);
        if sky {
            pass.set_pipeline(if offscreen {
                &self.pipelines.sky_offscreen
            } else {
                &self.pipelines.sky_main
            });
            pass.draw(0..3, 0..1);
        }
    }

    fn blit_pass(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView, source: &wgpu::BindGroup) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("water::blit pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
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
        self.blitter.draw(&mut pass, source);
    }

    /// The water surface, first into the cleared main target: it writes
    /// depth, so the scene drawn after it is not shaded where the water
    /// hides it (the lake bed).
    fn water_pass(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView, keep: bool) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("water::water pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: if keep {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(wgpu::Color::BLACK)
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.targets.main_depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: if keep {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(1.0)
                    },
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: self.timer.as_ref().and_then(|t| t.pass_writes(Pass::Water)),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let Some(pipeline) = self.pipelines.water(self.water_variant) else {
            return;
        };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.frame_bind_group, &[(VIEW_MAIN * UNIFORM_ALIGN) as u32]);
        pass.set_bind_group(1, &self.water_bind_group, &[]);
        pass.draw(0..6 * self.water_grid_cells * self.water_grid_cells, 0..1);
    }

    /// Records the frame's passes into `encoder`, drawing into `target`
    /// (of the renderer's format and size). Never submits.
    pub fn render(&self, encoder: &mut wgpu::CommandEncoder, scene: &GpuScene, target: &wgpu::TextureView) {
        let t = &self.targets;
        let [offscreen, _, main, water] = self.passes_to_run();
        if offscreen {
            self.scene_pass(
                encoder,
                "water::reflection pass",
                &t.reflection.color_view,
                &t.reflection.depth_view,
                VIEW_REFLECTION,
                scene,
                true,
                true,
                false,
            );
            self.scene_pass(
                encoder,
                "water::refraction pass",
                &t.refraction.color_view,
                &t.refraction.depth_view,
                VIEW_REFRACTION,
                scene,
                true,
                self.visibility.eye_below_water,
                false,
            );
        }
        match self.view {
            DebugView::Reflection => self.blit_pass(encoder, target, &self.blit_reflection),
            DebugView::Refraction => self.blit_pass(encoder, target, &self.blit_refraction),
            _ => {}
        }
        // Water first: the scene after it is depth-tested against the surface.
        let water_first = self.tuning.water_first;
        if water && water_first {
            self.water_pass(encoder, target, false);
        }
        if main {
            self.scene_pass(
                encoder,
                "water::main pass",
                target,
                &t.main_depth_view,
                VIEW_MAIN,
                scene,
                false,
                true,
                water && water_first,
            );
        }
        if water && !water_first {
            self.water_pass(encoder, target, main);
        }
        if let Some(timer) = &self.timer {
            timer.resolve(encoder);
        }
    }
}
