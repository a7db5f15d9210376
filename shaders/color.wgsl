// Output colour encoding, shared by every shader that writes a caller's target.

// Encodes linear colour for the target: the identity on *Srgb formats (the
// hardware encodes), the sRGB curve on plain Unorm formats, and unclamped
// linear values on float formats (HDR, and where a NaN would show).
override ENCODE_SRGB: bool = false;
override LINEAR_FLOAT: bool = false;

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

