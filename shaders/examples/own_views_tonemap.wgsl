// The `own_views` example's tonemapping pass: a fullscreen triangle reading
// the resolved HDR (linear, Rgba16Float) texture texel by texel and
// writing display colour into the output (an 8-bit texture or the
// window's surface). ENCODE_SRGB is set where the output is not an `*Srgb`
// format, which then needs the transfer curve applied here.

override ENCODE_SRGB: bool = false;
override EXPOSURE: f32 = 1.0;

@group(0) @binding(0) var hdr: texture_2d<f32>;

@vertex
fn vs_tonemap(@builtin(vertex_index) vertex_index: u32) -> @builtin(position) vec4<f32> {
    let x = f32((vertex_index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(vertex_index & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

// Narkowicz's fit of the ACES filmic curve.
fn aces(x: vec3<f32>) -> vec3<f32> {
    let a = 2.51;
    let b = 0.03;
    let c = 2.43;
    let d = 0.59;
    let e = 0.14;
    return clamp((x * (a * x + b)) / (x * (c * x + d) + e), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_tonemap(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let hdr_color = textureLoad(hdr, vec2<i32>(position.xy), 0).rgb;
    let mapped = aces(max(hdr_color, vec3<f32>(0.0)) * EXPOSURE);
    return vec4<f32>(select(mapped, linear_to_srgb(mapped), ENCODE_SRGB), 1.0);
}
