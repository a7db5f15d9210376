//! # water-core
//!
//! Planar water for wgpu after Lee, Kwon and Sung, "Realtime Rendering of
//! Water Surface using GPU", for any scene an app draws. Each frame:
//!
//! 1. a **reflection** pass: the app's scene draws itself through the
//!    mirror about the water plane `y = h`, cut to keep `y > h`, into the
//!    renderer's own colour + depth target;
//! 2. a **refraction** pass: the scene cut to keep `y < h`, into another;
//! 3. the **water** surface: projective lookups of both textures offset by a
//!    scrolling DU/DV map, `F = (N·V)^r`, a Phong highlight `L`, and
//!    `mix(reflection, refraction, F) + L`, composited into the app's own
//!    colour target, depth-tested against the app's depth and writing it;
//! 4. the app's **main** pass.
//!
//! The scene is anything implementing [`SceneDrawer`]: it records its draws
//! for each pass from a [`PassView`] (matrices, eye, clip plane, formats,
//! mirrored winding, a bind group of the view). Its shaders clip with
//! `water_clip_distance` from [`shaders::WATER_VIEW`] (hardware clip
//! distances or `discard`), or need nothing at all with oblique near-plane
//! clipping ([`ClipMode::Oblique`], the default for an app's scene).
//! [`MeshScene`] is the crate's own implementation, for the built-in
//! terrain and loaded OBJ / glTF models (chunks, culling, levels of detail).
//!
//! ## Example
//!
//! ```no_run
//! use water_core::{builtin_scene, DebugView, Frame, MeshScene, WaterParams, WaterRenderer, WaterRendererDescriptor};
//!
//! # fn run(device: &wgpu::Device, queue: &wgpu::Queue, target: &wgpu::TextureView)
//! #     -> Result<(), water_core::RenderError> {
//! let scene = builtin_scene();
//! let descriptor = WaterRendererDescriptor::new(wgpu::TextureFormat::Rgba8UnormSrgb, (1280, 720));
//! let mut renderer = WaterRenderer::new(device, queue, &descriptor)?;
//! let mut mesh = MeshScene::new(device, queue, &renderer, &scene)?;
//! let frame = Frame {
//!     camera: scene.default_camera(55.0),
//!     params: WaterParams::default(),
//!     time_seconds: 1.5,
//!     view: DebugView::Final,
//! };
//! renderer.prepare(device, queue, &frame, &mut mesh)?;
//! let mut encoder = device.create_command_encoder(&Default::default());
//! renderer.render(&mut encoder, &mesh, target)?;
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

#![warn(missing_docs)]

// The crate's versions of the libraries its API speaks in: an app uses these
// (`water_core::wgpu`, `water_core::glam`, `water_core::image`) and never
// has two copies that do not fit together.
pub use glam;
pub use image;
pub use wgpu;

#[cfg(test)]
mod architecture;
mod bodies;
mod error;
mod gpu;
mod headless;
mod interact;
mod loaders;
mod mesh;
mod renderer;
pub mod shaders;
mod simulation;
mod technique;

pub use technique::{mirror, oblique, params};

pub use bodies::body_map::BodyMap;
pub use bodies::look::body_params;
pub use bodies::shape::{RiverPoint, WaterBody, WaterShape, bodies_from_json};
pub use bodies::stats::{BodiesStats, BodyDraw, LevelStats};
pub use bodies::world::{DEFAULT_LEVEL_BUDGET, WaterBodies};
pub use error::{
    BodiesFileError, BodyError, CameraError, FloaterError, HeadlessError, ParamsError, QueryError, RenderError,
    SceneError, TextureError,
};
pub use gpu::formats::DepthConvention;
pub use gpu::gpu_timer::PassTimings;
pub use gpu::gpu_types::GpuWaterView;
pub use gpu::limits::{MAX_PROPS, MAX_QUERY_POINTS};
pub use gpu::maps::{decode_image, load_image};
pub use gpu::readback::{create_target, read_texture, read_texture_floats};
pub use headless::{GpuContext, HEADLESS_FORMAT, HeadlessOptions, HeadlessRenderer, render_image, render_scene};
pub use interact::floater::BUMP_VOLUME;
pub use interact::floater::{
    BodiesSurface, FLOAT_STEP, FloatSurface, Floater, FloaterDesc, Floaters, Hull, MAX_FLOATERS, Path, Pose,
};
pub use interact::query::{SurfaceAnswer, SurfaceQuery};
pub use interact::surface::{SurfaceSample, wave_surface};
pub use interact::wake::WakeTarget;
pub use loaders::loader::{FsResources, MemoryResources, NoResources, ResourceReader, load_scene, load_scene_bytes};
pub use loaders::obj::{load_obj, load_obj_bytes};
pub use mesh::mesh_scene::{MeshScene, MeshTuning};
pub use mesh::props::{Prop, PropShape, Props, SceneLayers};
pub use mesh::scene::{Chunk, Material, Scene, WrapMode};
pub use mesh::terrain::{TerrainOptions, builtin_scene, terrain_scene};
pub use renderer::{OffscreenTarget, RenderTuning, WaterRenderer, WaterRendererDescriptor};
pub use simulation::{Disturbance, WaterSimulation};
pub use technique::blit::Blitter;
pub use technique::bounds::Aabb;
pub use technique::camera::Camera;
pub use technique::frame::{DebugView, Frame};
pub use technique::params::{
    ClipMode, FresnelModel, OffscreenDetail, SimArea, SpecularModel, WaterExtent, WaterParams,
};
pub use technique::stats::{FrameStats, PassStats};
pub use technique::view::{
    ClipMethod, ClipSupport, FrameViews, PassView, SceneDrawer, SceneInfo, ScenePass, TargetKey,
};
pub use technique::water_pass::WAVE_GRID_COLUMNS;

/// What the crate's own tests, benchmarks and fuzz targets reach into: the
/// GPU twins of the WGSL structs, pipeline helpers, limits. Not an API.
#[doc(hidden)]
pub mod internals {
    pub use crate::gpu::formats::pipeline_constants;
    pub use crate::gpu::gpu_types::{GpuMeshShading, GpuSim, GpuVertex, GpuWater};
    pub use crate::gpu::gpu_util::{
        buffer_binding, pipeline_layout, sampler_entry, shader_module, texture_entry, uniform_entry,
    };
    pub use crate::mesh::mesh_scene::check_scene;
    pub use crate::simulation::{MAX_STEPS_PER_SECOND, history_seconds};
    pub use crate::technique::targets::DEPTH_FORMAT;
    pub use crate::technique::view::{VIEW_BUFFER_SIZE, view_layout};
}

/// The README's Rust examples, compiled as doc tests so they keep building.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeExamples;

/// The library guide's Rust examples (`docs/library.md`), compiled as doc
/// tests likewise.
#[cfg(doctest)]
#[doc = include_str!("../../../docs/library.md")]
pub struct LibraryExamples;
