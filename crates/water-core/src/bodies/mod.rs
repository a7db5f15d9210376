//! Bodies of water: lakes, ponds, basins and rivers, each at its own level
//! with its own look, in one frame.

pub mod body_map;
pub mod from_mesh;
pub(crate) mod look;
mod occlusion;
pub mod shape;
pub(crate) mod stats;
pub mod world;
