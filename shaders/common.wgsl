// Shared by every water-core shader that draws a pass: the sky and the
// small helpers whose CPU twins are tested. Needs color.wgsl and
// water_view.wgsl before it.

// Projective texture coordinate of a clip-space position:
// ndc.xy * (0.5, -0.5) + 0.5.
fn projective_uv(clip: vec4<f32>) -> vec2<f32> {
    let ndc = clip.xy / clip.w;
    return ndc * vec2<f32>(0.5, -0.5) + vec2<f32>(0.5, 0.5);
}

// View depth (clip-space w) of what a depth texel holds: `row` is the
// fourth row of the pass's own world_from_clip, `ndc` the texel's position
// and `d` its 0..1 depth. Exact under any projection, the bent oblique one
// included; for a plain perspective it is near * far / (far - d * (far - near)).
fn view_depth_from(row: vec4<f32>, ndc: vec2<f32>, d: f32) -> f32 {
    return 1.0 / dot(row, vec4<f32>(ndc, d, 1.0));
}

// The direction of the view ray through a clip-space point, for any
// projective world_from_clip (also bent ones, whose far plane may lie
// behind the eye for some rays): the homogeneous point's w carries the sign.
fn view_ray(world_from_clip: mat4x4<f32>, ndc: vec2<f32>, eye: vec3<f32>) -> vec3<f32> {
    let h = world_from_clip * vec4<f32>(ndc, far_depth(), 1.0);
    return normalize(h.xyz - eye * h.w);
}

// The paper's Fresnel term F = (N.V)^r: the weight of the refraction.
fn fresnel_power(n_dot_v: f32, r: f32) -> f32 {
    return pow(clamp(abs(n_dot_v), 0.0, 1.0), r);
}

// The sRGB transfer curve, decoded (for vertex colours stored as sRGB bytes).
fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

// Reflectance of water at normal incidence.
const WATER_F0: f32 = 0.02;

// Schlick's reflectance; the refraction weight is 1 minus it.
fn schlick_reflectance(n_dot_v: f32) -> f32 {
    let c = clamp(abs(n_dot_v), 0.0, 1.0);
    return WATER_F0 + (1.0 - WATER_F0) * pow(1.0 - c, 5.0);
}

// A bright, moving network like light focused by a rippled surface, 0..~1.5.
fn caustic_pattern(p: vec2<f32>, t: f32) -> f32 {
    let q = p * 0.45;
    let w1 = sin(q.x * 1.7 + sin(q.y * 1.3 + t * 0.9) * 1.5 + t * 0.7);
    let w2 = sin(q.y * 1.9 + sin(q.x * 1.1 - t * 0.8) * 1.5 - t * 0.6);
    let w3 = sin((q.x + q.y) * 1.2 + sin((q.x - q.y) * 0.9 + t) * 1.2 + t * 0.5);
    return 1.5 * pow(clamp(1.0 - abs(w1 + w2 + w3) * 0.45, 0.0, 1.0), 8.0);
}

const SKY_ZENITH: vec3<f32> = vec3<f32>(0.09, 0.24, 0.62);
const SKY_HORIZON: vec3<f32> = vec3<f32>(0.58, 0.70, 0.86);
const SKY_GROUND: vec3<f32> = vec3<f32>(0.30, 0.32, 0.33);
// cos(1.2 degrees): the sun disc's angular radius.
const SUN_DISC_COS: f32 = 0.99978;

// Sky radiance along a unit direction: gradient, glow around the sun and
// its disc. Below the horizon: grey ground, or, where the water reaches the
// horizon, open water far away, which at such grazing angles mirrors the sky.
fn sky_color(dir: vec3<f32>) -> vec3<f32> {
    let up = clamp(dir.y, -1.0, 1.0);
    let open_water = (water_view.flags.x > 0.5) & (up < 0.0);
    // Open water shows the sky mirrored, a little darker.
    let d = select(dir, vec3<f32>(dir.x, -dir.y, dir.z), open_water);
    let u = select(up, -up, open_water);
    var c = mix(SKY_HORIZON, SKY_ZENITH, pow(max(u, 0.0), 0.55));
    c = select(c, mix(SKY_HORIZON, SKY_GROUND, min(-u * 6.0, 1.0)), u < 0.0);
    let sun = water_view.sun_water_height.xyz;
    let s = max(dot(d, sun), 0.0);
    let sun_color = water_view.sun_color_haze.rgb;
    c += sun_color * (0.18 * pow(s, 10.0) + 0.35 * pow(s, 2000.0));
    let disc = smoothstep(SUN_DISC_COS - 0.00004, SUN_DISC_COS + 0.00004, s);
    c = mix(c, sun_color * 4.0, disc * step(-0.02, sun.y));
    return c * select(1.0, 0.85, open_water);
}

// Aerial perspective: fade towards the horizon colour with distance.
fn apply_haze(color: vec3<f32>, distance: f32) -> vec3<f32> {
    let k = 1.0 - exp(-distance * water_view.sun_color_haze.w);
    return mix(color, SKY_HORIZON, k);
}

// A triangle covering the screen from three vertex indices, no buffer.
fn fullscreen_position(vertex_index: u32) -> vec4<f32> {
    let x = f32((vertex_index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(vertex_index & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, far_depth(), 1.0);
}
