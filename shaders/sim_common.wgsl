// The wave simulation's parameters, shared by its compute shaders (twin of
// GpuSim in gpu_types.rs), written once per frame.
struct Sim {
    // xy: min corner (x, z) of the simulated rectangle, zw: max corner.
    rect: vec4<f32>,
    // x: cells per side, y: cell size (m, along x), z: cell size along z, w: time step (s).
    grid: vec4<f32>,
    // x: deep-water wave speed (m/s), y: velocity kept per step (exp(-damping dt)),
    // z: 1 when waves slow in shallow water, w: water height.
    waves: vec4<f32>,
    // x, y: the ground pass's top and bottom heights (depth 0 and 1), zw: unused.
    ground: vec4<f32>,
    // x: the crest height (m) at which the water foams, y: foam kept per
    // step (a tenth after the decay time), z: foam made per step by a crest
    // twice that height, w: unused.
    foam: vec4<f32>,
};

@group(0) @binding(0) var<uniform> sim: Sim;
