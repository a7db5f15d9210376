//! OBJ scenes through tobj: triangulated, normals computed when absent,
//! colour from MTL `Kd`, `map_Kd`, vertex colours, else by height.

use crate::bodies::shape::WaterBody;
use crate::error::TextureError;
use crate::gpu::gpu_types::GpuVertex;
use crate::gpu::maps::decode_image;
use crate::loaders::resources::{FsResources, ResourceReader, sibling};
use crate::mesh::scene::{Aabb, Chunk, Material, Scene, TRIANGLES_PER_CHUNK, split_spatially};
use crate::mesh::terrain::terrain_color;
use glam::Vec3;
use std::path::Path;

pub use crate::error::SceneError;

/// Most vertices accepted from one file (keeps memory bounded).
pub const MAX_VERTICES: usize = 1 << 25;

/// How many problems of one kind are listed by line before they are counted.
const LISTED: usize = 3;

fn note(list: &mut Vec<String>, count: &mut usize, message: impl FnOnce() -> String) {
    if *count < LISTED {
        list.push(message());
    }
    *count += 1;
}

/// One pass over the OBJ text before tobj sees it: vertices must have three
/// coordinates (an error naming the line), and faces with fewer than three
/// vertices or with an index out of range (negative ones counted from the
/// end, as OBJ says) are dropped with a warning naming their lines. Also
/// bounds the vertex count before anything is allocated for it.
fn sanitize(text: &str, path: &str, warnings: &mut Vec<String>) -> Result<String, SceneError> {
    let parse_err = |line: usize, message: String| SceneError::Parse {
        path: path.to_string(),
        message: format!("line {line}: {message}"),
    };
    let (mut v, mut vt, mut vn) = (0i64, 0i64, 0i64);
    let mut out = String::with_capacity(text.len());
    let mut dropped = Vec::new();
    let mut dropped_count = 0usize;
    for (i, line) in text.lines().enumerate() {
        let number = i + 1;
        let mut words = line.split_whitespace();
        let keep = match words.next() {
            Some("v") => {
                let coords = words.take(3).filter(|w| w.parse::<f32>().is_ok()).count();
                if coords < 3 {
                    return Err(parse_err(
                        number,
                        format!("vertex needs 3 coordinates: `{}`", line.trim()),
                    ));
                }
                v += 1;
                if v as usize > MAX_VERTICES {
                    return Err(SceneError::TooLarge {
                        path: path.to_string(),
                        count: v as usize,
                        limit: MAX_VERTICES,
                    });
                }
                true
            }
            Some("vt") => {
                vt += 1;
                true
            }
            Some("vn") => {
                vn += 1;
                true
            }
            Some("f") => {
                let refs: Vec<&str> = words.collect();
                let resolve = |s: &str, count: i64| -> bool {
                    match s.parse::<i64>() {
                        Ok(i) if i > 0 => i <= count,
                        Ok(i) if i < 0 => -i <= count,
                        _ => false,
                    }
                };
                let valid = |r: &&str| {
                    let mut parts = r.split('/');
                    let pos = parts.next().is_some_and(|p| resolve(p, v));
                    let tex = parts.next().is_none_or(|t| t.is_empty() || resolve(t, vt));
                    let nor = parts.next().is_none_or(|n| n.is_empty() || resolve(n, vn));
                    pos && tex && nor
                };
                if refs.len() < 3 {
                    note(&mut dropped, &mut dropped_count, || {
                        format!("line {number}: face with fewer than 3 vertices")
                    });
                    false
                } else if !refs.iter().all(valid) {
                    note(&mut dropped, &mut dropped_count, || {
                        format!("line {number}: face index out of range")
                    });
                    false
                } else {
                    true
                }
            }
            _ => true,
        };
        if keep {
            out.push_str(line);
        }
        out.push('\n');
    }
    if dropped_count > 0 {
        let more = dropped_count.saturating_sub(LISTED);
        let tail = if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        };
        warnings.push(format!(
            "{path}: skipped {dropped_count} faces ({}{tail})",
            dropped.join("; ")
        ));
    }
    Ok(out)
}

/// Loads an OBJ file (and its MTL and textures, relative to their files).
/// A missing MTL or texture is a warning in [`Scene::warnings`], not an error.
pub fn load_obj(path: &Path) -> Result<Scene, SceneError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: shown.clone(),
        source,
    })?;
    load_obj_from(&bytes, &shown, &FsResources::beside(path))
}

/// Loads OBJ text from memory; `shown_path` names it in errors, `dir` is
/// where its MTL files are looked up.
pub fn load_obj_bytes(bytes: &[u8], shown_path: &str, dir: &Path) -> Result<Scene, SceneError> {
    load_obj_from(bytes, shown_path, &FsResources::new(dir))
}

/// Loads OBJ text from memory, its MTL files and textures through
/// `resources` (MTL paths relative to the OBJ, textures to their MTL).
pub fn load_obj_from(bytes: &[u8], shown_path: &str, resources: &dyn ResourceReader) -> Result<Scene, SceneError> {
    let text = obj_text(bytes, shown_path)?;
    let mut warnings = Vec::new();
    let cleaned = sanitize(text, shown_path, &mut warnings)?;
    let text = cleaned.as_str();
    let ObjFile {
        models,
        materials,
        first_mtl,
    } = read_obj(text, shown_path, resources, &mut warnings)?;
    let scene_materials = scene_materials(&materials, first_mtl.as_deref(), resources, &mut warnings);

    let total: usize = models.iter().map(|m| m.mesh.positions.len() / 3).sum();
    if total > MAX_VERTICES {
        return Err(SceneError::TooLarge {
            path: shown_path.to_string(),
            count: total,
            limit: MAX_VERTICES,
        });
    }

    let bounds = height_bounds(&models);
    let Geometry {
        vertices,
        indices,
        chunks,
        water_bodies,
    } = geometry(
        &models,
        &materials,
        &scene_materials,
        &bounds,
        shown_path,
        &mut warnings,
    );
    if indices.is_empty() {
        return Err(SceneError::NoTriangles {
            path: shown_path.to_string(),
        });
    }
    for w in &warnings {
        log::warn!("{w}");
    }
    let mut scene = Scene::from_parts(vertices, indices, chunks, scene_materials);
    scene.warnings = warnings;
    scene.water_bodies = water_bodies;
    Ok(scene)
}

/// The file's bytes as text: an error where they are not UTF-8.
fn obj_text<'b>(bytes: &'b [u8], shown_path: &str) -> Result<&'b str, SceneError> {
    let parse_err = |message: String| SceneError::Parse {
        path: shown_path.to_string(),
        message,
    };
    std::str::from_utf8(bytes).map_err(|e| {
        let hint = if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
            " (it looks like UTF-16; save it as UTF-8)"
        } else {
            ""
        };
        parse_err(format!("not UTF-8 text at byte {}{hint}", e.valid_up_to()))
    })
}

/// What tobj reads from an OBJ file.
struct ObjFile {
    models: Vec<tobj::Model>,
    /// The materials of its material libraries.
    materials: Vec<tobj::Material>,
    /// The first material library read, which textures are relative to.
    first_mtl: Option<String>,
}

/// The sanitised OBJ text through tobj; its materials are none, with a
/// warning, where its material libraries cannot be read.
fn read_obj(
    text: &str,
    shown_path: &str,
    resources: &dyn ResourceReader,
    warnings: &mut Vec<String>,
) -> Result<ObjFile, SceneError> {
    let parse_err = |message: String| SceneError::Parse {
        path: shown_path.to_string(),
        message,
    };
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mtl_files: std::cell::RefCell<Vec<String>> = Default::default();
    // Why a material library could not be read, naming it (tobj only says
    // "open file failed").
    let mtl_error: std::cell::RefCell<Option<String>> = Default::default();
    let mut reader = std::io::BufReader::new(text.as_bytes());
    let (models, materials) = tobj::load_obj_buf(&mut reader, &options, |mtl_path| {
        let relative = mtl_path.to_string_lossy().into_owned();
        let bytes = resources.read(&relative).map_err(|e| {
            mtl_error.replace(Some(format!("`{}`: {e}", resources.shown(&relative))));
            tobj::LoadError::OpenFileFailed
        })?;
        mtl_files.borrow_mut().push(relative);
        tobj::load_mtl_buf(&mut std::io::BufReader::new(bytes.as_slice()))
    })
    .map_err(|e| parse_err(e.to_string()))?;

    // Textures are relative to the (first) MTL file that names them.
    let first_mtl = mtl_files.borrow().first().cloned();
    let materials = match materials {
        Ok(m) => m,
        Err(e) => {
            if text.lines().any(|l| l.trim_start().starts_with("mtllib")) {
                let why = mtl_error.borrow_mut().take().unwrap_or_else(|| e.to_string());
                warnings.push(format!("{shown_path}: material library not loaded: {why}"));
            }
            Vec::new()
        }
    };
    Ok(ObjFile {
        models,
        materials,
        first_mtl,
    })
}

/// Our materials for tobj's: material 0 is untextured; tobj material i
/// becomes ours i + 1. A texture that cannot be read is a warning.
fn scene_materials(
    materials: &[tobj::Material],
    first_mtl: Option<&str>,
    resources: &dyn ResourceReader,
    warnings: &mut Vec<String>,
) -> Vec<Material> {
    let mut scene_materials = vec![Material::default()];
    for m in materials {
        let texture = m.diffuse_texture.as_ref().and_then(|t| {
            let relative = match first_mtl {
                Some(mtl) => sibling(mtl, t.trim()),
                None => t.trim().to_string(),
            };
            let shown = resources.shown(&relative);
            let result = resources
                .read(&relative)
                .map_err(|source| TextureError::Io {
                    path: shown.clone(),
                    source,
                })
                .and_then(|bytes| decode_image(&bytes, &shown));
            match result {
                Ok(img) => Some(img),
                Err(e) => {
                    warnings.push(format!("material `{}`: texture skipped: {e}", m.name));
                    None
                }
            }
        });
        scene_materials.push(Material {
            name: m.name.clone(),
            texture,
            ..Default::default()
        });
    }
    scene_materials
}

/// First pass: positions, to find the height range for height colouring.
fn height_bounds(models: &[tobj::Model]) -> Aabb {
    let mut bounds = Aabb::EMPTY;
    for m in models {
        for p in m.mesh.positions.chunks_exact(3) {
            let v = Vec3::new(p[0], p[1], p[2]);
            if v.is_finite() && v.abs().max_element() < 1e12 {
                bounds.include(v);
            }
        }
    }
    bounds
}

/// What the objects of a file add up to.
struct Geometry {
    vertices: Vec<GpuVertex>,
    indices: Vec<u32>,
    chunks: Vec<Chunk>,
    water_bodies: Vec<WaterBody>,
}

/// Vertex `i` of a mesh.
fn position(mesh: &tobj::Mesh, i: usize) -> Vec3 {
    Vec3::new(
        mesh.positions[3 * i],
        mesh.positions[3 * i + 1],
        mesh.positions[3 * i + 2],
    )
}

/// Whether vertex `i` of a mesh is finite and not huge.
fn valid_position(mesh: &tobj::Mesh, i: usize) -> bool {
    let p = position(mesh, i);
    p.is_finite() && p.abs().max_element() < 1e12
}

/// Second pass: every object's vertices, triangles and chunks; objects named
/// as water become bodies of water.
fn geometry(
    models: &[tobj::Model],
    materials: &[tobj::Material],
    scene_materials: &[Material],
    bounds: &Aabb,
    shown_path: &str,
    warnings: &mut Vec<String>,
) -> Geometry {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let mut chunks = Vec::new();
    let mut skipped = 0usize;
    let water = bounds.min.y + 0.4 * bounds.size().y;
    let height_scale = 20.0 / bounds.size().y.max(1e-6);
    let mut water_bodies = Vec::new();
    for model in models {
        let mesh = &model.mesh;
        let count = mesh.positions.len() / 3;
        let base = vertices.len() as u32;
        let pos = |i: usize| position(mesh, i);
        let tris = kept_triangles(mesh, count, &mut skipped);
        if tris.is_empty() {
            continue;
        }
        // A water plane of the file's: a body of water, not ground.
        if crate::bodies::from_mesh::is_water_name(&model.name) {
            let positions: Vec<Vec3> = (0..count).map(pos).collect();
            match crate::bodies::from_mesh::body_from_mesh(&model.name, &positions, &tris) {
                Ok(body) => {
                    water_bodies.push(body);
                    continue;
                }
                Err(why) => warnings.push(format!(
                    "{shown_path}: object `{}` is named as water but {why}; drawn as ground",
                    model.name
                )),
            }
        }
        let normals = vertex_normals(mesh, count, &tris);
        let material = mesh.material_id.and_then(|id| materials.get(id));
        let material_index = mesh
            .material_id
            .filter(|&id| id < materials.len())
            .map_or(0, |id| id as u32 + 1);
        let textured = scene_materials
            .get(material_index as usize)
            .is_some_and(|m| m.texture.is_some());
        let kd = material.and_then(|m| m.diffuse);
        push_vertices(&mut vertices, mesh, &normals, textured, kd, water, height_scale);
        // Chunks of nearby triangles, so each pass culls what it cannot see.
        for group in split_spatially(|i| pos(i as usize), &tris, TRIANGLES_PER_CHUNK) {
            let first = indices.len() as u32;
            for t in &group {
                indices.extend(t.iter().map(|&i| base + i));
            }
            chunks.push(Chunk {
                first_index: first,
                index_count: indices.len() as u32 - first,
                bounds: Aabb::EMPTY,
                material: material_index,
            });
        }
    }
    if skipped > 0 {
        warnings.push(format!(
            "{shown_path}: skipped {skipped} degenerate or invalid triangles"
        ));
    }
    Geometry {
        vertices,
        indices,
        chunks,
        water_bodies,
    }
}

/// Keep triangles whose three indices are in range and finite, and not
/// degenerate; the others are counted in `skipped`.
fn kept_triangles(mesh: &tobj::Mesh, count: usize, skipped: &mut usize) -> Vec<[u32; 3]> {
    let pos = |i: usize| position(mesh, i);
    let valid = |i: usize| valid_position(mesh, i);
    let mut tris: Vec<[u32; 3]> = Vec::with_capacity(mesh.indices.len() / 3);
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0] as usize, t[1] as usize, t[2] as usize];
        if a >= count || b >= count || c >= count || !valid(a) || !valid(b) || !valid(c) {
            *skipped += 1;
            continue;
        }
        let area = (pos(b) - pos(a)).cross(pos(c) - pos(a)).length_squared();
        if area.is_nan() || area <= 0.0 {
            *skipped += 1;
            continue;
        }
        tris.push([t[0], t[1], t[2]]);
    }
    tris
}

/// The mesh's own normals, else area-weighted face normals (not normalised).
fn vertex_normals(mesh: &tobj::Mesh, count: usize, tris: &[[u32; 3]]) -> Vec<Vec3> {
    let pos = |i: usize| position(mesh, i);
    let has_normals = mesh.normals.len() == mesh.positions.len();
    let mut normals = vec![Vec3::ZERO; count];
    if has_normals {
        for (i, n) in normals.iter_mut().enumerate() {
            *n = Vec3::new(mesh.normals[3 * i], mesh.normals[3 * i + 1], mesh.normals[3 * i + 2]);
        }
    } else {
        // Area-weighted face normals.
        for t in tris {
            let [a, b, c] = t.map(|i| i as usize);
            let n = (pos(b) - pos(a)).cross(pos(c) - pos(a));
            for i in [a, b, c] {
                normals[i] += n;
            }
        }
    }
    normals
}

/// The mesh's vertices: the material's `Kd` (white under a texture), else
/// vertex colours, else a colour by height.
fn push_vertices(
    vertices: &mut Vec<GpuVertex>,
    mesh: &tobj::Mesh,
    normals: &[Vec3],
    textured: bool,
    kd: Option<[f32; 3]>,
    water: f32,
    height_scale: f32,
) {
    let count = mesh.positions.len() / 3;
    let pos = |i: usize| position(mesh, i);
    let valid = |i: usize| valid_position(mesh, i);
    let has_vertex_colors = mesh.vertex_color.len() == mesh.positions.len();
    let has_uv = mesh.texcoords.len() / 2 == count;
    for (i, normal) in normals.iter().enumerate() {
        let p = pos(i);
        let p = if valid(i) { p } else { Vec3::ZERO };
        let n = normal.normalize_or(Vec3::Y);
        let color = if textured {
            kd.unwrap_or([1.0; 3])
        } else if let Some(kd) = kd {
            kd
        } else if has_vertex_colors {
            [
                mesh.vertex_color[3 * i],
                mesh.vertex_color[3 * i + 1],
                mesh.vertex_color[3 * i + 2],
            ]
        } else {
            terrain_color((p.y - water) * height_scale, n.y.abs(), 0.0)
        };
        let (u, v) = if has_uv {
            (mesh.texcoords[2 * i], mesh.texcoords[2 * i + 1])
        } else {
            (0.0, 1.0)
        };
        // OBJ v runs up; textures run down. A coordinate that does not
        // fit an f32 (`vt 0 1e39`) or is NaN reads as (0, 0), as in glTF.
        let uv = if u.is_finite() && v.is_finite() {
            [u, 1.0 - v]
        } else {
            [0.0, 0.0]
        };
        vertices.push(GpuVertex {
            position: p.to_array(),
            normal: GpuVertex::pack_normal(n),
            color: GpuVertex::pack_color(color),
            uv,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";

    #[test]
    fn quads_are_triangulated_and_normals_computed() {
        let s = load_obj_bytes(QUAD.as_bytes(), "quad.obj", Path::new(".")).unwrap();
        assert_eq!(s.triangle_count(), 2);
        assert_eq!(s.vertices[0].normal, [0, 0, 127, 0]);
        assert_eq!(s.bounds.max, Vec3::new(1.0, 1.0, 0.0));
    }

    /// Found by the `obj_bytes` fuzz target: a texture coordinate too large
    /// for an f32 read as infinity and reached the GPU.
    #[test]
    fn texture_coordinates_past_f32_read_as_zero() {
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0.25 0.5\nvt 0 1e39\nvt nan 0\nf 1/1 2/2 3/3\n";
        let s = load_obj_bytes(obj.as_bytes(), "uv.obj", Path::new(".")).unwrap();
        let uvs: Vec<[f32; 2]> = s.vertices.iter().map(|v| v.uv).collect();
        assert!(uvs.contains(&[0.25, 0.5]), "{uvs:?}");
        assert!(uvs.iter().all(|uv| uv.iter().all(|c| c.is_finite())), "{uvs:?}");
        assert_eq!(uvs.iter().filter(|uv| **uv == [0.0, 0.0]).count(), 2, "{uvs:?}");
    }

    #[test]
    fn kd_colours_the_mesh() {
        let dir = std::env::temp_dir().join(format!("water-obj-kd-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("m.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
        let obj = format!("mtllib m.mtl\nusemtl red\n{QUAD}");
        let s = load_obj_bytes(obj.as_bytes(), "m.obj", &dir).unwrap();
        assert_eq!(s.vertices[0].color, [255, 0, 0, 255]);
        assert!(s.warnings.is_empty(), "{:?}", s.warnings);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn missing_mtl_is_a_warning() {
        let obj = format!("mtllib nowhere.mtl\nusemtl x\n{QUAD}");
        let s = load_obj_bytes(obj.as_bytes(), "w.obj", Path::new("/nonexistent")).unwrap();
        assert!(
            s.warnings.iter().any(|w| w.contains("material library")),
            "{:?}",
            s.warnings
        );
    }

    #[test]
    fn bad_files_are_clean_errors() {
        let e = load_obj(Path::new("/no/such.obj")).unwrap_err().to_string();
        assert!(e.starts_with("/no/such.obj: "), "{e}");
        let e = load_obj_bytes(b"", "empty.obj", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("empty.obj") && e.contains("no triangles"), "{e}");
        let e = load_obj_bytes(&[0xff, 0xfe, b'v', 0], "u16.obj", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("UTF-16"), "{e}");
        let e = load_obj_bytes(b"v 0 0 0\nv 1 0 0\nf 1 2\n", "line.obj", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line.obj"), "{e}");
        let e = load_obj_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "oob.obj", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("oob.obj"), "{e}");
    }

    #[test]
    fn large_meshes_are_split_into_spatial_chunks_with_their_levels() {
        // A 100 x 100 grid: 20,000 triangles in one object.
        let n = 100;
        let mut text = String::new();
        for j in 0..=n {
            for i in 0..=n {
                text += &format!("v {i} {} {j}\n", ((i * 7 + j * 3) % 5) as f32 * 0.1);
            }
        }
        for j in 0..n {
            for i in 0..n {
                let a = j * (n + 1) + i + 1;
                let (b, c, d) = (a + 1, a + n + 1, a + n + 2);
                text += &format!("f {a} {c} {b}\nf {b} {c} {d}\n");
            }
        }
        let s = load_obj_bytes(text.as_bytes(), "grid.obj", Path::new(".")).unwrap();
        assert_eq!(s.triangle_count(), 20_000);
        assert!(s.chunks.len() >= 4, "{} chunks", s.chunks.len());
        let total: u32 = s.chunks.iter().map(|c| c.index_count).sum();
        assert_eq!(total as usize, s.indices.len());
        for c in &s.chunks {
            assert!(c.bounds.size().x < 60.0 && c.bounds.size().z < 60.0, "{:?}", c.bounds);
        }
        // Coarser levels exist for every chunk and have fewer triangles.
        assert_eq!(s.lods.chunks.len(), s.chunks.len());
        assert!(s.lods.triangles_at_level(crate::mesh::lod::LOD_LEVELS - 1) < s.triangle_count() as u64 / 2);
    }
}
