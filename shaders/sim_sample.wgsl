// The wave simulation's height field for shaders that draw (the water and
// the mesh scene's caustics; an app's shaders may use it too): group 2, the
// bind group `WaterRenderer::simulation_bind_group` hands over, layout
// `WaterRenderer::simulation_layout`. Outside the simulated rectangle the
// height is 0.
//
// Binding 0 is the simulated surface (sim_surface.wgsl makes it once a frame
// after the steps, in half floats): per cell x height (m), yz slope (dh/dx,
// dh/dz) at the cell's centre, w the height's Laplacian (1/m).

struct WaterSim {
    // xy: min corner (x, z) of the simulated rectangle, zw: max corner.
    rect: vec4<f32>,
    // x: cells per side, y: cell size along x (m), z: along z, w: time step (s).
    grid: vec4<f32>,
    // x: deep-water wave speed, y: velocity kept per step, z: shallow water on, w: water height.
    waves: vec4<f32>,
    // x, y: ground pass top and bottom, z: height shown as white by the
    // height view, w: 1 when the simulation has moved.
    ground: vec4<f32>,
    // x: foam crest height, y: foam kept per step, z: foam made per step, w: unused.
    foam: vec4<f32>,
};

@group(2) @binding(0) var water_sim_surface: texture_2d<f32>;
@group(2) @binding(1) var<uniform> water_sim: WaterSim;
// Bilinear, clamped to the edge.
@group(2) @binding(2) var water_sim_sampler: sampler;
// The simulated foam per cell (r, 0..1; sim_surface.wgsl from the state's w).
@group(2) @binding(3) var water_sim_foam: texture_2d<f32>;

// Fades to 0 over the last 8 cells of the simulated rectangle (no seam at
// its edge), and is 0 outside it.
fn water_sim_fade(xz: vec2<f32>) -> f32 {
    let inside = all(xz >= water_sim.rect.xy) & all(xz <= water_sim.rect.zw);
    let edge = min(xz - water_sim.rect.xy, water_sim.rect.zw - xz) / (8.0 * water_sim.grid.yz);
    return select(0.0, smoothstep(0.0, 1.0, clamp(min(edge.x, edge.y), 0.0, 1.0)), inside);
}

// The surface at a point: the four cells around it blended bilinearly by
// one filtered lookup (height, slope, curvature; half floats), faded at the
// rectangle's edge. The slope is each cell's central difference blended, so
// it is continuous across cell borders (the bilinear height's own
// derivative jumps there, which showed as bands of light and dark one cell
// wide on near water).
fn water_sim_surface_at(xz: vec2<f32>) -> vec4<f32> {
    let uv = (xz - water_sim.rect.xy) / (water_sim.rect.zw - water_sim.rect.xy);
    return textureSampleLevel(water_sim_surface, water_sim_sampler, uv, 0.0) * water_sim_fade(xz);
}

// The simulated foam at a point (0..1), faded as the height is.
fn water_sim_foam_at(xz: vec2<f32>) -> f32 {
    let uv = (xz - water_sim.rect.xy) / (water_sim.rect.zw - water_sim.rect.xy);
    return textureSampleLevel(water_sim_foam, water_sim_sampler, uv, 0.0).r * water_sim_fade(xz);
}

// Height (m) at a point. (What the vertex stage displaces by.)
fn water_sim_height(xz: vec2<f32>) -> f32 {
    return water_sim_surface_at(xz).x;
}

// Height (m) at a point and its slope (dh/dx, dh/dz).
fn water_sim_sample(xz: vec2<f32>) -> vec3<f32> {
    return water_sim_surface_at(xz).xyz;
}

// The height field's curvature (Laplacian, 1/m) at a point: where it is
// negative the surface bulges up and focuses the sun below it.
fn water_sim_curvature(xz: vec2<f32>) -> f32 {
    return water_sim_surface_at(xz).w;
}
