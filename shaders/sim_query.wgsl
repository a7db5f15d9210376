// The wave simulation's part of the surface at points an app asks about
// (needs sim_common.wgsl before it; `SurfaceQuery`): per point its height,
// slope and vertical velocity, read from the latest state as the water
// draws it (sim_sample.wgsl: the four cells around the point blended
// bilinearly, each cell's slope by central differences, faded over the last
// 8 cells of the rectangle and 0 outside it), and whether the cell under
// the point is water at all (a wall: ground at or above the surface, or
// outside a body's outline, has no wave speed).

@group(0) @binding(1) var state: texture_2d<f32>;
// x, z of each point (m).
@group(0) @binding(2) var<storage, read> points: array<vec2<f32>>;
// Per point two: height (m), dh/dx, dh/dz, vertical velocity (m/s); then
// x: 1 over water, 0 on a wall.
@group(0) @binding(3) var<storage, read_write> answers: array<vec4<f32>>;
// The cells' wave speed squared (x): 0 on walls.
@group(0) @binding(5) var speeds: texture_2d<f32>;

struct QueryCount {
    count: u32,
};
@group(0) @binding(4) var<uniform> query: QueryCount;

fn cell_height(p: vec2<i32>, n: i32) -> f32 {
    return textureLoad(state, clamp(p, vec2<i32>(0), vec2<i32>(n - 1)), 0).x;
}

// Height, slope and velocity of one cell (clamped to the grid).
fn cell_surface(c: vec2<i32>, n: i32) -> vec4<f32> {
    let p = clamp(c, vec2<i32>(0), vec2<i32>(n - 1));
    let here = textureLoad(state, p, 0);
    let dx = cell_height(p + vec2<i32>(1, 0), n) - cell_height(p - vec2<i32>(1, 0), n);
    let dz = cell_height(p + vec2<i32>(0, 1), n) - cell_height(p - vec2<i32>(0, 1), n);
    return vec4<f32>(here.x, vec2<f32>(dx, dz) / (2.0 * sim.grid.yz), here.y);
}

fn fade(xz: vec2<f32>) -> f32 {
    let inside = all(xz >= sim.rect.xy) & all(xz <= sim.rect.zw);
    let edge = min(xz - sim.rect.xy, sim.rect.zw - xz) / (8.0 * sim.grid.yz);
    return select(0.0, smoothstep(0.0, 1.0, clamp(min(edge.x, edge.y), 0.0, 1.0)), inside);
}

@compute @workgroup_size(64)
fn sample_points(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= query.count) {
        return;
    }
    let xz = points[i];
    let n = i32(sim.grid.x);
    // Texel centres at (k + 0.5) / n, as a bilinear lookup blends them.
    let f = (xz - sim.rect.xy) / (sim.rect.zw - sim.rect.xy) * f32(n) - 0.5;
    let base = floor(f);
    let w = f - base;
    let c = vec2<i32>(base);
    let s00 = cell_surface(c, n);
    let s10 = cell_surface(c + vec2<i32>(1, 0), n);
    let s01 = cell_surface(c + vec2<i32>(0, 1), n);
    let s11 = cell_surface(c + vec2<i32>(1, 1), n);
    let s = mix(mix(s00, s10, w.x), mix(s01, s11, w.x), w.y);
    answers[2u * i] = s * fade(xz);
    // The cell the point lies in; outside the rectangle nothing is known of walls.
    let inside = all(xz >= sim.rect.xy) & all(xz < sim.rect.zw);
    let cell = clamp(vec2<i32>(floor(f + 0.5)), vec2<i32>(0), vec2<i32>(n - 1));
    let wall = inside && textureLoad(speeds, cell, 0).x <= 0.0;
    answers[2u * i + 1u] = vec4<f32>(select(1.0, 0.0, wall), 0.0, 0.0, 0.0);
}
