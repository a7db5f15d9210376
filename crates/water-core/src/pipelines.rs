//! Every render pipeline of the renderer. The scene and water fragment
//! shaders are specialised with WGSL `override` constants for what a pass
//! needs (caustics, the view from below, the highlight and Fresnel models),
//! so code a frame cannot use is compiled out rather than run and discarded:
//! a CPU rasterizer runs both sides of every branch, and lavapipe must not
//! branch on uniforms at all (see `shaders/water.wgsl`). Each variant is
//! made the first time a frame needs it and kept.

use crate::gpu_types::GpuVertex;
use crate::shaders;
use crate::targets::{DEPTH_FORMAT, OFFSCREEN_FORMAT};

/// Compile-time switches of the scene's fragment shader.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct SceneVariant {
    /// The caustic pattern on terrain under the water.
    pub caustics: bool,
    /// The eye is under water: what lies under it is fogged.
    pub underwater: bool,
}

impl SceneVariant {
    fn index(self) -> usize {
        usize::from(self.caustics) | usize::from(self.underwater) << 1
    }

    fn constants(self) -> [(&'static str, f64); 2] {
        [
            ("CAUSTICS", f64::from(u8::from(self.caustics))),
            ("UNDERWATER", f64::from(u8::from(self.underwater))),
        ]
    }
}

/// Compile-time switches of the water's fragment shader.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct WaterVariant {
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

impl WaterVariant {
    fn index(self) -> usize {
        [
            self.underwater,
            self.blinn,
            self.schlick,
            self.detail_normals,
            self.depth_effects,
            self.rejection,
        ]
        .iter()
        .enumerate()
        .map(|(bit, &on)| usize::from(on) << bit)
        .sum()
    }

    fn constants(self) -> [(&'static str, f64); 6] {
        let f = |on: bool| f64::from(u8::from(on));
        [
            ("UNDERWATER", f(self.underwater)),
            ("BLINN", f(self.blinn)),
            ("SCHLICK", f(self.schlick)),
            ("DETAIL_NORMALS", f(self.detail_normals)),
            ("DEPTH_EFFECTS", f(self.depth_effects)),
            ("REJECTION", f(self.rejection)),
        ]
    }
}

/// Which scene pipeline: the main pass, or an offscreen pass clipped by
/// `discard` or by hardware clip distances.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SceneKind {
    Main = 0,
    Discard = 1,
    Clipped = 2,
}

struct Spec<'a> {
    label: &'a str,
    module: &'a wgpu::ShaderModule,
    vs: &'a str,
    fs: &'a str,
    format: wgpu::TextureFormat,
    vertex: bool,
    depth: Option<(wgpu::CompareFunction, bool)>,
    /// Overrides of the fragment stage, besides the output encoding.
    constants: &'a [(&'a str, f64)],
}

fn create(device: &wgpu::Device, layout: &wgpu::PipelineLayout, spec: Spec<'_>) -> wgpu::RenderPipeline {
    let mut constants = crate::blit::output_constants(spec.format).to_vec();
    constants.extend_from_slice(spec.constants);
    let buffers = [Some(GpuVertex::layout())];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: spec.module,
            entry_point: Some(spec.vs),
            compilation_options: Default::default(),
            buffers: if spec.vertex { &buffers } else { &[] },
        },
        // Double-sided: OBJ winding is unreliable, and the mirror flips it.
        primitive: wgpu::PrimitiveState {
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: spec.depth.map(|(compare, write)| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(compare),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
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

const WATER_VARIANTS: usize = 64;

const LESS: Option<(wgpu::CompareFunction, bool)> = Some((wgpu::CompareFunction::Less, true));

pub(crate) struct Pipelines {
    output_format: wgpu::TextureFormat,
    scene_layout: wgpu::PipelineLayout,
    water_layout: wgpu::PipelineLayout,
    scene_module: wgpu::ShaderModule,
    /// With `@builtin(clip_distances)`; only where the device has `CLIP_DISTANCES`.
    scene_clipped_module: Option<wgpu::ShaderModule>,
    water_module: wgpu::ShaderModule,
    /// `[kind][variant]`, made on first use.
    scene: [[Option<wgpu::RenderPipeline>; 4]; 3],
    water: [Option<wgpu::RenderPipeline>; WATER_VARIANTS],
    pub sky_main: wgpu::RenderPipeline,
    pub sky_offscreen: wgpu::RenderPipeline,
}

impl Pipelines {
    /// `frame`, `material` and `water` are the bind-group layouts of groups
    /// 0 and 1. Makes the sky pipelines and the modules; scene and water
    /// variants come with [`Pipelines::ensure_scene`] / [`Pipelines::ensure_water`].
    pub fn new(
        device: &wgpu::Device,
        output_format: wgpu::TextureFormat,
        frame: &wgpu::BindGroupLayout,
        material: &wgpu::BindGroupLayout,
        water: &wgpu::BindGroupLayout,
        hardware_clip: bool,
    ) -> Self {
        let layout = |label, groups: &[Option<&wgpu::BindGroupLayout>]| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let module = |label: &str, src: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(src.into()),
            })
        };
        let sky_layout = layout("water::sky pipeline layout", &[Some(frame)]);
        let sky_module = module("water::sky shader", shaders::SKY);
        let sky = |label, format| {
            create(
                device,
                &sky_layout,
                Spec {
                    label,
                    module: &sky_module,
                    vs: "vs_sky",
                    fs: "fs_sky",
                    format,
                    vertex: false,
                    depth: Some((wgpu::CompareFunction::LessEqual, false)),
                    constants: &[],
                },
            )
        };
        Self {
            output_format,
            scene_layout: layout("water::scene pipeline layout", &[Some(frame), Some(material)]),
            water_layout: layout("water::water pipeline layout", &[Some(frame), Some(water)]),
            scene_module: module("water::scene shader", shaders::SCENE),
            scene_clipped_module: hardware_clip.then(|| module("water::scene clipped shader", shaders::SCENE_CLIPPED)),
            water_module: module("water::water shader", shaders::WATER),
            scene: Default::default(),
            water: std::array::from_fn(|_| None),
            sky_main: sky("water::sky main", output_format),
            sky_offscreen: sky("water::sky offscreen", OFFSCREEN_FORMAT),
        }
    }

    /// Makes the scene pipeline of this kind and variant if it does not
    /// exist yet. A clipped pipeline needs `CLIP_DISTANCES` (else nothing).
    pub fn ensure_scene(&mut self, device: &wgpu::Device, kind: SceneKind, v: SceneVariant) {
        if self.scene[kind as usize][v.index()].is_some() {
            return;
        }
        let (label, module, vs, fs, format) = match kind {
            SceneKind::Main => (
                "water::scene main",
                &self.scene_module,
                "vs_scene",
                "fs_scene",
                self.output_format,
            ),
            SceneKind::Discard => (
                "water::scene offscreen discard",
                &self.scene_module,
                "vs_scene",
                "fs_scene_discard",
                OFFSCREEN_FORMAT,
            ),
            SceneKind::Clipped => match &self.scene_clipped_module {
                Some(m) => (
                    "water::scene offscreen clipped",
                    m,
                    "vs_scene_clipped",
                    "fs_scene",
                    OFFSCREEN_FORMAT,
                ),
                None => return,
            },
        };
        let pipeline = create(
            device,
            &self.scene_layout,
            Spec {
                label,
                module,
                vs,
                fs,
                format,
                vertex: true,
                depth: LESS,
                constants: &v.constants(),
            },
        );
        self.scene[kind as usize][v.index()] = Some(pipeline);
    }

    /// Makes the water pipeline of this variant if it does not exist yet.
    pub fn ensure_water(&mut self, device: &wgpu::Device, v: WaterVariant) {
        if self.water[v.index()].is_some() {
            return;
        }
        let pipeline = create(
            device,
            &self.water_layout,
            Spec {
                label: "water::water",
                module: &self.water_module,
                vs: "vs_water",
                fs: "fs_water",
                format: self.output_format,
                vertex: false,
                depth: LESS,
                constants: &v.constants(),
            },
        );
        self.water[v.index()] = Some(pipeline);
    }

    pub fn scene(&self, kind: SceneKind, v: SceneVariant) -> Option<&wgpu::RenderPipeline> {
        self.scene[kind as usize][v.index()].as_ref()
    }

    pub fn water(&self, v: WaterVariant) -> Option<&wgpu::RenderPipeline> {
        self.water[v.index()].as_ref()
    }

    /// How many scene and water variants exist (for tests).
    pub fn variant_count(&self) -> usize {
        self.scene.iter().flatten().flatten().count() + self.water.iter().flatten().count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variant_has_its_own_slot() {
        let mut seen = std::collections::HashSet::new();
        for caustics in [false, true] {
            for underwater in [false, true] {
                assert!(seen.insert(SceneVariant { caustics, underwater }.index()));
            }
        }
        assert!(seen.iter().all(|&i| i < 4));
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
            };
            assert!(seen.insert(v.index()) && v.index() < WATER_VARIANTS);
        }
    }
}
