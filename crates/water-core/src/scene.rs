//! A scene: one indexed mesh split into chunks with bounds, and its materials.

use crate::camera::Camera;
use crate::gpu_types::GpuVertex;
use glam::Vec3;

/// Axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }

    /// The empty box: `include` of any point gives that point.
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    pub fn include(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb::new(self.min.min(other.min), self.max.max(other.max))
    }

    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }
}

/// A contiguous range of the index buffer drawn with one material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chunk {
    pub first_index: u32,
    pub index_count: u32,
    pub bounds: Aabb,
    /// Index into [`Scene::materials`].
    pub material: u32,
}

/// A material: an optional diffuse texture (sRGB), multiplied by the vertex colour.
#[derive(Clone, Debug, Default)]
pub struct Material {
    pub name: String,
    pub texture: Option<image::RgbaImage>,
}

/// Triangles ready for the GPU.
#[derive(Clone, Debug)]
pub struct Scene {
    pub vertices: Vec<GpuVertex>,
    pub indices: Vec<u32>,
    pub chunks: Vec<Chunk>,
    /// Material 0 is always the untextured one.
    pub materials: Vec<Material>,
    pub bounds: Aabb,
    /// A camera the scene was made to be seen from, if any.
    pub camera: Option<Camera>,
    /// A water height the scene was made for, if any.
    pub water_height: Option<f32>,
    /// What was skipped or replaced while loading (a missing texture, bad faces).
    pub warnings: Vec<String>,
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
        Scene {
            vertices,
            indices,
            chunks,
            materials,
            bounds,
            camera: None,
            water_height: None,
            warnings: Vec::new(),
        }
    }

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

    /// The water quad's extent `(min x, min z, max x, max z)`: the bounds with a margin.
    pub fn water_extent(&self) -> [f32; 4] {
        let margin = self.bounds.size().max_element() * 0.05;
        [
            self.bounds.min.x - margin,
            self.bounds.min.z - margin,
            self.bounds.max.x + margin,
            self.bounds.max.z + margin,
        ]
    }
}
