// One step of the height-field wave simulation (needs sim_common.wgsl
// before it). State per cell: height h and vertical velocity v (rgba32float
// x, y), ping-ponged between two textures. Symplectic Euler on the wave
// equation in flux form:
//
//   v += dt / dx^2 * sum over the 4 neighbours of k_ij (h_j - h_i)
//   v *= exp(-damping dt);  h += dt v
//
// with k_ij = (c_i^2 + c_j^2) / 2 on an edge between two water cells and 0
// where either side is a wall or outside the grid: every edge moves as much
// water into one cell as out of the other, so the total volume stays put
// (walls and the grid's border reflect). Stable while c dt / dx <= 1/sqrt(2);
// the simulation (simulation/mod.rs) keeps it at most 0.5.
//
// On a flowing body (ADVECTION) the state is first carried along the flow,
// semi-Lagrangian: the stencil is read where the water of this cell was one
// step before, `p - u` with `u` the flow in cells per step (speed.ba, from
// the body's map), each of its five heights interpolated between cells.
//
// Foam (w): kept per step by `sim.foam.y`, carried with the water, and made
// where a crest stands above `sim.foam.x` (rings meeting, a wave striking a
// wall or the shore, a wake), saturating at 1.
//
// No branch here has a condition made only of uniforms (lavapipe would
// recompile the shader at each bind).

// The water flows (a river): its waves drift downstream with it.
override ADVECTION: bool = false;
// The water draws foam: it is simulated (off: w stays 0, as it did).
override FOAM: bool = false;

@group(0) @binding(1) var state_in: texture_2d<f32>;
@group(0) @binding(2) var state_out: texture_storage_2d<rgba32float, write>;
// r: c^2 (0 on walls), g: water depth (m), ba: the flow (cells per step).
@group(0) @binding(3) var speed: texture_2d<f32>;

// What this step's pushes depress each cell by, in micrometres, summed by
// `push` below; read and zeroed here.
@group(0) @binding(4) var<storage, read_write> pushed: array<atomic<i32>>;

fn state(p: vec2<i32>) -> vec2<f32> {
    return textureLoad(state_in, p, 0).xy;
}

// c^2 of a cell, 0 outside the grid or on a wall.
fn k(p: vec2<i32>, n: i32) -> f32 {
    let inside = all(p >= vec2<i32>(0)) & all(p < vec2<i32>(n));
    let q = clamp(p, vec2<i32>(0), vec2<i32>(n - 1));
    return select(0.0, textureLoad(speed, q, 0).r, inside);
}

// The state at a point between cells (bilinear, clamped to the grid).
fn state_at(x: vec2<f32>, n: i32) -> vec2<f32> {
    let base = floor(x);
    let f = x - base;
    let b = vec2<i32>(base);
    let m = vec2<i32>(n - 1);
    let s00 = state(clamp(b, vec2<i32>(0), m));
    let s10 = state(clamp(b + vec2<i32>(1, 0), vec2<i32>(0), m));
    let s01 = state(clamp(b + vec2<i32>(0, 1), vec2<i32>(0), m));
    let s11 = state(clamp(b + vec2<i32>(1, 1), vec2<i32>(0), m));
    return mix(mix(s00, s10, f.x), mix(s01, s11, f.x), f.y);
}

// The foam at a point between cells (bilinear, clamped to the grid).
fn foam_at(x: vec2<f32>, n: i32) -> f32 {
    let base = floor(x);
    let f = x - base;
    let b = vec2<i32>(base);
    let m = vec2<i32>(n - 1);
    let s00 = textureLoad(state_in, clamp(b, vec2<i32>(0), m), 0).w;
    let s10 = textureLoad(state_in, clamp(b + vec2<i32>(1, 0), vec2<i32>(0), m), 0).w;
    let s01 = textureLoad(state_in, clamp(b + vec2<i32>(0, 1), vec2<i32>(0), m), 0).w;
    let s11 = textureLoad(state_in, clamp(b + vec2<i32>(1, 1), vec2<i32>(0), m), 0).w;
    return mix(mix(s00, s10, f.x), mix(s01, s11, f.x), f.y);
}

@compute @workgroup_size(8, 8)
fn step(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = i32(sim.grid.x);
    let p = vec2<i32>(id.xy);
    if (any(p >= vec2<i32>(n))) {
        return;
    }
    // Where this cell's stencil is read: here, or upstream on a flowing body.
    var upstream = vec2<f32>(p);
    if (ADVECTION) {
        upstream -= textureLoad(speed, p, 0).ba;
    }
    // One load of the cell: its height, velocity and foam.
    let cell = textureLoad(state_in, p, 0);
    var here = cell.xy;
    var foam = cell.w;
    if (ADVECTION) {
        here = state_at(upstream, n);
        foam = foam_at(upstream, n);
    }
    let ki = k(p, n);
    let dt = sim.grid.w;
    var flux = 0.0;
    // The height's Laplacian over the water neighbours, kept for the
    // caustics (the curvature that focuses the sun), one step behind.
    var laplacian = 0.0;
    let offsets = array<vec2<i32>, 4>(vec2<i32>(1, 0), vec2<i32>(-1, 0), vec2<i32>(0, 1), vec2<i32>(0, -1));
    let inv_dx2 = vec2<f32>(1.0 / (sim.grid.y * sim.grid.y), 1.0 / (sim.grid.z * sim.grid.z));
    for (var i = 0; i < 4; i++) {
        let q = p + offsets[i];
        let kj = k(q, n);
        // An edge counts only between two water cells.
        let kij = select(0.5 * (ki + kj), 0.0, ki == 0.0 || kj == 0.0);
        var hj = state(clamp(q, vec2<i32>(0), vec2<i32>(n - 1))).x;
        if (ADVECTION) {
            hj = state_at(upstream + vec2<f32>(offsets[i]), n).x;
        }
        let d = (hj - here.x) * select(inv_dx2.y, inv_dx2.x, i < 2);
        flux += kij * d;
        laplacian += select(d, 0.0, kij == 0.0);
    }
    let v = (here.y + dt * flux) * sim.waves.y;
    // This step's pushes: a depression where each one landed.
    let i = u32(p.y) * u32(n) + u32(p.x);
    let push = f32(atomicExchange(&pushed[i], 0)) * 1e-6;
    let h = here.x + dt * v - push;
    // Walls hold no water that moves.
    let wall = ki == 0.0;
    var foamed = 0.0;
    if (FOAM) {
        let crest = clamp((h - sim.foam.x) / sim.foam.x, 0.0, 1.0);
        foamed = clamp(foam * sim.foam.y + crest * sim.foam.z, 0.0, 1.0);
    }
    textureStore(
        state_out,
        p,
        vec4<f32>(select(h, 0.0, wall), select(v, 0.0, wall), select(laplacian, 0.0, wall), select(foamed, 0.0, wall)),
    );
}

// Zeroes the state (a reset).
@compute @workgroup_size(8, 8)
fn clear(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = i32(sim.grid.x);
    let p = vec2<i32>(id.xy);
    if (any(p >= vec2<i32>(n))) {
        return;
    }
    textureStore(state_out, p, vec4<f32>(0.0));
}
