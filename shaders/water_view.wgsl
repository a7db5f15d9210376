// The view of one scene pass of water-core, for any shader that draws into
// the water's passes (the crate's own and an app's): put this file in front
// of your WGSL (`water_core::shaders::WATER_VIEW`). It binds group 0,
// binding 0: the bind group water-core hands to each pass (`PassView`).

struct WaterView {
    // World to clip space of this pass: for the reflection it includes the
    // mirror about the water plane; with oblique clipping the projection is
    // bent so that its near plane lies on the water plane.
    clip_from_world: mat4x4<f32>,
    world_from_clip: mat4x4<f32>,
    // xyz: the eye this pass sees the world from (the mirrored eye for the
    // reflection); w: animation time in seconds.
    eye_time: vec4<f32>,
    // dot(clip_plane, vec4(world, 1)) >= 0 is kept.
    clip_plane: vec4<f32>,
    // xyz: unit vector towards the sun; w: height of the water plane.
    sun_water_height: vec4<f32>,
    // rgb: linear sun colour; w: aerial haze per metre.
    sun_color_haze: vec4<f32>,
    // x: pass (0 reflection, 1 refraction, 2 main, 3 ground), y: 1 when the
    // winding is mirrored, z: 1 when the eye is under water, w: projection
    // scale in pixels (L metres at D metres cover L * w / D pixels).
    pass_info: vec4<f32>,
    // x: 1 when the water reaches the horizon (the sky below the horizon is
    // open water); y: 1 when depth is reversed (cleared to 0, nearer is
    // greater); z: 1 when this pass's colour target needs the shader to
    // encode sRGB (a plain Unorm target: use `water_encode_color`); w: the
    // pass's sample count.
    flags: vec4<f32>,
};

@group(0) @binding(0) var<uniform> water_view: WaterView;

// The paper's clip distance, dot(p, (world, 1)): this pass keeps what is
// >= 0. Write it to `@builtin(clip_distances)[0]` (with `enable
// clip_distances;` at the top of the composed shader; never read that
// builtin in the fragment stage), or discard where it is negative.
fn water_clip_distance(world_position: vec3<f32>) -> f32 {
    return dot(water_view.clip_plane, vec4<f32>(world_position, 1.0));
}

// Linear colour as this pass's colour target wants it written: encoded
// with the sRGB curve where the target is a plain Unorm format (an app's
// `Bgra8Unorm` swapchain), unchanged where the hardware encodes (`*Srgb`)
// or the target holds linear floats (HDR). Return
// `vec4(water_encode_color(linear), a)` from a fragment shader and the
// same linear colour looks the same in every pass of the frame.
fn water_encode_color(linear: vec3<f32>) -> vec3<f32> {
    let c = clamp(linear, vec3<f32>(0.0), vec3<f32>(1.0));
    let encoded = select(1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055, c * 12.92, c <= vec3<f32>(0.0031308));
    return select(linear, encoded, water_view.flags.z > 0.5);
}
