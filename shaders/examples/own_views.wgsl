// The material of the `own_views` example: an engine's own shader, which
// knows nothing of water-core (no WATER_VIEW, no clip plane). Group 0 is
// the engine's camera of the view being drawn (one uniform slot per view,
// chosen with a dynamic offset); the meshes are instanced, one model matrix
// and colour per instance.
//
// It only multiplies by `clip_from_view * view_from_world`: for the
// reflection and refraction the engine writes water-core's matrices of
// that pass there (mirror and oblique near plane included), which is all
// the cut at the water needs. It writes linear HDR colour (a float target:
// no encoding; the tonemap pass does that).

struct EngineCamera {
    clip_from_view: mat4x4<f32>,
    view_from_world: mat4x4<f32>,
    // xyz: the eye of this view (mirrored in the reflection).
    eye: vec4<f32>,
    // xyz: towards the light, unit length.
    light_direction: vec4<f32>,
    // rgb: the light's colour times its intensity (linear).
    light_color: vec4<f32>,
    // rgb: ambient light from above and from below.
    sky_ambient: vec4<f32>,
    ground_ambient: vec4<f32>,
    _pad: array<vec4<f32>, 3>,
};

@group(0) @binding(0) var<uniform> camera: EngineCamera;

struct MeshVertex {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct Instance {
    @location(2) world_0: vec4<f32>,
    @location(3) world_1: vec4<f32>,
    @location(4) world_2: vec4<f32>,
    @location(5) world_3: vec4<f32>,
    // rgb: albedo (linear); w: pattern (0 plain, 1 checker, 2 bands in y).
    @location(6) albedo_pattern: vec4<f32>,
};

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) albedo_pattern: vec4<f32>,
};

@vertex
fn vs_mesh(v: MeshVertex, i: Instance) -> Varyings {
    let world_from_local = mat4x4<f32>(i.world_0, i.world_1, i.world_2, i.world_3);
    let world = world_from_local * vec4<f32>(v.position, 1.0);
    // Rotation times scale (no shear): the inverse transpose is the matrix
    // with each column divided by its squared length.
    let m = mat3x3<f32>(i.world_0.xyz, i.world_1.xyz, i.world_2.xyz);
    let scale2 = vec3<f32>(dot(m[0], m[0]), dot(m[1], m[1]), dot(m[2], m[2]));
    var out: Varyings;
    out.clip = camera.clip_from_view * (camera.view_from_world * world);
    out.world = world.xyz;
    out.normal = m * (v.normal / scale2);
    out.albedo_pattern = i.albedo_pattern;
    return out;
}

fn pattern(kind: f32, world: vec3<f32>) -> f32 {
    if (kind > 1.5) {
        // Bands 0.8 m tall: a dark band every other one.
        return select(1.0, 0.18, fract(world.y / 1.6) < 0.5);
    }
    if (kind > 0.5) {
        let cell = floor(world.xz / 2.0);
        return select(1.0, 0.55, fract((cell.x + cell.y) * 0.5) > 0.25);
    }
    return 1.0;
}

@fragment
fn fs_mesh(in: Varyings) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let albedo = in.albedo_pattern.rgb * pattern(in.albedo_pattern.w, in.world);
    let lambert = max(dot(n, camera.light_direction.xyz), 0.0);
    let ambient = mix(camera.ground_ambient.rgb, camera.sky_ambient.rgb, n.y * 0.5 + 0.5);
    return vec4<f32>(albedo * (camera.light_color.rgb * lambert + ambient), 1.0);
}
