//! Draws a texture over the whole viewport of a render pass: the renderer's
//! reflection/refraction debug views, and a window showing a rendered frame.

use crate::gpu::formats::DepthConvention;
use crate::gpu::gpu_util::{
    PipelineSpec, create_pipeline, pipeline_layout, sampler_entry, shader_module, texture_entry,
};
use crate::shaders;

/// A fullscreen-triangle pipeline for one target format.
pub struct Blitter {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

impl Blitter {
    /// A blitter drawing into targets of `format` (sRGB encoded in the
    /// shader when `format` is not an sRGB format), in a pass without depth.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        Self::for_target(device, format, None, DepthConvention::Forward, 1)
    }

    /// A blitter for a pass with a depth attachment of `depth` format and
    /// `sample_count` samples: a debug view drawn inside an app's main pass.
    /// It writes the near plane's depth (in `convention`) everywhere, so
    /// nothing the app draws after it shows over it.
    pub fn for_target(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        depth: Option<wgpu::TextureFormat>,
        convention: DepthConvention,
        sample_count: u32,
    ) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water::blit layout"),
            entries: &[texture_entry(0), sampler_entry(1, true)],
        });
        let pipeline_layout = pipeline_layout(device, "water::blit pipeline layout", &[&layout]);
        let module = shader_module(device, "water::blit shader", shaders::BLIT);
        let pipeline = create_pipeline(
            device,
            PipelineSpec {
                label: "water::blit",
                layout: &pipeline_layout,
                module: &module,
                vs: "vs_blit",
                fs: "fs_blit",
                format,
                vertex_buffers: &[],
                cull_mode: None,
                depth: depth.map(|d| (d, wgpu::CompareFunction::Always, true)),
                convention,
                sample_count,
                constants: &[],
            },
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("water::blit sampler"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            pipeline,
            layout,
            sampler,
        }
    }

    /// A bind group for a source texture view (create once per texture).
    pub fn bind_group(&self, device: &wgpu::Device, label: &str, source: &wgpu::TextureView) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(source),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        })
    }

    /// Draws the source of `bind_group` over the pass's viewport.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, bind_group: &wgpu::BindGroup) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
