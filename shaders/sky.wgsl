// The sky behind everything: a fullscreen triangle at the far plane, drawn
// after the scene with depth test LessEqual so it only fills empty pixels.
// Needs water_view.wgsl and common.wgsl before it.

struct SkyOut {
    @builtin(position) position: vec4<f32>,
    @location(0) ndc: vec2<f32>,
};

@vertex
fn vs_sky(@builtin(vertex_index) vertex_index: u32) -> SkyOut {
    let p = fullscreen_position(vertex_index);
    return SkyOut(p, p.xy);
}

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    // The ray through this pixel, back in the world this pass sees.
    let dir = view_ray(water_view.world_from_clip, in.ndc, water_view.eye_time.xyz);
    return vec4<f32>(encode_output(sky_color(dir)), 1.0);
}
