//! What a frame is made from (its inputs), and why it may be refused.

use crate::error::RenderError;
use crate::technique::camera::Camera;
use crate::technique::params::WaterParams;

/// What the frame shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DebugView {
    /// The water over the scene (the paper's image).
    #[default]
    Final,
    /// The scene without water (no water passes at all).
    Scene,
    /// The reflection texture as the water pass samples it, undistorted.
    Reflection,
    /// The refraction texture as the water pass samples it, undistorted.
    Refraction,
    /// The Fresnel term F on the water, as grey.
    Fresnel,
    /// Water depth along the view ray, grey from 0 (black) to 10 m (white).
    Depth,
    /// The rippled water normal as RGB (`n * 0.5 + 0.5`).
    Normals,
    /// The simulated height as grey: mid grey is the calm surface, white and
    /// black a quarter of the strongest push above and below it.
    Height,
    /// The foam on the water as grey (white: solid foam), as the final
    /// frame draws it at this `foam_strength` (at least 1).
    Foam,
}

impl DebugView {
    /// Every view, in the order of the enum (`Final` first).
    pub const ALL: [DebugView; 9] = [
        DebugView::Final,
        DebugView::Scene,
        DebugView::Reflection,
        DebugView::Refraction,
        DebugView::Fresnel,
        DebugView::Depth,
        DebugView::Normals,
        DebugView::Height,
        DebugView::Foam,
    ];

    /// The view's lower-case name (`"final"`, `"depth"`, ...), as
    /// [`DebugView::from_name`] reads it.
    pub fn name(self) -> &'static str {
        match self {
            DebugView::Final => "final",
            DebugView::Scene => "scene",
            DebugView::Reflection => "reflection",
            DebugView::Refraction => "refraction",
            DebugView::Fresnel => "fresnel",
            DebugView::Depth => "depth",
            DebugView::Normals => "normals",
            DebugView::Height => "height",
            DebugView::Foam => "foam",
        }
    }

    /// The view called `name` (exactly as [`DebugView::name`] gives it),
    /// or `None`.
    pub fn from_name(name: &str) -> Option<DebugView> {
        DebugView::ALL.into_iter().find(|v| v.name() == name)
    }

    /// The value of `Water::mode.x` in `water.wgsl`.
    pub(crate) fn shader_mode(self) -> f32 {
        match self {
            DebugView::Fresnel => 1.0,
            DebugView::Depth => 2.0,
            DebugView::Normals => 3.0,
            DebugView::Height => 4.0,
            DebugView::Foam => 5.0,
            _ => 0.0,
        }
    }
}

/// Everything one frame depends on. A frame is reproducible from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The viewer's camera; checked with [`Camera::validate`].
    pub camera: Camera,
    /// The water's look and motion; checked with [`WaterParams::validate`].
    pub params: WaterParams,
    /// Animation time in seconds.
    pub time_seconds: f32,
    /// What the frame shows: the final image or one of its ingredients.
    pub view: DebugView,
}

/// Checks an output size against the device.
pub fn check_size(device: &wgpu::Device, width: u32, height: u32) -> Result<(), RenderError> {
    if width == 0 || height == 0 {
        return Err(RenderError::ZeroSize { width, height });
    }
    let limit = device.limits().max_texture_dimension_2d;
    if width > limit || height > limit {
        return Err(RenderError::TooLarge { width, height, limit });
    }
    Ok(())
}
