// The water surface (pass 4): projective reflection and refraction lookups
// offset by a scrolling DU/DV map, Fresnel F = (N.V)^r (or Schlick),
// Phong (or Blinn) specular from the sun on the rippled normal, final
// mix(reflection, refraction, F) + L. On top of the paper, each switched off
// by a zero parameter: detail normal maps, Gerstner waves, water depth from
// the refraction depth (soft shore, Beer-Lambert absorption, damping in the
// shallows), foreground rejection, edge fade, and the view from under water.
// Needs water_view.wgsl (group 0: the main pass's view) and common.wgsl before it.
//
// No `if` or loop here has a condition made only of uniforms: Mesa's
// lavapipe (22.x, Debian 12) inlines such uniforms and recompiles the
// shader each time the pipeline is bound, leaking the old one. Switches
// on parameters are `select`s (a CPU rasterizer runs both sides of a
// branch anyway), or the override constants below, with which
// pipelines.rs compiles what a frame does not use out of the shader;
// tests/memory.rs and shaders.rs check this.

// Seen from below (Snell's window, total internal reflection, fog).
override UNDERWATER: bool = false;
// Blinn-Phong instead of the paper's Phong.
override BLINN: bool = false;
// Schlick instead of the paper's (N.V)^r.
override SCHLICK: bool = false;
// The two detail normal-map layers (normal_map_strength > 0).
override DETAIL_NORMALS: bool = true;
// Water depth from the refraction depth: soft shore, absorption, the depth view.
override DEPTH_EFFECTS: bool = true;
// Foreground rejection of the distorted lookups.
override REJECTION: bool = true;
// The wave simulation has moved the water: its heights displace the
// surface and its slopes tilt the normal and the distortion (off: the
// surface is exactly the unsimulated one).
override SIMULATION: bool = false;
// The surface is displaced (waves, or the simulation): drawn as the grid
// projected from the screen, cut to the extent per pixel (off: one quad
// over the extent).
override GRID: bool = false;
// Gerstner waves (wave_amplitude > 0): their normal is shaded per pixel.
override GERSTNER: bool = false;
// Open water fading into the sky at its far end (off: the sky is never
// looked up, as over a bounded lake).
override HORIZON_FADE: bool = true;
// A body cut to its outline per pixel (a circle, a polygon, a river), from
// its body map (off: the whole extent is water).
override SHAPED: bool = false;
// A flowing body: the ripples move along the body map's velocity, in two
// phases blended so the pattern never visibly resets (Vlachos, "Water Flow
// in Portal 2", 2010).
override FLOW: bool = false;
// Foam (foam_strength > 0): on the simulation's crests, on folding Gerstner
// crests, in shallow water along the shore and a river's banks (off: none,
// and the frame is as without it).
override FOAM: bool = false;

// How much the simulated slope shifts the reflection and refraction lookups.
const SIM_DISTORTION: f32 = 0.12;
// Seconds a flowing pattern travels before it fades out for the other phase.
const FLOW_PERIOD: f32 = 2.0;

// The water's parameters (twin of GpuWater), written once per frame.
struct Water {
    // rgb: water tint; w: tint strength.
    tint: vec4<f32>,
    // x: water height, y: distortion strength, z: map scroll speed, w: DU/DV tiling.
    surface: vec4<f32>,
    // x: Fresnel power r, y: specular shininess, z: specular strength, w: normal flatness.
    optics: vec4<f32>,
    // xy: min corner (x, z) of the water, zw: max corner.
    extent: vec4<f32>,
    // x: debug view (0 final, 1 fresnel, 2 depth, 3 normals), y, z: distance
    // at which the water starts and ends fading into the sky (0, 0: never).
    mode: vec4<f32>,
    // x: shore softness (m), w: foreground rejection (0/1).
    depth: vec4<f32>,
    // rgb: absorption per metre, w: edge fade (uv).
    absorption: vec4<f32>,
    // rgb: deep colour, w: underwater fog per metre.
    deep_color: vec4<f32>,
    // x: amplitude (m), y: wavelength (m), z: steepness, w: how far (m) from
    // the eye the grid's rows above the horizon are laid (past the extent).
    waves: vec4<f32>,
    // x: normal map strength.
    shading: vec4<f32>,
    // Fourth rows of the refraction's and the reflection's world_from_clip:
    // they turn those passes' depth into view depth under any projection.
    refraction_depth_row: vec4<f32>,
    reflection_depth_row: vec4<f32>,
    // The displaced surface's grid on screen: x, y its cells across and down,
    // z, w the half-width and half-height in NDC it spans (a little past
    // the screen's edges, so that displaced vertices leave no gap there).
    grid: vec4<f32>,
};

@group(1) @binding(0) var<uniform> water: Water;
@group(1) @binding(1) var reflection_texture: texture_2d<f32>;
@group(1) @binding(2) var refraction_texture: texture_2d<f32>;
@group(1) @binding(3) var screen_sampler: sampler;
// RG: the DU/DV map; BA: the normal map's x and z (its up is rebuilt).
@group(1) @binding(4) var ripple_map: texture_2d<f32>;
@group(1) @binding(6) var map_sampler: sampler;
// Bindings 7 and 8, `refraction_depth` and `reflection_depth` (of type
// `WaterDepthTexture`), and `depth_texels` come from water_depth_gather.wgsl
// (textureGather on depth textures) or water_depth_sampled.wgsl (WebGL2,
// whose GLSL ES 3.0 has neither textureGather nor reads of depth textures
// without a comparison).
@group(1) @binding(9) var depth_sampler: sampler;
// RG: the body's velocity (m/s, x and z); A: its coverage, 0.5 on the
// outline (bodies/body_map.rs), over the extent.
@group(1) @binding(10) var body_map: texture_2d<f32>;

struct WaterOut {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) clip: vec4<f32>,
    // The undisplaced point (x, z) of the plane: the grid is cut to the
    // extent by it, and the waves' normal is taken there per pixel.
    @location(2) plane: vec2<f32>,
};

// (direction x, direction z, wavelength factor, amplitude factor); twin of
// params::WAVES.
const WAVES = array<vec4<f32>, 4>(
    vec4<f32>(0.8, -0.6, 1.0, 1.0),
    vec4<f32>(-0.4, -0.92, 0.61, 0.55),
    vec4<f32>(0.96, 0.28, 0.37, 0.3),
    vec4<f32>(-0.7, 0.71, 0.23, 0.18),
);

struct Displaced {
    position: vec3<f32>,
    normal: vec3<f32>,
};

// Wave `i` of the sum at the plane point `xz` and time `t`: its direction,
// wave number, amplitude, steepness factor and phase (twin of
// `wave_term` in interact/surface.rs).
struct WaveTerm {
    d: vec2<f32>,
    k: f32,
    a: f32,
    q: f32,
    phase: f32,
};

fn wave_term(i: u32, xz: vec2<f32>, t: f32) -> WaveTerm {
    let w = WAVES[i];
    let d = normalize(w.xy);
    let k = 6.2831853 / (water.waves.y * w.z);
    let a = water.waves.x * w.w;
    let omega = sqrt(9.81 * k);
    let phase = k * dot(d, xz) - omega * t;
    let q = water.waves.z / max(k * a * 4.0, 1e-6);
    return WaveTerm(d, k, a, q, phase);
}

// A sum of Gerstner waves (GPU Gems 1, ch. 1) with its analytic normal.
fn gerstner(xz: vec2<f32>, t: f32) -> Displaced {
    var p = vec3<f32>(xz.x, water.surface.x, xz.y);
    var n = vec3<f32>(0.0, 1.0, 0.0);
    // With no amplitude every term below is zero: a flat plane.
    for (var i = 0u; i < 4u; i++) {
        let w = wave_term(i, xz, t);
        let d = w.d;
        let k = w.k;
        let a = w.a;
        let q = w.q;
        let c = cos(w.phase);
        let s = sin(w.phase);
        p += vec3<f32>(q * a * d.x * c, a * s, q * a * d.y * c);
        n -= vec3<f32>(d.x * k * a * c, q * k * a * s, d.y * k * a * c);
    }
    return Displaced(p, normalize(n));
}

// How much the waves fold the surface sideways at the plane point `xz`: the
// Jacobian of the horizontal displacement (1 where flat, falling towards 0
// and below where crests sharpen and fold; Tessendorf 2001).
fn gerstner_fold(xz: vec2<f32>, t: f32) -> f32 {
    var jxx = 1.0;
    var jzz = 1.0;
    var jxz = 0.0;
    for (var i = 0u; i < 4u; i++) {
        let w = wave_term(i, xz, t);
        let d = w.d;
        let s = sin(w.phase) * w.q * w.a * w.k;
        jxx -= d.x * d.x * s;
        jzz -= d.y * d.y * s;
        jxz -= d.x * d.y * s;
    }
    return jxx * jzz - jxz * jxz;
}

// Value noise in 0..1 (a hash of the lattice, smoothly blended).
fn foam_hash(p: vec2<f32>) -> f32 {
    let q = fract(p * vec2<f32>(0.1031, 0.1030));
    let r = q + dot(q, q.yx + 33.33);
    return fract((r.x + r.y) * r.x);
}

fn foam_noise(p: vec2<f32>) -> f32 {
    let i = floor(p);
    let f = p - i;
    let u = f * f * (3.0 - 2.0 * f);
    let a = foam_hash(i);
    let b = foam_hash(i + vec2<f32>(1.0, 0.0));
    let c = foam_hash(i + vec2<f32>(0.0, 1.0));
    let d = foam_hash(i + vec2<f32>(1.0, 1.0));
    return mix(mix(a, b, u.x), mix(c, d, u.x), u.y);
}

// Foam's texture at a point (0..1): bubbly cells over broad patches,
// drifting slowly.
fn foam_pattern(xz: vec2<f32>, t: f32) -> f32 {
    let broad = foam_noise(xz * 0.9 + vec2<f32>(t * 0.05, -t * 0.03));
    let fine = foam_noise(xz * 4.3 - vec2<f32>(t * 0.11, t * 0.07));
    return clamp(0.45 * broad + 0.55 * fine, 0.0, 1.0);
}

// Where the eye ray through `ndc` meets the water plane, in (x, z): the
// projected grid (Johanson, "Real-time water rendering", 2004). Rays that
// miss the plane (above the horizon), and hits farther away, end `waves.w`
// metres from the eye along their own direction, past the extent, so the
// grid reaches the extent's far edge and its rows above the horizon fold
// there. (Not held inside the extent: a clamped vertex off screen could
// land on screen and leave a gap; the fragment stage cuts to the extent.)
fn grid_point(ndc: vec2<f32>) -> vec2<f32> {
    // The line through the near plane and the middle of the depth range
    // (finite under forward, reversed and infinite projections alike); it
    // meets the plane in view where it does so ahead of the eye (a point of
    // the near plane far off screen may already lie under the water).
    let near_z = select(0.0, 1.0, water_view.flags.y > 0.5);
    let a = water_view.world_from_clip * vec4<f32>(ndc, near_z, 1.0);
    let b = water_view.world_from_clip * vec4<f32>(ndc, 0.5, 1.0);
    let origin = a.xyz / a.w;
    let dir = b.xyz / b.w - origin;
    let t = (water.surface.x - origin.y) / dir.y;
    let t_eye = dot(water_view.eye_time.xyz - origin, dir) / dot(dir, dir);
    let hit = (abs(dir.y) > 1e-12) & (t > t_eye);
    let eye = water_view.eye_time.xz;
    let across = dir.xz / max(length(dir.xz), 1e-12);
    let xz = select(eye + across * water.waves.w, origin.xz + dir.xz * t, hit);
    let reach = length(xz - eye);
    return select(xz, eye + (xz - eye) * (water.waves.w / reach), reach > water.waves.w);
}

// The surface: the extent's four corners (the flat quad), or with GRID the
// corners of a grid of cells of a set size on screen, projected onto the
// plane, both displaced by the waves and the simulation.
@vertex
fn vs_water(@builtin(vertex_index) vertex_index: u32) -> WaterOut {
    let e = water.extent;
    var xz = vec2<f32>(select(e.x, e.z, (vertex_index & 1u) != 0u), select(e.y, e.w, (vertex_index & 2u) != 0u));
    if (GRID) {
        let cols = u32(water.grid.x);
        let cell = vec2<f32>(f32(vertex_index % (cols + 1u)), f32(vertex_index / (cols + 1u))) / water.grid.xy;
        // The waves move points sideways too (Gerstner): start from the point
        // that they move onto the ray's hit (two fixed-point steps), so the
        // grid stays as laid on screen, with no gap at its edges.
        let hit = grid_point((cell * 2.0 - 1.0) * water.grid.zw);
        xz = hit;
        for (var i = 0; i < 2; i++) {
            xz = hit - (gerstner(xz, water_view.eye_time.w).position.xz - xz);
        }
    }
    var d = gerstner(xz, water_view.eye_time.w);
    if (SIMULATION) {
        d.position.y += water_sim_height(d.position.xz);
    }
    let clip = water_view.clip_from_world * vec4<f32>(d.position, 1.0);
    return WaterOut(clip, d.position, clip, xz);
}

struct Ripples {
    // Offset added to both screen-space lookups.
    offset: vec2<f32>,
    // Rippled surface normal (world space, pointing up).
    normal: vec3<f32>,
};

// The normal map's x and z at `uv`, and its up component rebuilt from them
// (tangent-space normals are unit length), as the map stored it (0.5..1).
fn map_normal(m: vec2<f32>) -> vec3<f32> {
    let xz = m * 2.0 - 1.0;
    let up = sqrt(max(1.0 - dot(xz, xz), 0.0));
    return vec3<f32>(xz.x, up * 0.5 + 0.5, xz.y);
}

// The ripples at map coordinates `tc`, the maps scrolled by `t`.
fn ripples_at(tc: vec2<f32>, t: f32, wave_normal: vec3<f32>) -> Ripples {
    // Sample the DU/DV map twice, the second lookup displaced by the first
    // (so the pattern does not just slide); the second reads the normal too.
    let first = textureSample(ripple_map, map_sampler, vec2<f32>(tc.x + t, tc.y)).rg * 0.1;
    let distorted = tc + vec2<f32>(first.x, first.y + t);
    let both = textureSample(ripple_map, map_sampler, distorted);
    let dv = (both.rg * 2.0 - 1.0) * water.surface.y;
    let nm = map_normal(both.ba);
    var n = normalize(vec3<f32>(nm.x, nm.y * water.optics.w, nm.z));
    // Two detail layers of the normal map scrolled in different directions.
    if (DETAIL_NORMALS) {
        let strength = water.shading.x;
        let a = textureSample(ripple_map, map_sampler, tc * 2.3 + vec2<f32>(t * 1.7, -t * 0.9)).ba * 2.0 - 1.0;
        let b = textureSample(ripple_map, map_sampler, tc * 3.7 + vec2<f32>(-t * 1.1, t * 1.9)).ba * 2.0 - 1.0;
        n += vec3<f32>(a.x + b.x, 0.0, a.y + b.y) * strength;
    }
    // Tilt by the waves' normal.
    n = normalize(n + (wave_normal - vec3<f32>(0.0, 1.0, 0.0)) * 2.0 * water.optics.w);
    return Ripples(dv, normalize(n));
}

// The ripples at `world`: scrolled with time, or on a flowing body carried
// along its velocity `flow` (m/s), in two phases half a period apart, each
// fading out as it restarts.
fn ripples(world: vec3<f32>, wave_normal: vec3<f32>, flow: vec2<f32>) -> Ripples {
    let tiling = water.surface.w;
    if (FLOW) {
        let phase = fract(water_view.eye_time.w / FLOW_PERIOD);
        let travelled = vec2<f32>(phase, fract(phase + 0.5)) * FLOW_PERIOD;
        let a = ripples_at((world.xz - flow * travelled.x) * tiling, 0.0, wave_normal);
        let b = ripples_at((world.xz - flow * travelled.y) * tiling + vec2<f32>(0.5, 0.37), 0.0, wave_normal);
        let w = abs(2.0 * phase - 1.0);
        return Ripples(mix(a.offset, b.offset, w), normalize(mix(a.normal, b.normal, w)));
    }
    return ripples_at(world.xz * tiling, water_view.eye_time.w * water.surface.z, wave_normal);
}

// The view-space distances of the 2x2 texels a bilinear lookup at `uv`
// reads, and the weights within them. Texels nothing was drawn into
// (still at the far plane) count as `empty`.
struct DepthQuad {
    z: vec4<f32>,
    f: vec2<f32>,
};

fn depth_quad(tex: WaterDepthTexture, row: vec4<f32>, uv: vec2<f32>, empty: f32) -> DepthQuad {
    let size = vec2<f32>(textureDimensions(tex));
    let texel = uv * size - 0.5;
    let f = fract(texel);
    // (i, j), (i+1, j), (i, j+1), (i+1, j+1); the edge texels repeat past the border.
    let raw = depth_texels(tex, uv, texel, size);
    // Each texel's centre in NDC, to linearise through the pass's own matrix.
    let lo = (floor(texel) + 0.5) / size;
    let hi = lo + 1.0 / size;
    let x = vec2<f32>(lo.x, hi.x) * 2.0 - 1.0;
    let y = 1.0 - vec2<f32>(lo.y, hi.y) * 2.0;
    let linear = vec4<f32>(
        view_depth_from(row, vec2<f32>(x.x, y.x), raw.x),
        view_depth_from(row, vec2<f32>(x.y, y.x), raw.y),
        view_depth_from(row, vec2<f32>(x.x, y.y), raw.z),
        view_depth_from(row, vec2<f32>(x.y, y.y), raw.w),
    );
    let z = select(linear, vec4<f32>(empty), depth_is_far(raw));
    return DepthQuad(z, f);
}

// Bilinear view depth (depth textures cannot be filtered, so interpolate
// after linearising). Texels the refraction left empty take the nearest
// filled texel of the footprint: at the shoreline, where the terrain above
// the water was clipped, that keeps the water shallow (no dark seam). Where
// all four are empty nothing lies under the water at all (open water
// beyond a model, to the horizon): `open`, bottomless.
fn view_depth(tex: WaterDepthTexture, row: vec4<f32>, uv: vec2<f32>, open: f32) -> f32 {
    let q = depth_quad(tex, row, uv, 1e30);
    let filled = q.z < vec4<f32>(1e29);
    let nearest = min(min(q.z.x, q.z.y), min(q.z.z, q.z.w));
    let fallback = select(open, nearest, any(filled));
    let z = select(vec4<f32>(fallback), q.z, filled);
    return mix(mix(z[0], z[1], q.f.x), mix(z[2], z[3], q.f.x), q.f.y);
}

// The nearest of the texels a colour lookup at `uv` blends: a lookup is
// rejected if any of them lies in front of the water.
fn nearest_depth(tex: WaterDepthTexture, row: vec4<f32>, uv: vec2<f32>) -> f32 {
    let z = depth_quad(tex, row, uv, 1e9).z;
    return min(min(z[0], z[1]), min(z[2], z[3]));
}

@fragment
fn fs_water(in: WaterOut) -> @location(0) vec4<f32> {
    if (GRID) {
        if (any(in.plane < water.extent.xy) | any(in.plane > water.extent.zw)) {
            discard;
        }
    }
    var flow = vec2<f32>(0.0);
    if (SHAPED) {
        let e = water.extent;
        let body = textureSampleLevel(body_map, screen_sampler, (in.plane - e.xy) / (e.zw - e.xy), 0.0);
        if (body.a < 0.5) {
            discard;
        }
        flow = body.rg;
    }
    let uv = projective_uv(in.clip);
    let below = UNDERWATER;
    // The simulated surface: its slope tilts the wave normal (per pixel, so
    // ripples stay sharp on a coarse grid) and shifts the lookups.
    var sim = vec3<f32>(0.0);
    // The waves' normal per pixel (the grid's cells are far larger than
    // the shortest wave on screen).
    var wave_normal = vec3<f32>(0.0, 1.0, 0.0);
    // The waves' fold at this pixel (1: none).
    var fold = 1.0;
    if (GERSTNER) {
        // The plane point whose waves move onto this pixel's: the blend of
        // the grid's corners, corrected by one fixed-point step at the pixel
        // (the sideways motion varies faster than the cells).
        let t = water_view.eye_time.w;
        let plane = in.plane + (in.world.xz - gerstner(in.plane, t).position.xz);
        wave_normal = gerstner(plane, t).normal;
        if (FOAM) {
            fold = gerstner_fold(plane, t);
        }
    }
    if (SIMULATION) {
        sim = water_sim_sample(in.world.xz);
        wave_normal = normalize(wave_normal + vec3<f32>(-sim.y, 0.0, -sim.z));
    }
    var r = ripples(in.world, wave_normal, flow);
    r.offset += -sim.yz * SIM_DISTORTION;
    let eye = water_view.eye_time.xyz;
    let v = normalize(eye - in.world);
    let eye_distance = length(eye - in.world);
    // Seen from below, the surface faces down.
    let n = select(r.normal, -r.normal, below);

    // How far the view ray travels under water before it meets the terrain
    // (from the refraction depth, linearised through the refraction pass's
    // own matrix, so also under oblique clipping).
    let surface_z = in.clip.w;
    // (Without depth effects the water is as deep as the surface: no shore, no absorption.)
    var floor_z = surface_z;
    if (DEPTH_EFFECTS) {
        floor_z = view_depth(refraction_depth, water.refraction_depth_row, uv, surface_z + 1e4);
    }
    let water_depth = select(max(floor_z - surface_z, 0.0) * eye_distance / max(surface_z, 1e-4), 1e4, below);
    let softness = water.depth.x;
    let shallow = select(1.0, smoothstep(0.0, softness, water_depth), softness > 0.0);

    // Distortion: damped in the shallows and near the texture edges.
    let edge = min(uv, 1.0 - uv);
    let fade_width = water.absorption.w;
    let edge_fade = select(1.0, smoothstep(0.0, fade_width, min(edge.x, edge.y)), fade_width > 0.0);
    let offset = r.offset * shallow * edge_fade;
    // (The screen and depth samplers clamp to the edge: a distorted lookup
    // never reads outside the texture.)
    let distorted_uv = uv + offset;
    // Foreground rejection: a distorted lookup landing on something in front
    // of the water falls back to the undistorted one.
    var refraction_blocked = false;
    var reflection_blocked = false;
    if (REJECTION) {
        let on = water.depth.w > 0.5;
        let refraction_z = nearest_depth(refraction_depth, water.refraction_depth_row, distorted_uv);
        let reflection_z = nearest_depth(reflection_depth, water.reflection_depth_row, distorted_uv);
        refraction_blocked = on & !below & (refraction_z < surface_z);
        reflection_blocked = on & (reflection_z < surface_z);
    }
    let uv_refraction = select(distorted_uv, uv, refraction_blocked);
    // Likewise in the mirror: mirrored geometry nearer than the surface stands
    // between the mirrored eye and the plane, so it is not what this pixel reflects.
    let uv_reflection = select(distorted_uv, uv, reflection_blocked);
    // The offscreen targets have one mip level: no derivatives needed.
    let reflection = textureSampleLevel(reflection_texture, screen_sampler, uv_reflection, 0.0).rgb;
    var refraction = textureSampleLevel(refraction_texture, screen_sampler, uv_refraction, 0.0).rgb;
    // What the soft shore fades into. The distortion is damped to nothing
    // there (`offset` scales with `shallow`), so the distorted lookup is the
    // undistorted one where this counts: no third lookup.
    let undisturbed = refraction;

    // Beer-Lambert: light from the bed is absorbed per channel, the deep
    // colour scattered in.
    // (From below, water_depth is "bottomless" and the fog does this instead.)
    let transmittance = select(exp(-water.absorption.rgb * water_depth), vec3<f32>(1.0), below);
    refraction = refraction * transmittance + water.deep_color.rgb * (1.0 - transmittance);
    refraction = mix(refraction, water.tint.rgb, water.tint.w);

    let n_dot_v = dot(n, v);
    let f_above = select(fresnel_power(n_dot_v, water.optics.x), 1.0 - schlick_reflectance(n_dot_v), SCHLICK);
    // Snell's window: from below, beyond the critical angle (sin > 1/1.33)
    // total internal reflection shows only the mirrored underwater world.
    let sin_t = 1.333 * sqrt(max(1.0 - n_dot_v * n_dot_v, 0.0));
    let f = select(f_above, 0.0, below & (sin_t >= 1.0));

    let l = water_view.sun_water_height.xyz;
    let shininess = water.optics.y;
    let phong = pow(max(dot(reflect(-l, n), v), 0.0), shininess);
    let blinn = pow(max(dot(n, normalize(l + v)), 0.0), shininess * 4.0);
    let highlight = select(phong, blinn, BLINN);
    let sun_up = smoothstep(-0.02, 0.05, l.y) * select(1.0, 0.0, below);
    let specular = water_view.sun_color_haze.rgb * water.optics.z * highlight * sun_up * shallow;

    let lit = mix(reflection, refraction, f) + specular;
    let fog = 1.0 - exp(-eye_distance * water.deep_color.w);
    let from_below = mix(lit, water.deep_color.rgb + water.tint.rgb * 0.15, fog);
    // Soft shoreline: the surface fades into the undistorted refraction.
    var from_above = mix(undisturbed, lit, shallow);
    // Open water to the horizon: its far end fades into the sky behind it
    // (no hard edge where the surface ends).
    let fade_end = max(water.mode.z, water.mode.y + 1e-3);
    if (HORIZON_FADE) {
        let horizon = smoothstep(water.mode.y, fade_end, eye_distance) * step(water.mode.y, water.mode.z - 1e-6);
        from_above = mix(from_above, sky_color(-v), horizon);
    }
    var color = select(from_above, from_below, below);

    // Foam: how much of it lies here (the simulation's, the waves' folds,
    // the shallows and a river's banks), shown through its texture as
    // white, lit by the sun and the sky.
    var foam = 0.0;
    if (FOAM) {
        // (The foam view shows it at a strength of at least 1.)
        let foam_strength = select(water.shading.y, max(water.shading.y, 1.0), water.mode.x > 4.5);
        var amount = 0.0;
        if (SIMULATION) {
            amount = max(amount, water_sim_foam_at(in.world.xz));
        }
        if (GERSTNER) {
            amount = max(amount, 1.0 - smoothstep(water.shading.z - 0.5, water.shading.z, fold));
        }
        let shore = water.shading.w;
        // (No branch on the uniforms alone: lavapipe would recompile.)
        let shore_on = select(0.0, 1.0, shore > 0.0);
        if (DEPTH_EFFECTS) {
            let vertical = water_depth * abs(v.y);
            let shallows = 1.0 - smoothstep(0.0, max(shore, 1e-6), vertical);
            amount = max(amount, shallows * shore_on * select(1.0, 0.0, below));
        }
        if (SHAPED & FLOW) {
            // Along a river's banks, as fast as it flows there.
            let e = water.extent;
            let cover = textureSampleLevel(body_map, screen_sampler, (in.plane - e.xy) / (e.zw - e.xy), 0.0).a;
            amount = max(amount, (1.0 - smoothstep(0.5, 0.95, cover)) * min(length(flow), 1.0) * shore_on);
        }
        let t = water_view.eye_time.w;
        var pattern = foam_pattern(in.world.xz, t);
        if (FLOW) {
            // Carried with the river, in the ripples' two phases.
            let phase = fract(t / FLOW_PERIOD);
            let travelled = vec2<f32>(phase, fract(phase + 0.5)) * FLOW_PERIOD;
            pattern = mix(
                foam_pattern(in.world.xz - flow * travelled.x, 0.0),
                foam_pattern(in.world.xz - flow * travelled.y + vec2<f32>(7.1, 3.3), 0.0),
                abs(2.0 * phase - 1.0),
            );
        }
        // Thin foam shows only its brightest cells; thick foam is solid.
        foam = smoothstep(0.0, 1.0, (amount * 1.3 - (1.0 - pattern)) * 2.0) * min(foam_strength, 1.0);
        foam = min(foam * max(foam_strength, 1.0), 1.0);
        let sun = max(dot(wave_normal, l), 0.0) * sun_up;
        let foam_color = vec3<f32>(0.92, 0.95, 0.97) * (0.35 + 0.65 * sun) * water_view.sun_color_haze.rgb
            + sky_color(vec3<f32>(0.0, 1.0, 0.0)) * 0.25;
        color = select(mix(color, foam_color, foam), color, below);
    }

    // Debug views (0 final, 1 Fresnel, 2 depth, 3 normals, 4 height).
    let view_mode = water.mode.x;
    color = select(color, vec3<f32>(f), (view_mode > 0.5) & (view_mode < 1.5));
    color = select(color, vec3<f32>(min(water_depth / 10.0, 1.0)), (view_mode > 1.5) & (view_mode < 2.5));
    color = select(color, n * 0.5 + 0.5, (view_mode > 2.5) & (view_mode < 3.5));
    let height_grey = clamp(0.5 + 0.5 * sim.x / max(water_sim.ground.z, 1e-6), 0.0, 1.0);
    // (ground.z: a quarter of the strongest push, so spreading rings still show.)
    color = select(color, vec3<f32>(height_grey), (view_mode > 3.5) & (view_mode < 4.5));
    color = select(color, vec3<f32>(foam), view_mode > 4.5);
    return vec4<f32>(encode_output(color), 1.0);
}
