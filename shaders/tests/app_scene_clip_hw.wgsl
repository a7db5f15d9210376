// Hardware clipping for app_scene.wgsl: composed as "enable clip_distances;"
// + WATER_VIEW + app_scene.wgsl + this file.

struct ClippedVaryings {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec3<f32>,
    @location(1) keep: f32,
    @builtin(clip_distances) clip_distances: array<f32, 1>,
};

@vertex
fn vs_clipped(v: TestVertex) -> ClippedVaryings {
    let t = transform(v);
    return ClippedVaryings(t.clip, t.color, t.keep, array<f32, 1>(t.keep));
}
