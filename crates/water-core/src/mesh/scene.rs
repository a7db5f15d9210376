//! A scene: one indexed mesh split into chunks with bounds, and its materials.

use crate::gpu::gpu_types::GpuVertex;
use crate::mesh::lod::{self, Lods};
use crate::technique::camera::Camera;
use crate::technique::params::WaterExtent;
use glam::Vec3;

pub(crate) use crate::technique::bounds::Aabb;

/// Triangles per chunk that [`split_spatially`] aims for.
pub const TRIANGLES_PER_CHUNK: usize = 4096;

/// Splits triangles into groups by where their centroids fall on a square
/// grid over their XZ extent, about `target` triangles per group (at most
/// 32 x 32 groups), so culling can skip what a pass cannot see. Empty
/// groups are left out; the order within a group is kept.
pub fn split_spatially(position: impl Fn(u32) -> Vec3, tris: &[[u32; 3]], target: usize) -> Vec<Vec<[u32; 3]>> {
    let centroid = |t: &[u32; 3]| (position(t[0]) + position(t[1]) + position(t[2])) / 3.0;
    let cells = ((tris.len() as f64 / target.max(1) as f64).sqrt().ceil() as usize).clamp(1, 32);
    if cells == 1 {
        return vec![tris.to_vec()];
    }
    let mut bounds = Aabb::EMPTY;
    for t in tris {
        bounds.include(centroid(t));
    }
    let size = bounds.size().max(Vec3::splat(1e-6));
    let cell_of = |p: Vec3| {
        let f = |v: f32, lo: f32, len: f32| (((v - lo) / len * cells as f32) as usize).min(cells - 1);
        f(p.z, bounds.min.z, size.z) * cells + f(p.x, bounds.min.x, size.x)
    };
    let mut groups = vec![Vec::new(); cells * cells];
    for t in tris {
        groups[cell_of(centroid(t))].push(*t);
    }
    groups.retain(|g| !g.is_empty());
    groups
}

/// A contiguous range of the index buffer drawn with one material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chunk {
    /// First index of the range, counted in indices (not bytes) into
    /// [`Scene::indices`].
    pub first_index: u32,
    /// Indices in the range: three per triangle.
    pub index_count: u32,
    /// Bounds of the range's vertices, world space (set by [`Scene::from_parts`]).
    pub bounds: Aabb,
    /// Index into [`Scene::materials`].
    pub material: u32,
}

/// How a texture is sampled outside 0..1 along one axis (glTF's sampler
/// `wrapS` / `wrapT`; OBJ textures repeat).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum WrapMode {
    /// The texture tiles (`REPEAT`, glTF's default).
    #[default]
    Repeat,
    /// The edge texel continues (`CLAMP_TO_EDGE`).
    ClampToEdge,
    /// The texture tiles, every other copy mirrored (`MIRRORED_REPEAT`).
    MirrorRepeat,
}

/// A material: an optional diffuse texture (sRGB), multiplied by the vertex colour.
#[derive(Clone, Debug, Default)]
pub struct Material {
    /// The name the file gives it (OBJ `newmtl`; glTF `name`, else `material N`).
    pub name: String,
    /// The diffuse texture, sRGB RGBA8; `None`: the vertex colour alone.
    pub texture: Option<image::RgbaImage>,
    /// How [`Material::texture`] wraps along u and v (the mesh scene's sampler follows it).
    pub wrap: [WrapMode; 2],
}

/// Triangles ready for the GPU.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Every vertex of the mesh, world space.
    pub vertices: Vec<GpuVertex>,
    /// Triangle list: three indices into [`Scene::vertices`] per triangle.
    pub indices: Vec<u32>,
    /// The ranges of [`Scene::indices`] drawn, culled and simplified one by one.
    pub chunks: Vec<Chunk>,
    /// Material 0 is always the untextured one.
    pub materials: Vec<Material>,
    /// Bounds of every chunk, world space.
    pub bounds: Aabb,
    /// A camera the scene was made to be seen from, if any.
    pub camera: Option<Camera>,
    /// A water height the scene was made for, if any.
    pub water_height: Option<f32>,
    /// What `water_extent: "auto"` means for this scene: open water to the
    /// horizon for a model (the default), the scene's bounds for a terrain
    /// made around a lake (the built-in one).
    pub auto_water_extent: WaterExtent,
    /// What was skipped or replaced while loading (a missing texture, bad faces).
    pub warnings: Vec<String>,
    /// The scene's own bodies of water: its meshes named `water*`, which are
    /// not drawn as ground ([`crate::low_level::WaterBodies`]). A scene with bodies of
    /// its own has no other water.
    pub water_bodies: Vec<crate::bodies::shape::WaterBody>,
    /// Coarser meshes of every chunk for the offscreen passes, with their
    /// errors (see the `lod` module); filled by [`Scene::from_parts`] and [`Scene::rebuild_lods`].
    pub lods: Lods,
}

impl Scene {
    /// Builds a scene from per-chunk triangle lists, computing bounds.
    pub fn from_parts(
        vertices: Vec<GpuVertex>,
        indices: Vec<u32>,
        mut chunks: Vec<Chunk>,
        materials: Vec<Material>,
    ) -> Scene {
        let mut bounds = Aabb::EMPTY;
        for chunk in &mut chunks {
            let mut b = Aabb::EMPTY;
            let start = chunk.first_index as usize;
            let end = start + chunk.index_count as usize;
            for &i in indices.get(start..end).unwrap_or(&[]) {
                if let Some(v) = vertices.get(i as usize) {
                    b.include(Vec3::from(v.position));
                }
            }
            chunk.bounds = b;
            bounds = bounds.union(&b);
        }
        let materials = if materials.is_empty() {
            vec![Material::default()]
        } else {
            materials
        };
        let mut scene = Scene {
            vertices,
            indices,
            chunks,
            materials,
            bounds,
            camera: None,
            water_height: None,
            auto_water_extent: WaterExtent::Horizon,
            warnings: Vec::new(),
            water_bodies: Vec::new(),
            lods: Lods::default(),
        };
        scene.rebuild_lods();
        scene
    }

    /// Recomputes the coarser levels from the full mesh (after editing it).
    pub fn rebuild_lods(&mut self) {
        let ranges: Vec<(u32, u32)> = self.chunks.iter().map(|c| (c.first_index, c.index_count)).collect();
        self.lods = lod::build_levels(&self.vertices, &self.indices, &ranges);
    }

    /// Triangles of the full mesh (`indices.len() / 3`).
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The scene's own camera, or one that frames its bounds.
    pub fn default_camera(&self, fov_y_degrees: f32) -> Camera {
        self.camera
            .unwrap_or_else(|| Camera::framing(&self.bounds, fov_y_degrees))
    }

    /// The scene's own water height, or 40% up its bounding box.
    pub fn default_water_height(&self) -> f32 {
        self.water_height
            .unwrap_or(self.bounds.min.y + 0.4 * self.bounds.size().y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles per unit square of an n x n grid in XZ.
    fn grid(n: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let side = n + 1;
        let points = (0..side * side)
            .map(|k| Vec3::new((k % side) as f32, 0.0, (k / side) as f32))
            .collect();
        let mut tris = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let a = j * side + i;
                tris.push([a, a + side, a + 1]);
                tris.push([a + 1, a + side, a + side + 1]);
            }
        }
        (points, tris)
    }

    #[test]
    fn spatial_split_covers_every_triangle_once_in_compact_groups() {
        let (points, tris) = grid(128); // 32,768 triangles
        let groups = split_spatially(|i| points[i as usize], &tris, 2048);
        // ceil(sqrt(16)) = 4 cells a side.
        assert_eq!(groups.len(), 16);
        let mut all: Vec<[u32; 3]> = groups.concat();
        all.sort();
        let mut expected = tris.clone();
        expected.sort();
        assert_eq!(all, expected);
        for g in &groups {
            let mut b = Aabb::EMPTY;
            for t in g {
                for &i in t {
                    b.include(points[i as usize]);
                }
            }
            // A quarter of the 128-unit grid each way, plus the triangles straddling a border.
            assert!(b.size().x <= 33.0 && b.size().z <= 33.0, "group spans {:?}", b.size());
        }
    }

    #[test]
    fn small_meshes_stay_one_chunk() {
        let (points, tris) = grid(8);
        let groups = split_spatially(|i| points[i as usize], &tris, 4096);
        assert_eq!(groups, vec![tris]);
        assert!(
            split_spatially(|i| points[i as usize], &[], 4096)
                .iter()
                .all(|g| g.is_empty())
        );
    }
}
