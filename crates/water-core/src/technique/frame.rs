//! What a frame is made from (its inputs), and why it may be refused.

use crate::technique::camera::{Camera, CameraError};
use crate::technique::params::{ParamsError, WaterParams};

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

/// Why a frame cannot be prepared, or a renderer or scene made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The frame's [`WaterParams`] are invalid.
    #[error("invalid parameters: {0}")]
    Params(#[from] ParamsError),
    /// The frame's [`Camera`] is invalid.
    #[error("invalid camera: {0}")]
    Camera(#[from] CameraError),
    /// A body of water is invalid ([`crate::WaterBody::validate`]).
    #[error("{0}")]
    Body(#[from] crate::bodies::shape::BodyError),
    /// [`ClipMode::Hardware`](crate::ClipMode::Hardware) was asked for on a
    /// device without `CLIP_DISTANCES`.
    #[error(
        "clip_mode \"hardware\" needs the CLIP_DISTANCES feature, which this device lacks; use \"auto\", \"oblique\" or \"discard\""
    )]
    HardwareClipUnsupported,
    /// The clip mode asked for (hardware or discard) is one the scene's
    /// [`ClipSupport`](crate::ClipSupport) does not offer.
    #[error("clip_mode \"{mode}\" is not implemented by the scene's pipelines; use \"auto\" or \"oblique\"")]
    ClipModeNotImplementedByScene {
        /// `"hardware"` or `"discard"`.
        mode: &'static str,
    },
    /// An output size has a zero width or height.
    #[error("output size {width}x{height} must be at least 1x1")]
    ZeroSize {
        /// Width asked for, pixels.
        width: u32,
        /// Height asked for, pixels.
        height: u32,
    },
    /// An output side exceeds the device's `max_texture_dimension_2d`.
    #[error("output size {width}x{height} exceeds the device's max_texture_dimension_2d of {limit}")]
    TooLarge {
        /// Width asked for, pixels.
        width: u32,
        /// Height asked for, pixels.
        height: u32,
        /// The device's `max_texture_dimension_2d`, pixels.
        limit: u32,
    },
    /// A scene's vertex or index buffer would exceed the device's
    /// `max_buffer_size`.
    #[error("the scene's {what} need {bytes} bytes, more than the device's max_buffer_size of {limit}")]
    SceneTooLarge {
        /// `"vertices"` or `"indices"`.
        what: &'static str,
        /// Size the buffer needs, bytes.
        bytes: u64,
        /// The device's `max_buffer_size`, bytes.
        limit: u64,
    },
    /// The scene given to [`MeshScene::new`](crate::MeshScene::new) has no
    /// vertices or no indices.
    #[error("the scene has no triangles")]
    EmptyScene,
    /// The descriptor's depth format (given) has no depth aspect.
    #[error("the depth format {0:?} has no depth aspect")]
    NotADepthFormat(wgpu::TextureFormat),
    /// A colour or depth format needs device features the device lacks.
    #[error("the format {format:?} needs device features {features:?}, which this device was not created with")]
    FormatNeedsFeatures {
        /// The format asked for.
        format: wgpu::TextureFormat,
        /// The features it needs that the device was not created with.
        features: wgpu::Features,
    },
    /// The descriptor's MSAA sample count cannot be used with one of its
    /// formats on this device.
    #[error(
        "sample count {count} is not supported for {format:?} on this device (1 always is; 4 for most render formats)"
    )]
    UnsupportedSampleCount {
        /// Samples per pixel asked for.
        count: u32,
        /// The colour or depth format that does not allow it.
        format: wgpu::TextureFormat,
    },
    /// A target handed to a call differs in format, sample count or size
    /// from what the renderer was made for.
    #[error("the {what} handed to {call} is {got}, but the renderer was made for {expected}")]
    TargetMismatch {
        /// The call the target was handed to.
        call: &'static str,
        /// Which target: colour or depth.
        what: &'static str,
        /// What the renderer's descriptor asks for.
        expected: String,
        /// What the target is.
        got: String,
    },
    /// A [`Disturbance`](crate::Disturbance) pushed on the water is not
    /// finite or out of range (the message says which field).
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
    /// No adapter (matching the name asked for) was found; the message lists
    /// those there are, or hints at a missing driver.
    #[error("no GPU adapter found{0}")]
    NoAdapter(String),
    /// The adapter refused to create a device, or a blocking creation was
    /// asked for on the web.
    #[error("could not create the GPU device: {0}")]
    Device(String),
    /// The renderer, the scene or the frame was refused.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A validation or out-of-memory error from the GPU, or waiting for
    /// it failed.
    #[error("GPU error: {0}")]
    Gpu(String),
    /// The device was lost (reason and message).
    #[error("GPU device lost: {0}")]
    DeviceLost(String),
    /// Copying a texture back failed: mapping the buffer failed, the format
    /// is not one the read handles, or a blocking read was asked for on the web.
    #[error("reading the frame back failed: {0}")]
    Readback(String),
}
