// What an app's own material looks like when it draws into water-core's
// passes (the `own_scene` example and the app-scene tests). Composed as
// water_core::shaders::WATER_VIEW + this file: group 0 is the pass's view
// (`water_view`); group 1 is the app's own, one slot per object.
//
// It knows nothing of reflection or refraction: it only multiplies by
// `water_view.clip_from_world`, which is all oblique clipping needs. For
// the other clip modes it also offers `fs_discard` (and, composed with
// own_scene_clip_hw.wgsl, `vs_clipped`), reading `water_clip_distance`.

struct Object {
    world_from_local: mat4x4<f32>,
    // rgb: colour multiplied in; w: strength of a checker pattern (0: none).
    tint_pattern: vec4<f32>,
};

@group(1) @binding(0) var<uniform> object: Object;

struct AppVertex {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
};

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
    @location(3) keep: f32,
};

fn transform(v: AppVertex) -> Varyings {
    let world = (object.world_from_local * vec4<f32>(v.position, 1.0)).xyz;
    // Uniform scales only, so the normal goes through the same matrix.
    let normal = normalize((object.world_from_local * vec4<f32>(v.normal, 0.0)).xyz);
    var out: Varyings;
    out.clip = water_view.clip_from_world * vec4<f32>(world, 1.0);
    out.world = world;
    out.normal = normal;
    out.color = v.color * object.tint_pattern.rgb;
    out.keep = water_clip_distance(world);
    return out;
}

@vertex
fn vs(v: AppVertex) -> Varyings {
    return transform(v);
}

// Lambert from water-core's sun, a sky-ish ambient, an optional checker.
fn shade(in: Varyings) -> vec4<f32> {
    let n = normalize(in.normal);
    let sun = water_view.sun_water_height.xyz;
    let diffuse = max(dot(n, sun), 0.0);
    let ambient = mix(vec3<f32>(0.20, 0.19, 0.17), vec3<f32>(0.32, 0.40, 0.52), n.y * 0.5 + 0.5);
    let cell = floor(in.world.xz * 0.5) + floor(in.world.y * 0.5);
    let checker = 1.0 - object.tint_pattern.w * 0.35 * (abs(cell.x + cell.y) % 2.0);
    let lit = in.color * checker * (water_view.sun_color_haze.rgb * diffuse + ambient);
    // Linear light, encoded as each pass's target wants it (a window's
    // surface may be a plain Unorm format).
    return vec4<f32>(water_encode_color(lit), 1.0);
}

@fragment
fn fs(in: Varyings) -> @location(0) vec4<f32> {
    return shade(in);
}

// For the discard clip mode: drop what this pass does not keep.
@fragment
fn fs_discard(in: Varyings) -> @location(0) vec4<f32> {
    if (in.keep < 0.0) {
        discard;
    }
    return shade(in);
}
