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
//! clipping ([`params::ClipMode::Oblique`], the default for an app's scene).
//! [`MeshScene`] is the crate's own implementation, for the built-in
//! terrain and loaded OBJ / glTF models (chunks, culling, levels of detail).
//!
//! ## What an app does, and where it finds it
//!
//! - **Set up**: [`Water`], the water of a world (one plane, or bodies at
//!   their levels, and what floats on them), from a
//!   [`WaterRendererDescriptor`] (the target's formats, [`DepthConvention`],
//!   sample count), switches in [`RenderTuning`]; without a window
//!   [`headless::GpuContext`] and [`headless::HeadlessRenderer`]. Under it,
//!   in [`low_level`], `WaterBodies` (the bodies alone) and `WaterRenderer`
//!   (the technique for one level).
//! - **Describe the world**: [`WaterParams`] (and the kinds in [`params`]),
//!   [`WaterBody`] and [`WaterShape`] (and the rest of [`bodies`]), pushes
//!   ([`Disturbance`]), things that float ([`interact::Floaters`]), the
//!   [`Camera`]; a scene from a file or the built-in terrain ([`scene`]).
//! - **Each frame**: a [`Frame`] and its [`DebugView`];
//!   [`Water::prepare`] (the world stepped, the offscreen passes through
//!   [`SceneDrawer`]), then `render` / `render_to` or `draw_water` into the
//!   app's pass of [`TargetKey`]; or, for an engine's own cameras,
//!   [`Water::prepare_views`] and each [`LevelView`]'s [`PassView`] of a
//!   [`ScenePass`].
//! - **Read back**: [`stats`] (passes, draws, GPU times, bodies),
//!   [`interact::SurfaceQuery`] (heights, normals, velocities),
//!   [`headless::read_texture`]; every error in [`error`].
//! - **Below all of it**: [`low_level`], the technique's maths and parts.
//!
//! ## Example
//!
//! ```no_run
//! use water_core::scene::builtin_scene;
//! use water_core::{DebugView, Frame, MeshScene, Water, WaterParams, WaterRendererDescriptor};
//!
//! # fn run(device: &wgpu::Device, queue: &wgpu::Queue, target: &wgpu::TextureView)
//! #     -> Result<(), water_core::error::RenderError> {
//! let scene = builtin_scene();
//! let descriptor = WaterRendererDescriptor::new(wgpu::TextureFormat::Rgba8UnormSrgb, (1280, 720));
//! let mut renderer = Water::new(device, queue, &descriptor)?;
//! let mut mesh = MeshScene::new(device, queue, renderer.main_renderer(), &scene)?;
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
//! through [`scene::load_scene`] (or [`scene::load_scene_bytes`] with a
//! [`scene::ResourceReader`] for the files they refer to);
//! [`scene::builtin_scene`] is a procedural terrain.
//!
//! Without a window, [`headless::render_image`] creates a device and
//! returns one frame as an RGBA image; [`headless::HeadlessRenderer`]
//! renders many.

#![warn(missing_docs)]

// The crate's versions of the libraries its API speaks in: an app uses these
// (`water_core::wgpu`, `water_core::glam`, `water_core::image`) and never
// has two copies that do not fit together.
pub use glam;
pub use image;
pub use wgpu;

#[cfg(test)]
mod architecture;
pub mod bodies;
pub mod error;
mod gpu;
pub mod headless;
pub mod interact;
mod loaders;
mod mesh;
mod renderer;
pub mod shaders;
mod simulation;
mod technique;
mod water;

// ---- Set up: the water and the targets it draws into.
pub use gpu::formats::DepthConvention;
pub use renderer::{RenderTuning, WaterRendererDescriptor};
pub use water::{LevelView, Water};

// ---- Describe the world: its look, its bodies, the pushes, the camera.
pub use bodies::shape::{WaterBody, WaterShape};
pub use simulation::Disturbance;
pub use technique::camera::Camera;
pub use technique::params::WaterParams;

// ---- Each frame: its inputs and the scene interface.
pub use mesh::mesh_scene::MeshScene;
pub use mesh::scene::Scene;
pub use technique::frame::{DebugView, Frame};
pub use technique::view::{
    ClipMethod, ClipSupport, FrameViews, PassView, SceneDrawer, SceneInfo, ScenePass, TargetKey,
};

/// The parameters' kinds and ranges ([`WaterParams`] itself is at the root).
pub mod params {
    pub use crate::technique::params::{
        ClipMode, FresnelModel, OffscreenDetail, RANGES, SimArea, SpecularModel, WAVE_AMPLITUDE_SUM, WAVES,
        WaterExtent, range_of,
    };
}

/// Scenes: loading OBJ and glTF files (and the files they refer to), the
/// built-in terrain (and its height at a point), the crate's own meshes in
/// memory (their vertex, [`scene::GpuVertex`]), and props (boxes and balls
/// an app moves) drawn beside any scene. [`MeshScene`] and [`Scene`] are at
/// the root.
pub mod scene {
    pub use crate::gpu::gpu_types::GpuVertex;
    pub use crate::gpu::limits::MAX_PROPS;
    pub use crate::gpu::maps::{decode_image, load_image};
    pub use crate::loaders::loader::{
        FsResources, MemoryResources, NoResources, ResourceReader, load_scene, load_scene_bytes,
    };
    pub use crate::loaders::obj::{load_obj, load_obj_bytes};
    pub use crate::mesh::mesh_scene::{MeshTuning, check_scene};
    pub use crate::mesh::props::{Prop, PropShape, Props, SceneLayers};
    pub use crate::mesh::scene::{Chunk, Material, WrapMode};
    pub use crate::mesh::terrain::{TerrainOptions, builtin_scene, terrain_height, terrain_scene};
    pub use crate::technique::bounds::Aabb;
}

/// What a prepared frame records: its passes and draws, the GPU's time per
/// pass, and what each body of water got.
pub mod stats {
    pub use crate::bodies::stats::{BodiesStats, BodyDraw, LevelStats};
    pub use crate::gpu::gpu_timer::PassTimings;
    pub use crate::technique::stats::{FrameStats, PassStats};
}

/// What [`Water`] is made of, for apps that want only a part: the technique
/// for one level ([`low_level::WaterRenderer`]: one plane, its passes, its
/// simulation), the bodies without their floaters ([`low_level::WaterBodies`]),
/// the planar-reflection maths ([`low_level::mirror`]), oblique near-plane
/// clipping ([`low_level::oblique`]), the view uniform's GPU struct, the
/// engine path's offscreen targets, the debug blit and the wave simulation
/// one renderer steps.
pub mod low_level {
    pub use crate::bodies::world::WaterBodies;
    pub use crate::gpu::gpu_types::GpuWaterView;
    pub use crate::renderer::{OffscreenTarget, WaterRenderer};
    pub use crate::simulation::{WaterSimulation, history_seconds};
    pub use crate::technique::blit::Blitter;
    pub use crate::technique::water_pass::WAVE_GRID_COLUMNS;
    pub use crate::technique::{mirror, oblique};
}

/// What the crate's own tests, benchmarks and fuzz targets reach into: the
/// GPU twins of the WGSL structs, pipeline helpers, limits. Not an API.
#[doc(hidden)]
pub mod internals {
    pub use crate::gpu::formats::pipeline_constants;
    pub use crate::gpu::gpu_types::{GpuMeshShading, GpuSim, GpuWater};
    pub use crate::gpu::gpu_util::{
        buffer_binding, pipeline_layout, sampler_entry, shader_module, texture_entry, uniform_entry,
    };
    pub use crate::simulation::MAX_STEPS_PER_SECOND;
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
