//! What a prepared frame records, pass by pass (for tests, benchmarks and
//! the viewer's readout).

/// What one pass of the prepared frame records.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PassStats {
    /// Whether the frame records the pass at all (all else is 0 when not).
    pub recorded: bool,
    /// `set_pipeline` calls.
    pub pipelines: u32,
    /// `set_bind_group` calls (the simulation's included).
    pub bind_groups: u32,
    /// Whether the wave simulation's heights (a float texture) are bound, once.
    pub simulation: bool,
    /// Whether the scene's vertex and index buffers are bound.
    pub scene_buffers: bool,
    /// Draw calls: the scene's, and the sky or the water surface.
    pub draws: u32,
    /// Triangles submitted, the sky's and the water's included.
    pub triangles: u64,
}

/// What the prepared frame records, pass by pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// The reflection pass: the scene through the mirror, and the sky.
    pub reflection: PassStats,
    /// The refraction pass: the scene below the water (the sky only from
    /// under water).
    pub refraction: PassStats,
    /// The water pass: the surface grid.
    pub water: PassStats,
    /// The main pass: the scene and the sky into the app's target.
    pub main: PassStats,
}
