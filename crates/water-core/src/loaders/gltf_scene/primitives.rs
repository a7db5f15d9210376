//! Mesh primitives read in their mesh's own space as triangle lists.

use super::Loader;
use super::accessors::{to_f32, to_u32};
use super::materials::MaterialInputs;
use crate::error::SceneError;
use glam::Vec3;
use gltf::json;
use json::accessor::Type;
use json::mesh::{Mode, Semantic};
use json::validation::Checked;

/// One primitive read in its mesh's own space, before any node places it.
pub(super) struct Primitive {
    pub(super) positions: Vec<Vec3>,
    pub(super) normals: Option<Vec<Vec3>>,
    pub(super) uvs: Option<Vec<[f32; 2]>>,
    /// Linear RGB, 0..1.
    pub(super) colors: Option<Vec<Vec3>>,
    /// In the file's winding, indices in range.
    pub(super) triangles: Vec<[u32; 3]>,
    /// Index into the scene's materials.
    pub(super) material: u32,
}

fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

impl Loader<'_> {
    /// Whether a primitive is drawn (a triangle mode with positions), and
    /// how many vertices and at most how many triangles it adds.
    pub(super) fn primitive_size(&self, p: &json::mesh::Primitive) -> Option<(u64, u64)> {
        let triangles = matches!(
            p.mode,
            Checked::Valid(Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan)
        );
        let vertices = self.accessor_count(p.attributes.get(&Checked::Valid(Semantic::Positions))?.value())?;
        let n = match p.indices {
            Some(i) => self.accessor_count(i.value()).unwrap_or(0),
            None => vertices,
        };
        let tris = match p.mode {
            Checked::Valid(Mode::Triangles) => n / 3,
            _ => n.saturating_sub(2),
        };
        triangles.then_some((vertices, tris))
    }

    /// Reads one primitive in its mesh's space; `None` (with a warning)
    /// where it is not drawn.
    pub(super) fn primitive(
        &mut self,
        mesh: usize,
        index: usize,
        inputs: &[MaterialInputs],
    ) -> Result<Option<Primitive>, SceneError> {
        let root = self.root;
        let p = &root.meshes[mesh].primitives[index];
        let label = format!("{} primitive {index}", self.mesh_label(mesh));
        let mode = match p.mode {
            Checked::Valid(m @ (Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan)) => m,
            Checked::Valid(other) => {
                self.warn(format!(
                    "{label}: {} are not drawn (only triangles); skipped",
                    mode_name(other)
                ));
                return Ok(None);
            }
            Checked::Invalid => {
                self.warn(format!("{label}: unknown mode; skipped"));
                return Ok(None);
            }
        };
        let Some(position) = p.attributes.get(&Checked::Valid(Semantic::Positions)) else {
            self.warn(format!("{label}: no POSITION attribute; skipped"));
            return Ok(None);
        };
        let (pos, _) = self.read_floats(position.value(), &format!("POSITION of {label}"), &[Type::Vec3])?;
        let positions: Vec<Vec3> = pos.chunks_exact(3).map(Vec3::from_slice).collect();
        let count = positions.len();

        let material = self.primitive_material(p, &label, inputs);
        let MaterialInputs {
            tex_coord,
            uv_transform,
            ..
        } = inputs[material as usize];

        let normals = match self.attribute(p, &label, count, Semantic::Normals, "NORMAL".into()) {
            Some(a) => Some(self.read_normals(a, &label)?),
            None => None,
        };
        let uv_name = format!("TEXCOORD_{tex_coord}");
        let uvs = match self.attribute(p, &label, count, Semantic::TexCoords(tex_coord), uv_name.clone()) {
            Some(a) => Some(self.read_uvs(a, &uv_name, &label, uv_transform)?),
            None => None,
        };
        let colors = match self.attribute(p, &label, count, Semantic::Colors(0), "COLOR_0".into()) {
            Some(a) => Some(self.read_colors(a, &label)?),
            None => None,
        };

        let triangles = self.triangles(p, &label, mode, count)?;
        Ok(Some(Primitive {
            positions,
            normals,
            uvs,
            colors,
            triangles,
            material,
        }))
    }

    /// The primitive's material as an index into our materials (0, the
    /// default, where it names none or one that does not exist).
    fn primitive_material(&mut self, p: &json::mesh::Primitive, label: &str, inputs: &[MaterialInputs]) -> u32 {
        match p.material {
            Some(m) if m.value() + 1 < inputs.len() => m.value() as u32 + 1,
            Some(m) => {
                self.warn(format!(
                    "{label}: material {} does not exist; the default is used",
                    m.value()
                ));
                0
            }
            None => 0,
        }
    }

    /// An optional attribute's accessor; one whose count differs from
    /// POSITION's (`count`) is left out.
    fn attribute(
        &mut self,
        p: &json::mesh::Primitive,
        label: &str,
        count: usize,
        semantic: Semantic,
        name: String,
    ) -> Option<usize> {
        let a = p.attributes.get(&Checked::Valid(semantic))?.value();
        match self.accessor_count(a) {
            Some(c) if c == count as u64 => Some(a),
            Some(c) => {
                self.warn(format!(
                    "{label}: {name} has {c} elements but POSITION has {count}; ignored"
                ));
                None
            }
            None => Some(a), // read_accessor names the missing accessor
        }
    }

    /// The NORMAL attribute from accessor `a`.
    fn read_normals(&mut self, a: usize, label: &str) -> Result<Vec<Vec3>, SceneError> {
        let (v, _) = self.read_floats(a, &format!("NORMAL of {label}"), &[Type::Vec3])?;
        Ok(v.chunks_exact(3).map(Vec3::from_slice).collect())
    }

    /// The `TEXCOORD_n` attribute (`uv_name`) from accessor `a`, through the
    /// material's texture transform; non-finite coordinates read as (0, 0).
    fn read_uvs(
        &mut self,
        a: usize,
        uv_name: &str,
        label: &str,
        uv_transform: Option<[[f32; 3]; 2]>,
    ) -> Result<Vec<[f32; 2]>, SceneError> {
        let (v, _) = self.read_floats(a, &format!("{uv_name} of {label}"), &[Type::Vec2])?;
        Ok(v.chunks_exact(2)
            .map(|c| {
                let uv = if c[0].is_finite() && c[1].is_finite() {
                    [c[0], c[1]]
                } else {
                    [0.0, 0.0]
                };
                match uv_transform {
                    Some([a, b]) => [a[0] * uv[0] + a[1] * uv[1] + a[2], b[0] * uv[0] + b[1] * uv[1] + b[2]]
                        .map(|v| if v.is_finite() { v } else { 0.0 }),
                    None => uv,
                }
            })
            .collect())
    }

    /// The COLOR_0 attribute from accessor `a` as linear RGB, 0..1.
    fn read_colors(&mut self, a: usize, label: &str) -> Result<Vec<Vec3>, SceneError> {
        // Integer colours are normalised whatever the flag says (glTF allows no other kind).
        let (v, n) = self.read_accessor(
            a,
            &format!("COLOR_0 of {label}"),
            &[Type::Vec3, Type::Vec4],
            false,
            |c, _, b| to_f32(c, true, b),
        )?;
        Ok(v.chunks_exact(n)
            .map(|c| {
                let rgb = Vec3::new(c[0], c[1], c[2]);
                if rgb.is_finite() {
                    rgb.clamp(Vec3::ZERO, Vec3::ONE)
                } else {
                    Vec3::ONE
                }
            })
            .collect())
    }

    /// The primitive's triangles (its indices, else its vertices in order,
    /// as a list, strip or fan), in the file's winding; those with an index
    /// past POSITION's `count` vertices are skipped with a warning.
    fn triangles(
        &mut self,
        p: &json::mesh::Primitive,
        label: &str,
        mode: Mode,
        count: usize,
    ) -> Result<Vec<[u32; 3]>, SceneError> {
        let indices: Vec<u32> = match p.indices {
            Some(i) => {
                self.read_accessor(i.value(), &format!("indices of {label}"), &[Type::Scalar], true, to_u32)?
                    .0
            }
            None => (0..count as u32).collect(),
        };
        let n = indices.len();
        let tri = |k: usize| -> [u32; 3] {
            match mode {
                Mode::TriangleStrip => {
                    // glTF: {v_i, v_(i+(1+i%2)), v_(i+(2-i%2))} keeps every triangle's winding.
                    [indices[k], indices[k + 1 + k % 2], indices[k + 2 - k % 2]]
                }
                Mode::TriangleFan => [indices[k + 1], indices[k + 2], indices[0]],
                _ => [indices[3 * k], indices[3 * k + 1], indices[3 * k + 2]],
            }
        };
        let total = match mode {
            Mode::Triangles => n / 3,
            _ => n.saturating_sub(2),
        };
        let mut triangles = Vec::with_capacity(total);
        let mut out_of_range = 0usize;
        for k in 0..total {
            let t = tri(k);
            if t.iter().any(|&i| i as usize >= count) {
                out_of_range += 1;
            } else {
                triangles.push(t);
            }
        }
        if out_of_range > 0 {
            self.warn(format!(
                "{label}: skipped {out_of_range} triangles with an index out of range (POSITION has {count})"
            ));
        }
        Ok(triangles)
    }
}
