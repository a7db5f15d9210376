//! Coarser levels of detail for the offscreen passes, by vertex clustering
//! (Rossignac and Borrel): space is cut into cubes, every vertex in a cube
//! is replaced by the one nearest the cube's mean, and triangles that
//! collapse are dropped. No new vertices are made, so a level is only an
//! index list into the scene's vertex buffer, and one grid for the whole
//! scene means neighbouring chunks agree at their borders (no cracks).
//!
//! The reflection and refraction images are distorted and blurred by the
//! water, so they can be drawn from a mesh with a quarter of the triangles.

use crate::gpu_types::GpuVertex;
use glam::Vec3;
use std::collections::{HashMap, HashSet};

/// Levels kept per scene: 0 is the full mesh; level `k` clusters with cubes
/// `2^k` mean edges wide (about `4^-k` of the triangles on a height field).
pub const LOD_LEVELS: usize = 3;

/// The simplified triangles of one level: an index list and, per chunk of
/// the scene, its `(first, count)` range in it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LodLevel {
    pub indices: Vec<u32>,
    pub ranges: Vec<(u32, u32)>,
}

/// Mean length of the triangles' edges (0 for no triangles).
pub fn mean_edge_length(vertices: &[GpuVertex], indices: &[u32]) -> f32 {
    let pos = |i: u32| vertices.get(i as usize).map(|v| Vec3::from(v.position));
    let (mut sum, mut count) = (0.0f64, 0u64);
    for t in indices.chunks_exact(3) {
        if let (Some(a), Some(b), Some(c)) = (pos(t[0]), pos(t[1]), pos(t[2])) {
            sum += f64::from(a.distance(b) + b.distance(c) + c.distance(a));
            count += 3;
        }
    }
    if count == 0 { 0.0 } else { (sum / count as f64) as f32 }
}

/// For every vertex, the vertex that stands for its cube of side `cell`.
pub fn cluster_representatives(vertices: &[GpuVertex], cell: f32) -> Vec<u32> {
    if !(cell.is_finite() && cell > 0.0) {
        return (0..vertices.len() as u32).collect();
    }
    let key = |p: Vec3| {
        let c = (p / cell).floor();
        (c.x as i64, c.y as i64, c.z as i64)
    };
    // Sum and count of each cube's vertices.
    let mut slots: HashMap<(i64, i64, i64), u32> = HashMap::new();
    let mut sums: Vec<(Vec3, u32)> = Vec::new();
    let mut slot_of = Vec::with_capacity(vertices.len());
    for v in vertices {
        let p = Vec3::from(v.position);
        let next = sums.len() as u32;
        let s = *slots.entry(key(p)).or_insert(next);
        if s == next {
            sums.push((Vec3::ZERO, 0));
        }
        sums[s as usize].0 += p;
        sums[s as usize].1 += 1;
        slot_of.push(s);
    }
    // The vertex nearest each cube's mean stands for the cube.
    let mut best: Vec<(u32, f32)> = vec![(u32::MAX, f32::INFINITY); sums.len()];
    for (i, v) in vertices.iter().enumerate() {
        let s = slot_of[i] as usize;
        let mean = sums[s].0 / sums[s].1 as f32;
        let d = Vec3::from(v.position).distance_squared(mean);
        if d < best[s].1 || best[s].0 == u32::MAX {
            best[s] = (i as u32, d);
        }
    }
    slot_of.iter().map(|&s| best[s as usize].0).collect()
}

/// The triangles of `indices` after clustering: collapsed ones dropped,
/// duplicates drawn once, winding kept. Appended to `out`.
pub fn simplify(indices: &[u32], representatives: &[u32], out: &mut Vec<u32>) {
    let rep = |i: u32| representatives.get(i as usize).copied().unwrap_or(i);
    let mut seen = HashSet::new();
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [rep(t[0]), rep(t[1]), rep(t[2])];
        if a == b || b == c || c == a {
            continue;
        }
        // The same triangle in any rotation (not mirrored: that is the back face).
        let key = if a < b && a < c {
            [a, b, c]
        } else if b < c {
            [b, c, a]
        } else {
            [c, a, b]
        };
        if seen.insert(key) {
            out.extend_from_slice(&[a, b, c]);
        }
    }
}

/// Levels 1.. of a scene's chunked mesh (`ranges`: each chunk's `(first, count)` in `indices`).
pub fn build_levels(vertices: &[GpuVertex], indices: &[u32], ranges: &[(u32, u32)]) -> Vec<LodLevel> {
    let edge = mean_edge_length(vertices, indices);
    (1..LOD_LEVELS)
        .map(|k| {
            let reps = cluster_representatives(vertices, edge * (1u32 << k) as f32);
            let mut level = LodLevel::default();
            for &(first, count) in ranges {
                let start = first as usize;
                let chunk = indices.get(start..start + count as usize).unwrap_or(&[]);
                let begin = level.indices.len() as u32;
                simplify(chunk, &reps, &mut level.indices);
                level.ranges.push((begin, level.indices.len() as u32 - begin));
            }
            level
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::builtin_scene;

    fn vertex(p: [f32; 3]) -> GpuVertex {
        GpuVertex {
            position: p,
            normal: GpuVertex::pack_normal(Vec3::Y),
            color: GpuVertex::pack_color([1.0; 3]),
            uv: [0.0; 2],
        }
    }

    #[test]
    fn a_flat_grid_keeps_about_a_quarter_per_level() {
        let s = builtin_scene();
        let full = s.triangle_count() as f32;
        let l1 = s.lods[0].indices.len() as f32 / 3.0;
        let l2 = s.lods[1].indices.len() as f32 / 3.0;
        assert!((0.15..0.4).contains(&(l1 / full)), "level 1 keeps {l1} of {full}");
        assert!((0.03..0.12).contains(&(l2 / full)), "level 2 keeps {l2} of {full}");
        assert_eq!(s.lods[0].ranges.len(), s.chunks.len());
    }

    #[test]
    fn representatives_are_vertices_of_their_own_cube() {
        let verts: Vec<_> = [[0.1, 0.0, 0.1], [0.9, 0.0, 0.9], [0.5, 0.0, 0.5], [1.5, 0.0, 0.5]]
            .map(vertex)
            .to_vec();
        let reps = cluster_representatives(&verts, 1.0);
        // The first three share the cube [0,1)^3; (0.5, 0, 0.5) is nearest their mean.
        assert_eq!(reps, vec![2, 2, 2, 3]);
    }

    #[test]
    fn collapsed_and_duplicate_triangles_are_dropped_and_winding_kept() {
        let reps = vec![0, 0, 2, 3, 4];
        let mut out = Vec::new();
        // (0,1,2) collapses; (2,3,4) stays; (3,4,2) is the same triangle; (2,4,3) is its back face.
        simplify(&[0, 1, 2, 2, 3, 4, 3, 4, 2, 2, 4, 3], &reps, &mut out);
        assert_eq!(out, vec![2, 3, 4, 2, 4, 3]);
    }

    #[test]
    fn degenerate_input_gives_the_identity() {
        let verts = vec![vertex([0.0; 3]); 3];
        assert_eq!(mean_edge_length(&verts, &[]), 0.0);
        assert_eq!(cluster_representatives(&verts, 0.0), vec![0, 1, 2]);
        assert_eq!(cluster_representatives(&verts, f32::NAN), vec![0, 1, 2]);
    }
}
