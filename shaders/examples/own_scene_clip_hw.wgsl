// Hardware clipping for own_scene.wgsl: composed as "enable clip_distances;"
// + WATER_VIEW + own_scene.wgsl + this file. The clip distance is a vertex
// output only; `fs` never reads it.

struct ClippedVaryings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
    @location(3) keep: f32,
    @builtin(clip_distances) clip_distances: array<f32, 1>,
};

@vertex
fn vs_clipped(v: AppVertex) -> ClippedVaryings {
    let t = transform(v);
    return ClippedVaryings(t.clip, t.world, t.normal, t.color, t.keep, array<f32, 1>(t.keep));
}
