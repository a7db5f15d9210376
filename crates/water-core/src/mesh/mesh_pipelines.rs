//! The mesh scene's pipelines: one per target format, clip method and
//! shader variant, each made the first time a frame needs it and kept. The
//! fragment shader is specialised with WGSL `override` constants (caustics,
//! the view from below), so code a pass cannot use is compiled out rather
//! than run and discarded: a CPU rasterizer runs both sides of every
//! branch, and lavapipe must not branch on uniforms at all.

use crate::gpu::formats::DepthConvention;
use crate::gpu::gpu_types::GpuVertex;
use crate::gpu::gpu_util::{PipelineSpec, create_pipeline, pipeline_layout, shader_module};
use crate::shaders;
use crate::technique::view::{ClipMethod, TargetKey};

/// Compile-time switches of the scene's fragment shader.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub(crate) struct SceneVariant {
    /// The caustic pattern on terrain under the water.
    pub caustics: bool,
    /// The eye is under water: what lies under it is fogged.
    pub underwater: bool,
    /// The caustics follow the simulated surface.
    pub simulation: bool,
}

impl SceneVariant {
    fn constants(self) -> [(&'static str, f64); 3] {
        let f = |on: bool| f64::from(u8::from(on));
        [
            ("CAUSTICS", f(self.caustics)),
            ("UNDERWATER", f(self.underwater)),
            ("SIMULATION", f(self.simulation && self.caustics)),
        ]
    }
}

/// What a pipeline is made for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct PipelineKey {
    pub target: TargetKey,
    pub convention: DepthConvention,
    pub clip: ClipMethod,
    pub variant: SceneVariant,
}

impl PipelineKey {
    /// Oblique clipping needs nothing of the shader: the same pipeline as none.
    fn normalized(self) -> Self {
        Self {
            clip: if self.clip == ClipMethod::Oblique {
                ClipMethod::None
            } else {
                self.clip
            },
            ..self
        }
    }
}

pub(crate) struct MeshPipelines {
    layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    /// With `@builtin(clip_distances)`; only where the device has `CLIP_DISTANCES`.
    clipped_module: Option<wgpu::ShaderModule>,
    made: Vec<(PipelineKey, wgpu::RenderPipeline)>,
}

impl MeshPipelines {
    /// `view`, `material` and `simulation` are the layouts of groups 0, 1 and 2.
    pub fn new(
        device: &wgpu::Device,
        view: &wgpu::BindGroupLayout,
        material: &wgpu::BindGroupLayout,
        simulation: &wgpu::BindGroupLayout,
    ) -> Self {
        let hardware = device.features().contains(wgpu::Features::CLIP_DISTANCES);
        Self {
            layout: pipeline_layout(device, "water::mesh pipeline layout", &[view, material, simulation]),
            module: shader_module(device, "water::mesh shader", shaders::SCENE),
            clipped_module: hardware
                .then(|| shader_module(device, "water::mesh clipped shader", shaders::SCENE_CLIPPED)),
            made: Vec::new(),
        }
    }

    /// Makes the pipeline for `key` if it does not exist yet. A hardware-
    /// clipped pipeline needs `CLIP_DISTANCES` (else nothing is made).
    pub fn ensure(&mut self, device: &wgpu::Device, key: PipelineKey) {
        let key = key.normalized();
        if self.get(key).is_some() {
            return;
        }
        let (label, module, vs, fs) = match key.clip {
            ClipMethod::None | ClipMethod::Oblique => ("water::mesh", &self.module, "vs_scene", "fs_scene"),
            ClipMethod::Discard => ("water::mesh discard", &self.module, "vs_scene", "fs_scene_discard"),
            ClipMethod::Hardware => match &self.clipped_module {
                Some(m) => ("water::mesh clipped", m, "vs_scene_clipped", "fs_scene"),
                None => return,
            },
        };
        let buffers = [Some(GpuVertex::layout())];
        let pipeline = create_pipeline(
            device,
            PipelineSpec {
                label,
                layout: &self.layout,
                module,
                vs,
                fs,
                format: key.target.color_format,
                vertex_buffers: &buffers,
                // Double-sided: OBJ winding is unreliable, and the mirror flips it.
                cull_mode: None,
                depth: Some((key.target.depth_format, key.target.depth_compare, true)),
                convention: key.convention,
                sample_count: key.target.sample_count,
                constants: &key.variant.constants(),
            },
        );
        self.made.push((key, pipeline));
    }

    pub fn get(&self, key: PipelineKey) -> Option<&wgpu::RenderPipeline> {
        let key = key.normalized();
        self.made.iter().find(|(k, _)| *k == key).map(|(_, p)| p)
    }

    /// How many pipelines exist (for tests).
    pub fn count(&self) -> usize {
        self.made.len()
    }
}
