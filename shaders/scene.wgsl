// The crate's mesh scene (the built-in terrain, OBJ and glTF models), one
// implementation of the scene interface: drawn in the reflection,
// refraction, main and ground passes. Needs water_view.wgsl, sim_sample.wgsl
// and common.wgsl before it.

// Compile-time switches, set per pass by mesh_pipelines.rs: the caustics
// on terrain under the water, and the fog when the eye is under water.
override CAUSTICS: bool = true;
override UNDERWATER: bool = false;
// The wave simulation has moved the water: the caustics follow its surface
// (needs sim_sample.wgsl, group 2).
override SIMULATION: bool = false;

// The mesh scene's lighting beyond the view (twin of GpuMeshShading).
struct MeshShading {
    // rgb: deep water colour; w: caustic strength.
    deep_color_caustics: vec4<f32>,
    // rgb: underwater fog colour; w: underwater fog per metre.
    fog: vec4<f32>,
    // Where the model is: the identity, or a floating model's pose.
    world_from_model: mat4x4<f32>,
};

@group(1) @binding(0) var<uniform> shading: MeshShading;
@group(1) @binding(1) var albedo_texture: texture_2d<f32>;
@group(1) @binding(2) var albedo_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) color: vec4<f32>,
    @location(3) uv: vec2<f32>,
};

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) uv: vec2<f32>,
    @location(4) clip_distance: f32,
};

// What the fragment stage reads; the clip distance is optional for it.
struct FragmentIn {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) uv: vec2<f32>,
};

fn scene_vertex(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    // (The identity leaves every position exactly as it is.)
    let world = (shading.world_from_model * vec4<f32>(v.position, 1.0)).xyz;
    out.position = water_view.clip_from_world * vec4<f32>(world, 1.0);
    out.world = world;
    out.normal = (shading.world_from_model * vec4<f32>(v.normal.xyz, 0.0)).xyz;
    out.color = vec4<f32>(srgb_to_linear(v.color.rgb), v.color.a);
    out.uv = v.uv;
    out.clip_distance = water_clip_distance(world);
    return out;
}

fn shade_scene(in: FragmentIn) -> vec3<f32> {
    let to_eye = water_view.eye_time.xyz - in.world;
    var n = normalize(in.normal);
    // Double-sided: light the side that faces the eye.
    if (dot(n, to_eye) < 0.0) {
        n = -n;
    }
    let albedo = in.color.rgb * textureSample(albedo_texture, albedo_sampler, in.uv).rgb;
    let sun = water_view.sun_water_height.xyz;
    let sun_color = water_view.sun_color_haze.rgb;
    let diffuse = max(dot(n, sun), 0.0) * smoothstep(-0.05, 0.1, sun.y);
    let ambient = mix(vec3<f32>(0.22, 0.20, 0.17), vec3<f32>(0.36, 0.44, 0.58), n.y * 0.5 + 0.5);
    var lit = albedo * (sun_color * diffuse + ambient);
    let water_height = water_view.sun_water_height.w;
    let depth = water_height - in.world.y;
    if (CAUSTICS && depth > 0.0) {
        // Caustics: the pattern where the sun's ray through this point crossed the surface.
        let t = water_view.eye_time.w;
        let at_surface = in.world.xz + sun.xz / max(sun.y, 0.15) * depth;
        let fade = smoothstep(0.0, 0.5, depth) * exp(-depth * 0.3);
        var pattern = caustic_pattern(at_surface, t);
        if (SIMULATION) {
            // A bulge in the simulated surface focuses the sun below it, a
            // dip spreads it: brighter and darker bands under the ripples.
            let focus = clamp(-water_sim_curvature(at_surface) * depth * 0.5, -0.8, 3.0);
            pattern = pattern * (1.0 + focus) + max(focus, 0.0) * 0.5;
        }
        let caustics = pattern * shading.deep_color_caustics.w * fade;
        lit += albedo * sun_color * caustics * diffuse;
    }
    let distance = length(to_eye);
    // Seen from under the water: fog with the water's colour.
    let k = 1.0 - exp(-distance * shading.fog.w);
    let fogged = mix(lit, shading.fog.rgb, k);
    return select(apply_haze(lit, distance), fogged, UNDERWATER && depth > 0.0);
}

@vertex
fn vs_scene(v: VertexIn) -> VertexOut {
    return scene_vertex(v);
}

// Used where no clipping is wanted, with hardware clip distances and with
// oblique clipping (which needs nothing from the shader).
@fragment
fn fs_scene(in: FragmentIn) -> @location(0) vec4<f32> {
    return vec4<f32>(encode_output(shade_scene(in)), 1.0);
}

// The fallback without CLIP_DISTANCES: drop what lies on the wrong side.
@fragment
fn fs_scene_discard(in: VertexOut) -> @location(0) vec4<f32> {
    if (in.clip_distance < 0.0) {
        discard;
    }
    let f = FragmentIn(in.position, in.world, in.normal, in.color, in.uv);
    return vec4<f32>(encode_output(shade_scene(f)), 1.0);
}
