// The simulated surface the water and the scene draw with (needs
// sim_common.wgsl before it), made once a frame after the last step from the
// latest state: x height h, yz slope (dh/dx, dh/dz) at the cell's centre by
// central differences over the neighbours (clamped to the grid), w the
// height's Laplacian that the step kept (for the caustics). A pixel then
// reads four texels for its height, slope and curvature instead of sixteen
// state texels for the slope alone (sim_sample.wgsl).

@group(0) @binding(1) var state_in: texture_2d<f32>;
@group(0) @binding(2) var surface_out: texture_storage_2d<rgba16float, write>;
// The foam the water draws (r), from the state's w; written only while the
// water draws foam (FOAM: a storage write per cell costs on lavapipe).
@group(0) @binding(3) var foam_out: texture_storage_2d<rgba16float, write>;
override FOAM: bool = false;

fn height_at(p: vec2<i32>, n: i32) -> f32 {
    return textureLoad(state_in, clamp(p, vec2<i32>(0), vec2<i32>(n - 1)), 0).x;
}

@compute @workgroup_size(8, 8)
fn surface(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = i32(sim.grid.x);
    let p = vec2<i32>(id.xy);
    if (any(p >= vec2<i32>(n))) {
        return;
    }
    let here = textureLoad(state_in, p, 0);
    let dx = height_at(p + vec2<i32>(1, 0), n) - height_at(p - vec2<i32>(1, 0), n);
    let dz = height_at(p + vec2<i32>(0, 1), n) - height_at(p - vec2<i32>(0, 1), n);
    let slope = vec2<f32>(dx, dz) / (2.0 * sim.grid.yz);
    textureStore(surface_out, p, vec4<f32>(here.x, slope, here.z));
    if (FOAM) {
        textureStore(foam_out, p, vec4<f32>(here.w, 0.0, 0.0, 0.0));
    }
}
