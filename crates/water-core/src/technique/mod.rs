//! The water technique: a frame's inputs (camera, parameters), its views
//! (the mirror, the clip planes, the oblique projections), the scene
//! interface, the offscreen targets, and the passes that draw it: the
//! water surface, the sky, the debug blit. `renderer/` beside this folder
//! runs them, with the wave simulation (`simulation/`).

pub(crate) mod blit;
pub(crate) mod bounds;
pub(crate) mod camera;
pub(crate) mod culling;
pub(crate) mod frame;
pub mod mirror;
pub mod oblique;
pub mod params;
pub(crate) mod pass_views;
pub(crate) mod sky;
pub(crate) mod stats;
pub(crate) mod targets;
pub(crate) mod view;
pub(crate) mod water_pass;
