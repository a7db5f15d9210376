//! Small wgpu helpers shared by the passes: bind group layout entries,
//! textures from images, and render pipelines from a short description.

use crate::gpu::formats::{DepthConvention, pipeline_constants};
use crate::gpu::maps;
use wgpu::util::DeviceExt;

/// A uniform buffer of at least `size` bytes at `binding`, seen by the vertex
/// and fragment stages.
pub fn uniform_entry(binding: u32, size: usize) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size as u64),
        },
        count: None,
    }
}

/// A filterable 2D float texture at `binding`, for the fragment stage.
pub fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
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

/// A 2D depth texture at `binding`, for the fragment stage.
pub fn depth_texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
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

/// A sampler at `binding` for the fragment stage: filtering, or
/// non-filtering when `filtering` is false.
pub fn sampler_entry(binding: u32, filtering: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(if filtering {
            wgpu::SamplerBindingType::Filtering
        } else {
            wgpu::SamplerBindingType::NonFiltering
        }),
        count: None,
    }
}

/// A whole buffer, or `size` bytes of it from `offset`, as a binding.
pub fn buffer_binding(buffer: &wgpu::Buffer, offset: u64, size: usize) -> wgpu::BindingResource<'_> {
    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
        buffer,
        offset,
        size: wgpu::BufferSize::new(size as u64),
    })
}

/// An RGBA8 texture with its mip chain, downscaled (with a warning) to fit the device.
pub fn texture_from_image(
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

/// A render pipeline in a few fields; the rest is what every pipeline
/// of the crate shares (no blending, triangle lists).
pub struct PipelineSpec<'a> {
    pub label: &'a str,
    pub layout: &'a wgpu::PipelineLayout,
    pub module: &'a wgpu::ShaderModule,
    pub vs: &'a str,
    pub fs: &'a str,
    pub format: wgpu::TextureFormat,
    pub vertex_buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    pub cull_mode: Option<wgpu::Face>,
    /// Depth format, compare function and whether depth is written.
    pub depth: Option<(wgpu::TextureFormat, wgpu::CompareFunction, bool)>,
    /// The depth convention the shaders read depth in (`REVERSED_DEPTH`).
    pub convention: DepthConvention,
    pub sample_count: u32,
    /// Overrides of the fragment stage, besides the output encoding.
    pub constants: &'a [(&'a str, f64)],
}

pub fn create_pipeline(device: &wgpu::Device, spec: PipelineSpec<'_>) -> wgpu::RenderPipeline {
    let mut constants = pipeline_constants(spec.format, spec.convention).to_vec();
    constants.extend_from_slice(spec.constants);
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(spec.layout),
        // The override constants reach both stages (the water's vertex
        // stage displaces the surface only in its simulated variant).
        vertex: wgpu::VertexState {
            module: spec.module,
            entry_point: Some(spec.vs),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants: &constants,
                ..Default::default()
            },
            buffers: spec.vertex_buffers,
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: spec.cull_mode,
            ..Default::default()
        },
        depth_stencil: spec.depth.map(|(format, compare, write)| wgpu::DepthStencilState {
            format,
            depth_write_enabled: Some(write),
            depth_compare: Some(compare),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: spec.sample_count,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module: spec.module,
            entry_point: Some(spec.fs),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants: &constants,
                ..Default::default()
            },
            targets: &[Some(spec.format.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// A shader module from composed WGSL.
pub fn shader_module(device: &wgpu::Device, label: &str, source: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// A pipeline layout from bind group layouts.
pub fn pipeline_layout(device: &wgpu::Device, label: &str, groups: &[&wgpu::BindGroupLayout]) -> wgpu::PipelineLayout {
    let groups: Vec<Option<&wgpu::BindGroupLayout>> = groups.iter().map(|g| Some(*g)).collect();
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &groups,
        immediate_size: 0,
    })
}
