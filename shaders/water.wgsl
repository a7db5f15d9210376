// The water surface (pass 4): projective reflection and refraction lookups
// offset by a scrolling DU/DV map, Fresnel F = (N.V)^r, Phong specular from
// the sun on the rippled normal, final mix(reflection, refraction, F) + L.
// Needs common.wgsl before it.

@group(1) @binding(0) var reflection_texture: texture_2d<f32>;
@group(1) @binding(1) var refraction_texture: texture_2d<f32>;
@group(1) @binding(2) var screen_sampler: sampler;
@group(1) @binding(3) var dudv_map: texture_2d<f32>;
@group(1) @binding(4) var normal_map: texture_2d<f32>;
@group(1) @binding(5) var map_sampler: sampler;

struct WaterOut {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) clip: vec4<f32>,
};

// Two triangles spanning the water extent at the water height.
@vertex
fn vs_water(@builtin(vertex_index) vertex_index: u32) -> WaterOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0),
    );
    let c = corners[vertex_index % 6u];
    let e = frame.water_extent;
    let xz = mix(e.xy, e.zw, c);
    let world = vec3<f32>(xz.x, frame.water.x, xz.y);
    let clip = view.clip_from_world * vec4<f32>(world, 1.0);
    return WaterOut(clip, world, clip);
}

struct Ripples {
    // Offset added to both screen-space lookups.
    offset: vec2<f32>,
    // Rippled surface normal (world space, pointing up).
    normal: vec3<f32>,
};

fn ripples(world: vec3<f32>) -> Ripples {
    let t = frame.sun_dir_time.w * frame.water.z;
    let tiling = frame.water.w;
    let tc = world.xz * tiling;
    // Sample the DU/DV map twice, the second lookup displaced by the first
    // (so the pattern does not just slide).
    let first = textureSample(dudv_map, map_sampler, vec2<f32>(tc.x + t, tc.y)).rg * 0.1;
    let distorted = tc + vec2<f32>(first.x, first.y + t);
    let dv = (textureSample(dudv_map, map_sampler, distorted).rg * 2.0 - 1.0) * frame.water.y;
    let nm = textureSample(normal_map, map_sampler, distorted).rgb;
    let n = normalize(vec3<f32>(nm.r * 2.0 - 1.0, nm.b * frame.optics.w, nm.g * 2.0 - 1.0));
    return Ripples(dv, n);
}

// Keeps a distorted lookup inside the texture.
fn keep_inside(uv: vec2<f32>) -> vec2<f32> {
    return clamp(uv, vec2<f32>(0.001), vec2<f32>(0.999));
}

@fragment
fn fs_water(in: WaterOut) -> @location(0) vec4<f32> {
    let uv = projective_uv(in.clip);
    let r = ripples(in.world);
    let reflection = textureSample(reflection_texture, screen_sampler, keep_inside(uv + r.offset)).rgb;
    var refraction = textureSample(refraction_texture, screen_sampler, keep_inside(uv + r.offset)).rgb;
    refraction = mix(refraction, frame.water_tint.rgb, frame.water_tint.w);

    let v = normalize(view.eye.xyz - in.world);
    // Seen from below, the surface faces down.
    let n = select(r.normal, -r.normal, view.eye.y < frame.water.x);
    let f = fresnel_power(dot(n, v), frame.optics.x);
    if (frame.mode.x > 0.5) {
        return vec4<f32>(encode_output(vec3<f32>(f)), 1.0);
    }

    let l = frame.sun_dir_time.xyz;
    let reflected = reflect(-l, n);
    let phong = pow(max(dot(reflected, v), 0.0), frame.optics.y);
    let sun_up = smoothstep(-0.02, 0.05, l.y);
    let specular = frame.sun_color_specular.rgb * frame.sun_color_specular.w * phong * sun_up;

    let color = mix(reflection, refraction, f) + specular;
    return vec4<f32>(encode_output(color), 1.0);
}
