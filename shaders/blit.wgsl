// Copies a texture to the target at the target's size: the reflection and
// refraction debug views (sampled at each pixel's own screen UV, the way the
// water pass samples them before distortion). Needs color.wgsl before it.

@group(0) @binding(0) var source: texture_2d<f32>;
@group(0) @binding(1) var source_sampler: sampler;

struct BlitOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_blit(@builtin(vertex_index) vertex_index: u32) -> BlitOut {
    let x = f32((vertex_index << 1u) & 2u);
    let y = f32(vertex_index & 2u);
    // At the near plane: inside a main pass, nothing drawn after it shows over it.
    let p = vec4<f32>(x * 2.0 - 1.0, y * 2.0 - 1.0, 1.0 - far_depth(), 1.0);
    return BlitOut(p, vec2<f32>(x, 1.0 - y));
}

@fragment
fn fs_blit(in: BlitOut) -> @location(0) vec4<f32> {
    let c = textureSample(source, source_sampler, in.uv).rgb;
    return vec4<f32>(encode_output(c), 1.0);
}
