//! glTF 2.0 scenes: files the tests write themselves (JSON plus a binary
//! buffer, as `.gltf` with an external `.bin`, as `.gltf` with a base64
//! data URI, and as `.glb`), checked against the same geometry from OBJ,
//! and bad files that must fail or warn naming the file.

mod common;

use common::*;
use glam::{Mat4, Quat, Vec3};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use water_core::{
    Camera, DebugView, Scene, error::SceneError, scene::MemoryResources, scene::NoResources, scene::WrapMode,
    scene::load_scene, scene::load_scene_bytes,
};

fn dir(name: &str) -> PathBuf {
    let d = out_dir().join("gltf").join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const FLOAT: u32 = 5126;
const U8: u32 = 5121;
const U16: u32 = 5123;
const U32: u32 = 5125;

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// A GLB container around JSON and an optional BIN chunk.
fn glb_from(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    let pad = |v: &mut Vec<u8>, b: u8| {
        while !v.len().is_multiple_of(4) {
            v.push(b)
        }
    };
    let mut j = json.to_vec();
    pad(&mut j, b' ');
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(0u32.to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&j);
    if let Some(bin) = bin {
        let mut b = bin.to_vec();
        pad(&mut b, 0);
        out.extend((b.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(b);
    }
    let len = out.len() as u32;
    out[8..12].copy_from_slice(&len.to_le_bytes());
    out
}

/// A glTF under construction: its JSON and its one binary buffer.
#[derive(Clone)]
struct Doc {
    json: Value,
    bin: Vec<u8>,
}

impl Doc {
    fn new() -> Doc {
        Doc {
            json: json!({"asset": {"version": "2.0", "generator": "water-core tests"}}),
            bin: Vec::new(),
        }
    }

    fn push(&mut self, key: &str, v: Value) -> usize {
        if self.json.get(key).is_none() {
            self.json[key] = json!([]);
        }
        let a = self.json[key].as_array_mut().unwrap();
        a.push(v);
        a.len() - 1
    }

    fn view(&mut self, bytes: &[u8], stride: Option<usize>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        let mut v = json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()});
        if let Some(s) = stride {
            v["byteStride"] = s.into();
        }
        self.push("bufferViews", v)
    }

    fn accessor(&mut self, view: usize, component: u32, count: usize, ty: &str, extra: Value) -> usize {
        let mut a = json!({"bufferView": view, "componentType": component, "count": count, "type": ty});
        if let Value::Object(m) = extra {
            for (k, v) in m {
                a[k] = v;
            }
        }
        self.push("accessors", a)
    }

    fn positions(&mut self, p: &[Vec3]) -> usize {
        let bytes: Vec<u8> = p.iter().flat_map(|v| v.to_array()).flat_map(f32::to_le_bytes).collect();
        let view = self.view(&bytes, None);
        let min = p.iter().fold(Vec3::splat(f32::INFINITY), |a, &b| a.min(b));
        let max = p.iter().fold(Vec3::splat(f32::NEG_INFINITY), |a, &b| a.max(b));
        let (min, max) = if p.iter().all(|v| v.is_finite()) {
            (min.to_array(), max.to_array())
        } else {
            ([0.0; 3], [0.0; 3])
        };
        self.accessor(view, FLOAT, p.len(), "VEC3", json!({"min": min, "max": max}))
    }

    fn floats(&mut self, data: &[f32], ty: &str) -> usize {
        let n = match ty {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            _ => 4,
        };
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes, None);
        self.accessor(view, FLOAT, data.len() / n, ty, json!({}))
    }

    /// Integers of one component type (u8, u16 or u32), optionally normalised.
    fn ints(&mut self, data: &[u32], component: u32, ty: &str, normalized: bool) -> usize {
        let n = match ty {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            _ => 4,
        };
        let bytes: Vec<u8> = match component {
            U8 => data.iter().map(|&i| i as u8).collect(),
            U16 => data.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
            _ => data.iter().flat_map(|&i| i.to_le_bytes()).collect(),
        };
        // Vertex attributes keep 4-byte aligned elements.
        let elem = bytes.len() / data.len().max(1) * n;
        let stride = (ty != "SCALAR" && !elem.is_multiple_of(4)).then(|| elem.div_ceil(4) * 4);
        let bytes = match stride {
            Some(s) => bytes
                .chunks(elem)
                .flat_map(|c| {
                    let mut c = c.to_vec();
                    c.resize(s, 0);
                    c
                })
                .collect(),
            None => bytes,
        };
        let view = self.view(&bytes, stride);
        let extra = if normalized {
            json!({"normalized": true})
        } else {
            json!({})
        };
        self.accessor(view, component, data.len() / n, ty, extra)
    }

    fn mesh(&mut self, name: &str, primitives: Vec<Value>) -> usize {
        self.push("meshes", json!({"name": name, "primitives": primitives}))
    }

    fn node(&mut self, v: Value) -> usize {
        self.push("nodes", v)
    }

    fn scene(&mut self, nodes: &[usize]) {
        let s = self.push("scenes", json!({"nodes": nodes}));
        self.json["scene"] = s.into();
    }

    /// The JSON with its buffer (if any) at `uri` (`None`: the GLB's chunk).
    fn json_with(&self, uri: Option<String>) -> Value {
        let mut j = self.json.clone();
        if !self.bin.is_empty() {
            let mut b = json!({"byteLength": self.bin.len()});
            if let Some(uri) = uri {
                b["uri"] = uri.into();
            }
            j["buffers"] = json!([b]);
        }
        j
    }

    /// `stem.gltf` beside `stem.bin` in `dir`.
    fn write_external(&self, dir: &Path, stem: &str) -> PathBuf {
        let path = dir.join(format!("{stem}.gltf"));
        let j = self.json_with(Some(format!("{stem}.bin")));
        std::fs::write(&path, serde_json::to_vec_pretty(&j).unwrap()).unwrap();
        std::fs::write(dir.join(format!("{stem}.bin")), &self.bin).unwrap();
        path
    }

    fn embedded(&self) -> Vec<u8> {
        let uri = format!("data:application/octet-stream;base64,{}", base64(&self.bin));
        serde_json::to_vec(&self.json_with(Some(uri))).unwrap()
    }

    fn glb(&self) -> Vec<u8> {
        let j = serde_json::to_vec(&self.json_with(None)).unwrap();
        glb_from(&j, (!self.bin.is_empty()).then_some(&self.bin[..]))
    }
}

/// A regular octahedron with a vertex triple and flat normal per face, wound outward.
fn octahedron() -> (Vec<Vec3>, Vec<Vec3>) {
    let (mut p, mut n) = (Vec::new(), Vec::new());
    for sx in [1.0f32, -1.0] {
        for sy in [1.0f32, -1.0] {
            for sz in [1.0f32, -1.0] {
                let (a, mut b, mut c) = (Vec3::X * sx, Vec3::Y * sy, Vec3::Z * sz);
                let out = Vec3::new(sx, sy, sz);
                if (b - a).cross(c - a).dot(out) < 0.0 {
                    std::mem::swap(&mut b, &mut c);
                }
                p.extend([a, b, c]);
                n.extend([out.normalize(); 3]);
            }
        }
    }
    (p, n)
}

fn triangle_doc() -> Doc {
    let mut d = Doc::new();
    let pos = d.positions(&[Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0), Vec3::X]);
    let mesh = d.mesh("Tri", vec![json!({"attributes": {"POSITION": pos}})]);
    let node = d.node(json!({"mesh": mesh}));
    d.scene(&[node]);
    d
}

/// Each triangle as (positions, vertex normals), rotated to start at its
/// smallest corner (which keeps its winding), all sorted.
fn triangles(s: &Scene) -> Vec<([Vec3; 3], [[i8; 4]; 3])> {
    let key = |p: Vec3| (p * 1000.0).round().to_array().map(|c| c as i64);
    let mut out: Vec<([Vec3; 3], [[i8; 4]; 3])> = Vec::new();
    for c in &s.chunks {
        let range = c.first_index as usize..(c.first_index + c.index_count) as usize;
        for t in s.indices[range].chunks_exact(3) {
            let v = [t[0], t[1], t[2]].map(|i| s.vertices[i as usize]);
            let first = (0..3).min_by_key(|&k| key(Vec3::from(v[k].position))).unwrap();
            let r = [v[first], v[(first + 1) % 3], v[(first + 2) % 3]];
            out.push((r.map(|v| Vec3::from(v.position)), r.map(|v| v.normal)));
        }
    }
    out.sort_by_key(|(p, _)| p.map(key));
    out
}

fn assert_same_triangles(a: &Scene, b: &Scene, what: &str) {
    let (ta, tb) = (triangles(a), triangles(b));
    assert_eq!(ta.len(), tb.len(), "{what}: triangle count");
    for ((pa, na), (pb, nb)) in ta.iter().zip(&tb) {
        for k in 0..3 {
            assert!(pa[k].distance(pb[k]) < 1e-4, "{what}: {pa:?} vs {pb:?}");
            for c in 0..3 {
                assert!(
                    (na[k][c] as i32 - nb[k][c] as i32).abs() <= 2,
                    "{what}: normals {na:?} vs {nb:?} at {pa:?}"
                );
            }
        }
    }
}

/// The parent-child-mirror scene: its document and the world matrix of each mesh instance.
fn hierarchy_doc() -> (Doc, Vec<Mat4>) {
    let (p, n) = octahedron();
    let mut d = Doc::new();
    let pos = d.positions(&p);
    let nor = d.floats(&n.iter().flat_map(|v| v.to_array()).collect::<Vec<_>>(), "VEC3");
    let idx = d.ints(&(0..24).collect::<Vec<u32>>(), U16, "SCALAR", false);
    let mesh = d.mesh(
        "Octahedron",
        vec![json!({"attributes": {"POSITION": pos, "NORMAL": nor}, "indices": idx})],
    );
    let parent_r = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2 * 0.6);
    let parent = Mat4::from_scale_rotation_translation(Vec3::new(2.0, 1.0, 0.5), parent_r, Vec3::new(1.0, 2.0, 3.0));
    let child_r = Quat::from_rotation_x(0.5);
    let child = Mat4::from_scale_rotation_translation(Vec3::new(1.0, 3.0, 1.0), child_r, Vec3::new(0.0, 1.0, 0.0));
    let mirror = Mat4::from_translation(Vec3::new(10.0, 0.0, 0.0)) * Mat4::from_scale(Vec3::new(-1.0, 1.0, 2.0));
    let c = d.node(json!({"name": "child", "mesh": mesh, "translation": [0.0, 1.0, 0.0],
        "rotation": child_r.to_array(), "scale": [1.0, 3.0, 1.0]}));
    let pnode = d.node(
        json!({"name": "parent", "children": [c], "translation": [1.0, 2.0, 3.0],
        "rotation": parent_r.to_array(), "scale": [2.0, 1.0, 0.5]}),
    );
    let m = d.node(json!({"name": "mirror", "mesh": mesh, "matrix": mirror.to_cols_array()}));
    d.scene(&[pnode, m]);
    (d, vec![parent * child, mirror])
}

/// The same instances written as OBJ in world space, faces wound outward.
fn hierarchy_obj(worlds: &[Mat4]) -> String {
    let (p, _) = octahedron();
    let mut text = String::new();
    let mut faces = String::new();
    let mut k = 1;
    for m in worlds {
        for t in p.chunks(3) {
            for v in t {
                let w = m.transform_point3(*v);
                text += &format!("v {} {} {}\n", w.x, w.y, w.z);
            }
            if m.determinant() < 0.0 {
                faces += &format!("f {} {} {}\n", k, k + 2, k + 1);
            } else {
                faces += &format!("f {} {} {}\n", k, k + 1, k + 2);
            }
            k += 3;
        }
    }
    text + &faces
}

#[test]
fn hierarchy_and_mirrored_nodes_match_the_same_geometry_from_obj() {
    let d = dir("hierarchy");
    let (doc, worlds) = hierarchy_doc();
    assert!(worlds[1].determinant() < 0.0 && worlds[0].determinant() > 0.0);
    let obj_path = d.join("world.obj");
    std::fs::write(&obj_path, hierarchy_obj(&worlds)).unwrap();
    let obj = load_scene(&obj_path).unwrap();
    assert_eq!(obj.triangle_count(), 16);

    let external = load_scene(&doc.write_external(&d, "hierarchy")).unwrap();
    std::fs::write(d.join("embedded.gltf"), doc.embedded()).unwrap();
    let embedded = load_scene(&d.join("embedded.gltf")).unwrap();
    std::fs::write(d.join("binary.glb"), doc.glb()).unwrap();
    let binary = load_scene(&d.join("binary.glb")).unwrap();
    for (what, s) in [("external", &external), ("embedded", &embedded), ("glb", &binary)] {
        assert!(s.warnings.is_empty(), "{what}: {:?}", s.warnings);
        // Positions through the hierarchy, winding and inverse-transpose normals
        // all agree with the OBJ, whose normals come from its world-space faces.
        assert_same_triangles(s, &obj, what);
        // Front faces face out of each instance, mirrored or not.
        for (i, m) in worlds.iter().enumerate() {
            let centre = m.transform_point3(Vec3::ZERO);
            let mine: Vec<_> = triangles(s)
                .into_iter()
                .filter(|(p, _)| p[0].distance(centre) < 4.0)
                .collect();
            assert_eq!(mine.len(), 8, "{what}: instance {i}");
            for (p, n) in mine {
                let face = (p[1] - p[0]).cross(p[2] - p[0]);
                let mid = (p[0] + p[1] + p[2]) / 3.0;
                assert!(face.dot(mid - centre) > 0.0, "{what}: instance {i} face turned inward");
                let n = Vec3::new(n[0][0] as f32, n[0][1] as f32, n[0][2] as f32);
                assert!(
                    n.normalize().dot(face.normalize()) > 0.99,
                    "{what}: normal {n} vs face {face}"
                );
            }
        }
    }
}

fn load_doc(doc: &Doc, name: &str) -> Scene {
    load_scene_bytes(&doc.glb(), name, &NoResources).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn strips_fans_and_every_index_width_become_upward_triangle_lists() {
    let mut d = Doc::new();
    // A strip of 4 triangles and a fan of 6, both counter-clockwise seen from above.
    let strip: Vec<Vec3> = (0..6).map(|i| Vec3::new((i / 2) as f32, 0.0, (i % 2) as f32)).collect();
    let mut fan = vec![Vec3::new(10.0, 0.0, 0.0)];
    for k in 0..=6 {
        let a = k as f32 * std::f32::consts::TAU / 6.0;
        fan.push(Vec3::new(10.0 + a.cos(), 0.0, -a.sin()));
    }
    let quad = |x: f32| {
        vec![
            Vec3::new(x, 0.0, 20.0),
            Vec3::new(x, 0.0, 21.0),
            Vec3::new(x + 1.0, 0.0, 20.0),
            Vec3::new(x + 1.0, 0.0, 21.0),
        ]
    };
    let strip_pos = d.positions(&strip);
    let strip_idx = d.ints(&(0..6).collect::<Vec<_>>(), U8, "SCALAR", false);
    let fan_pos = d.positions(&fan);
    let mut prims = vec![
        json!({"attributes": {"POSITION": strip_pos}, "indices": strip_idx, "mode": 5}),
        json!({"attributes": {"POSITION": strip_pos}, "mode": 5}),
        json!({"attributes": {"POSITION": fan_pos}, "mode": 6}),
    ];
    for (k, width) in [U8, U16, U32].into_iter().enumerate() {
        let pos = d.positions(&quad(k as f32 * 2.0));
        let idx = d.ints(&[0, 1, 2, 2, 1, 3], width, "SCALAR", false);
        prims.push(json!({"attributes": {"POSITION": pos}, "indices": idx}));
    }
    let q = quad(8.0);
    let flat = d.positions(&[q[0], q[1], q[2], q[2], q[1], q[3]]);
    prims.push(json!({"attributes": {"POSITION": flat}}));
    let mesh = d.mesh("Modes", prims);
    let node = d.node(json!({"mesh": mesh}));
    d.scene(&[node]);
    let s = load_doc(&d, "modes.glb");
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert_eq!(s.triangle_count(), 4 + 4 + 6 + 3 * 2 + 2);
    assert_eq!(s.chunks.len(), 7, "one chunk per primitive");
    for (p, n) in triangles(&s) {
        let face = (p[1] - p[0]).cross(p[2] - p[0]);
        assert!(
            face.y > 0.0 && face.x.abs() < 1e-6 && face.z.abs() < 1e-6,
            "{p:?} faces {face}"
        );
        // Computed normals point up too.
        assert_eq!(n[0], [0, 127, 0, 0]);
    }
    // The fan covers its hexagon: six triangles around the centre.
    let around: Vec<_> = triangles(&s)
        .into_iter()
        .filter(|(p, _)| p.iter().any(|v| v.x > 8.5 && v.z < 5.0))
        .collect();
    assert_eq!(around.len(), 6);
}

fn srgb_byte(c: f32) -> u8 {
    let s = if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

#[test]
fn vertex_colours_factors_and_texture_coordinates_come_through() {
    let mut d = Doc::new();
    let tri = |x: f32| {
        [
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x, 0.0, 1.0),
            Vec3::new(x + 1.0, 0.0, 0.0),
        ]
    };
    let factor = d.push(
        "materials",
        json!({"name": "half red", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 1.0, 0.25, 1.0]}}),
    );
    let colours = [[1.0f32, 0.5, 0.2], [0.0, 1.0, 0.0], [0.2, 0.2, 1.0]];
    let mut prims = Vec::new();
    // Float VEC3 colours, float UVs, with a factor.
    let pos = d.positions(&tri(0.0));
    let col = d.floats(&colours.concat(), "VEC3");
    let uv = d.floats(&[0.0, 0.0, 0.25, 0.5, 1.0, 1.0], "VEC2");
    prims.push(json!({"attributes": {"POSITION": pos, "COLOR_0": col, "TEXCOORD_0": uv}, "material": factor}));
    // Normalised u8 VEC4 colours and u8 UVs, no material.
    let pos = d.positions(&tri(2.0));
    let col = d.ints(&[255, 128, 51, 255, 0, 255, 0, 10, 51, 51, 255, 255], U8, "VEC4", true);
    let uv = d.ints(&[0, 0, 255, 128, 51, 255], U8, "VEC2", true);
    prims.push(json!({"attributes": {"POSITION": pos, "COLOR_0": col, "TEXCOORD_0": uv}}));
    // Normalised u16 VEC3 colours and u16 UVs, with the factor.
    let pos = d.positions(&tri(4.0));
    let col = d.ints(
        &[65535, 32768, 13107, 0, 65535, 0, 13107, 13107, 65535],
        U16,
        "VEC3",
        true,
    );
    let uv = d.ints(&[0, 0, 65535, 32768, 16384, 65535], U16, "VEC2", true);
    prims.push(json!({"attributes": {"POSITION": pos, "COLOR_0": col, "TEXCOORD_0": uv}, "material": factor}));
    // No colours: the factor alone.
    let pos = d.positions(&tri(6.0));
    prims.push(json!({"attributes": {"POSITION": pos}, "material": factor}));
    let mesh = d.mesh("Colours", prims);
    let node = d.node(json!({"mesh": mesh}));
    d.scene(&[node]);
    let s = load_doc(&d, "colours.glb");
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert_eq!(s.materials.len(), 2);
    assert_eq!(s.materials[1].name, "half red");
    let f = [0.5, 1.0, 0.25];
    let at = |x: f32| s.vertices.iter().position(|v| v.position == [x, 0.0, 0.0]).unwrap();
    let expect = |c: [f32; 3], with_factor: bool| {
        let k = if with_factor { f } else { [1.0; 3] };
        [
            srgb_byte(c[0] * k[0]),
            srgb_byte(c[1] * k[1]),
            srgb_byte(c[2] * k[2]),
            255,
        ]
    };
    let close = |a: [u8; 4], b: [u8; 4], what: &str| {
        assert!(
            a.iter().zip(&b).all(|(x, y)| x.abs_diff(*y) <= 1),
            "{what}: {a:?} vs {b:?}"
        )
    };
    for (x, with_factor) in [(0.0, true), (2.0, false), (4.0, true)] {
        let first = at(x);
        for (k, &c) in colours.iter().enumerate() {
            close(
                s.vertices[first + k].color,
                expect(c, with_factor),
                &format!("x {x} vertex {k}"),
            );
        }
    }
    close(s.vertices[at(6.0)].color, expect([1.0; 3], true), "factor alone");
    // UVs: as written (glTF's v already runs down the image), integers normalised.
    let uv = |i: usize| s.vertices[i].uv;
    assert_eq!(uv(at(0.0) + 1), [0.25, 0.5]);
    assert_eq!(uv(at(2.0) + 1), [1.0, 128.0 / 255.0]);
    assert_eq!(uv(at(2.0) + 2), [0.2, 1.0]);
    assert_eq!(uv(at(4.0) + 1), [1.0, 32768.0 / 65535.0]);
    // No normals given: computed, pointing up from the counter-clockwise triangles.
    assert!(s.vertices.iter().all(|v| v.normal == [0, 127, 0, 0]));
}

fn png(w: u32, h: u32, rgba: [u8; 4]) -> Vec<u8> {
    let mut bytes = Vec::new();
    image::DynamicImage::ImageRgba8(image::RgbaImage::from_pixel(w, h, image::Rgba(rgba)))
        .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .unwrap();
    bytes
}

#[test]
fn base_colour_textures_keep_their_sampler_wrap_modes() {
    let d = dir("textures");
    let mut doc = triangle_doc();
    let mut prims = Vec::new();
    let image_view = doc.view(&png(3, 2, [10, 200, 30, 255]), None);
    let in_buffer = doc.push("images", json!({"bufferView": image_view, "mimeType": "image/png"}));
    std::fs::write(d.join("blue.png"), png(4, 4, [0, 0, 250, 255])).unwrap();
    let beside = doc.push("images", json!({"uri": "blue.png"}));
    let clamp_mirror = doc.push("samplers", json!({"wrapS": 33071, "wrapT": 33648}));
    let mirror_repeat = doc.push("samplers", json!({"wrapS": 33648}));
    let textures = [
        doc.push("textures", json!({"source": in_buffer, "sampler": clamp_mirror})),
        doc.push("textures", json!({"source": beside, "sampler": mirror_repeat})),
        doc.push("textures", json!({"source": beside})),
    ];
    for (k, t) in textures.iter().enumerate() {
        let m = doc.push(
            "materials",
            json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": t}, "baseColorFactor": [1.0, 0.0, 0.0, 1.0]}}),
        );
        let pos = doc.positions(&[
            Vec3::new(k as f32, 0.0, 5.0),
            Vec3::new(k as f32, 0.0, 6.0),
            Vec3::new(k as f32 + 1.0, 0.0, 5.0),
        ]);
        prims.push(json!({"attributes": {"POSITION": pos}, "material": m}));
    }
    let mesh = doc.mesh("Textured", prims);
    let node = doc.node(json!({"mesh": mesh}));
    doc.json["scenes"][0]["nodes"].as_array_mut().unwrap().push(node.into());
    let s = load_scene(&doc.write_external(&d, "textured")).unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let m = &s.materials;
    assert_eq!(m.len(), 4);
    assert!(m[0].texture.is_none(), "material 0 is the untextured default");
    let t1 = m[1].texture.as_ref().expect("texture from a buffer view");
    assert_eq!((t1.dimensions(), t1.get_pixel(1, 1).0), ((3, 2), [10, 200, 30, 255]));
    assert_eq!(m[1].wrap, [WrapMode::ClampToEdge, WrapMode::MirrorRepeat]);
    let t2 = m[2].texture.as_ref().expect("texture from a file");
    assert_eq!(t2.get_pixel(0, 0).0, [0, 0, 250, 255]);
    assert_eq!(m[2].wrap, [WrapMode::MirrorRepeat, WrapMode::Repeat]);
    assert_eq!(m[3].wrap, [WrapMode::Repeat, WrapMode::Repeat], "no sampler: repeat");
    // The factor still colours the vertices of a textured material.
    let red = s.vertices.iter().filter(|v| v.color == [255, 0, 0, 255]).count();
    assert_eq!(red, 9);
}

#[test]
fn khr_texture_transform_moves_the_base_colour_uvs() {
    let d = dir("texture_transform");
    let mut doc = triangle_doc();
    let image_view = doc.view(&png(2, 2, [200, 100, 50, 255]), None);
    let image = doc.push("images", json!({"bufferView": image_view, "mimeType": "image/png"}));
    let texture = doc.push("textures", json!({"source": image}));
    let uv0 = [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0];
    let uv1 = [0.5f32, 0.5, 0.5, 0.5, 0.5, 0.5];
    let transforms = [
        // Offset, a quarter turn and a scale, as in the extension's example.
        json!({"offset": [0.5, 0.25], "rotation": std::f32::consts::FRAC_PI_2, "scale": [2.0, 3.0]}),
        // Only a texCoord override: TEXCOORD_1, untransformed.
        json!({"texCoord": 1}),
        // A value that is not finite (1e39 is beyond f32): a warning, no transform.
        json!({"scale": [1e39, 1.0]}),
    ];
    let mut prims = Vec::new();
    for (k, t) in transforms.iter().enumerate() {
        let m = doc.push(
            "materials",
            json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": texture, "extensions": {"KHR_texture_transform": t}}}}),
        );
        let x = 10.0 + 2.0 * k as f32;
        let pos = doc.positions(&[
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x, 0.0, 1.0),
            Vec3::new(x + 1.0, 0.0, 0.0),
        ]);
        let t0 = doc.floats(&uv0, "VEC2");
        let t1 = doc.floats(&uv1, "VEC2");
        prims.push(json!({"attributes": {"POSITION": pos, "TEXCOORD_0": t0, "TEXCOORD_1": t1}, "material": m}));
    }
    let mesh = doc.mesh("Transformed", prims);
    let node = doc.node(json!({"mesh": mesh}));
    doc.json["scenes"][0]["nodes"].as_array_mut().unwrap().push(node.into());
    doc.json["extensionsUsed"] = json!(["KHR_texture_transform"]);
    doc.json["extensionsRequired"] = json!(["KHR_texture_transform"]);
    let s = load_scene(&doc.write_external(&d, "transformed")).unwrap_or_else(|e| panic!("{e}"));
    // The vertices of the triangle at x, in the order written.
    let uvs = |x: f32| {
        let first = s.vertices.iter().position(|v| v.position == [x, 0.0, 0.0]).unwrap();
        [0, 1, 2].map(|k| s.vertices[first + k].uv)
    };
    let near = |a: [f32; 2], b: [f32; 2], what: &str| {
        assert!(
            (a[0] - b[0]).abs() < 1e-5 && (a[1] - b[1]).abs() < 1e-5,
            "{what}: {a:?} vs {b:?}"
        )
    };
    // u' = cos r sx u + sin r sy v + ox, v' = -sin r sx u + cos r sy v + oy.
    let [a, b, c] = uvs(10.0);
    near(a, [0.5, 0.25], "origin goes to the offset");
    near(b, [0.5, -1.75], "u = 1 turns to -v, scaled by 2");
    near(c, [3.5, 0.25], "v = 1 turns to +u, scaled by 3");
    for (k, uv) in uvs(12.0).into_iter().enumerate() {
        near(uv, [0.5, 0.5], &format!("texCoord override, vertex {k}"));
    }
    let untransformed = uvs(14.0);
    for (k, uv) in untransformed.into_iter().enumerate() {
        near(uv, [uv0[2 * k], uv0[2 * k + 1]], &format!("not finite, vertex {k}"));
    }
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    let w = &s.warnings[0];
    assert!(
        w.contains("transformed.gltf")
            && w.contains("material 2")
            && w.contains("KHR_texture_transform")
            && w.contains("not finite"),
        "{w}"
    );
}

#[test]
fn points_and_lines_are_skipped_with_a_warning_naming_the_file_and_mesh() {
    let mut d = triangle_doc();
    let pos = d.positions(&[Vec3::ZERO, Vec3::X, Vec3::Y]);
    let mesh = d.mesh(
        "Wires",
        vec![
            json!({"attributes": {"POSITION": pos}, "mode": 0}),
            json!({"attributes": {"POSITION": pos}, "mode": 1}),
            json!({"attributes": {"POSITION": pos}, "mode": 3}),
            json!({"attributes": {"POSITION": pos}, "mode": 4}),
        ],
    );
    let node = d.node(json!({"mesh": mesh}));
    d.json["scenes"][0]["nodes"].as_array_mut().unwrap().push(node.into());
    let s = load_doc(&d, "wires.glb");
    assert_eq!(s.triangle_count(), 2);
    for (prim, mode) in [(0, "POINTS"), (1, "LINES"), (2, "LINE_STRIP")] {
        let w = format!("wires.glb: mesh 1 (`Wires`) primitive {prim}: {mode} are not drawn");
        assert!(s.warnings.iter().any(|x| x.starts_with(&w)), "{w}: {:?}", s.warnings);
    }
}

enum Expect {
    /// Loads, with a warning containing this.
    Loads(&'static str),
    /// Fails with a message containing this.
    Fails(&'static str),
}

/// `doc` with its JSON changed by `edit`, as a GLB.
fn edited(doc: &Doc, edit: impl FnOnce(&mut Value)) -> Vec<u8> {
    let mut j = doc.json_with(None);
    edit(&mut j);
    glb_from(&serde_json::to_vec(&j).unwrap(), Some(&doc.bin))
}

fn with_glb_header(bytes: &[u8], edit: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut b = bytes.to_vec();
    edit(&mut b);
    b
}

#[test]
fn bad_gltf_files_fail_or_warn_naming_the_file() {
    use Expect::*;
    let d = dir("bad");
    let good = triangle_doc();
    let glb = good.glb();
    std::fs::write(d.join("garbage.png"), b"not a png at all").unwrap();

    // A mesh with 1000 vertices placed by 40,000 nodes: 40 million vertices.
    let mut many = Doc::new();
    let pos = many.positions(&vec![Vec3::ZERO; 1000]);
    let mesh = many.mesh("Many", vec![json!({"attributes": {"POSITION": pos}})]);
    let nodes: Vec<usize> = (0..40_000).map(|_| many.node(json!({"mesh": mesh}))).collect();
    many.scene(&nodes);

    let cases: Vec<(&str, Vec<u8>, Expect)> = vec![
        ("good.glb", glb.clone(), Loads("")),
        (
            "missing-bin.gltf",
            serde_json::to_vec(&good.json_with(Some("nowhere.bin".into()))).unwrap(),
            Fails("cannot read buffer 0"),
        ),
        (
            "truncated-buffer.glb",
            edited(&good, |j| j["buffers"][0]["byteLength"] = 4096.into()),
            Fails("holds 36 bytes but its byteLength is 4096 (truncated?)"),
        ),
        (
            "accessor-past-view.glb",
            edited(&good, |j| j["accessors"][0]["count"] = 4.into()),
            Fails(
                "accessor 0 (POSITION of mesh 0 (`Tri`) primitive 0): 4 elements from byte 0 run past the end of buffer view 0",
            ),
        ),
        (
            "accessor-offset-past-view.glb",
            edited(&good, |j| j["accessors"][0]["byteOffset"] = 4.into()),
            Fails("run past the end of buffer view 0"),
        ),
        (
            "view-past-buffer.glb",
            edited(&good, |j| j["bufferViews"][0]["byteLength"] = 400.into()),
            Fails("buffer view 0 covers bytes 0..400 of buffer 0, which holds 36"),
        ),
        (
            "tiny-stride.glb",
            edited(&good, |j| j["bufferViews"][0]["byteStride"] = 2.into()),
            Fails("byteStride 2 (it must be 4 to 252)"),
        ),
        (
            "short-stride.glb",
            edited(&good, |j| j["bufferViews"][0]["byteStride"] = 8.into()),
            Fails("byteStride 8 of buffer view 0 is less than the 12 bytes of one element"),
        ),
        (
            "indices-out-of-range.glb",
            {
                let mut doc = triangle_doc();
                let idx = doc.ints(&[0, 1, 2, 0, 1, 7], U8, "SCALAR", false);
                doc.json["meshes"][0]["primitives"][0]["indices"] = idx.into();
                doc.glb()
            },
            Loads("skipped 1 triangles with an index out of range (POSITION has 3)"),
        ),
        (
            "non-finite.glb",
            {
                let mut doc = triangle_doc();
                let pos = doc.positions(&[Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X]);
                doc.json["meshes"][0]["primitives"]
                    .as_array_mut()
                    .unwrap()
                    .push(json!({"attributes": {"POSITION": pos}}));
                doc.glb()
            },
            Loads("skipped 1 triangles with non-finite or huge positions"),
        ),
        (
            "loop.glb",
            edited(&good, |j| {
                j["nodes"] = json!([{"children": [1]}, {"children": [0], "mesh": 0}]);
            }),
            Fails("the node hierarchy loops: node 0 is its own ancestor"),
        ),
        (
            "own-child.glb",
            edited(&good, |j| j["nodes"][0]["children"] = json!([0])),
            Fails("the node hierarchy loops"),
        ),
        (
            "two-parents.glb",
            edited(&good, |j| {
                j["nodes"] = json!([{"children": [2]}, {"children": [2]}, {"mesh": 0}]);
                j["scenes"][0]["nodes"] = json!([0, 1]);
            }),
            Loads("1 nodes reached a second time"),
        ),
        (
            "deep-chain.glb",
            edited(&good, |j| {
                // 50,000 nodes each the only child of the one before: no recursion to overflow.
                let n = 50_000;
                let mut nodes: Vec<Value> = (1..n)
                    .map(|c| json!({"children": [c], "translation": [0.0, 1e-3, 0.0]}))
                    .collect();
                nodes.push(json!({"mesh": 0}));
                j["nodes"] = nodes.into();
            }),
            Loads(""),
        ),
        (
            "diamonds.glb",
            edited(&good, |j| {
                // 40 levels of two nodes both parents of the next two: 2^40 paths, each node drawn once.
                let mut nodes = Vec::new();
                for level in 0..40 {
                    for _ in 0..2 {
                        let next = [2 * level + 2, 2 * level + 3];
                        nodes.push(json!({"children": next, "mesh": 0}));
                    }
                }
                nodes.push(json!({"mesh": 0}));
                nodes.push(json!({"mesh": 0}));
                j["nodes"] = nodes.into();
                j["scenes"][0]["nodes"] = json!([0, 1]);
            }),
            Loads("80 nodes reached a second time (a node has one parent) drawn once: 80, 81, 78 and 77 more"),
        ),
        (
            "missing-node.glb",
            edited(&good, |j| j["scenes"][0]["nodes"] = json!([5])),
            Fails("the scene lists node 5, which does not exist"),
        ),
        (
            "missing-mesh.glb",
            edited(&good, |j| j["nodes"][0]["mesh"] = 3.into()),
            Fails("node 0 refers to mesh 3, which does not exist"),
        ),
        (
            "missing-accessor.glb",
            edited(&good, |j| {
                j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 9.into()
            }),
            Fails("accessor 9 does not exist"),
        ),
        (
            "no-scene.glb",
            edited(&good, |j| {
                j.as_object_mut().unwrap().remove("scene");
                j.as_object_mut().unwrap().remove("scenes");
                j.as_object_mut().unwrap().remove("nodes");
            }),
            Fails("no scene: the file has no scenes and no nodes"),
        ),
        (
            "default-scene-missing.glb",
            edited(&good, |j| j["scene"] = 4.into()),
            Fails("the default scene 4 does not exist"),
        ),
        (
            "nodes-but-no-scene.glb",
            edited(&good, |j| {
                j.as_object_mut().unwrap().remove("scene");
                j.as_object_mut().unwrap().remove("scenes");
            }),
            Loads("the file has no scenes; drawing its 1 root nodes"),
        ),
        (
            "draco.glb",
            edited(&good, |j| {
                j["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
                j["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
            }),
            Fails("unsupported required extension `KHR_draco_mesh_compression`"),
        ),
        (
            "meshopt.glb",
            edited(&good, |j| {
                j["extensionsRequired"] = json!(["KHR_mesh_quantization", "EXT_meshopt_compression"]);
                // Meshopt buffers need not fit our types at all.
                j["bufferViews"][0]["byteLength"] = json!("compressed");
            }),
            Fails("unsupported required extension `EXT_meshopt_compression`"),
        ),
        (
            "quantized.glb",
            edited(&good, |j| j["extensionsRequired"] = json!(["KHR_mesh_quantization"])),
            Loads(""),
        ),
        (
            "other-extension.glb",
            edited(&good, |j| j["extensionsRequired"] = json!(["EXT_made_up"])),
            Fails("unsupported required extension `EXT_made_up`"),
        ),
        (
            "bad-texture.glb",
            {
                let mut doc = triangle_doc();
                let img = doc.push("images", json!({"uri": "garbage.png"}));
                let missing = doc.push("images", json!({"uri": "missing.png"}));
                let t0 = doc.push("textures", json!({"source": img}));
                let t1 = doc.push("textures", json!({"source": missing}));
                for t in [t0, t1] {
                    doc.push(
                        "materials",
                        json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": t}}}),
                    );
                }
                doc.json["meshes"][0]["primitives"][0]["material"] = 0.into();
                doc.glb()
            },
            Loads("material 0: base colour texture skipped, its factor alone is used: "),
        ),
        (
            "not-base64.gltf",
            serde_json::to_vec(&good.json_with(Some("data:application/octet-stream,%00%01".into()))).unwrap(),
            Fails("cannot read buffer 0 (data URI): the data URI is not base64"),
        ),
        (
            "bad-base64.gltf",
            serde_json::to_vec(&good.json_with(Some("data:application/octet-stream;base64,AAA*".into()))).unwrap(),
            Fails("invalid base64 character"),
        ),
        (
            "bad-escape.gltf",
            serde_json::to_vec(&good.json_with(Some("parts/a%FF.bin".into()))).unwrap(),
            Fails("cannot read buffer 0 `parts/a%FF.bin`: its %-escapes do not decode to UTF-8 text"),
        ),
        (
            "no-uri.gltf",
            serde_json::to_vec(&good.json_with(None)).unwrap(),
            Fails("buffer 0 has no uri"),
        ),
        (
            "remote.gltf",
            serde_json::to_vec(&good.json_with(Some("https://example.com/a.bin".into()))).unwrap(),
            Fails("only relative paths and data: URIs are read"),
        ),
        (
            "glb-without-bin.glb",
            glb_from(&serde_json::to_vec(&good.json_with(None)).unwrap(), None),
            Fails("binary chunk, which the file lacks"),
        ),
        (
            "glb-version.glb",
            with_glb_header(&glb, |b| b[4] = 1),
            Fails("not a valid GLB file: version 1"),
        ),
        (
            "glb-long.glb",
            with_glb_header(&glb, |b| b[8..12].copy_from_slice(&9999u32.to_le_bytes())),
            Fails("the header says 9999 bytes"),
        ),
        (
            "glb-short.glb",
            with_glb_header(&glb, |b| b[8..12].copy_from_slice(&3u32.to_le_bytes())),
            Fails("leaves no room for a JSON chunk"),
        ),
        (
            "glb-chunk.glb",
            with_glb_header(&glb, |b| b[12..16].copy_from_slice(&u32::MAX.to_le_bytes())),
            Fails("chunk 0 at byte 12 says 4294967295 bytes"),
        ),
        (
            "glb-not-json.glb",
            with_glb_header(&glb, |b| b[16..20].copy_from_slice(b"BIN\0")),
            Fails("the first chunk is of type"),
        ),
        ("glb-cut.glb", glb[..30].to_vec(), Fails("not a valid GLB file")),
        (
            "glb-header-only.glb",
            b"glTF\x02\0\0".to_vec(),
            Fails("shorter than the 12-byte header"),
        ),
        (
            "bad-json.gltf",
            b"{\"asset\": {\"version\": \"2.0\"},".to_vec(),
            Fails("not a valid glTF file: EOF"),
        ),
        (
            "no-asset.gltf",
            b"{\"scenes\": []}".to_vec(),
            Fails("missing field `asset`"),
        ),
        ("empty.gltf", Vec::new(), Fails("not a valid glTF file")),
        (
            "huge-count.glb",
            edited(&good, |j| j["accessors"][0]["count"] = 4_000_000_000u64.into()),
            Fails("4000000000 vertices exceed the limit"),
        ),
        (
            "huge-index-count.glb",
            {
                let mut doc = triangle_doc();
                let idx = doc.ints(&[0, 1, 2], U16, "SCALAR", false);
                doc.json["meshes"][0]["primitives"][0]["indices"] = idx.into();
                edited(&doc, |j| j["accessors"][1]["count"] = 3_000_000_000u64.into())
            },
            Fails("1000000000 triangles exceed the limit"),
        ),
        (
            "huge-index-view.glb",
            {
                let mut doc = triangle_doc();
                let idx = doc.ints(&[0, 1, 2], U16, "SCALAR", false);
                doc.json["meshes"][0]["primitives"][0]["indices"] = idx.into();
                edited(&doc, |j| j["accessors"][1]["count"] = 3_000_000u64.into())
            },
            Fails("3000000 elements from byte 0 run past the end of buffer view 1"),
        ),
        (
            "sparse-without-data.glb",
            edited(&good, |j| {
                j["accessors"][0] = json!({"componentType": FLOAT, "count": 2_000_000, "type": "VEC3",
                    "min": [0, 0, 0], "max": [0, 0, 0],
                    "sparse": {"count": 1, "indices": {"bufferView": 0, "componentType": U8},
                               "values": {"bufferView": 0}}});
            }),
            Fails("2000000 elements with no buffer view exceed the limit of 1048576"),
        ),
        (
            "sparse-read-twice.glb",
            edited(&good, |j| {
                j["accessors"][0] = json!({"componentType": FLOAT, "count": 600_000, "type": "VEC3",
                    "min": [0, 0, 0], "max": [0, 0, 0],
                    "sparse": {"count": 1, "indices": {"bufferView": 0, "componentType": U8},
                               "values": {"bufferView": 0}}});
                let p = j["meshes"][0]["primitives"][0].clone();
                j["meshes"][0]["primitives"] = json!([p.clone(), p]);
            }),
            Fails("600000 elements with no buffer view exceed the limit of 1048576 for all such accessors"),
        ),
        (
            "sparse-index-past-count.glb",
            edited(&good, |j| {
                j["accessors"][0] = json!({"componentType": FLOAT, "count": 3, "type": "VEC3",
                    "sparse": {"count": 1, "indices": {"bufferView": 0, "byteOffset": 22, "componentType": U8},
                               "values": {"bufferView": 0}}});
            }),
            Fails("sparse index 128 is past its 3 elements"),
        ),
        (
            "too-many-vertices.glb",
            many.glb(),
            Fails("40000000 vertices exceed the limit of 33554432"),
        ),
        (
            "wrong-type.glb",
            edited(&good, |j| j["accessors"][0]["type"] = "VEC2".into()),
            Fails("is VEC2 but must be VEC3"),
        ),
        (
            "vector-indices.glb",
            edited(&good, |j| j["meshes"][0]["primitives"][0]["indices"] = 0.into()),
            Fails("is VEC3 but must be SCALAR"),
        ),
        (
            "float-indices.glb",
            {
                let mut doc = triangle_doc();
                let idx = doc.floats(&[0.0, 1.0, 2.0], "SCALAR");
                doc.json["meshes"][0]["primitives"][0]["indices"] = idx.into();
                doc.glb()
            },
            Fails("indices must be unsigned bytes, shorts or ints, not F32"),
        ),
        (
            "only-points.glb",
            edited(&good, |j| j["meshes"][0]["primitives"][0]["mode"] = 0.into()),
            Fails("no triangles to draw"),
        ),
    ];
    for (name, bytes, expect) in cases {
        let path = d.join(name);
        std::fs::write(&path, &bytes).unwrap();
        let result = load_scene(&path);
        match (expect, result) {
            (Loads(warning), Ok(scene)) => {
                assert!(scene.triangle_count() > 0, "{name}");
                if warning.is_empty() {
                    assert!(scene.warnings.is_empty(), "{name}: {:?}", scene.warnings);
                } else {
                    let w = scene.warnings.iter().find(|w| w.contains(warning));
                    let w = w.unwrap_or_else(|| panic!("{name}: no `{warning}` in {:?}", scene.warnings));
                    assert!(w.starts_with(&path.display().to_string()), "{name}: {w}");
                }
            }
            (Fails(msg), Err(e)) => {
                let e = e.to_string();
                assert!(e.contains(msg), "{name}: `{msg}` not in: {e}");
                assert!(e.starts_with(&path.display().to_string()), "{name}: {e}");
                assert_eq!(e.lines().count(), 1, "{name}: one line: {e}");
            }
            (Loads(_), Err(e)) => panic!("{name} should load: {e}"),
            (Fails(_), Ok(s)) => panic!("{name} should fail, loaded with {:?}", s.warnings),
        }
    }
    // The missing file is named in full.
    let e = load_scene(&d.join("missing-bin.gltf")).unwrap_err().to_string();
    assert!(e.contains(&d.join("nowhere.bin").display().to_string()), "{e}");
}

#[test]
fn content_decides_the_loader_where_the_extension_lies() {
    let d = dir("sniffing");
    let doc = triangle_doc();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "really-glb.obj",
            doc.glb(),
            "is a binary glTF (GLB) file despite its name",
        ),
        (
            "really-glb.gltf",
            doc.glb(),
            "is a binary glTF (GLB) file despite its name",
        ),
        (
            "really-gltf.glb",
            doc.embedded(),
            "is a glTF JSON file despite its name",
        ),
        (
            "really-obj.gltf",
            b"v 0 0 0\nv 0 0 1\nv 1 0 0\nf 1 2 3\n".to_vec(),
            "is an OBJ file despite its name",
        ),
        ("unnamed.dat", doc.glb(), ""),
    ];
    for (name, bytes, warning) in cases {
        let path = d.join(name);
        std::fs::write(&path, bytes).unwrap();
        let s = load_scene(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(s.triangle_count(), 1, "{name}");
        if warning.is_empty() {
            assert!(s.warnings.is_empty(), "{name}: {:?}", s.warnings);
        } else {
            assert!(
                s.warnings
                    .iter()
                    .any(|w| w.starts_with(&path.display().to_string()) && w.contains(warning)),
                "{name}: {:?}",
                s.warnings
            );
        }
    }
    // A broken GLB named .glb reports as GLB, not as OBJ text.
    let e = load_scene_bytes(b"\x00\x01\x02", "broken.glb", &NoResources).unwrap_err();
    assert!(matches!(e, SceneError::Glb { .. }), "{e}");
    assert!(e.to_string().starts_with("broken.glb: not a valid GLB file: "), "{e}");
}

#[test]
fn external_files_come_through_the_resource_reader() {
    let (doc, _) = hierarchy_doc();
    let json = serde_json::to_vec(&doc.json_with(Some("parts/scene%20data.bin".into()))).unwrap();
    // In memory, as files dropped together on a page (folders lost).
    let files = MemoryResources::new().with("scene data.bin", doc.bin.clone());
    let s = load_scene_bytes(&json, "dropped.gltf", &files).unwrap();
    assert_eq!(s.triangle_count(), 16);
    // With no files, the buffer is named in the error.
    let e = load_scene_bytes(&json, "alone.gltf", &NoResources)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("alone.gltf: cannot read buffer 0 `parts/scene data.bin`: "),
        "{e}"
    );
    // Embedded data needs no files.
    assert_eq!(
        load_scene_bytes(&doc.embedded(), "e.gltf", &NoResources)
            .unwrap()
            .triangle_count(),
        16
    );
    // OBJ reads its MTL and textures the same way, textures beside their MTL.
    let obj = b"mtllib mats/m.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let files = MemoryResources::new()
        .with("mats/m.mtl", b"newmtl red\nKd 1 0 0\nmap_Kd t.png\n".to_vec())
        .with("mats/t.png", png(2, 2, [9, 8, 7, 255]));
    let s = load_scene_bytes(obj, "m.obj", &files).unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert_eq!(s.vertices[0].color, [255, 0, 0, 255]);
    assert_eq!(
        s.materials[1].texture.as_ref().unwrap().get_pixel(0, 0).0,
        [9, 8, 7, 255]
    );
    let s = load_scene_bytes(obj, "m.obj", &NoResources).unwrap();
    assert!(
        s.warnings.iter().any(|w| w.contains("material library not loaded")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn a_red_gltf_box_above_the_water_shows_red_pixels() {
    let Some(ctx) = gpu() else { return };
    // A unit cube (24 vertices, flat normals) placed and scaled by its node, red by its factor.
    let mut d = Doc::new();
    let (mut p, mut n, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let mut normal = Vec3::ZERO;
            normal[axis] = sign;
            let (u, v) = (
                normal.any_orthonormal_vector(),
                normal.cross(normal.any_orthonormal_vector()),
            );
            let base = p.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                p.push((normal + u * a + v * b) * 0.5);
                n.push(normal);
            }
            let quad = [base, base + 1, base + 2, base, base + 2, base + 3];
            let face = (p[base as usize + 1] - p[base as usize]).cross(p[base as usize + 2] - p[base as usize]);
            if face.dot(normal) > 0.0 {
                idx.extend(quad);
            } else {
                idx.extend(quad.iter().rev());
            }
        }
    }
    let pos = d.positions(&p);
    let nor = d.floats(&n.iter().flat_map(|v| v.to_array()).collect::<Vec<_>>(), "VEC3");
    let ind = d.ints(&idx, U16, "SCALAR", false);
    let red = d.push(
        "materials",
        json!({"pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.0, 0.0, 1.0]}}),
    );
    let mesh = d.mesh(
        "Box",
        vec![json!({"attributes": {"POSITION": pos, "NORMAL": nor}, "indices": ind, "material": red})],
    );
    let node = d.node(json!({"mesh": mesh, "translation": [0.0, 2.25, -10.0], "scale": [4.0, 3.5, 4.0]}));
    d.scene(&[node]);
    let mut scene = load_scene_bytes(&d.glb(), "box.glb", &NoResources).unwrap();
    scene.water_height = Some(0.0);
    assert!((scene.bounds.min.y - 0.5).abs() < 1e-5 && (scene.bounds.max.y - 4.0).abs() < 1e-5);
    let camera = Camera {
        eye: Vec3::new(0.0, 4.0, 12.0),
        target: Vec3::new(0.0, 0.0, -10.0),
        fov_y_degrees: 60.0,
        near: 0.1,
        far: 500.0,
    };
    let img = render(&ctx, &scene, &frame(camera, calm_params(), DebugView::Final), 256, 192);
    img.save(out_dir().join("gltf-red-box.png")).ok();
    let red = count(&img, is_red);
    assert!(red > 500, "the red glTF box is drawn ({red} red pixels)");
    // It stands above the water, so the reflection pass holds it too.
    let reflection = render(
        &ctx,
        &scene,
        &frame(camera, calm_params(), DebugView::Reflection),
        256,
        192,
    );
    let mirrored = count(&reflection, is_red);
    assert!(
        mirrored > 200,
        "the red glTF box is in the reflection ({mirrored} red pixels)"
    );
}

#[test]
fn a_node_named_water_is_a_body_of_water_not_ground() {
    // As Blender exports a scene: a rock, and a plane whose node is `Water`
    // (its mesh `Plane.001`), moved up 1.5 m and scaled to 20 m x 10 m.
    let (p, n) = octahedron();
    let mut d = Doc::new();
    let pos = d.positions(&p);
    let nor = d.floats(&n.iter().flat_map(|v| v.to_array()).collect::<Vec<_>>(), "VEC3");
    let idx = d.ints(&(0..24).collect::<Vec<u32>>(), U16, "SCALAR", false);
    let rock = d.mesh(
        "Rock",
        vec![json!({"attributes": {"POSITION": pos, "NORMAL": nor}, "indices": idx})],
    );
    let quad = [
        Vec3::new(-1.0, 0.0, -1.0),
        Vec3::new(-1.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, 1.0),
        Vec3::new(1.0, 0.0, -1.0),
    ];
    let qpos = d.positions(&quad);
    let qidx = d.ints(&[0, 1, 2, 0, 2, 3], U16, "SCALAR", false);
    let plane = d.mesh(
        "Plane.001",
        vec![json!({"attributes": {"POSITION": qpos}, "indices": qidx})],
    );
    let r = d.node(json!({"name": "Rock", "mesh": rock}));
    let w = d.node(json!({"name": "Water", "mesh": plane, "translation": [4.0, 1.5, 0.0], "scale": [10.0, 1.0, 5.0]}));
    d.scene(&[r, w]);
    let scene = load_doc(&d, "lake.glb");
    assert_eq!(scene.triangle_count(), 8, "the water plane was drawn as ground");
    assert_eq!(scene.water_bodies.len(), 1);
    let body = &scene.water_bodies[0];
    assert_eq!(body.name, "Water");
    assert_eq!(body.level, 1.5);
    assert_eq!(body.shape, water_core::WaterShape::Rect([-6.0, -5.0, 14.0, 5.0]));
}
