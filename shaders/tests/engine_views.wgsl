// An engine's own material for tests/app_scene.rs: its own camera uniform
// (no water_core::shaders::WATER_VIEW), written from the crate's offscreen
// views' matrices. It knows nothing of clip planes: oblique clipping cuts
// its draws at the water.

struct EngineCamera {
    clip_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> engine_camera: EngineCamera;

struct EngineVertex {
    @location(0) position: vec3<f32>,
    @location(1) color: vec3<f32>,
};

struct EngineVaryings {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec3<f32>,
};

@vertex
fn vs(v: EngineVertex) -> EngineVaryings {
    return EngineVaryings(engine_camera.clip_from_world * vec4<f32>(v.position, 1.0), v.color);
}

// Into sRGB targets: linear colour, the hardware encodes.
@fragment
fn fs(in: EngineVaryings) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color, 1.0);
}
