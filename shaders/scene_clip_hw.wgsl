// Hardware clipping for the scene: composed as
// enable_clip_distances.wgsl + color.wgsl + water_view.wgsl + common.wgsl
// + scene.wgsl + this file.
// The clip distance is a vertex output only; the fragment stage (fs_scene)
// never reads it.

struct VertexOutClipped {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) uv: vec2<f32>,
    @builtin(clip_distances) clip_distances: array<f32, 1>,
};

@vertex
fn vs_scene_clipped(v: VertexIn) -> VertexOutClipped {
    let s = scene_vertex(v);
    var out: VertexOutClipped;
    out.position = s.position;
    out.world = s.world;
    out.normal = s.normal;
    out.color = s.color;
    out.uv = s.uv;
    out.clip_distances[0] = s.clip_distance;
    return out;
}
