//! The simulation's GPU side: its grid of state textures and the compute and
//! render pipelines that step, push, read the ground and write the surface.

use super::*;

pub(super) struct Grid {
    pub(super) resolution: u32,
    /// Height and velocity, ping-ponged: `state[current]` holds the latest.
    pub(super) state: [wgpu::Texture; 2],
    pub(super) state_views: [wgpu::TextureView; 2],
    /// What the drawing shaders read (`sim_surface.wgsl`): height, slope
    /// and curvature per cell, made from `state[current]` after the steps.
    pub(super) surface_view: wgpu::TextureView,
    /// The foam the water draws (r), made with the surface from the state's w.
    pub(super) foam_view: wgpu::TextureView,
    pub(super) speed: wgpu::Texture,
    pub(super) speed_view: wgpu::TextureView,
    pub(super) pushed: wgpu::Buffer,
    pub(super) ground_color: wgpu::TextureView,
    pub(super) ground_depth: wgpu::TextureView,
    /// The ground's depth aspect, read by `sim_ground.wgsl`.
    pub(super) ground_depth_sample: wgpu::TextureView,
}

impl Grid {
    pub(super) fn new(device: &wgpu::Device, resolution: u32, formats: OffscreenFormats) -> Self {
        let texture = |label: &str, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: resolution,
                    height: resolution,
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
        let state_usage =
            wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
        let state = [
            texture("water::sim state a", wgpu::TextureFormat::Rgba32Float, state_usage),
            texture("water::sim state b", wgpu::TextureFormat::Rgba32Float, state_usage),
        ];
        let speed = texture("water::sim speed", wgpu::TextureFormat::Rgba32Float, state_usage);
        let surface = texture("water::sim surface", SURFACE_FORMAT, state_usage);
        let foam = texture("water::sim foam", SURFACE_FORMAT, state_usage);
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let ground_depth = texture("water::sim ground depth", formats.depth, attachment);
        Self {
            resolution,
            state_views: [view(&state[0]), view(&state[1])],
            state,
            surface_view: view(&surface),
            foam_view: view(&foam),
            speed_view: view(&speed),
            speed,
            pushed: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("water::sim pushes"),
                size: 4 * u64::from(resolution) * u64::from(resolution),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            ground_color: view(&texture("water::sim ground color", formats.color, attachment)),
            ground_depth: view(&ground_depth),
            ground_depth_sample: depth_only_view(&ground_depth),
        }
    }
}

/// The pipelines and layouts, made once.
pub(super) struct Kernels {
    pub(super) step: wgpu::ComputePipeline,
    pub(super) clear: wgpu::ComputePipeline,
    pub(super) push: wgpu::ComputePipeline,
    pub(super) ground: wgpu::ComputePipeline,
    pub(super) surface: wgpu::ComputePipeline,
    /// The same, writing the foam texture too.
    pub(super) surface_foam: wgpu::ComputePipeline,
    /// A step that simulates the foam too.
    pub(super) step_foam: wgpu::ComputePipeline,
    pub(super) step_layout: wgpu::BindGroupLayout,
    pub(super) surface_layout: wgpu::BindGroupLayout,
    pub(super) push_layout: wgpu::BindGroupLayout,
    pub(super) ground_layout: wgpu::BindGroupLayout,
    pub(super) range_layout: wgpu::BindGroupLayout,
}

/// The surface the drawing shaders read: half floats, so that one filtered
/// lookup blends its four cells (32-bit floats cannot be filtered everywhere).
pub(super) const SURFACE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

pub(super) fn storage_texture_entry(binding: u32, format: wgpu::TextureFormat) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture {
            access: wgpu::StorageTextureAccess::WriteOnly,
            format,
            view_dimension: wgpu::TextureViewDimension::D2,
        },
        count: None,
    }
}

pub(super) fn float_texture_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

pub(super) fn storage_entry(binding: u32, read_only: bool, dynamic: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: dynamic,
            min_binding_size: None,
        },
        count: None,
    }
}

pub(super) fn compute_uniform_entry() -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        visibility: wgpu::ShaderStages::COMPUTE,
        ..uniform_entry(0, std::mem::size_of::<GpuSim>())
    }
}

impl Kernels {
    /// `advect`: the step carries the water along the flow (a river).
    pub(super) fn new(device: &wgpu::Device, convention: DepthConvention, advect: bool) -> Self {
        let layout = |label, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        let step_layout = layout(
            "water::sim step layout",
            &[
                compute_uniform_entry(),
                float_texture_entry(1, wgpu::ShaderStages::COMPUTE),
                storage_texture_entry(2, wgpu::TextureFormat::Rgba32Float),
                float_texture_entry(3, wgpu::ShaderStages::COMPUTE),
                storage_entry(4, false, false),
            ],
        );
        let push_layout = layout(
            "water::sim push layout",
            &[
                compute_uniform_entry(),
                storage_entry(1, true, false),
                storage_entry(2, false, false),
            ],
        );
        let range_layout = layout("water::sim step range layout", &[storage_entry(0, true, true)]);
        let surface_layout = layout(
            "water::sim surface layout",
            &[
                compute_uniform_entry(),
                float_texture_entry(1, wgpu::ShaderStages::COMPUTE),
                storage_texture_entry(2, SURFACE_FORMAT),
                storage_texture_entry(3, SURFACE_FORMAT),
            ],
        );
        let ground_layout = layout(
            "water::sim ground layout",
            &[
                compute_uniform_entry(),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                storage_texture_entry(2, wgpu::TextureFormat::Rgba32Float),
                // The body's outline (`bodies::body_map`): walls outside it.
                float_texture_entry(3, wgpu::ShaderStages::COMPUTE),
            ],
        );
        let pipeline_with = |label: &str,
                             source: &str,
                             entry: &str,
                             layouts: &[&wgpu::BindGroupLayout],
                             extra: &[(&'static str, f64)]| {
            let module = crate::gpu::gpu_util::shader_module(device, label, source);
            let layout = crate::gpu::gpu_util::pipeline_layout(device, label, layouts);
            // The ground's depth runs as the scene's pipelines write it; a
            // flowing body's step advects.
            let constants: Vec<(&str, f64)> = [
                ("REVERSED_DEPTH", f64::from(u8::from(convention.is_reversed()))),
                ("ADVECTION", f64::from(u8::from(advect))),
            ]
            .into_iter()
            .chain(extra.iter().copied())
            .filter(|(name, _)| source.contains(&format!("override {name}")))
            .collect();
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                cache: None,
            })
        };
        let pipeline = |label: &str, source: &str, entry: &str, layouts: &[&wgpu::BindGroupLayout]| {
            pipeline_with(label, source, entry, layouts, &[])
        };
        Self {
            step: pipeline("water::sim step", shaders::SIM_STEP, "step", &[&step_layout]),
            step_foam: pipeline_with(
                "water::sim step with foam",
                shaders::SIM_STEP,
                "step",
                &[&step_layout],
                &[("FOAM", 1.0)],
            ),
            clear: pipeline("water::sim clear", shaders::SIM_STEP, "clear", &[&step_layout]),
            push: pipeline(
                "water::sim push",
                shaders::SIM_PUSH,
                "push",
                &[&push_layout, &range_layout],
            ),
            ground: pipeline("water::sim ground", shaders::SIM_GROUND, "ground", &[&ground_layout]),
            surface: pipeline(
                "water::sim surface",
                shaders::SIM_SURFACE,
                "surface",
                &[&surface_layout],
            ),
            surface_foam: pipeline_with(
                "water::sim surface and foam",
                shaders::SIM_SURFACE,
                "surface",
                &[&surface_layout],
                &[("FOAM", 1.0)],
            ),
            step_layout,
            surface_layout,
            push_layout,
            ground_layout,
            range_layout,
        }
    }
}

/// Bind group entries numbered in order.
pub(super) fn entries(list: Vec<wgpu::BindingResource<'_>>) -> Vec<wgpu::BindGroupEntry<'_>> {
    list.into_iter()
        .enumerate()
        .map(|(i, resource)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource,
        })
        .collect()
}

pub(super) fn render_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    [state, foam]: [&wgpu::TextureView; 2],
    uniform: &wgpu::Buffer,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("water::simulation"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(state),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: buffer_binding(uniform, 0, std::mem::size_of::<GpuSim>()),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: wgpu::BindingResource::TextureView(foam),
            },
        ],
    })
}
