//! The built-in scene: a seeded procedural terrain with hills around a lake
//! basin, an island, sandy shores and a lake bed, coloured by height and slope.

use crate::gpu::gpu_types::GpuVertex;
use crate::gpu::noise::fbm;
use crate::mesh::scene::{Aabb, Chunk, Material, Scene};
use crate::technique::camera::Camera;
use glam::{Vec2, Vec3};

/// Shape of the built-in terrain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerrainOptions {
    /// Seed of the noise that shapes the terrain (default 7).
    pub seed: u32,
    /// Side of the square terrain in metres.
    pub size: f32,
    /// Grid cells per side (triangles = 2 * cells²).
    pub cells: u32,
    /// Cells per side of one chunk.
    pub chunk_cells: u32,
}

impl Default for TerrainOptions {
    fn default() -> Self {
        Self {
            seed: 7,
            size: 240.0,
            cells: 160,
            chunk_cells: 20,
        }
    }
}

const LAKE_CENTER: Vec2 = Vec2::new(0.0, -12.0);
const LAKE_RADIUS: f32 = 68.0;

/// Terrain height at a point (water at 0): the built-in scene's ground with
/// `TerrainOptions::default().seed` (where to put a body or a floater on it).
pub fn terrain_height(x: f32, z: f32, seed: u32) -> f32 {
    let p = Vec2::new(x, z);
    let d = (p - LAKE_CENTER) / Vec2::new(LAKE_RADIUS * 1.25, LAKE_RADIUS);
    // A wobbly shoreline.
    let wobble = 0.22 * fbm(x * 0.02, z * 0.02, seed ^ 0x51, 3, 0);
    let r = d.length() + wobble;
    let detail = fbm(x * 0.045, z * 0.045, seed, 5, 0);
    let basin = -7.5 * (1.0 - smoothstep(0.15, 1.0, r));
    let hills = (fbm(x * 0.012, z * 0.012, seed ^ 0x77, 4, 0) * 0.5 + 0.6) * 26.0 * smoothstep(0.85, 1.9, r);
    // A ridge of higher hills behind the lake (towards -z).
    let ridge = 22.0 * smoothstep(-40.0, -110.0, z) * (0.6 + 0.4 * fbm(x * 0.02, 3.0, seed ^ 0x99, 3, 0));
    // A small island.
    let island_d = (p - Vec2::new(22.0, -22.0)).length() / 11.0;
    let island = 10.0 * (1.0 - smoothstep(0.0, 1.0, island_d)).powf(1.5);
    1.2 + basin + hills + ridge + island + detail * (1.2 + 2.5 * smoothstep(0.7, 1.6, r))
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn mix3(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    let t = t.clamp(0.0, 1.0);
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ]
}

/// sRGB colour by height and slope (normal.y): lake bed, sand, grass, rock.
pub fn terrain_color(height: f32, normal_y: f32, variation: f32) -> [f32; 3] {
    const LAKE_BED: [f32; 3] = [0.42, 0.40, 0.30];
    const DEEP_BED: [f32; 3] = [0.30, 0.33, 0.26];
    const SAND: [f32; 3] = [0.82, 0.75, 0.56];
    const GRASS: [f32; 3] = [0.30, 0.52, 0.16];
    const GRASS_DRY: [f32; 3] = [0.50, 0.55, 0.28];
    const ROCK: [f32; 3] = [0.50, 0.47, 0.44];
    let bed = mix3(LAKE_BED, DEEP_BED, -height / 6.0);
    let grass = mix3(GRASS, GRASS_DRY, variation * 0.5 + 0.5);
    let mut c = mix3(bed, SAND, smoothstep(-1.6, -0.4, height));
    c = mix3(c, grass, smoothstep(0.9, 1.8, height));
    mix3(c, ROCK, smoothstep(0.85, 0.7, normal_y) * smoothstep(0.0, 1.5, height))
}

/// The built-in scene: no files needed.
pub fn builtin_scene() -> Scene {
    terrain_scene(&TerrainOptions::default())
}

/// A terrain scene with the given options.
pub fn terrain_scene(opt: &TerrainOptions) -> Scene {
    let n = opt.cells.max(2);
    let side = n + 1;
    let step = opt.size / n as f32;
    let half = opt.size * 0.5;
    let pos = |i: u32, j: u32| -> Vec3 {
        let x = -half + i as f32 * step;
        let z = -half + j as f32 * step;
        Vec3::new(x, terrain_height(x, z, opt.seed), z)
    };
    let mut vertices = Vec::with_capacity((side * side) as usize);
    for j in 0..side {
        for i in 0..side {
            let p = pos(i, j);
            // Central differences for the normal.
            let e = step;
            let hx = terrain_height(p.x + e, p.z, opt.seed) - terrain_height(p.x - e, p.z, opt.seed);
            let hz = terrain_height(p.x, p.z + e, opt.seed) - terrain_height(p.x, p.z - e, opt.seed);
            let normal = Vec3::new(-hx, 2.0 * e, -hz).normalize();
            let variation = fbm(p.x * 0.08, p.z * 0.08, opt.seed ^ 0x33, 3, 0);
            let mut color = terrain_color(p.y, normal.y, variation);
            let jitter = 1.0 + 0.06 * fbm(p.x * 0.5, p.z * 0.5, opt.seed ^ 0x12, 2, 0);
            color = color.map(|c| c * jitter);
            vertices.push(GpuVertex {
                position: p.to_array(),
                normal: GpuVertex::pack_normal(normal),
                color: GpuVertex::pack_color(color),
                uv: [0.0, 0.0],
            });
        }
    }
    let cc = opt.chunk_cells.clamp(1, n);
    let mut indices = Vec::with_capacity((n * n * 6) as usize);
    let mut chunks = Vec::new();
    let mut cj = 0;
    while cj < n {
        let mut ci = 0;
        while ci < n {
            let first = indices.len() as u32;
            for j in cj..(cj + cc).min(n) {
                for i in ci..(ci + cc).min(n) {
                    let a = j * side + i;
                    let b = a + 1;
                    let c = a + side;
                    let d = c + 1;
                    indices.extend_from_slice(&[a, c, b, b, c, d]);
                }
            }
            chunks.push(Chunk {
                first_index: first,
                index_count: indices.len() as u32 - first,
                bounds: Aabb::EMPTY,
                material: 0,
            });
            ci += cc;
        }
        cj += cc;
    }
    let mut scene = Scene::from_parts(vertices, indices, chunks, vec![Material::default()]);
    scene.camera = Some(Camera {
        eye: Vec3::new(-4.0, 9.0, 46.0),
        target: Vec3::new(6.0, 1.5, -60.0),
        fov_y_degrees: 55.0,
        near: 0.2,
        far: 1000.0,
    });
    scene.water_height = Some(0.0);
    // The lake is ringed by hills: its water ends with the terrain.
    scene.auto_water_extent = crate::technique::params::WaterExtent::Scene;
    scene
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_terrain_has_relief_above_and_below_water() {
        let s = builtin_scene();
        assert!(s.triangle_count() >= 35_000);
        assert!(s.bounds.min.y < -3.0, "lake bed {}", s.bounds.min.y);
        assert!(s.bounds.max.y > 15.0, "hills {}", s.bounds.max.y);
        let below = s.chunks.iter().filter(|c| c.bounds.min.y < 0.0).count();
        let above_only = s.chunks.iter().filter(|c| c.bounds.min.y > 0.0).count();
        assert!(below > 0 && above_only > 0 && s.chunks.len() > 16);
        // The chunks cover every triangle once.
        let total: u32 = s.chunks.iter().map(|c| c.index_count).sum();
        assert_eq!(total as usize, s.indices.len());
    }

    #[test]
    fn terrain_is_seeded() {
        assert_eq!(terrain_height(10.0, 5.0, 1), terrain_height(10.0, 5.0, 1));
        assert_ne!(terrain_height(10.0, 5.0, 1), terrain_height(10.0, 5.0, 2));
    }
}
