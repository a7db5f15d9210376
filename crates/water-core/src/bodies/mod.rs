//! Bodies of water: lakes, ponds, basins and rivers, each at its own level
//! with its own look, in one frame. [`WaterBodies`](crate::low_level::WaterBodies),
//! [`WaterBody`](crate::WaterBody) and [`WaterShape`](crate::WaterShape)
//! are at the crate root.

pub(crate) mod body_map;
pub(crate) mod from_mesh;
pub(crate) mod look;
mod occlusion;
pub(crate) mod shape;
pub(crate) mod stats;
pub(crate) mod world;

pub use body_map::BodyMap;
pub use look::body_params;
pub use shape::{RiverPoint, bodies_from_json};
pub use world::DEFAULT_LEVEL_BUDGET;
