// The target's conventions, shared by every shader that writes a caller's
// target or reads a pass's depth: colour encoding and depth direction
// (formats.rs sets these overrides per pipeline).

// Encodes linear colour for the target: the identity on *Srgb formats (the
// hardware encodes), the sRGB curve on plain Unorm formats, and unclamped
// linear values on float formats (HDR, and where a NaN would show).
override ENCODE_SRGB: bool = false;
override LINEAR_FLOAT: bool = false;
// Reversed depth: 1 at the near plane, 0 at the far plane (cleared to 0).
override REVERSED_DEPTH: bool = false;

fn encode_output(linear: vec3<f32>) -> vec3<f32> {
    if (LINEAR_FLOAT) {
        return linear;
    }
    let c = clamp(linear, vec3<f32>(0.0), vec3<f32>(1.0));
    if (ENCODE_SRGB) {
        let lo = c * 12.92;
        let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
        return select(hi, lo, c <= vec3<f32>(0.0031308));
    }
    return c;
}

// The depth of the far plane (what a depth target is cleared to).
fn far_depth() -> f32 {
    return select(1.0, 0.0, REVERSED_DEPTH);
}

// Which of four depth texels hold nothing (still at the far plane).
fn depth_is_far(d: vec4<f32>) -> vec4<bool> {
    return select(d >= vec4<f32>(1.0), d <= vec4<f32>(0.0), REVERSED_DEPTH);
}
