//! The water touching the world: where its surface is (queries), things
//! that float on it, and the wakes they push into it.

pub(crate) mod floater;
pub(crate) mod query;
pub(crate) mod surface;
pub(crate) mod wake;

pub use crate::gpu::limits::MAX_QUERY_POINTS;
pub use floater::{
    BUMP_VOLUME, BodiesSurface, FLOAT_STEP, FloatSurface, Floater, FloaterDesc, Floaters, Hull, MAX_FLOATERS, Path,
    Pose,
};
pub use query::{SurfaceAnswer, SurfaceQuery};
pub use surface::{SurfaceSample, wave_surface};
pub use wake::WakeTarget;
