//! # water-core
//!
//! Planar water for wgpu after Lee, Kwon and Sung, "Realtime Rendering of
//! Water Surface using GPU": each frame draws
//!
//! 1. a **reflection** pass: the scene through the mirror matrix about the
//!    water plane `y = h`, clipped to keep `y > h`, into its own colour + depth;
//! 2. a **refraction** pass: the scene clipped to keep `y < h`, into its own
//!    colour + depth;
//! 3. the **water** pass: projective lookups of both textures offset by a
//!    scrolling DU/DV map, `F = (N·V)^r`, a Phong highlight `L`, and
//!    `mix(reflection, refraction, F) + L`, into the caller's target,
//!    writing depth;
//! 4. the **main** pass: the scene and sky, depth-tested against the water
//!    (so what lies under the surface is never shaded twice).
//!
//! The offscreen passes draw a coarser mesh ([`OffscreenDetail`], [`lod`]),
//! and every pass draws only the chunks it can see, nearest first.
//!
//! Clipping uses hardware clip distances where the device has
//! `Features::CLIP_DISTANCES`, else `discard` ([`ClipMode`]).
//!
//! ## Example
//!
//! ```no_run
//! use water_core::{builtin_scene, DebugView, Frame, WaterParams, WaterRenderer};
//!
//! # fn run(device: &wgpu::Device, queue: &wgpu::Queue, target: &wgpu::TextureView)
//! #     -> Result<(), water_core::RenderError> {
//! let scene = builtin_scene();
//! let mut renderer = WaterRenderer::new(device, queue, wgpu::TextureFormat::Rgba8UnormSrgb, (1280, 720))?;
//! let gpu_scene = renderer.upload_scene(device, queue, &scene)?;
//! let frame = Frame {
//!     camera: scene.default_camera(55.0),
//!     params: WaterParams::default(),
//!     time_seconds: 1.5,
//!     view: DebugView::Final,
//! };
//! renderer.prepare(device, queue, &gpu_scene, &frame)?;
//! let mut encoder = device.create_command_encoder(&Default::default());
//! renderer.render(&mut encoder, &gpu_scene, target);
//! queue.submit([encoder.finish()]);
//! # Ok(()) }
//! ```
//!
//! Scenes come from OBJ, glTF 2.0 (`.gltf`) and binary glTF (`.glb`) files
//! through [`load_scene`] (or [`load_scene_bytes`] with a [`ResourceReader`]
//! for the files they refer to); [`builtin_scene`] is a procedural terrain.
//!
//! Without a window, [`render_image`] creates a device and returns one frame
//! as an RGBA image; [`HeadlessRenderer`] renders many.

pub mod blit;
pub mod camera;
pub mod culling;
pub mod gltf_scene;
pub mod gpu_timer;
pub mod gpu_types;
pub mod headless;
pub mod loader;
pub mod lod;
pub mod maps;
pub mod mirror;
mod noise;
pub mod obj;
pub mod params;
mod pipelines;
pub mod renderer;
pub mod scene;
pub mod shaders;
pub mod targets;
pub mod terrain;

pub use camera::{Camera, CameraError};
pub use gpu_timer::PassTimings;
pub use headless::{
    GpuContext, HEADLESS_FORMAT, HeadlessError, HeadlessOptions, HeadlessRenderer, read_texture, render_image,
};
pub use loader::{FsResources, MemoryResources, NoResources, ResourceReader, SceneError, load_scene, load_scene_bytes};
pub use maps::TextureError;
pub use obj::load_obj;
pub use params::{ClipMode, FresnelModel, OffscreenDetail, ParamsError, SpecularModel, WaterParams};
pub use renderer::{DebugView, Frame, FrameStats, GpuScene, PassStats, RenderError, RenderTuning, WaterRenderer};
pub use scene::{Aabb, Scene, WrapMode};
pub use terrain::builtin_scene;
