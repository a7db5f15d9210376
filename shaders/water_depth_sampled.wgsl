// The water's depth reads for wgpu's GL backend (WebGL2): GLSL ES 3.0 has no
// textureGather, and naga turns `texture_depth_2d` into a sampler2DShadow,
// which only compares. So the depth targets are bound as unfilterable float
// textures (Depth32Float allows it) and read with four nearest-sampler
// lookups at the centres of the texels a gather would return. (A textureLoad
// of them read 0 under ANGLE: the GL texture then has no nearest sampler, and
// a depth texture with linear filtering is incomplete in GLSL ES 3.0.)
// Composed with water.wgsl in place of water_depth_gather.wgsl; same results.

alias WaterDepthTexture = texture_2d<f32>;

@group(1) @binding(7) var refraction_depth: texture_2d<f32>;
@group(1) @binding(8) var reflection_depth: texture_2d<f32>;

// The raw depths of the 2x2 texels a bilinear lookup at `uv` reads
// (`texel` = uv * size - 0.5): (i, j), (i+1, j), (i, j+1), (i+1, j+1),
// clamped to the texture like a gather with a clamping sampler.
fn depth_texels(tex: texture_2d<f32>, uv: vec2<f32>, texel: vec2<f32>, size: vec2<f32>) -> vec4<f32> {
    let i = floor(texel);
    let c0 = (clamp(i, vec2<f32>(0.0), size - 1.0) + 0.5) / size;
    let c1 = (clamp(i + 1.0, vec2<f32>(0.0), size - 1.0) + 0.5) / size;
    return vec4<f32>(
        textureSampleLevel(tex, depth_sampler, c0, 0.0).x,
        textureSampleLevel(tex, depth_sampler, vec2<f32>(c1.x, c0.y), 0.0).x,
        textureSampleLevel(tex, depth_sampler, vec2<f32>(c0.x, c1.y), 0.0).x,
        textureSampleLevel(tex, depth_sampler, c1, 0.0).x,
    );
}
