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
}

const WATER_VARIANTS: usize = 128;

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
        ]
        .iter()
        .enumerate()
        .map(|(bit, &on)| usize::from(on) << bit)
        .sum()
    }

    fn constants(self) -> [(&'static str, f64); 7] {
        let f = |on: bool| f64::from(u8::from(on));
        [
            ("SIMULATION", f(self.simulation)),
            ("UNDERWATER", f(self.underwater)),
            ("BLINN", f(self.blinn)),
            ("SCHLICK", f(self.schlick)),
            ("DETAIL_NORMALS", f(self.detail_normals)),
            ("DEPTH_EFFECTS", f(self.depth_effects)),
            ("REJECTION", f(self.rejection)),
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
    pipelines: [Option<wgpu::RenderPipeline>; WATER_VARIANTS],
    uniform: wgpu::Buffer,
    samplers: Samplers,
    dudv: wgpu::TextureView,
    normal: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
    /// The flat quad's 6 indices, then the grid's (shared vertices, so each
    /// is shaded once, not six times).
    indices: wgpu::Buffer,
    grid_cells: u32,
}

/// Indices of a `cells` x `cells` grid of quads whose vertex `j * (cells + 1) + i`
/// is corner `(i, j)`, each quad split along the same diagonal as the flat quad.
pub(crate) fn grid_indices(cells: u32) -> Vec<u32> {
    let row = cells + 1;
    let mut out = Vec::with_capacity(6 * (cells * cells) as usize);
    for j in 0..cells {
        for i in 0..cells {
            let (a, b, c, d) = (j * row + i, j * row + i + 1, (j + 1) * row + i, (j + 1) * row + i + 1);
            out.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    out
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
        grid_cells: u32,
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
                texture_entry(5),
                sampler_entry(6, true),
                depth_reads.entry(7),
                depth_reads.entry(8),
                sampler_entry(9, false),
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
        let map = |label, image: &image::RgbaImage| {
            texture_from_image(device, queue, label, image, wgpu::TextureFormat::Rgba8Unorm)
                .create_view(&Default::default())
        };
        let dudv = map("water::dudv map", &maps::procedural_dudv(256, 11));
        let normal = map("water::normal map", &maps::procedural_normal(256, 11));
        let samplers = Samplers::new(device);
        let bind_group = Self::make_bind_group(device, &layout, &uniform, &samplers, &dudv, &normal, targets);
        let mut indices = grid_indices(1);
        indices.extend(grid_indices(grid_cells));
        let indices = wgpu::util::DeviceExt::create_buffer_init(
            device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("water::water grid indices"),
                contents: bytemuck::cast_slice(&indices),
                usage: wgpu::BufferUsages::INDEX,
            },
        );
        Self {
            indices,
            grid_cells,
            main,
            convention,
            module: shader_module(device, "water::water shader", depth_reads.shader()),
            pipelines: std::array::from_fn(|_| None),
            layout,
            pipeline_layout,
            uniform,
            samplers,
            dudv,
            normal,
            bind_group,
        }
    }

    fn make_bind_group(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        uniform: &wgpu::Buffer,
        samplers: &Samplers,
        dudv: &wgpu::TextureView,
        normal: &wgpu::TextureView,
        targets: &Targets,
    ) -> wgpu::BindGroup {
        let view = wgpu::BindingResource::TextureView;
        let sampler = wgpu::BindingResource::Sampler;
        let resources = [
            buffer_binding(uniform, 0, std::mem::size_of::<GpuWater>()),
            view(&targets.reflection.color_view),
            view(&targets.refraction.color_view),
            sampler(&samplers.screen),
            view(dudv),
            view(normal),
            sampler(&samplers.map),
            // The offscreen passes' own depths, never attachments of the water pass.
            view(&targets.refraction.depth_sample_view),
            view(&targets.reflection.depth_sample_view),
            sampler(&samplers.depth),
        ];
        let entries: Vec<wgpu::BindGroupEntry> = resources
            .into_iter()
            .enumerate()
            .map(|(i, resource)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource,
            })
            .collect();
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::water bind group"),
            layout,
            entries: &entries,
        })
    }

    /// Points the bind group at new targets or maps (after a resize or a map change).
    pub fn rebuild_bind_group(&mut self, device: &wgpu::Device, targets: &Targets) {
        self.bind_group = Self::make_bind_group(
            device,
            &self.layout,
            &self.uniform,
            &self.samplers,
            &self.dudv,
            &self.normal,
            targets,
        );
    }

    pub fn set_dudv_map(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        image: &image::RgbaImage,
        targets: &Targets,
    ) {
        let t = texture_from_image(device, queue, "water::dudv map", image, wgpu::TextureFormat::Rgba8Unorm);
        self.dudv = t.create_view(&Default::default());
        self.rebuild_bind_group(device, targets);
    }

    pub fn set_normal_map(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        image: &image::RgbaImage,
        targets: &Targets,
    ) {
        let t = texture_from_image(
            device,
            queue,
            "water::normal map",
            image,
            wgpu::TextureFormat::Rgba8Unorm,
        );
        self.normal = t.create_view(&Default::default());
        self.rebuild_bind_group(device, targets);
    }

    pub fn write(&self, queue: &wgpu::Queue, water: &GpuWater) {
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(water));
    }

    /// Makes the pipeline of this variant if it does not exist yet.
    pub fn ensure(&mut self, device: &wgpu::Device, v: WaterVariant) {
        if self.pipelines[v.index()].is_some() {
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
        self.pipelines[v.index()] = Some(pipeline);
    }

    /// Records the surface (`cells` x `cells` quads: 1, or the grid's) into a
    /// pass with the main view and the simulation's heights. Nothing if the
    /// variant was never made.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        main_view: &wgpu::BindGroup,
        simulation: &wgpu::BindGroup,
        v: WaterVariant,
        cells: u32,
    ) {
        let Some(pipeline) = &self.pipelines[v.index()] else {
            return;
        };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, main_view, &[]);
        pass.set_bind_group(1, &self.bind_group, &[]);
        pass.set_bind_group(2, simulation, &[]);
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        if cells == 1 {
            pass.draw_indexed(0..6, 0, 0..1);
        } else {
            debug_assert_eq!(cells, self.grid_cells);
            pass.draw_indexed(6..6 + 6 * self.grid_cells * self.grid_cells, 0, 0..1);
        }
    }

    /// How many variants exist (for tests).
    pub fn variant_count(&self) -> usize {
        self.pipelines.iter().flatten().count()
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
            };
            assert!(seen.insert(v.index()) && v.index() < WATER_VARIANTS);
        }
    }

    #[test]
    fn the_grid_indices_cover_every_cell_once_with_shared_corners() {
        // The flat quad: corners (0,0) (1,0) (0,1) (1,1), split along (0,0)-(1,1).
        assert_eq!(grid_indices(1), vec![0, 1, 3, 0, 3, 2]);
        let n = 5;
        let idx = grid_indices(n);
        assert_eq!(idx.len(), 6 * (n * n) as usize);
        let corner = |v: u32| glam::Vec2::new((v % (n + 1)) as f32, (v / (n + 1)) as f32);
        let mut area = 0.0;
        for t in idx.chunks(3) {
            let [a, b, c] = [corner(t[0]), corner(t[1]), corner(t[2])];
            // Counter-clockwise in (x, z), each half a cell.
            let twice = (b - a).perp_dot(c - a);
            assert_eq!(twice, 1.0, "{t:?}");
            area += twice / 2.0;
        }
        assert_eq!(area, (n * n) as f32);
        // Every vertex of the (n + 1)^2 is used: shared, not repeated.
        let used: std::collections::HashSet<u32> = idx.iter().copied().collect();
        assert_eq!(used.len(), ((n + 1) * (n + 1)) as usize);
    }
}
