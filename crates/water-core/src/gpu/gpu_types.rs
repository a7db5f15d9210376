//! `#[repr(C)]` structs shared with WGSL. Each has a twin in `shaders/`
//! whose size a test checks through naga.

use bytemuck::{Pod, Zeroable};

/// One scene vertex: 28 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuVertex {
    /// World-space position, metres.
    pub position: [f32; 3],
    /// Unit normal as snorm8 (w unused).
    pub normal: [i8; 4],
    /// sRGB colour as unorm8 (a unused).
    pub color: [u8; 4],
    /// Texture coordinates (repeating beyond 0..1 where the material wraps).
    pub uv: [f32; 2],
}

impl GpuVertex {
    /// Shader locations 0..=3: position, normal, colour, uv.
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 4] = wgpu::vertex_attr_array![
        0 => Float32x3,
        1 => Snorm8x4,
        2 => Unorm8x4,
        3 => Float32x2,
    ];

    /// The vertex buffer layout of [`GpuVertex::ATTRIBUTES`], one vertex per
    /// 28-byte step.
    pub fn layout() -> wgpu::VertexBufferLayout<'static> {
        wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<GpuVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &Self::ATTRIBUTES,
        }
    }

    /// Normalises `n` (+Y where it has no direction) and packs it as snorm8.
    pub fn pack_normal(n: glam::Vec3) -> [i8; 4] {
        let n = n.normalize_or(glam::Vec3::Y);
        let q = |c: f32| (c.clamp(-1.0, 1.0) * 127.0).round() as i8;
        [q(n.x), q(n.y), q(n.z), 0]
    }

    /// Packs an sRGB colour, each channel clamped to 0..=1, as unorm8 with
    /// alpha 255.
    pub fn pack_color(c: [f32; 3]) -> [u8; 4] {
        let q = |c: f32| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
        [q(c[0]), q(c[1]), q(c[2]), 255]
    }
}

/// Twin of `WaterView` in `water_view.wgsl`: one pass's view, the uniform
/// of every scene pass's group 0 (an app's shaders read it too).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuWaterView {
    /// World to clip space of the pass (column-major), as in
    /// [`PassView::clip_from_world`](crate::PassView::clip_from_world).
    pub clip_from_world: [[f32; 4]; 4],
    /// Its inverse (column-major), for world positions from depth.
    pub world_from_clip: [[f32; 4]; 4],
    /// xyz: the eye this pass sees from; w: animation time in seconds.
    pub eye_time: [f32; 4],
    /// `dot(clip_plane, (world, 1)) >= 0` is kept.
    pub clip_plane: [f32; 4],
    /// xyz: unit vector towards the sun; w: water height in metres.
    pub sun_water_height: [f32; 4],
    /// rgb: linear sun colour; w: haze density per metre.
    pub sun_color_haze: [f32; 4],
    /// x: pass (0 reflection, 1 refraction, 2 main, 3 ground), y: 1 when the
    /// winding is mirrored, z: 1 when the eye is under water, w: projection
    /// scale in pixels.
    pub pass_info: [f32; 4],
    /// x: 1 when the water reaches the horizon (the sky below the horizon is
    /// open water); y: 1 when depth is reversed; z: 1 when the pass's colour
    /// target needs the shader to encode sRGB; w: the pass's sample count.
    pub flags: [f32; 4],
}

/// Twin of `Water` in `water.wgsl`: the water pass's parameters.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuWater {
    /// rgb: water tint; w: tint strength.
    pub tint: [f32; 4],
    /// x: water height, y: distortion strength, z: map scroll speed, w: DU/DV tiling.
    pub surface: [f32; 4],
    /// x: Fresnel power r, y: specular shininess, z: specular strength, w: normal flatness.
    pub optics: [f32; 4],
    /// xy: min corner (x, z) of the water, zw: max corner.
    pub extent: [f32; 4],
    /// x: debug view (0 final, 1 fresnel, 2 depth, 3 normals), y, z: distance
    /// (m) at which the water starts and ends fading into the sky (0, 0:
    /// never), w: unused.
    pub mode: [f32; 4],
    /// x: shore softness (m), y, z: unused, w: foreground rejection (0/1).
    pub depth: [f32; 4],
    /// rgb: absorption per metre; w: edge fade (uv).
    pub absorption: [f32; 4],
    /// rgb: deep colour; w: underwater fog per metre.
    pub deep_color: [f32; 4],
    /// x: amplitude (m), y: wavelength (m), z: steepness, w: how far (m)
    /// from the eye the grid's rows above the horizon are laid.
    pub waves: [f32; 4],
    /// x: normal map strength, yzw: unused.
    pub shading: [f32; 4],
    /// Row 4 of the refraction pass's `world_from_clip`: view depth of a
    /// refraction depth texel is `1 / dot(row, (ndc, depth, 1))`.
    pub refraction_depth_row: [f32; 4],
    /// The same for the reflection pass.
    pub reflection_depth_row: [f32; 4],
    /// The displaced surface's grid on screen: x, y cells across and down,
    /// z, w the half-width and half-height it spans in NDC.
    pub grid: [f32; 4],
}

/// Twin of `MeshShading` in `scene.wgsl`: the mesh scene's lighting beyond the view.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuMeshShading {
    /// rgb: deep water colour; w: caustic strength.
    pub deep_color_caustics: [f32; 4],
    /// rgb: underwater fog colour; w: underwater fog per metre.
    pub fog: [f32; 4],
    /// Where the model is (column-major): the identity, or a floating
    /// model's pose (`MeshScene::set_pose`).
    pub world_from_model: [[f32; 4]; 4],
}

/// Twin of `OcclusionBoxes` in `occlusion.wgsl`: the boxes of the bodies
/// of water an occlusion query each tests.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuOcclusionBoxes {
    pub clip_from_world: [[f32; 4]; 4],
    /// Box `i`: its least corner at `2i`, its greatest at `2i + 1` (w unused).
    pub corners: [[f32; 4]; 2 * crate::gpu::limits::MAX_BODIES],
}

/// Twin of `Sim` in `sim_common.wgsl` and `WaterSim` in `sim_sample.wgsl`:
/// the wave simulation's grid and parameters.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuSim {
    /// xy: min corner (x, z) of the simulated rectangle, zw: max corner.
    pub rect: [f32; 4],
    /// x: cells per side, y: cell size along x (m), z: along z, w: time step (s).
    pub grid: [f32; 4],
    /// x: deep-water wave speed (m/s), y: velocity kept per step, z: 1 when
    /// waves slow in shallow water, w: water height.
    pub waves: [f32; 4],
    /// x, y: the ground pass's top and bottom heights, z: the height the
    /// height view shows as white (a quarter of the strongest push), w: 1
    /// when the simulation has moved.
    pub ground: [f32; 4],
    /// x: the crest height (m) at which the water foams, y: foam kept per
    /// step, z: foam made per step by a crest twice that height, w: unused.
    pub foam: [f32; 4],
}

/// Uniform offsets must be multiples of this (the WebGPU minimum, which every
/// device accepts).
pub const UNIFORM_ALIGN: usize = 256;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_what_the_offsets_assume() {
        assert_eq!(std::mem::size_of::<GpuVertex>(), 28);
        assert!(std::mem::size_of::<GpuWaterView>() <= UNIFORM_ALIGN);
        assert_eq!(std::mem::size_of::<GpuWaterView>() % 16, 0);
        assert_eq!(std::mem::size_of::<GpuWater>() % 16, 0);
    }

    #[test]
    fn normals_and_colours_pack() {
        assert_eq!(GpuVertex::pack_normal(glam::Vec3::Y), [0, 127, 0, 0]);
        assert_eq!(GpuVertex::pack_normal(glam::Vec3::ZERO), [0, 127, 0, 0]);
        assert_eq!(GpuVertex::pack_color([1.0, 0.0, 2.0]), [255, 0, 255, 255]);
    }
}
