// The water's depth reads with textureGather (Vulkan, Metal, DX12, WebGPU):
// the reflection and refraction passes' depth targets as depth textures.
// Composed with water.wgsl (water_pass.rs picks this or water_depth_sampled.wgsl).

alias WaterDepthTexture = texture_depth_2d;

@group(1) @binding(7) var refraction_depth: texture_depth_2d;
@group(1) @binding(8) var reflection_depth: texture_depth_2d;

// The raw depths of the 2x2 texels a bilinear lookup at `uv` reads
// (`texel` = uv * size - 0.5): (i, j), (i+1, j), (i, j+1), (i+1, j+1).
fn depth_texels(tex: texture_depth_2d, uv: vec2<f32>, texel: vec2<f32>, size: vec2<f32>) -> vec4<f32> {
    // One gather reads the footprint: x (i, j+1), y (i+1, j+1), z (i+1, j), w (i, j);
    // the clamping sampler repeats the edge texels past the border.
    let g = textureGather(tex, depth_sampler, uv);
    return vec4<f32>(g.w, g.z, g.x, g.y);
}
