//! Water planes carried by a scene file: a mesh whose name starts with
//! `water` (as Blender scenes and game assets carry theirs) becomes a body,
//! its level the mean height of its vertices, its shape its outline.

use crate::bodies::shape::{WaterBody, WaterShape, signed_area};
use glam::{Vec2, Vec3};
use std::collections::HashMap;

/// Whether a mesh or node of this name is a water plane.
pub fn is_water_name(name: &str) -> bool {
    name.trim().to_lowercase().starts_with("water")
}

/// The body a water mesh stands for (`positions` in world space, `tris`
/// indexing them), or why it cannot be one.
pub fn body_from_mesh(name: &str, positions: &[Vec3], tris: &[[u32; 3]]) -> Result<WaterBody, String> {
    if tris.is_empty() {
        return Err("has no triangles".into());
    }
    // Weld vertices at one position (files split them at seams).
    let scale = positions
        .iter()
        .fold(0.0f32, |m, p| m.max(p.abs().max_element()))
        .max(1.0);
    let key = |p: Vec3| ((p.x / scale * 1e6).round() as i64, (p.z / scale * 1e6).round() as i64);
    let mut welded: HashMap<(i64, i64), u32> = HashMap::new();
    let mut points: Vec<Vec2> = Vec::new();
    let mut ids = vec![0u32; positions.len()];
    let mut used = vec![false; positions.len()];
    for t in tris {
        for &i in t {
            used[i as usize] = true;
        }
    }
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (i, &p) in positions.iter().enumerate() {
        if !used[i] {
            continue;
        }
        sum += f64::from(p.y);
        n += 1;
        ids[i] = *welded.entry(key(p)).or_insert_with(|| {
            points.push(Vec2::new(p.x, p.z));
            points.len() as u32 - 1
        });
    }
    let level = (sum / n.max(1) as f64) as f32;
    // Edges used by one triangle are the outline; kept in the triangle's direction.
    let mut count: HashMap<(u32, u32), (u32, u32, u32)> = HashMap::new();
    for t in tris {
        let t = t.map(|i| ids[i as usize]);
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a == b {
                continue;
            }
            let e = count.entry((a.min(b), a.max(b))).or_insert((a, b, 0));
            e.2 += 1;
        }
    }
    // In a fixed order, so the same file gives the same outline every time.
    let mut boundary: Vec<(u32, u32)> = count.values().filter(|e| e.2 == 1).map(|e| (e.0, e.1)).collect();
    boundary.sort_unstable();
    let mut next: HashMap<u32, u32> = HashMap::new();
    for (a, b) in boundary {
        if next.insert(a, b).is_some() {
            return Err("has an outline that touches itself at a corner (two loops meet there)".into());
        }
    }
    // Chain the outline's edges into loops; the largest is the outline
    // (holes, islands in the water, are not kept).
    let mut best: Vec<Vec2> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    for start in starts {
        if seen.contains(&start) {
            continue;
        }
        let mut ring = Vec::new();
        let mut at = start;
        let mut closed = false;
        while seen.insert(at) {
            ring.push(points[at as usize]);
            match next.get(&at) {
                Some(&b) => {
                    at = b;
                    closed = at == start;
                }
                None => break,
            }
        }
        // (An open chain, from edges wound against their neighbours, is no outline.)
        if closed && ring.len() >= 3 && signed_area(&ring).abs() > signed_area(&best).abs() {
            best = ring;
        }
    }
    let outline = drop_collinear(&best);
    if outline.len() < 3 {
        return Err("has no outline (it is closed, or flat on edge)".into());
    }
    let shape = match axis_rect(&outline) {
        Some(r) => WaterShape::Rect(r),
        None => WaterShape::Polygon(outline.iter().map(|p| p.to_array()).collect()),
    };
    let body = WaterBody::new(name, level, shape);
    body.validate().map_err(|e| format!("`{}` {}", e.field, e.problem))?;
    Ok(body)
}

/// The outline without points that lie on the line between their neighbours
/// (a subdivided plane's edge).
fn drop_collinear(ring: &[Vec2]) -> Vec<Vec2> {
    let n = ring.len();
    if n < 3 {
        return ring.to_vec();
    }
    let size = ring.iter().fold(0.0f32, |m, p| m.max(p.distance(ring[0]))).max(1e-6);
    (0..n)
        .filter(|&i| {
            let (a, p, b) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
            (b - a).perp_dot(p - a).abs() > 1e-6 * size * size
        })
        .map(|i| ring[i])
        .collect()
}

/// `[min x, min z, max x, max z]` when the outline is an axis-aligned rectangle.
fn axis_rect(ring: &[Vec2]) -> Option<[f32; 4]> {
    if ring.len() != 4 {
        return None;
    }
    let (lo, hi) = ring
        .iter()
        .fold((Vec2::splat(f32::MAX), Vec2::splat(f32::MIN)), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        });
    let tol = 1e-4 * (hi - lo).max_element();
    let on_corner = |p: &Vec2| {
        ((p.x - lo.x).abs() < tol || (p.x - hi.x).abs() < tol) && ((p.y - lo.y).abs() < tol || (p.y - hi.y).abs() < tol)
    };
    ring.iter().all(on_corner).then_some([lo.x, lo.y, hi.x, hi.y])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plane of `n` x `n` quads over `[x0, x1] x [z0, z1]` at height `y`.
    fn grid(x0: f32, z0: f32, x1: f32, z1: f32, y: f32, n: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut p = Vec::new();
        let mut t = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                p.push(Vec3::new(x0 + (x1 - x0) * u, y, z0 + (z1 - z0) * v));
            }
        }
        let id = |i: u32, j: u32| j * (n + 1) + i;
        for j in 0..n {
            for i in 0..n {
                t.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
            }
        }
        (p, t)
    }

    #[test]
    fn a_subdivided_plane_is_its_rectangle_at_its_height() {
        let (p, t) = grid(-10.0, -5.0, 30.0, 15.0, 2.5, 6);
        let b = body_from_mesh("Water.001", &p, &t).unwrap();
        assert_eq!(b.level, 2.5);
        assert_eq!(b.shape, WaterShape::Rect([-10.0, -5.0, 30.0, 15.0]));
        assert!(is_water_name("WaterPlane") && is_water_name(" water_pond") && !is_water_name("Rock"));
    }

    #[test]
    fn an_l_shaped_plane_is_a_polygon_and_split_vertices_are_welded() {
        // Three quads of an L, each with its own copy of the shared vertices.
        let quad = |x0: f32, z0: f32, x1: f32, z1: f32, base: u32| {
            (
                vec![
                    Vec3::new(x0, 1.0, z0),
                    Vec3::new(x0, 1.0, z1),
                    Vec3::new(x1, 1.0, z1),
                    Vec3::new(x1, 1.0, z0),
                ],
                vec![[base, base + 1, base + 2], [base, base + 2, base + 3]],
            )
        };
        let (mut p, mut t) = quad(0.0, 0.0, 1.0, 1.0, 0);
        for (k, (x0, z0, x1, z1)) in [(1.0, 0.0, 4.0, 1.0), (0.0, 1.0, 1.0, 4.0)].into_iter().enumerate() {
            let (p2, t2) = quad(x0, z0, x1, z1, 4 * (k as u32 + 1));
            p.extend(p2);
            t.extend(t2);
        }
        let b = body_from_mesh("water", &p, &t).unwrap();
        let WaterShape::Polygon(points) = &b.shape else {
            panic!("{:?}", b.shape)
        };
        assert_eq!(points.len(), 6, "{points:?}");
        assert!(b.contains(0.5, 3.0) && b.contains(3.0, 0.5) && !b.contains(3.0, 3.0));
    }

    #[test]
    fn a_closed_mesh_is_refused() {
        // A tetrahedron: every edge is shared.
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Z, Vec3::Y];
        let t = vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 3, 0]];
        assert!(body_from_mesh("water", &p, &t).unwrap_err().contains("no outline"));
    }
}
