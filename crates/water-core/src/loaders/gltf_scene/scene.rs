//! The [`Scene`]: placed primitives transformed, coloured and chunked; water meshes become bodies.

use super::materials::MaterialInputs;
use super::nodes::normal_matrix;
use super::primitives::Primitive;
use super::{Loader, MAX_TRIANGLES};
use crate::bodies::shape::WaterBody;
use crate::error::SceneError;
use crate::gpu::gpu_types::GpuVertex;
use crate::loaders::obj::MAX_VERTICES;
use crate::mesh::scene::{Aabb, Chunk, Scene, TRIANGLES_PER_CHUNK, split_spatially};
use glam::{Mat3, Mat4, Vec3};
use std::collections::HashMap;

/// Linear 0..1 to the sRGB curve.
fn linear_to_srgb(c: f32) -> f32 {
    let c = if c.is_finite() { c.clamp(0.0, 1.0) } else { 1.0 };
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

impl Loader<'_> {
    pub(super) fn build(&mut self) -> Result<Scene, SceneError> {
        let instances = self.instances()?;
        self.check_totals(&instances)?;

        let (materials, inputs) = self.materials();
        let meshes = self.read_meshes(&instances, &inputs)?;

        let mut vertices: Vec<GpuVertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut chunks = Vec::new();
        let mut non_finite = 0usize;
        let mut water_bodies = Vec::new();
        for (mesh, world, node) in &instances {
            let normal_from_local = normal_matrix(world);
            let mirrored = world.determinant() < 0.0;
            if let Some(body) = self.water_body(*mesh, world, *node, &meshes[mesh]) {
                water_bodies.push(body);
                continue;
            }
            for prim in &meshes[mesh] {
                let positions: Vec<Vec3> = prim.positions.iter().map(|&p| world.transform_point3(p)).collect();
                let valid = |i: u32| {
                    let p = positions[i as usize];
                    p.is_finite() && p.abs().max_element() < 1e12
                };
                let mut tris = Vec::with_capacity(prim.triangles.len());
                for &[a, b, c] in &prim.triangles {
                    if !(valid(a) && valid(b) && valid(c)) {
                        non_finite += 1;
                        continue;
                    }
                    let t = if mirrored { [a, c, b] } else { [a, b, c] };
                    let [pa, pb, pc] = t.map(|i| positions[i as usize]);
                    let area = (pb - pa).cross(pc - pa).length_squared();
                    // Degenerate triangles (strip restarts) are dropped quietly.
                    if area.is_finite() && area > 0.0 {
                        tris.push(t);
                    }
                }
                if tris.is_empty() {
                    continue;
                }
                let normals = placed_normals(prim, &positions, &tris, normal_from_local);
                let factor = inputs[prim.material as usize].factor;
                let base = vertices.len() as u32;
                for (i, &p) in positions.iter().enumerate() {
                    let linear = prim.colors.as_ref().map_or(Vec3::ONE, |c| c[i]) * factor;
                    let srgb = linear.to_array().map(linear_to_srgb);
                    vertices.push(GpuVertex {
                        position: if valid(i as u32) { p.to_array() } else { [0.0; 3] },
                        normal: GpuVertex::pack_normal(normals[i]),
                        color: GpuVertex::pack_color(srgb),
                        uv: prim.uvs.as_ref().map_or([0.0, 0.0], |u| u[i]),
                    });
                }
                for group in split_spatially(|i| positions[i as usize], &tris, TRIANGLES_PER_CHUNK) {
                    let first = indices.len() as u32;
                    for t in &group {
                        indices.extend(t.iter().map(|&i| base + i));
                    }
                    chunks.push(Chunk {
                        first_index: first,
                        index_count: indices.len() as u32 - first,
                        bounds: Aabb::EMPTY,
                        material: prim.material,
                    });
                }
            }
        }
        if non_finite > 0 {
            self.warn(format!(
                "skipped {non_finite} triangles with non-finite or huge positions"
            ));
        }
        if indices.is_empty() {
            return Err(SceneError::NoTriangles {
                path: self.shown.to_string(),
            });
        }
        for w in &self.warnings {
            log::warn!("{w}");
        }
        let mut scene = Scene::from_parts(vertices, indices, chunks, materials);
        scene.warnings = std::mem::take(&mut self.warnings);
        scene.water_bodies = water_bodies;
        Ok(scene)
    }

    /// Sizes first, from the counts alone: nothing is allocated for a
    /// count until it is known to fit the limits.
    fn check_totals(&self, instances: &[(usize, Mat4, usize)]) -> Result<(), SceneError> {
        let root = self.root;
        let (mut vertex_total, mut triangle_total) = (0u64, 0u64);
        for &(mesh, _, _) in instances {
            for p in &root.meshes[mesh].primitives {
                if let Some((v, t)) = self.primitive_size(p) {
                    vertex_total = vertex_total.saturating_add(v);
                    triangle_total = triangle_total.saturating_add(t);
                }
            }
        }
        if vertex_total > MAX_VERTICES as u64 {
            return Err(SceneError::TooLarge {
                path: self.shown.to_string(),
                count: vertex_total.min(usize::MAX as u64) as usize,
                limit: MAX_VERTICES,
            });
        }
        if triangle_total > MAX_TRIANGLES as u64 {
            return Err(SceneError::TooManyTriangles {
                path: self.shown.to_string(),
                count: triangle_total.min(usize::MAX as u64) as usize,
                limit: MAX_TRIANGLES,
            });
        }
        Ok(())
    }

    /// The primitives of every placed mesh. Each mesh is read once however
    /// many nodes place it.
    fn read_meshes(
        &mut self,
        instances: &[(usize, Mat4, usize)],
        inputs: &[MaterialInputs],
    ) -> Result<HashMap<usize, Vec<Primitive>>, SceneError> {
        let root = self.root;
        let mut meshes: HashMap<usize, Vec<Primitive>> = HashMap::new();
        for &(mesh, _, _) in instances {
            if meshes.contains_key(&mesh) {
                continue;
            }
            let mut prims = Vec::new();
            for index in 0..root.meshes[mesh].primitives.len() {
                if let Some(p) = self.primitive(mesh, index, inputs)? {
                    prims.push(p);
                }
            }
            meshes.insert(mesh, prims);
        }
        Ok(meshes)
    }

    /// A node or mesh named `water*`: a body of water, not ground. `None`
    /// where neither is so named, or (with a warning) where the mesh is no
    /// body of water and is drawn as ground.
    fn water_body(&mut self, mesh: usize, world: &Mat4, node: usize, prims: &[Primitive]) -> Option<WaterBody> {
        let root = self.root;
        let names = [root.nodes[node].name.as_deref(), root.meshes[mesh].name.as_deref()];
        let water_name = names
            .into_iter()
            .flatten()
            .find(|n| crate::bodies::from_mesh::is_water_name(n));
        let name = water_name?;
        let (mut positions, mut tris) = (Vec::new(), Vec::new());
        for prim in prims {
            let base = positions.len() as u32;
            positions.extend(prim.positions.iter().map(|&p| world.transform_point3(p)));
            tris.extend(prim.triangles.iter().map(|t| t.map(|i| base + i)));
        }
        tris.retain(|t: &[u32; 3]| t.iter().all(|&i| positions[i as usize].is_finite()));
        match crate::bodies::from_mesh::body_from_mesh(name, &positions, &tris) {
            Ok(body) => Some(body),
            Err(why) => {
                self.warn(format!(
                    "node {node} (`{name}`) is named as water but {why}; drawn as ground"
                ));
                None
            }
        }
    }
}

/// A placed primitive's normals: its own through `normal_from_local`, else
/// area-weighted face normals from the winding as drawn (`tris`).
fn placed_normals(prim: &Primitive, positions: &[Vec3], tris: &[[u32; 3]], normal_from_local: Mat3) -> Vec<Vec3> {
    match &prim.normals {
        Some(n) => n
            .iter()
            .map(|&n| (normal_from_local * n).normalize_or(Vec3::Y))
            .collect(),
        None => {
            // Area-weighted face normals, from the winding as drawn.
            let mut sum = vec![Vec3::ZERO; positions.len()];
            for t in tris {
                let [pa, pb, pc] = t.map(|i| positions[i as usize]);
                let n = (pb - pa).cross(pc - pa);
                for &i in t {
                    sum[i as usize] += n;
                }
            }
            sum.into_iter().map(|n| n.normalize_or(Vec3::Y)).collect()
        }
    }
}
