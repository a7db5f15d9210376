// The simulation's walls and wave speeds, from a top-down orthographic
// depth pass of the scene (needs sim_common.wgsl before it): where the
// ground rises above the water a cell is a wall (c = 0); elsewhere waves run
// at the deep-water speed, or, with shallow water on, at
// min(speed, sqrt(g * depth)). Where the ground pass saw nothing the water
// is deep. Outside a body's outline (its map's coverage under one half) a
// cell is a wall too.

@group(0) @binding(1) var ground_depth: texture_depth_2d;
@group(0) @binding(2) var speed_out: texture_storage_2d<rgba32float, write>;
// The body's map over the simulated rectangle (bodies/body_map.rs): A its
// coverage. 1x1 and full for water without an outline.
@group(0) @binding(3) var outline: texture_2d<f32>;

const GRAVITY: f32 = 9.81;
// The scene's pipelines write reversed depth (1 at the top, 0 at the bottom).
override REVERSED_DEPTH: bool = false;

@compute @workgroup_size(8, 8)
fn ground(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = i32(sim.grid.x);
    let p = vec2<i32>(id.xy);
    if (any(p >= vec2<i32>(n))) {
        return;
    }
    // The ground pass looks down with +z of the texture along +z of the world.
    let raw = textureLoad(ground_depth, p, 0);
    // 0 at the top of the scene, 1 at its bottom (the far plane).
    let d = select(raw, 1.0 - raw, REVERSED_DEPTH);
    let top = sim.ground.x;
    let bottom = sim.ground.y;
    let ground_height = mix(top, bottom, d);
    let nothing = d >= 1.0;
    let depth = select(sim.waves.w - ground_height, 1e6, nothing);
    let c = sim.waves.x;
    let shallow_c = min(c, sqrt(GRAVITY * max(depth, 0.0)));
    let speed = select(c, shallow_c, sim.waves.z > 0.5);
    // The body's outline and flow, at this cell's centre.
    let dims = vec2<i32>(textureDimensions(outline));
    let at = vec2<i32>((vec2<f32>(p) + 0.5) / f32(n) * vec2<f32>(dims));
    let body = textureLoad(outline, clamp(at, vec2<i32>(0), dims - 1), 0);
    let inside = body.a >= 0.5;
    // The flow in cells per step (for ADVECTION in sim_step.wgsl).
    let flow = body.rg * sim.grid.w / sim.grid.yz;
    // At or above the water, or outside the outline: a wall.
    let c2 = select(speed * speed, 0.0, (depth <= 0.0) | !inside);
    textureStore(speed_out, p, vec4<f32>(c2, depth, select(flow, vec2<f32>(0.0), c2 == 0.0)));
}
