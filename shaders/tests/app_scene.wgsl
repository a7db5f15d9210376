// A test app's flat-colour material, owned by tests/app_scene.rs: composed
// as water_core::shaders::WATER_VIEW + this file. Unlit, so a pixel's
// colour says which object it shows.

struct TestVertex {
    @location(0) position: vec3<f32>,
    @location(1) color: vec3<f32>,
};

struct TestVaryings {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec3<f32>,
    @location(1) keep: f32,
};

fn transform(v: TestVertex) -> TestVaryings {
    let clip = water_view.clip_from_world * vec4<f32>(v.position, 1.0);
    return TestVaryings(clip, v.color, water_clip_distance(v.position));
}

@vertex
fn vs(v: TestVertex) -> TestVaryings {
    return transform(v);
}

// Linear colour, encoded as each pass's target wants it.
@fragment
fn fs(in: TestVaryings) -> @location(0) vec4<f32> {
    return vec4<f32>(water_encode_color(in.color), 1.0);
}

@fragment
fn fs_discard(in: TestVaryings) -> @location(0) vec4<f32> {
    if (in.keep < 0.0) {
        discard;
    }
    return vec4<f32>(water_encode_color(in.color), 1.0);
}
