//! `#[repr(C)]` structs shared with WGSL. Each has a twin in `shaders/`
//! whose size a test checks through naga.

use bytemuck::{Pod, Zeroable};

/// One scene vertex: 28 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuVertex {
    pub position: [f32; 3],
    /// Unit normal as snorm8 (w unused).
    pub normal: [i8; 4],
    /// sRGB colour as unorm8 (a unused).
    pub color: [u8; 4],
    pub uv: [f32; 2],
}

impl GpuVertex {
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 4] = wgpu::vertex_attr_array![
        0 => Float32x3,
        1 => Snorm8x4,
        2 => Unorm8x4,
        3 => Float32x2,
    ];

    pub fn layout() -> wgpu::VertexBufferLayout<'static> {
        wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<GpuVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &Self::ATTRIBUTES,
        }
    }

    pub fn pack_normal(n: glam::Vec3) -> [i8; 4] {
        let n = n.normalize_or(glam::Vec3::Y);
        let q = |c: f32| (c.clamp(-1.0, 1.0) * 127.0).round() as i8;
        [q(n.x), q(n.y), q(n.z), 0]
    }

    pub fn pack_color(c: [f32; 3]) -> [u8; 4] {
        let q = |c: f32| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
        [q(c[0]), q(c[1]), q(c[2]), 255]
    }
}

/// Twin of `View` in `common.wgsl`: one per pass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuView {
    pub clip_from_world: [[f32; 4]; 4],
    pub world_from_clip: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub clip_plane: [f32; 4],
}

/// Twin of `Frame` in `common.wgsl`: written once per frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuFrame {
    pub sun_dir_time: [f32; 4],
    pub sun_color_specular: [f32; 4],
    pub water_tint: [f32; 4],
    pub water: [f32; 4],
    pub optics: [f32; 4],
    pub water_extent: [f32; 4],
    pub mode: [f32; 4],
    pub depth: [f32; 4],
    pub absorption: [f32; 4],
    pub deep_color: [f32; 4],
    pub waves: [f32; 4],
    pub shading: [f32; 4],
}

/// Uniform offsets must be multiples of this (the WebGPU minimum, which every
/// device accepts).
pub const UNIFORM_ALIGN: usize = 256;

/// A [`GpuView`] padded to the dynamic-offset alignment.
#[repr(C, align(256))]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuViewSlot {
    pub view: GpuView,
    pub _pad: [u8; UNIFORM_ALIGN - std::mem::size_of::<GpuView>()],
}

/// Everything the frame's passes read, written with one `write_buffer`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuUniforms {
    /// Reflection, refraction, main.
    pub views: [GpuViewSlot; 3],
    pub frame: GpuFrame,
    pub _pad: [u8; UNIFORM_ALIGN - std::mem::size_of::<GpuFrame>()],
}

/// Index of each pass's view in [`GpuUniforms::views`].
pub const VIEW_REFLECTION: usize = 0;
pub const VIEW_REFRACTION: usize = 1;
pub const VIEW_MAIN: usize = 2;
/// Byte offset of [`GpuUniforms::frame`].
pub const FRAME_OFFSET: u64 = (3 * UNIFORM_ALIGN) as u64;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_what_the_offsets_assume() {
        assert_eq!(std::mem::size_of::<GpuVertex>(), 28);
        assert_eq!(std::mem::size_of::<GpuViewSlot>(), UNIFORM_ALIGN);
        assert_eq!(std::mem::offset_of!(GpuUniforms, frame) as u64, FRAME_OFFSET);
        assert_eq!(std::mem::size_of::<GpuUniforms>(), 4 * UNIFORM_ALIGN);
    }

    #[test]
    fn normals_and_colours_pack() {
        assert_eq!(GpuVertex::pack_normal(glam::Vec3::Y), [0, 127, 0, 0]);
        assert_eq!(GpuVertex::pack_normal(glam::Vec3::ZERO), [0, 127, 0, 0]);
        assert_eq!(GpuVertex::pack_color([1.0, 0.0, 2.0]), [255, 0, 255, 255]);
    }
}
