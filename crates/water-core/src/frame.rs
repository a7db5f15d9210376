//! What a frame is made from (its inputs), and why it may be refused.

use crate::camera::{Camera, CameraError};
use crate::params::{ParamsError, WaterParams};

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
}

impl DebugView {
    pub const ALL: [DebugView; 8] = [
        DebugView::Final,
        DebugView::Scene,
        DebugView::Reflection,
        DebugView::Refraction,
        DebugView::Fresnel,
        DebugView::Depth,
        DebugView::Normals,
        DebugView::Height,
    ];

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
        }
    }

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
            _ => 0.0,
        }
    }
}

/// Everything one frame depends on. A frame is reproducible from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub camera: Camera,
    pub params: WaterParams,
    /// Animation time in seconds.
    pub time_seconds: f32,
    pub view: DebugView,
}

/// Why a frame cannot be prepared, or a renderer or scene made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("invalid parameters: {0}")]
    Params(#[from] ParamsError),
    #[error("invalid camera: {0}")]
    Camera(#[from] CameraError),
    #[error(
        "clip_mode \"hardware\" needs the CLIP_DISTANCES feature, which this device lacks; use \"auto\", \"oblique\" or \"discard\""
    )]
    HardwareClipUnsupported,
    #[error("clip_mode \"{mode}\" is not implemented by the scene's pipelines; use \"auto\" or \"oblique\"")]
    ClipModeNotImplementedByScene { mode: &'static str },
    #[error("output size {width}x{height} must be at least 1x1")]
    ZeroSize { width: u32, height: u32 },
    #[error("output size {width}x{height} exceeds the device's max_texture_dimension_2d of {limit}")]
    TooLarge { width: u32, height: u32, limit: u32 },
    #[error("the scene's {what} need {bytes} bytes, more than the device's max_buffer_size of {limit}")]
    SceneTooLarge { what: &'static str, bytes: u64, limit: u64 },
    #[error("the scene has no triangles")]
    EmptyScene,
    #[error("the depth format {0:?} has no depth aspect")]
    NotADepthFormat(wgpu::TextureFormat),
    #[error("the format {format:?} needs device features {features:?}, which this device was not created with")]
    FormatNeedsFeatures {
        format: wgpu::TextureFormat,
        features: wgpu::Features,
    },
    #[error(
        "sample count {count} is not supported for {format:?} on this device (1 always is; 4 for most render formats)"
    )]
    UnsupportedSampleCount { count: u32, format: wgpu::TextureFormat },
    #[error("the {what} handed to {call} is {got}, but the renderer was made for {expected}")]
    TargetMismatch {
        call: &'static str,
        what: &'static str,
        expected: String,
        got: String,
    },
    #[error("invalid disturbance: {0}")]
    Disturbance(String),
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

/// Why a headless device or frame failed.
#[derive(Debug, thiserror::Error)]
pub enum HeadlessError {
    #[error("no GPU adapter found{0}")]
    NoAdapter(String),
    #[error("could not create the GPU device: {0}")]
    Device(String),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error("GPU error: {0}")]
    Gpu(String),
    #[error("GPU device lost: {0}")]
    DeviceLost(String),
    #[error("reading the frame back failed: {0}")]
    Readback(String),
}
