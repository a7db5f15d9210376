// The wave simulation's height field for shaders that draw (the water and
// the mesh scene's caustics; an app's shaders may use it too): group 2, the
// bind group `WaterRenderer::simulation_bind_group` hands over, layout
// `WaterRenderer::simulation_layout`. Outside the simulated rectangle the
// height is 0.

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
};

@group(2) @binding(0) var water_sim_state: texture_2d<f32>;
@group(2) @binding(1) var<uniform> water_sim: WaterSim;

// The height of cell `p`, clamped to the grid.
fn water_sim_cell(p: vec2<i32>, n: i32) -> f32 {
    return textureLoad(water_sim_state, clamp(p, vec2<i32>(0), vec2<i32>(n - 1)), 0).x;
}

// The slope (dh/dx, dh/dz) at the centre of cell `p`: central differences.
fn water_sim_cell_slope(p: vec2<i32>, n: i32, cell: vec2<f32>) -> vec2<f32> {
    let dx = water_sim_cell(p + vec2<i32>(1, 0), n) - water_sim_cell(p - vec2<i32>(1, 0), n);
    let dz = water_sim_cell(p + vec2<i32>(0, 1), n) - water_sim_cell(p - vec2<i32>(0, 1), n);
    return vec2<f32>(dx, dz) / (2.0 * cell);
}

// Fades to 0 over the last 8 cells of the simulated rectangle (no seam at
// its edge), and is 0 outside it.
fn water_sim_fade(xz: vec2<f32>) -> f32 {
    let inside = all(xz >= water_sim.rect.xy) & all(xz <= water_sim.rect.zw);
    let edge = min(xz - water_sim.rect.xy, water_sim.rect.zw - xz) / (8.0 * water_sim.grid.yz);
    return select(0.0, smoothstep(0.0, 1.0, clamp(min(edge.x, edge.y), 0.0, 1.0)), inside);
}

// Height (m) at a point: bilinear over the four cells around it, faded at
// the rectangle's edge. (What the vertex stage displaces by.)
fn water_sim_height(xz: vec2<f32>) -> f32 {
    let n = i32(water_sim.grid.x);
    let t = (xz - water_sim.rect.xy) / water_sim.grid.yz - 0.5;
    let base = vec2<i32>(floor(t));
    let f = t - floor(t);
    let h00 = water_sim_cell(base, n);
    let h10 = water_sim_cell(base + vec2<i32>(1, 0), n);
    let h01 = water_sim_cell(base + vec2<i32>(0, 1), n);
    let h11 = water_sim_cell(base + vec2<i32>(1, 1), n);
    return mix(mix(h00, h10, f.x), mix(h01, h11, f.x), f.y) * water_sim_fade(xz);
}

// Height (m) at a point and its slope (dh/dx, dh/dz). The slope is each of
// the four cells' central difference, blended bilinearly: continuous across
// cell borders (the bilinear height's own derivative jumps there, which
// showed as bands of light and dark one cell wide on near water).
fn water_sim_sample(xz: vec2<f32>) -> vec3<f32> {
    let n = i32(water_sim.grid.x);
    let cell = water_sim.grid.yz;
    let t = (xz - water_sim.rect.xy) / cell - 0.5;
    let base = vec2<i32>(floor(t));
    let f = t - floor(t);
    let h00 = water_sim_cell(base, n);
    let h10 = water_sim_cell(base + vec2<i32>(1, 0), n);
    let h01 = water_sim_cell(base + vec2<i32>(0, 1), n);
    let h11 = water_sim_cell(base + vec2<i32>(1, 1), n);
    let h = mix(mix(h00, h10, f.x), mix(h01, h11, f.x), f.y);
    let s00 = water_sim_cell_slope(base, n, cell);
    let s10 = water_sim_cell_slope(base + vec2<i32>(1, 0), n, cell);
    let s01 = water_sim_cell_slope(base + vec2<i32>(0, 1), n, cell);
    let s11 = water_sim_cell_slope(base + vec2<i32>(1, 1), n, cell);
    let slope = mix(mix(s00, s10, f.x), mix(s01, s11, f.x), f.y);
    return vec3<f32>(h, slope) * water_sim_fade(xz);
}

// The height field's curvature (Laplacian, 1/m) at a point, bilinear over
// the four cells around it (the step keeps each cell's in the state's z):
// where it is negative the surface bulges up and focuses the sun below it.
fn water_sim_curvature(xz: vec2<f32>) -> f32 {
    let n = i32(water_sim.grid.x);
    let t = (xz - water_sim.rect.xy) / water_sim.grid.yz - 0.5;
    let base = vec2<i32>(floor(t));
    let f = t - floor(t);
    let lo = clamp(base, vec2<i32>(0), vec2<i32>(n - 1));
    let hi = clamp(base + 1, vec2<i32>(0), vec2<i32>(n - 1));
    let c00 = textureLoad(water_sim_state, lo, 0).z;
    let c10 = textureLoad(water_sim_state, vec2<i32>(hi.x, lo.y), 0).z;
    let c01 = textureLoad(water_sim_state, vec2<i32>(lo.x, hi.y), 0).z;
    let c11 = textureLoad(water_sim_state, hi, 0).z;
    return mix(mix(c00, c10, f.x), mix(c01, c11, f.x), f.y) * water_sim_fade(xz);
}
