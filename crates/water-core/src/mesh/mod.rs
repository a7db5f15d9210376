//! The crate's own scene: meshes in memory (`Scene`), the built-in
//! terrain, the GPU mesh scene with its chunks, culling, levels of detail
//! and pipelines: one implementation of the scene interface.

pub(crate) mod lod;
pub(crate) mod mesh_pipelines;
pub(crate) mod mesh_scene;
pub(crate) mod props;
pub(crate) mod scene;
pub(crate) mod terrain;
// meshoptimizer's C++ needs operator new/delete on wasm32 (the LOD builder).
#[cfg(target_arch = "wasm32")]
mod cxx_shim;
