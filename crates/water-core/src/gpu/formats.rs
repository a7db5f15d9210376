//! The conventions of the frames the water draws into, in one place: how
//! depth runs (forward or reversed), which formats the offscreen passes use
//! for an output format, and whether a shader writing linear colour into a
//! target must encode sRGB itself. Everything that reads or writes depth or
//! colour asks here.

use glam::{Mat4, Vec4};

/// How depth runs in the app's frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum DepthConvention {
    /// Depth 0 at the near plane, 1 at the far plane: cleared to 1, tested `Less`.
    #[default]
    Forward,
    /// Depth 1 at the near plane, 0 at the far plane: cleared to 0, tested
    /// `Greater` (better precision far away; Bevy's default).
    Reversed,
}

impl DepthConvention {
    /// Whether depth is reversed.
    pub fn is_reversed(self) -> bool {
        self == DepthConvention::Reversed
    }

    /// The depth of the far plane: what a depth buffer is cleared to.
    pub fn far(self) -> f32 {
        match self {
            DepthConvention::Forward => 1.0,
            DepthConvention::Reversed => 0.0,
        }
    }

    /// The depth test that keeps what is nearer (`Less` or `Greater`).
    pub fn compare(self) -> wgpu::CompareFunction {
        match self {
            DepthConvention::Forward => wgpu::CompareFunction::Less,
            DepthConvention::Reversed => wgpu::CompareFunction::Greater,
        }
    }

    /// The depth test that also passes at equal depth (`LessEqual` or
    /// `GreaterEqual`): what fills only the pixels still at the far plane.
    pub fn compare_or_equal(self) -> wgpu::CompareFunction {
        match self {
            DepthConvention::Forward => wgpu::CompareFunction::LessEqual,
            DepthConvention::Reversed => wgpu::CompareFunction::GreaterEqual,
        }
    }

    /// Turns a forward (0..1) `clip_from_*` matrix into this convention's:
    /// the identity, or `z' = w - z` for reversed depth.
    pub fn clip_from_forward(self) -> Mat4 {
        match self {
            DepthConvention::Forward => Mat4::IDENTITY,
            DepthConvention::Reversed => Mat4::from_cols(
                Vec4::X,
                Vec4::Y,
                Vec4::new(0.0, 0.0, -1.0, 0.0),
                Vec4::new(0.0, 0.0, 1.0, 1.0),
            ),
        }
    }
}

/// Whether a colour format stores linear floats (HDR): colour written into
/// it is neither clamped nor encoded.
pub fn is_float_color(format: wgpu::TextureFormat) -> bool {
    use wgpu::TextureFormat as F;
    matches!(
        format,
        F::Rgba16Float | F::Rgba32Float | F::Rg11b10Ufloat | F::R16Float | F::Rg16Float | F::R32Float | F::Rg32Float
    )
}

/// Whether a shader writing linear colour into `format` must encode sRGB
/// itself: plain (non-sRGB, non-float) formats such as `Bgra8Unorm`. On
/// `*Srgb` formats the hardware encodes; float formats hold linear colour.
pub fn shader_encodes_srgb(format: wgpu::TextureFormat) -> bool {
    !format.is_srgb() && !is_float_color(format)
}

/// The reflection's and refraction's colour format for an output format:
/// `Rgba16Float` for a float (HDR) output, so highlights above 1 survive
/// the mirror; `Rgba8UnormSrgb` otherwise (8 bits stored sRGB-encoded by
/// the hardware: a shader writes linear colour into it, as into any `*Srgb`
/// target).
pub fn offscreen_color_format(output: wgpu::TextureFormat) -> wgpu::TextureFormat {
    if is_float_color(output) {
        wgpu::TextureFormat::Rgba16Float
    } else {
        wgpu::TextureFormat::Rgba8UnormSrgb
    }
}

/// The override constants of `color.wgsl` for a target: its colour
/// encoding and the depth convention.
pub fn pipeline_constants(format: wgpu::TextureFormat, depth: DepthConvention) -> [(&'static str, f64); 3] {
    let f = |on: bool| f64::from(u8::from(on));
    [
        ("ENCODE_SRGB", f(shader_encodes_srgb(format))),
        ("LINEAR_FLOAT", f(is_float_color(format))),
        ("REVERSED_DEPTH", f(depth.is_reversed())),
    ]
}

/// A view of a depth texture's depth aspect, for binding it as a texture
/// (a depth-stencil format cannot be bound whole).
pub fn depth_only_view(texture: &wgpu::Texture) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor {
        aspect: wgpu::TextureAspect::DepthOnly,
        ..Default::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn reversed_depth_swaps_near_and_far() {
        let p = glam::camera::rh::proj::directx::perspective(1.0, 1.5, 0.5, 100.0);
        let r = DepthConvention::Reversed.clip_from_forward() * p;
        let depth = |m: Mat4, z: f32| m.project_point3(Vec3::new(0.0, 0.0, -z)).z;
        assert!((depth(p, 0.5)).abs() < 1e-6 && (depth(p, 100.0) - 1.0).abs() < 1e-5);
        assert!((depth(r, 0.5) - 1.0).abs() < 1e-6 && depth(r, 100.0).abs() < 1e-5);
        // Nearer is larger under reversed depth, smaller under forward.
        assert!(depth(r, 2.0) > depth(r, 3.0) && depth(p, 2.0) < depth(p, 3.0));
        assert_eq!(DepthConvention::Reversed.far(), 0.0);
        assert_eq!(DepthConvention::Reversed.compare(), wgpu::CompareFunction::Greater);
        assert_eq!(
            DepthConvention::Forward.compare_or_equal(),
            wgpu::CompareFunction::LessEqual
        );
    }

    #[test]
    fn offscreen_formats_follow_the_output() {
        use wgpu::TextureFormat as F;
        assert_eq!(offscreen_color_format(F::Rgba16Float), F::Rgba16Float);
        assert_eq!(offscreen_color_format(F::Bgra8Unorm), F::Rgba8UnormSrgb);
        assert_eq!(offscreen_color_format(F::Rgba8UnormSrgb), F::Rgba8UnormSrgb);
        assert!(shader_encodes_srgb(F::Bgra8Unorm) && shader_encodes_srgb(F::Rgb10a2Unorm));
        assert!(!shader_encodes_srgb(F::Bgra8UnormSrgb) && !shader_encodes_srgb(F::Rgba16Float));
    }
}
