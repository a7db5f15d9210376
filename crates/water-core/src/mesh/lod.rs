//! Coarser levels of detail for the offscreen passes: error-bounded
//! quadric simplification (meshoptimizer, through the `meshopt` crate) of
//! each chunk on its own, with the chunk's border vertices locked so that
//! neighbouring chunks still meet at any mix of levels (no cracks), and the
//! geometric error of every level kept in metres.
//!
//! A pass then draws a chunk at a coarser level only where that level's
//! error, projected at the chunk's distance into the pass's target, stays
//! under a budget of about one texel ([`level_for`]): near chunks keep full
//! detail, far ones get coarse.
//!
//! An object never disappears for being small or thin: collapsing a pole to
//! a line costs only half its width in geometric error, so the error alone
//! would let it vanish a few metres away. Each connected part of a chunk
//! (welded by position) whose width (area over diagonal) is within
//! [`LOCK_WIDTH_FACTOR`] times a level's target error is locked at that
//! level: small props, poles and low-poly models keep their full mesh,
//! only surfaces wide enough to be simplified without vanishing are.
//!
//! No new vertices are made: a level is an index list into the scene's
//! vertex buffer.

use crate::gpu::gpu_types::GpuVertex;
use glam::Vec3;

/// Levels kept per chunk, the full mesh (level 0) included.
pub const LOD_LEVELS: usize = 5;

/// Target error of level `k` (`k >= 1`), relative to its chunk's extent: a
/// level stops simplifying before it would move the surface by more.
pub const LEVEL_RELATIVE_ERRORS: [f32; LOD_LEVELS - 1] = [0.0025, 0.008, 0.025, 0.08];

/// A connected part whose width (surface area over bounding diagonal: about
/// four times the width of a tube, the width of a strip, 3.5 times the side
/// of a box) is at most this many times a level's target error is not
/// simplified at that level: anything narrower could collapse to nothing
/// within the error.
pub const LOCK_WIDTH_FACTOR: f32 = 8.0;

/// Attributes the simplifier weighs besides position: colour and normal.
const ATTRIBUTES: usize = 6;

/// What changing a vertex's sRGB colour from black to white costs in
/// simplification error, as a share of its chunk's extent (1%): a level's error
/// bounds its colour change too, so a far chunk may blur its colours a
/// little, a near one not at all (positions alone would smear a sandy
/// shore's colour over the grass in long thin wedges).
pub const COLOR_ERROR_SHARE: f32 = 0.01;
/// The same for turning a normal by a unit length (shading).
pub const NORMAL_ERROR_SHARE: f32 = 0.005;

/// A level that keeps more than this share of the previous level's
/// triangles is not worth its memory: the previous one is used instead.
const MIN_REDUCTION: f32 = 0.9;

/// One chunk at every level: its `(first, count)` range in the scene's
/// index list followed by [`Lods::indices`] (level 0, and every level of a
/// chunk that could not be simplified, lie in the scene's own part), and
/// the level's geometric error in metres (0 for level 0, non-decreasing).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChunkLevels {
    pub ranges: [(u32, u32); LOD_LEVELS],
    pub errors: [f32; LOD_LEVELS],
}

impl ChunkLevels {
    /// The coarsest level whose error is at most `max_error` metres.
    pub fn coarsest_within(&self, max_error: f32) -> usize {
        (1..LOD_LEVELS)
            .rev()
            .find(|&k| self.errors[k] <= max_error)
            .unwrap_or(0)
    }
}

/// The simplified levels 1.. of a scene's chunks, laid out level by level
/// (all chunks' level 1, then all chunks' level 2, ...) so that adjacent
/// chunks drawn at the same level are adjacent in the index buffer.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Lods {
    pub indices: Vec<u32>,
    /// One per chunk of the scene, in the same order.
    pub chunks: Vec<ChunkLevels>,
}

impl Lods {
    /// Triangles of the whole scene if every chunk drew `level`.
    pub fn triangles_at_level(&self, level: usize) -> u64 {
        let level = level.min(LOD_LEVELS - 1);
        self.chunks.iter().map(|c| u64::from(c.ranges[level].1 / 3)).sum()
    }
}

/// The level a chunk is drawn at: the coarsest whose error, seen from
/// `distance` metres through a projection of `projection_scale_px` pixels
/// per metre at a distance of one metre, covers at most `budget_px` pixels.
/// A budget of 0 always gives the full mesh.
pub fn level_for(levels: &ChunkLevels, distance: f32, projection_scale_px: f32, budget_px: f32) -> usize {
    if !(budget_px > 0.0 && projection_scale_px > 0.0) {
        return 0;
    }
    let max_error = budget_px * distance.max(0.0) / projection_scale_px;
    levels.coarsest_within(max_error)
}

/// One chunk's triangles with their own compact vertex list, so the
/// simplifier only sees (and locks the border of) this chunk.
struct LocalMesh {
    positions: Vec<[f32; 3]>,
    /// Per local vertex: sRGB colour (0..1) and normal, what shading reads.
    attributes: Vec<[f32; ATTRIBUTES]>,
    /// Local vertex -> scene vertex.
    global: Vec<u32>,
    indices: Vec<u32>,
    extent: f32,
    /// Per local vertex: the width of the connected part it belongs to.
    part_width: Vec<f32>,
}

/// The width (area over bounding diagonal) of the connected part of every
/// vertex; vertices at the same position are connected.
fn part_widths(positions: &[[f32; 3]], indices: &[u32]) -> Vec<f32> {
    fn find(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            let up = parent[parent[v as usize] as usize];
            parent[v as usize] = up;
            v = up;
        }
        v
    }
    let n = positions.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    let union = |parent: &mut Vec<u32>, a: u32, b: u32| {
        let (ra, rb) = (find(parent, a), find(parent, b));
        if ra != rb {
            parent[ra.max(rb) as usize] = ra.min(rb);
        }
    };
    // Weld by position: split normals or texture seams stay one part.
    let mut at: std::collections::HashMap<[u32; 3], u32> = std::collections::HashMap::with_capacity(n);
    for (i, p) in positions.iter().enumerate() {
        let key = p.map(f32::to_bits);
        let first = *at.entry(key).or_insert(i as u32);
        union(&mut parent, first, i as u32);
    }
    for t in indices.chunks_exact(3) {
        union(&mut parent, t[0], t[1]);
        union(&mut parent, t[1], t[2]);
    }
    let mut area = vec![0.0f32; n];
    let mut lo = vec![Vec3::INFINITY; n];
    let mut hi = vec![Vec3::NEG_INFINITY; n];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| Vec3::from(positions[i as usize]));
        let r = find(&mut parent, t[0]) as usize;
        area[r] += 0.5 * (b - a).cross(c - a).length();
        for p in [a, b, c] {
            lo[r] = lo[r].min(p);
            hi[r] = hi[r].max(p);
        }
    }
    (0..n as u32)
        .map(|v| {
            let r = find(&mut parent, v) as usize;
            let diagonal = (hi[r] - lo[r]).length();
            if diagonal > 0.0 { area[r] / diagonal } else { 0.0 }
        })
        .collect()
}

fn local_mesh(vertices: &[GpuVertex], chunk: &[u32]) -> Option<LocalMesh> {
    let mut local_of = std::collections::HashMap::with_capacity(chunk.len());
    let mut mesh = LocalMesh {
        positions: Vec::new(),
        attributes: Vec::new(),
        global: Vec::new(),
        indices: Vec::with_capacity(chunk.len()),
        extent: 0.0,
        part_width: Vec::new(),
    };
    let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    for &g in chunk {
        let v = vertices.get(g as usize)?;
        let p = Vec3::from(v.position);
        if !p.is_finite() {
            return None;
        }
        let next = mesh.global.len() as u32;
        let l = *local_of.entry(g).or_insert_with(|| {
            mesh.positions.push(p.to_array());
            let c = v.color.map(|c| f32::from(c) / 255.0);
            let n = v.normal.map(|n| f32::from(n) / 127.0);
            mesh.attributes.push([c[0], c[1], c[2], n[0], n[1], n[2]]);
            mesh.global.push(g);
            lo = lo.min(p);
            hi = hi.max(p);
            next
        });
        mesh.indices.push(l);
    }
    mesh.extent = (hi - lo).max_element();
    mesh.part_width = part_widths(&mesh.positions, &mesh.indices);
    (mesh.indices.len() >= 3 && mesh.extent.is_finite() && mesh.extent > 0.0).then_some(mesh)
}

/// Simplifies one chunk to at most `target_error` metres, its border and
/// its parts too narrow for that error locked, colours and normals weighed
/// in ([`COLOR_ERROR_SHARE`], [`NORMAL_ERROR_SHARE`]). Returns the scene
/// indices and the error reached.
fn simplify_chunk(mesh: &LocalMesh, target_error: f32) -> (Vec<u32>, f32) {
    let mut error = 0.0f32;
    let options = meshopt::SimplifyOptions::LockBorder | meshopt::SimplifyOptions::ErrorAbsolute;
    let locks: Vec<bool> = mesh
        .part_width
        .iter()
        .map(|&w| w <= LOCK_WIDTH_FACTOR * target_error)
        .collect();
    debug_assert_eq!(locks.len(), mesh.positions.len());
    let (c, n) = (mesh.extent * COLOR_ERROR_SHARE, mesh.extent * NORMAL_ERROR_SHARE);
    let weights = [c, c, c, n, n, n];
    let attributes: &[f32] = bytemuck::cast_slice(&mesh.attributes);
    let local = meshopt::simplify_with_attributes_and_locks_decoder(
        &mesh.indices,
        &mesh.positions,
        attributes,
        &weights,
        std::mem::size_of::<[f32; ATTRIBUTES]>(),
        &locks,
        0,
        target_error,
        options,
        Some(&mut error),
    );
    let global = local.iter().map(|&l| mesh.global[l as usize]).collect();
    (
        global,
        if error.is_finite() {
            error.max(0.0)
        } else {
            target_error
        },
    )
}

/// Levels 1.. of a scene's chunked mesh (`ranges`: each chunk's `(first,
/// count)` in `indices`). A chunk that cannot be simplified (too small,
/// non-finite, out of range) keeps its full mesh at every level.
pub fn build_levels(vertices: &[GpuVertex], indices: &[u32], ranges: &[(u32, u32)]) -> Lods {
    let full = |&(first, count): &(u32, u32)| {
        let start = first as usize;
        indices.get(start..start + count as usize).unwrap_or(&[])
    };
    // Per chunk, per level k >= 1: its triangles and error.
    let per_chunk: Vec<Vec<(Vec<u32>, f32)>> = ranges
        .iter()
        .map(|r| {
            let chunk = full(r);
            let Some(mesh) = local_mesh(vertices, chunk) else {
                return Vec::new();
            };
            let mut levels: Vec<(Vec<u32>, f32)> = Vec::with_capacity(LOD_LEVELS - 1);
            let mut previous = (chunk.len(), 0.0f32);
            for rel in LEVEL_RELATIVE_ERRORS {
                let (tris, error) = simplify_chunk(&mesh, rel * mesh.extent);
                let error = error.max(previous.1);
                if tris.len() >= 3 && (tris.len() as f32) <= previous.0 as f32 * MIN_REDUCTION {
                    previous = (tris.len(), error);
                    levels.push((tris, error));
                } else if let Some(last) = levels.last().cloned() {
                    levels.push(last);
                } else {
                    // Nothing gained yet: this level is the full mesh.
                    levels.push((chunk.to_vec(), 0.0));
                }
            }
            levels
        })
        .collect();
    let base = indices.len() as u32;
    let mut lods = Lods {
        indices: Vec::new(),
        chunks: ranges
            .iter()
            .map(|&r| ChunkLevels {
                ranges: [r; LOD_LEVELS],
                errors: [0.0; LOD_LEVELS],
            })
            .collect(),
    };
    for k in 1..LOD_LEVELS {
        for (chunk, levels) in lods.chunks.iter_mut().zip(&per_chunk) {
            let Some((tris, error)) = levels.get(k - 1) else {
                // Unsimplified: every level is the chunk's own range.
                continue;
            };
            let first = base + lods.indices.len() as u32;
            lods.indices.extend_from_slice(tris);
            chunk.ranges[k] = (first, tris.len() as u32);
            chunk.errors[k] = *error;
        }
    }
    lods
}

/// The scene's indices followed by its levels': what [`ChunkLevels::ranges`] index.
pub fn concatenated(indices: &[u32], lods: &Lods) -> Vec<u32> {
    let mut all = Vec::with_capacity(indices.len() + lods.indices.len());
    all.extend_from_slice(indices);
    all.extend_from_slice(&lods.indices);
    all
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::terrain::builtin_scene;

    fn vertex(p: [f32; 3]) -> GpuVertex {
        GpuVertex {
            position: p,
            normal: GpuVertex::pack_normal(Vec3::Y),
            color: GpuVertex::pack_color([1.0; 3]),
            uv: [0.0; 2],
        }
    }

    /// An n x n grid of unit cells in XZ with a gentle bump, as one chunk.
    fn bumpy_grid(n: u32, bump: f32) -> (Vec<GpuVertex>, Vec<u32>) {
        let side = n + 1;
        let verts = (0..side * side)
            .map(|k| {
                let (x, z) = ((k % side) as f32, (k / side) as f32);
                vertex([x, bump * (x * 0.3).sin() * (z * 0.2).cos(), z])
            })
            .collect();
        let mut idx = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let a = j * side + i;
                idx.extend_from_slice(&[a, a + side, a + 1, a + 1, a + side, a + side + 1]);
            }
        }
        (verts, idx)
    }

    #[test]
    fn levels_get_coarser_with_growing_error() {
        let s = builtin_scene();
        let full = s.triangle_count() as u64;
        let counts: Vec<u64> = (0..LOD_LEVELS).map(|k| s.lods.triangles_at_level(k)).collect();
        let errors: Vec<f32> = (0..LOD_LEVELS)
            .map(|k| s.lods.chunks.iter().map(|c| c.errors[k]).fold(0.0, f32::max))
            .collect();
        println!("built-in terrain: triangles per level {counts:?}, largest error per level (m) {errors:?}");
        assert_eq!(counts[0], full);
        for k in 1..LOD_LEVELS {
            assert!(counts[k] <= counts[k - 1], "{counts:?}");
        }
        assert!(
            counts[LOD_LEVELS - 1] * 4 < full,
            "the coarsest level keeps {counts:?} of {full}"
        );
        for c in &s.lods.chunks {
            for k in 1..LOD_LEVELS {
                assert!(c.errors[k] >= c.errors[k - 1] && c.errors[k].is_finite());
            }
        }
        assert_eq!(s.lods.chunks.len(), s.chunks.len());
    }

    #[test]
    fn chunk_borders_are_kept_exactly() {
        // Two chunks side by side; every vertex on the shared edge x = 16
        // stays in both chunks' every level, so they still meet.
        let (verts, idx) = bumpy_grid(32, 2.0);
        let (mut left, mut right) = (Vec::new(), Vec::new());
        for t in idx.chunks_exact(3) {
            let cx: f32 = t.iter().map(|&i| verts[i as usize].position[0]).sum::<f32>() / 3.0;
            if cx < 16.0 { &mut left } else { &mut right }.extend_from_slice(t);
        }
        let mut all = left.clone();
        all.extend_from_slice(&right);
        let ranges = [(0, left.len() as u32), (left.len() as u32, right.len() as u32)];
        let lods = build_levels(&verts, &all, &ranges);
        let every = concatenated(&all, &lods);
        let on_seam = |i: &u32| verts[*i as usize].position[0] == 16.0;
        let seam: std::collections::BTreeSet<u32> = all.iter().copied().filter(on_seam).collect();
        for k in 1..LOD_LEVELS {
            for c in &lods.chunks {
                let (first, count) = c.ranges[k];
                let used: std::collections::BTreeSet<u32> = every[first as usize..(first + count) as usize]
                    .iter()
                    .copied()
                    .filter(on_seam)
                    .collect();
                assert_eq!(used, seam, "level {k}");
            }
        }
        // And the levels really are coarser.
        assert!(lods.triangles_at_level(LOD_LEVELS - 1) * 2 < lods.triangles_at_level(0));
    }

    #[test]
    fn error_decides_the_level() {
        let c = ChunkLevels {
            ranges: [(0, 0); LOD_LEVELS],
            errors: [0.0, 0.01, 0.05, 0.2, 1.0],
        };
        // 100 px per metre at 1 m: at 10 m a texel is 0.1 m.
        assert_eq!(level_for(&c, 10.0, 100.0, 1.0), 2);
        assert_eq!(level_for(&c, 0.5, 100.0, 1.0), 0);
        assert_eq!(level_for(&c, 1e6, 100.0, 1.0), 4);
        assert_eq!(level_for(&c, 1e6, 100.0, 0.0), 0, "no budget: full detail");
        assert_eq!(level_for(&c, 10.0, 100.0, 2.0), 3);
    }

    #[test]
    fn a_small_object_beside_a_large_one_is_never_simplified_away_up_close() {
        // A 40 m floor of two triangles and a closed 2 m box in one chunk:
        // no level may lose the box unless its error says so.
        let mut verts: Vec<GpuVertex> = [
            [-20.0, 0.0, -20.0],
            [20.0, 0.0, -20.0],
            [20.0, 0.0, 20.0],
            [-20.0, 0.0, 20.0],
        ]
        .map(vertex)
        .to_vec();
        let mut idx = vec![0, 2, 1, 0, 3, 2];
        let b = push_box(&mut verts, &mut idx, Vec3::new(0.0, 1.0, 0.0), Vec3::new(2.0, 3.0, 2.0)).start;
        let lods = build_levels(&verts, &idx, &[(0, idx.len() as u32)]);
        let c = &lods.chunks[0];
        let every = concatenated(&idx, &lods);
        for k in 1..LOD_LEVELS {
            let (first, count) = c.ranges[k];
            let keeps_box = every[first as usize..(first + count) as usize].iter().any(|&i| i >= b);
            // Losing the box is an error of its size at least.
            assert!(keeps_box || c.errors[k] >= 1.0, "level {k}: error {}", c.errors[k]);
        }
    }

    /// A closed box's twelve triangles, appended.
    fn push_box(verts: &mut Vec<GpuVertex>, idx: &mut Vec<u32>, lo: Vec3, hi: Vec3) -> std::ops::Range<u32> {
        let b = verts.len() as u32;
        for k in 0..8u32 {
            let pick = |bit: u32, l: f32, h: f32| if k >> bit & 1 == 1 { h } else { l };
            verts.push(vertex([pick(0, lo.x, hi.x), pick(1, lo.y, hi.y), pick(2, lo.z, hi.z)]));
        }
        for f in [
            [0, 2, 3, 0, 3, 1],
            [4, 5, 7, 4, 7, 6],
            [0, 1, 5, 0, 5, 4],
            [2, 6, 7, 2, 7, 3],
            [0, 4, 6, 0, 6, 2],
            [1, 3, 7, 1, 7, 5],
        ] {
            idx.extend(f.iter().map(|&i| b + i));
        }
        b..b + 8
    }

    #[test]
    fn thin_and_small_parts_are_locked_while_wide_ones_simplify() {
        // A bumpy 32 m ground, a 10 cm x 6 m pole and a 30 cm box in one chunk.
        let (mut verts, mut idx) = bumpy_grid(32, 1.5);
        let pole = push_box(
            &mut verts,
            &mut idx,
            Vec3::new(10.0, -1.0, 10.0),
            Vec3::new(10.1, 5.0, 10.1),
        );
        let cube = push_box(
            &mut verts,
            &mut idx,
            Vec3::new(20.0, 2.0, 20.0),
            Vec3::new(20.3, 2.3, 20.3),
        );
        let lods = build_levels(&verts, &idx, &[(0, idx.len() as u32)]);
        let every = concatenated(&idx, &lods);
        let c = &lods.chunks[0];
        for k in 1..LOD_LEVELS {
            let (first, count) = c.ranges[k];
            let tris = &every[first as usize..(first + count) as usize];
            for part in [&pole, &cube] {
                let kept = tris
                    .chunks_exact(3)
                    .filter(|t| t.iter().all(|i| part.contains(i)))
                    .count();
                assert_eq!(kept, 12, "level {k} keeps {kept} of the part's 12 triangles");
            }
        }
        // The ground itself got coarser.
        assert!(c.ranges[LOD_LEVELS - 1].1 * 3 < c.ranges[0].1, "{:?}", c.ranges);
    }

    #[test]
    fn part_width_is_area_over_diagonal() {
        let (mut verts, mut idx) = (Vec::new(), Vec::new());
        push_box(&mut verts, &mut idx, Vec3::ZERO, Vec3::new(0.1, 6.0, 0.1));
        let positions: Vec<[f32; 3]> = verts.iter().map(|v| v.position).collect();
        let w = part_widths(&positions, &idx);
        // 4 * 0.1 * 6 + 2 * 0.01 over a 6 m diagonal: about four times the width.
        assert!(w.iter().all(|&x| (x - 0.4).abs() < 0.01), "{w:?}");
    }

    #[test]
    fn degenerate_input_keeps_the_full_mesh() {
        let verts = vec![vertex([0.0; 3]); 3];
        let lods = build_levels(&verts, &[0, 1, 2], &[(0, 3)]);
        assert_eq!(lods.chunks[0].ranges, [(0, 3); LOD_LEVELS]);
        assert_eq!(lods.chunks[0].errors, [0.0; LOD_LEVELS]);
        let nan = vec![vertex([f32::NAN; 3]), vertex([1.0, 0.0, 0.0]), vertex([0.0, 0.0, 1.0])];
        let lods = build_levels(&nan, &[0, 1, 2, 9, 9, 9], &[(0, 3), (3, 3), (100, 3)]);
        assert!(lods.chunks.iter().all(|c| c.errors == [0.0; LOD_LEVELS]));
        assert!(lods.indices.is_empty());
    }
}
