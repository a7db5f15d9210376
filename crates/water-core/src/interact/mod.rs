//! The water touching the world: where its surface is (queries), things
//! that float on it, and the wakes they push into it.

pub(crate) mod floater;
pub(crate) mod query;
pub(crate) mod surface;
pub(crate) mod wake;

pub use crate::gpu::limits::MAX_QUERY_POINTS;
pub use floater::{
    BUMP_VOLUME, BodiesSurface, FLOAT_STEP, FLOAT_STEPS_PER_SECOND, FloatSurface, Floater, FloaterDesc, Floaters,
    GRAVITY, Hull, MAX_FLOATERS, MAX_PROBES, Path, Pose, WATER_DENSITY,
};
pub use query::{SurfaceAnswer, SurfaceQuery};
pub use surface::{SurfaceSample, wave_surface};
pub use wake::WakeTarget;
