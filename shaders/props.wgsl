// Props: boxes and balls an app places each frame (floaters, things that
// move), drawn into every pass of the water but the simulation's ground
// pass (`Props`). Composed after water_view.wgsl. Clipped at the water by
// discarding (so under any clip method), lit by the sun and the sky.

struct PropVertex {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // The instance: its world_from_local columns and colour (a: checker strength).
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) color: vec4<f32>,
};

struct PropOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) local: vec3<f32>,
};

@vertex
fn vs_prop(v: PropVertex) -> PropOut {
    let m = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    let world = (m * vec4<f32>(v.position, 1.0)).xyz;
    // Scales along the local axes keep the faces' normals on them.
    let normal = normalize((m * vec4<f32>(v.normal, 0.0)).xyz);
    return PropOut(water_view.clip_from_world * vec4<f32>(world, 1.0), world, normal, v.color, v.position);
}

@fragment
fn fs_prop(in: PropOut) -> @location(0) vec4<f32> {
    if (water_clip_distance(in.world) < 0.0) {
        discard;
    }
    // A crate's planks: a checker over the unit box, as strong as `color.a`.
    let cell = floor(in.local * 4.0 + 0.5);
    let checker = fract((cell.x + cell.y + cell.z) * 0.5) * 2.0;
    let base = in.color.rgb * (1.0 - 0.25 * in.color.a * checker);
    let sun = water_view.sun_water_height.xyz;
    let n = normalize(in.normal);
    let light = water_view.sun_color_haze.rgb * max(dot(n, sun), 0.0) + vec3<f32>(0.32, 0.36, 0.42) * (0.6 + 0.4 * n.y);
    let distance = length(in.world - water_view.eye_time.xyz);
    let haze = 1.0 - exp(-distance * water_view.sun_color_haze.w);
    let c = mix(base * light, vec3<f32>(0.62, 0.72, 0.82), haze);
    return vec4<f32>(water_encode_color(c), 1.0);
}
