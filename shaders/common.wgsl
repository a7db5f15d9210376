// Shared by every water-core shader: the per-pass view, the per-frame
// parameters, the sky and the small helpers whose CPU twins are tested.

// One per pass (reflection, refraction, main), bound with a dynamic offset.
struct View {
    // For the reflection pass this is clip_from_world * world_from_mirror.
    clip_from_world: mat4x4<f32>,
    world_from_clip: mat4x4<f32>,
    // The eye this pass sees the (unmirrored) world from: the mirrored eye
    // for the reflection pass. w unused.
    eye: vec4<f32>,
    // dot(clip_plane, vec4(world, 1)) >= 0 is kept.
    clip_plane: vec4<f32>,
};

// Written once per frame.
struct Frame {
    // xyz: unit vector towards the sun; w: time in seconds.
    sun_dir_time: vec4<f32>,
    // rgb: sun colour; w: specular strength.
    sun_color_specular: vec4<f32>,
    // rgb: water tint; w: tint strength.
    water_tint: vec4<f32>,
    // x: water height, y: distortion strength, z: wave speed, w: DU/DV tiling.
    water: vec4<f32>,
    // x: fresnel power r, y: specular shininess, z: haze density, w: normal flatness.
    optics: vec4<f32>,
    // xy: min corner (x, z) of the water quad, zw: max corner.
    water_extent: vec4<f32>,
    // x: debug view (0 final, 1 fresnel, 2 depth, 3 normals), y: 1 when the
    // eye is under water (the shaders take that from an override instead).
    mode: vec4<f32>,
    // x: shore softness (m), y: near, z: far, w: foreground rejection (0/1).
    depth: vec4<f32>,
    // rgb: absorption per metre, w: edge fade (uv).
    absorption: vec4<f32>,
    // rgb: deep colour, w: caustic strength.
    deep_color: vec4<f32>,
    // x: amplitude (m), y: wavelength (m), z: steepness, w: grid cells per side.
    waves: vec4<f32>,
    // x: normal map strength, y: Fresnel model (0 power, 1 Schlick),
    // z: specular model (0 Phong, 1 Blinn) (y and z, for debugging: the
    // shaders take them from overrides), w: underwater fog per metre.
    shading: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> frame: Frame;

// Projective texture coordinate of a clip-space position:
// ndc.xy * (0.5, -0.5) + 0.5.
fn projective_uv(clip: vec4<f32>) -> vec2<f32> {
    let ndc = clip.xy / clip.w;
    return ndc * vec2<f32>(0.5, -0.5) + vec2<f32>(0.5, 0.5);
}

// Linear view depth from a 0..1 depth-buffer value (WebGPU convention).
fn linear_depth(d: f32, near: f32, far: f32) -> f32 {
    return near * far / (far - d * (far - near));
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

// Sky radiance along a unit direction: gradient, glow around the sun and its disc.
fn sky_color(dir: vec3<f32>) -> vec3<f32> {
    let up = clamp(dir.y, -1.0, 1.0);
    var c = mix(SKY_HORIZON, SKY_ZENITH, pow(max(up, 0.0), 0.55));
    if (up < 0.0) {
        c = mix(SKY_HORIZON, SKY_GROUND, min(-up * 6.0, 1.0));
    }
    let sun = frame.sun_dir_time.xyz;
    let s = max(dot(dir, sun), 0.0);
    let sun_color = frame.sun_color_specular.rgb;
    c += sun_color * (0.18 * pow(s, 10.0) + 0.35 * pow(s, 2000.0));
    let disc = smoothstep(SUN_DISC_COS - 0.00004, SUN_DISC_COS + 0.00004, s);
    c = mix(c, sun_color * 4.0, disc * step(-0.02, sun.y));
    return c;
}

// Aerial perspective: fade towards the horizon colour with distance.
fn apply_haze(color: vec3<f32>, distance: f32) -> vec3<f32> {
    let k = 1.0 - exp(-distance * frame.optics.z);
    return mix(color, SKY_HORIZON, k);
}

// A triangle covering the screen from three vertex indices, no buffer.
fn fullscreen_position(vertex_index: u32) -> vec4<f32> {
    let x = f32((vertex_index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(vertex_index & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 1.0, 1.0);
}
