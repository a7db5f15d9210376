//! The sky behind everything: a bufferless fullscreen triangle at the far
//! plane, drawn after a pass's scene with depth test `LessEqual` so it only
//! fills what the scene left empty. One pipeline per target format.

use crate::gpu_util::{PipelineSpec, create_pipeline, pipeline_layout, shader_module};
use crate::shaders;
use crate::targets::{DEPTH_FORMAT, OFFSCREEN_FORMAT};

pub struct Sky {
    /// Into the caller's target (the main pass).
    main: wgpu::RenderPipeline,
    /// Into the reflection and refraction targets.
    offscreen: wgpu::RenderPipeline,
}

impl Sky {
    pub fn new(
        device: &wgpu::Device,
        view_layout: &wgpu::BindGroupLayout,
        output_format: wgpu::TextureFormat,
        output_depth: wgpu::TextureFormat,
    ) -> Self {
        let layout = pipeline_layout(device, "water::sky pipeline layout", &[view_layout]);
        let module = shader_module(device, "water::sky shader", shaders::SKY);
        let pipeline = |label, format, depth| {
            create_pipeline(
                device,
                PipelineSpec {
                    label,
                    layout: &layout,
                    module: &module,
                    vs: "vs_sky",
                    fs: "fs_sky",
                    format,
                    vertex_buffers: &[],
                    cull_mode: None,
                    depth: Some((depth, wgpu::CompareFunction::LessEqual, false)),
                    constants: &[],
                },
            )
        };
        Self {
            main: pipeline("water::sky main", output_format, output_depth),
            offscreen: pipeline("water::sky offscreen", OFFSCREEN_FORMAT, DEPTH_FORMAT),
        }
    }

    /// Draws the sky seen through `view_bind_group` into a pass: `offscreen`
    /// for the reflection and refraction targets, else the main target.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, view_bind_group: &wgpu::BindGroup, offscreen: bool) {
        pass.set_pipeline(if offscreen { &self.offscreen } else { &self.main });
        pass.set_bind_group(0, view_bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
