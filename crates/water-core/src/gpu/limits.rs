//! The sizes of the crate's fixed GPU arrays and buffers: what the uniform
//! structs, the query buffers and the prop buffer are laid out for.

/// Most bodies one [`WaterBodies`](crate::low_level::WaterBodies) holds: each is a renderer of its own
/// (pipelines, simulation, offscreen targets at its level).
pub const MAX_BODIES: usize = 64;

/// Most points one [`SurfaceQuery`](crate::interact::SurfaceQuery) request asks about.
pub const MAX_QUERY_POINTS: usize = 1024;

/// [`SurfaceQuery`](crate::interact::SurfaceQuery) requests in flight at once: the frame
/// recording one, the one mapping, a spare.
pub(crate) const QUERY_SLOTS: usize = 3;

/// Most props one [`Props`](crate::scene::Props) draws.
pub const MAX_PROPS: usize = 1024;
