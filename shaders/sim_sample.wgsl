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

// Height (m) at a point, and its slope (dh/dx, dh/dz): bilinear over the
// four cells around it, faded to 0 over the last 8 cells of the simulated
// rectangle so its edge leaves no seam on the surface.
fn water_sim_sample(xz: vec2<f32>) -> vec3<f32> {
    let n = i32(water_sim.grid.x);
    let cell = water_sim.grid.yz;
    let t = (xz - water_sim.rect.xy) / cell - 0.5;
    let base = vec2<i32>(floor(t));
    let f = t - floor(t);
    let lo = clamp(base, vec2<i32>(0), vec2<i32>(n - 1));
    let hi = clamp(base + 1, vec2<i32>(0), vec2<i32>(n - 1));
    let h00 = textureLoad(water_sim_state, lo, 0).x;
    let h10 = textureLoad(water_sim_state, vec2<i32>(hi.x, lo.y), 0).x;
    let h01 = textureLoad(water_sim_state, vec2<i32>(lo.x, hi.y), 0).x;
    let h11 = textureLoad(water_sim_state, hi, 0).x;
    let h = mix(mix(h00, h10, f.x), mix(h01, h11, f.x), f.y);
    let dx = mix(h10 - h00, h11 - h01, f.y) / cell.x;
    let dz = mix(h01 - h00, h11 - h10, f.x) / cell.y;
    let inside = all(xz >= water_sim.rect.xy) & all(xz <= water_sim.rect.zw);
    let edge = min(xz - water_sim.rect.xy, water_sim.rect.zw - xz) / (8.0 * cell);
    let fade = smoothstep(0.0, 1.0, clamp(min(edge.x, edge.y), 0.0, 1.0));
    return select(vec3<f32>(0.0), vec3<f32>(h, dx, dz) * fade, inside);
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
    let inside = all(xz >= water_sim.rect.xy) & all(xz <= water_sim.rect.zw);
    let edge = min(xz - water_sim.rect.xy, water_sim.rect.zw - xz) / (8.0 * water_sim.grid.yz);
    let fade = smoothstep(0.0, 1.0, clamp(min(edge.x, edge.y), 0.0, 1.0));
    return select(0.0, mix(mix(c00, c10, f.x), mix(c01, c11, f.x), f.y) * fade, inside);
}
