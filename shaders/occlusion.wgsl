// The boxes of bodies of water, drawn depth-only after the frame against its
// depth, one occlusion query each: a body none of whose box's samples pass
// is hidden behind the scene (`WaterBodies::set_occlusion_culling`).

struct OcclusionBoxes {
    clip_from_world: mat4x4<f32>,
    // Box i: its least corner at 2i, its greatest at 2i + 1 (w unused).
    corners: array<vec4<f32>, 128>,
};

@group(0) @binding(0) var<uniform> occlusion: OcclusionBoxes;

// The 12 triangles of a box, as corners whose bits 0, 1, 2 pick x, y, z.
const BOX_CORNERS = array<u32, 36>(
    0u, 2u, 6u, 0u, 6u, 4u, // -x
    1u, 5u, 7u, 1u, 7u, 3u, // +x
    0u, 4u, 5u, 0u, 5u, 1u, // -y
    2u, 3u, 7u, 2u, 7u, 6u, // +y
    0u, 1u, 3u, 0u, 3u, 2u, // -z
    4u, 6u, 7u, 4u, 7u, 5u, // +z
);

@vertex
fn vs_box(@builtin(vertex_index) vertex_index: u32, @builtin(instance_index) body: u32) -> @builtin(position) vec4<f32> {
    var corners = BOX_CORNERS;
    let c = corners[vertex_index];
    let lo = occlusion.corners[2u * body].xyz;
    let hi = occlusion.corners[2u * body + 1u].xyz;
    let p = select(lo, hi, vec3<bool>((c & 1u) != 0u, (c & 2u) != 0u, (c & 4u) != 0u));
    return occlusion.clip_from_world * vec4<f32>(p, 1.0);
}
