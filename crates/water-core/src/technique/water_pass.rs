//! The water surface: its pipelines (specialised with override constants),
//! its parameters' uniform, the DU/DV and normal maps, the samplers, and
//! the bind group pointing at the reflection and refraction targets.

use crate::gpu::gpu_types::GpuWater;
use crate::gpu::gpu_util::{
    PipelineSpec, buffer_binding, create_pipeline, depth_texture_entry, pipeline_layout, sampler_entry, shader_module,
    texture_entry, texture_from_image, uniform_entry,
};

/// How the water shader reads the offscreen depth targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DepthReads {
    /// One `textureGather` of a depth texture (Vulkan, Metal, DX12, WebGPU).
    Gather,
    /// Bound as unfilterable float and read with four nearest lookups: wgpu's
    /// GL backend (WebGL2), where naga makes a depth texture a
    /// `sampler2DShadow` and GLSL ES 3.0 has no gather. The same texels, so
    /// the same pixels (it costs a few percent more on lavapipe).
    Sampled,
}

impl DepthReads {
    pub fn for_device(device: &wgpu::Device) -> Self {
        match device.adapter_info().backend {
            wgpu::Backend::Gl => DepthReads::Sampled,
            _ => DepthReads::Gather,
        }
    }

    fn shader(self) -> &'static str {
        match self {
            DepthReads::Gather => shaders::WATER,
            DepthReads::Sampled => shaders::WATER_SAMPLED_DEPTH,
        }
    }

    fn entry(self, binding: u32) -> wgpu::BindGroupLayoutEntry {
        match self {
            DepthReads::Gather => depth_texture_entry(binding),
            DepthReads::Sampled => wgpu::BindGroupLayoutEntry {
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                ..depth_texture_entry(binding)
            },
        }
    }
}
use crate::gpu::formats::DepthConvention;
use crate::gpu::maps;
use crate::shaders;
use crate::technique::targets::{MainFormats, Targets};

/// Compile-time switches of the water's fragment shader.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct WaterVariant {
    /// The wave simulation has moved the water: its heights and slopes are read.
    pub simulation: bool,
    /// Seen from below: Snell's window, total internal reflection, fog.
    pub underwater: bool,
    /// Blinn-Phong instead of Phong.
    pub blinn: bool,
    /// Schlick instead of `(N·V)^r`.
    pub schlick: bool,
    /// The detail normal-map layers.
    pub detail_normals: bool,
    /// Water depth: soft shore, absorption, the depth view.
    pub depth_effects: bool,
    /// Foreground rejection of the distorted lookups.
    pub rejection: bool,
    /// The surface is displaced: drawn as the projected grid, cut to the extent.
    pub grid: bool,
    /// Open water whose far end fades into the sky.
    pub horizon_fade: bool,
    /// Gerstner waves: their normal per pixel.
    pub waves: bool,
    /// A body cut to its outline per pixel (a circle, polygon or river).
    pub shaped: bool,
    /// A flowing body: the ripples move along its map's velocity.
    pub flow: bool,
    /// Foam is drawn.
    pub foam: bool,
}

#[cfg(test)]
const WATER_VARIANTS: usize = 8192;

impl WaterVariant {
    fn index(self) -> usize {
        [
            self.underwater,
            self.blinn,
            self.schlick,
            self.detail_normals,
            self.depth_effects,
            self.rejection,
            self.simulation,
            self.grid,
            self.horizon_fade,
            self.waves,
            self.shaped,
            self.flow,
            self.foam,
        ]
        .iter()
        .enumerate()
        .map(|(bit, &on)| usize::from(on) << bit)
        .sum()
    }

    fn constants(self) -> [(&'static str, f64); 13] {
        let f = |on: bool| f64::from(u8::from(on));
        [
            ("GERSTNER", f(self.waves)),
            ("GRID", f(self.grid)),
            ("HORIZON_FADE", f(self.horizon_fade)),
            ("SIMULATION", f(self.simulation)),
            ("UNDERWATER", f(self.underwater)),
            ("BLINN", f(self.blinn)),
            ("SCHLICK", f(self.schlick)),
            ("DETAIL_NORMALS", f(self.detail_normals)),
            ("DEPTH_EFFECTS", f(self.depth_effects)),
            ("REJECTION", f(self.rejection)),
            ("SHAPED", f(self.shaped)),
            ("FLOW", f(self.flow)),
            ("FOAM", f(self.foam)),
        ]
    }
}

/// The samplers of the water pass, made once.
struct Samplers {
    /// Bilinear, clamped: the reflection and refraction colours.
    screen: wgpu::Sampler,
    /// Trilinear, repeating: the DU/DV and normal maps.
    map: wgpu::Sampler,
    /// Nearest, clamped, for gathering depth texels.
    depth: wgpu::Sampler,
}

impl Samplers {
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

pub(crate) struct WaterPass {
    main: MainFormats,
    convention: DepthConvention,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// The variants made so far, by `WaterVariant::index` (a few a session).
    pipelines: Vec<(usize, wgpu::RenderPipeline)>,
    uniform: wgpu::Buffer,
    samplers: Samplers,
    /// The maps as given, to pack again when one of them changes.
    dudv_image: image::RgbaImage,
    normal_image: image::RgbaImage,
    /// Both packed into one texture (`maps::pack_ripple_map`).
    ripple: wgpu::TextureView,
    /// The body's outline and flow (`bodies::body_map`; 1x1 when it has none).
    body_map: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
    /// The flat quad's 6 indices, then the grid's (shared vertices, so each
    /// is shaded once, not six times).
    indices: wgpu::Buffer,
    grid: ScreenGrid,
}

/// The displaced surface's grid: square cells on screen,
/// [`WAVE_GRID_COLUMNS`] across the target, and a cell more past each edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ScreenGrid {
    pub cols: u32,
    pub rows: u32,
    /// Side of a cell in pixels.
    pub cell: f32,
}

impl ScreenGrid {
    pub fn for_size((w, h): (u32, u32)) -> Self {
        let cell = w.max(1) as f32 / WAVE_GRID_COLUMNS as f32;
        Self {
            cols: WAVE_GRID_COLUMNS + 2,
            rows: (h.max(1) as f32 / cell).ceil() as u32 + 2,
            cell,
        }
    }

    /// `GpuWater::grid` for a target of `size`: the cells, and the half-spans
    /// in NDC that make each cell `self.cell` pixels wide and high.
    pub fn uniform(self, (w, h): (u32, u32)) -> [f32; 4] {
        let span = |cells: u32, px: u32| cells as f32 * self.cell / px.max(1) as f32;
        [
            self.cols as f32,
            self.rows as f32,
            span(self.cols, w),
            span(self.rows, h),
        ]
    }

    pub fn triangles(self) -> u32 {
        2 * self.cols * self.rows
    }
}

/// Cells across the screen of the displaced surface's grid. The grid is
/// projected from the screen onto the water plane (Johanson 2004), so its
/// square cells keep their size on screen near and far: 53 pixels at
/// 1280x720. (Smaller cells cost more than their triangles on a GPU that
/// shades 2x2 quads, or 4x4 blocks as lavapipe does, along every edge; the
/// ripples and the simulation's slopes are shaded per pixel either way.)
pub const WAVE_GRID_COLUMNS: u32 = 24;

/// Indices of the flat quad (vertices 0..3, the extent's corners) followed by
/// a `cols` x `rows` grid of quads whose vertex `j * (cols + 1) + i` is
/// corner `(i, j)`, each quad split along the same diagonal as the flat quad.
pub(crate) fn grid_indices(cols: u32, rows: u32) -> Vec<u32> {
    let row = cols + 1;
    let mut out = Vec::with_capacity(6 + 6 * (cols * rows) as usize);
    out.extend_from_slice(&[0, 1, 3, 0, 3, 2]);
    for j in 0..rows {
        for i in 0..cols {
            let v = |i: u32, j: u32| j * row + i;
            let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i, j + 1), v(i + 1, j + 1));
            out.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    out
}

fn ripple_map(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    dudv: &image::RgbaImage,
    normal: &image::RgbaImage,
) -> wgpu::TextureView {
    let packed = maps::pack_ripple_map(dudv, normal);
    texture_from_image(
        device,
        queue,
        "water::ripple map",
        &packed,
        wgpu::TextureFormat::Rgba8Unorm,
    )
    .create_view(&Default::default())
}

fn grid_index_buffer(device: &wgpu::Device, grid: ScreenGrid) -> wgpu::Buffer {
    wgpu::util::DeviceExt::create_buffer_init(
        device,
        &wgpu::util::BufferInitDescriptor {
            label: Some("water::water grid indices"),
            contents: bytemuck::cast_slice(&grid_indices(grid.cols, grid.rows)),
            usage: wgpu::BufferUsages::INDEX,
        },
    )
}

impl WaterPass {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view_layout: &wgpu::BindGroupLayout,
        sim_layout: &wgpu::BindGroupLayout,
        main: MainFormats,
        convention: DepthConvention,
        targets: &Targets,
    ) -> Self {
        let depth_reads = DepthReads::for_device(device);
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water::water layout"),
            entries: &[
                uniform_entry(0, std::mem::size_of::<GpuWater>()),
                texture_entry(1),
                texture_entry(2),
                sampler_entry(3, true),
                texture_entry(4),
                sampler_entry(6, true),
                depth_reads.entry(7),
                depth_reads.entry(8),
                sampler_entry(9, false),
                texture_entry(10),
            ],
        });
        let pipeline_layout = pipeline_layout(
            device,
            "water::water pipeline layout",
            &[view_layout, &layout, sim_layout],
        );
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::water uniform"),
            size: std::mem::size_of::<GpuWater>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let (dudv_image, normal_image) = (maps::procedural_dudv(256, 11), maps::procedural_normal(256, 11));
        let ripple = ripple_map(device, queue, &dudv_image, &normal_image);
        let samplers = Samplers::new(device);
        let body_map = crate::gpu::maps::blank_body_map(device, queue);
        let bind_group = Self::make_bind_group(device, &layout, &uniform, &samplers, &ripple, &body_map, targets);
        let grid = ScreenGrid::for_size(targets.output_size);
        Self {
            indices: grid_index_buffer(device, grid),
            grid,
            main,
            convention,
            module: shader_module(device, "water::water shader", depth_reads.shader()),
            pipelines: Vec::new(),
            layout,
            pipeline_layout,
            uniform,
            samplers,
            dudv_image,
            normal_image,
            ripple,
            body_map,
            bind_group,
        }
    }

    fn make_bind_group(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        uniform: &wgpu::Buffer,
        samplers: &Samplers,
        ripple: &wgpu::TextureView,
        body_map: &wgpu::TextureView,
        targets: &Targets,
    ) -> wgpu::BindGroup {
        let view = wgpu::BindingResource::TextureView;
        let sampler = wgpu::BindingResource::Sampler;
        let resources = [
            buffer_binding(uniform, 0, std::mem::size_of::<GpuWater>()),
            view(&targets.reflection.color_view),
            view(&targets.refraction.color_view),
            sampler(&samplers.screen),
            view(ripple),
            sampler(&samplers.map),
            // The offscreen passes' own depths, never attachments of the water pass.
            view(&targets.refraction.depth_sample_view),
            view(&targets.reflection.depth_sample_view),
            sampler(&samplers.depth),
            view(body_map),
        ];
        // (Binding 5, once the normal map's own, is no longer used.)
        let entries: Vec<wgpu::BindGroupEntry> = [0, 1, 2, 3, 4, 6, 7, 8, 9, 10]
            .into_iter()
            .zip(resources)
            .map(|(binding, resource)| wgpu::BindGroupEntry { binding, resource })
            .collect();
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::water bind group"),
            layout,
            entries: &entries,
        })
    }

    /// The grid for the output size (after a resize).
    pub fn grid(&self) -> ScreenGrid {
        self.grid
    }

    /// Points the bind group at new targets or maps (after a resize or a map
    /// change), and remakes the grid's indices for a new output size.
    pub fn rebuild_bind_group(&mut self, device: &wgpu::Device, targets: &Targets) {
        let grid = ScreenGrid::for_size(targets.output_size);
        if grid != self.grid {
            self.grid = grid;
            self.indices = grid_index_buffer(device, grid);
        }
        self.bind_group = Self::make_bind_group(
            device,
            &self.layout,
            &self.uniform,
            &self.samplers,
            &self.ripple,
            &self.body_map,
            targets,
        );
    }

    /// Replaces the body map (`None`: the blank one).
    pub fn set_body_map(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        map: Option<wgpu::TextureView>,
        targets: &Targets,
    ) {
        self.body_map = map.unwrap_or_else(|| crate::gpu::maps::blank_body_map(device, queue));
        self.rebuild_bind_group(device, targets);
    }

    pub fn set_dudv_map(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        image: &image::RgbaImage,
        targets: &Targets,
    ) {
        self.dudv_image = image.clone();
        self.ripple = ripple_map(device, queue, &self.dudv_image, &self.normal_image);
        self.rebuild_bind_group(device, targets);
    }

    pub fn set_normal_map(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        image: &image::RgbaImage,
        targets: &Targets,
    ) {
        self.normal_image = image.clone();
        self.ripple = ripple_map(device, queue, &self.dudv_image, &self.normal_image);
        self.rebuild_bind_group(device, targets);
    }

    pub fn write(&self, queue: &wgpu::Queue, water: &GpuWater) {
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(water));
    }

    /// Makes the pipeline of this variant if it does not exist yet.
    pub fn ensure(&mut self, device: &wgpu::Device, v: WaterVariant) {
        if self.pipeline(v).is_some() {
            return;
        }
        let pipeline = create_pipeline(
            device,
            PipelineSpec {
                label: "water::water",
                layout: &self.pipeline_layout,
                module: &self.module,
                vs: "vs_water",
                fs: "fs_water",
                format: self.main.color,
                vertex_buffers: &[],
                cull_mode: None,
                depth: Some((self.main.depth, self.convention.compare(), true)),
                convention: self.convention,
                sample_count: self.main.sample_count,
                constants: &v.constants(),
            },
        );
        self.pipelines.push((v.index(), pipeline));
    }

    fn pipeline(&self, v: WaterVariant) -> Option<&wgpu::RenderPipeline> {
        let i = v.index();
        self.pipelines.iter().find(|(k, _)| *k == i).map(|(_, p)| p)
    }

    /// Records the surface (the flat quad, or the displaced surface's grid)
    /// into a pass with the main view and the simulation's heights. Nothing if
    /// the variant was never made.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        main_view: &wgpu::BindGroup,
        simulation: &wgpu::BindGroup,
        v: WaterVariant,
    ) {
        let Some(pipeline) = self.pipeline(v) else {
            return;
        };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, main_view, &[]);
        pass.set_bind_group(1, &self.bind_group, &[]);
        pass.set_bind_group(2, simulation, &[]);
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        if v.grid {
            pass.draw_indexed(6..6 + 3 * self.grid.triangles(), 0, 0..1);
        } else {
            pass.draw_indexed(0..6, 0, 0..1);
        }
    }

    /// How many variants exist (for tests).
    pub fn variant_count(&self) -> usize {
        self.pipelines.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variant_has_its_own_slot() {
        let mut seen = std::collections::HashSet::new();
        for bits in 0..WATER_VARIANTS {
            let on = |b: usize| bits >> b & 1 == 1;
            let v = WaterVariant {
                underwater: on(0),
                blinn: on(1),
                schlick: on(2),
                detail_normals: on(3),
                depth_effects: on(4),
                rejection: on(5),
                simulation: on(6),
                grid: on(7),
                horizon_fade: on(8),
                waves: on(9),
                shaped: on(10),
                flow: on(11),
                foam: on(12),
            };
            assert!(seen.insert(v.index()) && v.index() < WATER_VARIANTS);
        }
    }

    #[test]
    fn the_grid_indices_cover_every_cell_once_with_shared_corners() {
        let (cols, rows) = (5, 3);
        let idx = grid_indices(cols, rows);
        // The flat quad: corners (0,0) (1,0) (0,1) (1,1), split along (0,0)-(1,1).
        assert_eq!(idx[..6], [0, 1, 3, 0, 3, 2]);
        let grid = &idx[6..];
        assert_eq!(grid.len(), 6 * (cols * rows) as usize);
        let corner = |v: u32| glam::Vec2::new((v % (cols + 1)) as f32, (v / (cols + 1)) as f32);
        let mut area = 0.0;
        for t in grid.chunks(3) {
            let [a, b, c] = [corner(t[0]), corner(t[1]), corner(t[2])];
            // Counter-clockwise in grid coordinates, each half a cell.
            let twice = (b - a).perp_dot(c - a);
            assert_eq!(twice, 1.0, "{t:?}");
            area += twice / 2.0;
        }
        assert_eq!(area, (cols * rows) as f32);
        // Every grid vertex is used, shared rather than repeated.
        let used: std::collections::HashSet<u32> = grid.iter().copied().collect();
        assert_eq!(used.len(), ((cols + 1) * (rows + 1)) as usize);
    }

    #[test]
    fn the_screen_grid_has_square_cells_past_every_edge() {
        for size in [(1280, 720), (641, 359), (192, 128), (1, 1), (100, 3000)] {
            let g = ScreenGrid::for_size(size);
            let [cols, rows, hx, hy] = g.uniform(size);
            assert_eq!((cols, rows), (g.cols as f32, g.rows as f32));
            // Cells as wide as high in pixels: 2 * half-span NDC over the cells.
            let px = |half: f32, cells: f32, n: u32| half * n as f32 / cells;
            assert!((px(hx, cols, size.0) - px(hy, rows, size.1)).abs() < 1e-3, "{size:?}");
            assert!((px(hx, cols, size.0) - g.cell).abs() < 1e-3);
            // The span reaches at least a cell past each edge of the screen.
            let cell_x = 2.0 * g.cell / size.0 as f32;
            let cell_y = 2.0 * g.cell / size.1 as f32;
            assert!(
                hx >= 1.0 + cell_x - 1e-5 && hy >= 1.0 + cell_y - 1e-5,
                "{size:?}: {hx} {hy}"
            );
        }
        let g = ScreenGrid::for_size((1280, 720));
        assert_eq!((g.cols, g.rows, g.triangles()), (26, 16, 2 * 26 * 16));
    }
}
