//! Every typed error of the crate, in one module at the bottom of its layers
//! (and of its public face: `water_core::error::RenderError`, ...): any
//! module may name any of them, and this module imports none of the crate's
//! others but the limits its messages state (its doc links name items by
//! their public paths).

use crate::gpu::limits::{MAX_QUERY_POINTS, QUERY_SLOTS};

// ---- From `technique/camera.rs`.
/// A camera that cannot be used.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CameraError {
    /// `eye` or `target` (named) has a NaN or infinite coordinate.
    #[error("camera {0} must be finite")]
    NotFinite(&'static str),
    /// `eye` and `target` are the same point, so there is no view direction.
    #[error("camera eye and target must differ")]
    EyeEqualsTarget,
    /// `fov_y_degrees` (given) is outside 1..=170 degrees.
    #[error("field of view must be in 1..=170 degrees, got {0}")]
    FieldOfView(f32),
    #[error("camera near ({near}) and far ({far}) must satisfy 0 < near < far")]
    /// `near` and `far` break `0 < near < far` (`far` may be infinite).
    DepthRange {
        /// The camera's `near`.
        near: f32,
        /// The camera's `far`.
        far: f32,
    },
}

// ---- From `technique/frame.rs`.
/// Why a frame cannot be prepared, or a renderer or scene made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The frame's [`WaterParams`](crate::WaterParams) are invalid.
    #[error("invalid parameters: {0}")]
    Params(#[from] ParamsError),
    /// The frame's [`Camera`](crate::Camera) is invalid.
    #[error("invalid camera: {0}")]
    Camera(#[from] CameraError),
    /// A body of water is invalid ([`crate::WaterBody::validate`]).
    #[error("{0}")]
    Body(#[from] BodyError),
    /// [`ClipMode::Hardware`](crate::params::ClipMode::Hardware) was asked for on a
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
    /// A target handed to a call (or an app's pass, as its formats are
    /// stated to `draw_water_checked`) differs in format, depth test, sample
    /// count or size from what the renderer was made for.
    #[error("the {what} handed to {call} is {got}, but the renderer was made for {expected}")]
    TargetMismatch {
        /// The call the target was handed to.
        call: &'static str,
        /// What differs: the colour or depth target, or (for an app's
        /// pass) its colour format, depth format, depth test or sample count.
        what: &'static str,
        /// What the renderer's descriptor asks for.
        expected: String,
        /// What the target is.
        got: String,
    },
    /// A view of [`Water`](crate::Water) that was never added.
    #[error("view {view} of the water does not exist ({views} views: 0 to {last}; Water::add_view adds one)", last = views - 1)]
    NoSuchView {
        /// The view asked for.
        view: usize,
        /// How many the water has (the main view, 0, and those added).
        views: usize,
    },
    /// Another view was prepared at a time the main view (0) was not
    /// prepared at first: the world steps with the main view's `prepare`.
    #[error(
        "view {view} was prepared at {time} s before the main view was: call Water::prepare (view 0) first each frame, then prepare_view for the others"
    )]
    ViewBeforeMain {
        /// The view prepared.
        view: usize,
        /// The frame's time, seconds.
        time: f32,
    },
    /// A [`Disturbance`](crate::Disturbance) pushed on the water is not
    /// finite or out of range (the message says which field).
    #[error("invalid disturbance: {0}")]
    Disturbance(String),
}

// ---- From `technique/frame.rs`.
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

// ---- From `technique/params.rs`.
/// A parameter that is out of its documented range, or a file that does not parse.
#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    /// A field is NaN or infinite.
    #[error("`{field}` must be a finite number, got {value}")]
    NotFinite {
        /// The field's JSON name.
        field: &'static str,
        /// The value it has.
        value: f32,
    },
    /// A field is outside its documented range.
    #[error("`{field}` = {value} is out of range {min}..={max}")]
    OutOfRange {
        /// The field's JSON name.
        field: &'static str,
        /// The value it has.
        value: f32,
        /// The smallest value allowed (from [`RANGES`](crate::params::RANGES)).
        min: f32,
        /// The largest value allowed.
        max: f32,
    },
    /// A rectangle whose min corner is not below its max corner.
    #[error("`{field}` must be [min x, min z, max x, max z] with min < max")]
    EmptyRect {
        /// `water_extent` or `sim_area`.
        field: &'static str,
    },
    /// A direction that must not be zero is zero.
    #[error("`{field}` must not be the zero vector")]
    ZeroVector {
        /// The field's JSON name (`sun_direction`).
        field: &'static str,
    },
    /// The JSON text is malformed, has a wrong type or an unknown field.
    #[error("{0}")]
    Json(#[from] serde_json::Error),
    /// The JSON is valid but not an object (serde would read an array's
    /// elements into the fields in order).
    #[error("parameters must be a JSON object such as {{\"fresnel_power\": 2.0}}, not {found}")]
    NotAnObject {
        /// What the JSON is instead: `"an array"` or `"a string"`.
        found: &'static str,
    },
    /// A field that does not exist, with the nearest name that does.
    #[error("{message}")]
    UnknownField {
        /// serde's message, with the suggestion appended.
        message: String,
    },
    /// A parameter file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file, as shown in messages.
        path: String,
        /// Why reading it failed.
        source: std::io::Error,
    },
    /// A parameter file is valid JSON but its values are wrong.
    #[error("{path}: {source}")]
    File {
        /// The file, as shown in messages.
        path: String,
        /// What is wrong with its contents.
        source: Box<ParamsError>,
    },
}

// ---- From `gpu/maps.rs`.
/// An image file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file, as shown in messages.
        path: String,
        /// Why reading it failed.
        source: std::io::Error,
    },
    /// The bytes are not a PNG or JPEG image, are corrupt, or exceed 16384
    /// pixels a side or 512 MiB decoded.
    #[error("{path}: not a readable PNG or JPEG image: {message}")]
    Decode {
        /// The file, as shown in messages.
        path: String,
        /// The decoder's reason.
        message: String,
    },
    /// The image decodes to zero width or height.
    #[error("{path}: image is empty (0 pixels)")]
    Empty {
        /// The file, as shown in messages.
        path: String,
    },
}

// ---- From `loaders/resources.rs`.
/// A scene file that cannot be used. Every message starts with the file's
/// shown path and is one line.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The scene file, as shown in messages.
        path: String,
        /// Why reading it failed.
        source: std::io::Error,
    },
    /// The OBJ text is not UTF-8 or has a line that does not parse.
    #[error("{path}: not a valid OBJ file: {message}")]
    Parse {
        /// The scene file, as shown in messages.
        path: String,
        /// What is wrong, with the line number where there is one.
        message: String,
    },
    /// The file loads but has no face with at least three valid vertices.
    #[error("{path}: no triangles to draw (faces with at least 3 valid vertices)")]
    NoTriangles {
        /// The scene file, as shown in messages.
        path: String,
    },
    /// The scene has more vertices than the loaders accept (2^25).
    #[error("{path}: {count} vertices exceed the limit of {limit}")]
    TooLarge {
        /// The scene file, as shown in messages.
        path: String,
        /// Vertices the file has (so far, for OBJ).
        count: usize,
        /// The most accepted.
        limit: usize,
    },
    /// A glTF scene has more triangles than the loader accepts (2^26).
    #[error("{path}: {count} triangles exceed the limit of {limit}")]
    TooManyTriangles {
        /// The scene file, as shown in messages.
        path: String,
        /// Triangles the scene would have.
        count: usize,
        /// The most accepted.
        limit: usize,
    },
    /// The glTF JSON, or what it says about its buffers, views and accessors, is wrong.
    #[error("{path}: not a valid glTF file: {message}")]
    Gltf {
        /// The scene file, as shown in messages.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The binary container of a `.glb` is wrong (header or chunk lengths).
    #[error("{path}: not a valid GLB file: {message}")]
    Glb {
        /// The scene file, as shown in messages.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// `extensionsRequired` names an extension this loader does not read.
    #[error("{path}: unsupported required extension `{extension}`")]
    UnsupportedExtension {
        /// The scene file, as shown in messages.
        path: String,
        /// The extension's name, e.g. `KHR_draco_mesh_compression`.
        extension: String,
    },
    /// The file places nothing in a scene.
    #[error("{path}: no scene: {message}")]
    NoScene {
        /// The scene file, as shown in messages.
        path: String,
        /// Why nothing is placed.
        message: String,
    },
    /// An external or embedded file the scene needs cannot be had.
    #[error("{path}: cannot read {what}: {message}")]
    Resource {
        /// The scene file, as shown in messages.
        path: String,
        /// What the file is for and where it was looked for, e.g.
        /// ``buffer 0 `scene.bin` ``.
        what: String,
        /// Why it cannot be read or decoded.
        message: String,
    },
}

// ---- From `bodies/shape.rs`.
/// Why a body was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("water body `{body}`: `{field}` {problem}")]
pub struct BodyError {
    /// The body's name (or its index, `#3`, when it has none).
    pub body: String,
    /// The field at fault (`level`, `shape.radius`, `shape.river[2].width`, ...).
    pub field: String,
    /// What is wrong with it.
    pub problem: String,
}

// ---- From `bodies/shape.rs`.
/// Why a file of bodies was refused.
#[derive(Debug, thiserror::Error)]
pub enum BodiesFileError {
    /// It is not JSON, or not a list of bodies.
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// What the parser said.
        message: String,
    },
    /// One of its bodies is bad.
    #[error("{file}: {error}")]
    Body {
        /// The file.
        file: String,
        /// The body and the field.
        error: BodyError,
    },
}

// ---- From `interact/floater.rs`.
/// A floater that cannot be made, by field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("floater `{field}` {problem}")]
pub struct FloaterError {
    /// The field at fault.
    pub field: &'static str,
    /// What is wrong with it.
    pub problem: String,
}

// ---- From `interact/query.rs`.
/// Why a request was refused.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum QueryError {
    /// More points than a request takes.
    #[error("{count} points asked; a request takes at most {MAX_QUERY_POINTS}")]
    TooMany {
        /// Points given.
        count: usize,
    },
    /// A point with a NaN or infinite coordinate.
    #[error("point {index} ({x}, {z}) is not finite")]
    NotFinite {
        /// Its index in the list given.
        index: usize,
        /// Its x.
        x: f32,
        /// Its z.
        z: f32,
    },
    /// Every slot has a request waiting for the GPU.
    #[error("{QUERY_SLOTS} requests are waiting for their answers; poll first")]
    Busy,
    /// The GPU's answer could not be read back.
    #[error("the answer could not be read back: {0}")]
    Readback(String),
}
