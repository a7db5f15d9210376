//! The sky behind everything: a bufferless fullscreen triangle at the far
//! plane, drawn after a pass's scene with the depth test that passes at the
//! far plane (`LessEqual`, or `GreaterEqual` under reversed depth), so it
//! only fills what the scene left empty. One pipeline per target.

use crate::gpu::formats::DepthConvention;
use crate::gpu::gpu_util::{PipelineSpec, create_pipeline, pipeline_layout, shader_module};
use crate::shaders;
use crate::technique::targets::{MainFormats, OffscreenFormats};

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
        main: MainFormats,
        offscreen: OffscreenFormats,
        convention: DepthConvention,
    ) -> Self {
        let layout = pipeline_layout(device, "water::sky pipeline layout", &[view_layout]);
        let module = shader_module(device, "water::sky shader", shaders::SKY);
        let pipeline = |label, format, depth, sample_count| {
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
                    depth: Some((depth, convention.compare_or_equal(), false)),
                    convention,
                    sample_count,
                    constants: &[],
                },
            )
        };
        Self {
            main: pipeline("water::sky main", main.color, main.depth, main.sample_count),
            offscreen: pipeline("water::sky offscreen", offscreen.color, offscreen.depth, 1),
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
