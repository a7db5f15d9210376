// The pushes of one simulation step (needs sim_common.wgsl before it): a
// cosine-shaped depression where each push lands, summed per cell with
// atomics in micrometres, read (and zeroed) by the step that follows. One
// workgroup per push, its 8 x 8 threads striding over the push's footprint.

// A push: x, z (m), radius (m), strength (m of depression at its centre).
@group(0) @binding(1) var<storage, read> drops: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> pushed: array<atomic<i32>>;

// This step's pushes: `first` in `drops` (bound with a dynamic offset; the
// workgroup count is the number of pushes).
struct StepDrops {
    first: u32,
    count: u32,
};
@group(1) @binding(0) var<storage, read> step_drops: StepDrops;

@compute @workgroup_size(8, 8)
fn push(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_id) local: vec3<u32>) {
    let d = drops[step_drops.first + group.x];
    let n = i32(sim.grid.x);
    let cell = sim.grid.yz;
    // The push's centre and reach in cells, cut to the grid (a push far
    // wider than the grid, or off it, visits no more than the grid's cells).
    let centre = (d.xy - sim.rect.xy) / cell - 0.5;
    let reach = vec2<f32>(ceil(vec2<f32>(d.z) / cell));
    let lo = vec2<i32>(clamp(floor(centre) - reach, vec2<f32>(0.0), vec2<f32>(f32(n))));
    let hi = vec2<i32>(clamp(floor(centre) + reach + 2.0, vec2<f32>(0.0), vec2<f32>(f32(n))));
    for (var y = lo.y + i32(local.y); y < hi.y; y += 8) {
        for (var x = lo.x + i32(local.x); x < hi.x; x += 8) {
            let p = vec2<i32>(x, y);
            let world = sim.rect.xy + (vec2<f32>(p) + 0.5) * cell;
            let r = length(world - d.xy) / max(d.z, 1e-4);
            if (r < 1.0) {
                let depth = (0.5 + 0.5 * cos(3.14159265 * r)) * d.w;
                atomicAdd(&pushed[u32(p.y) * u32(n) + u32(p.x)], i32(round(depth * 1e6)));
            }
        }
    }
}
