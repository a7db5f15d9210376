//! glTF 2.0 scenes: `.gltf` (external `.bin` and images, or base64 data
//! URIs) and binary `.glb`.
//!
//! The JSON is read into `gltf-json`'s types; the GLB container, buffers,
//! views and accessors are read here with every offset, stride and count
//! checked against the bytes actually present (the `gltf` crate's reader
//! and GLB splitter can panic on bad lengths), so a bad file is an error
//! or a warning naming it, never a panic.
//!
//! What is drawn: every triangle primitive of the default scene (else the
//! first scene; a file with nodes but no scenes draws its root nodes, with
//! a warning; one with no nodes is an error), each placed by its node's
//! world matrix (`matrix` or TRS down the hierarchy). Normals go through
//! the inverse transpose; a mirrored node (negative determinant) has its
//! triangles reversed so front faces stay front. Strips and fans become
//! lists; points and lines are skipped with a warning. Vertex colour is
//! `COLOR_0 * baseColorFactor` (both linear) stored as sRGB; the base
//! colour texture and its sampler's wrap modes go into the material.
//! Skins, morph targets, cameras, lights and the other PBR inputs are not
//! read.

use crate::gpu::gpu_types::GpuVertex;
use crate::gpu::maps::decode_image;
use crate::loaders::obj::MAX_VERTICES;
use crate::loaders::resources::{ResourceReader, SceneError};
use crate::mesh::scene::{Aabb, Chunk, Material, Scene, TRIANGLES_PER_CHUNK, WrapMode, split_spatially};
use base64::DecodeError;
use base64::engine::{DecodePaddingMode, Engine as _, GeneralPurpose, GeneralPurposeConfig};
use glam::{Mat3, Mat4, Quat, Vec3};
use gltf::json;
use json::accessor::{ComponentType, Type};
use json::mesh::{Mode, Semantic};
use json::validation::Checked;
use std::borrow::Cow;
use std::collections::HashMap;

/// Most triangles accepted from one file, instances included.
pub const MAX_TRIANGLES: usize = 1 << 26;

/// Most elements read from accessors with no buffer view (all zeros but
/// their sparse values), all of them together: their counts are not backed
/// by any data, so they are bounded.
pub const MAX_IMPLICIT_ELEMENTS: usize = 1 << 20;

/// Extensions this loader reads, which a file may therefore require.
/// (`KHR_mesh_quantization` only widens the accessor types allowed, and
/// every accessor is read through the same converter.)
pub const SUPPORTED_REQUIRED_EXTENSIONS: &[&str] = &["KHR_mesh_quantization", "KHR_texture_transform"];

const GLB_JSON: u32 = 0x4E4F_534A;
const GLB_BIN: u32 = 0x004E_4942;

/// How many problems of one kind are named before they are counted.
const LISTED: usize = 3;

/// Loads glTF JSON or GLB bytes; `shown` names the file in messages.
pub(crate) fn load_gltf_bytes(bytes: &[u8], shown: &str, resources: &dyn ResourceReader) -> Result<Scene, SceneError> {
    let glb = bytes.starts_with(b"glTF");
    let (json_bytes, bin) = if glb { split_glb(bytes, shown)? } else { (bytes, None) };
    let json_bytes = json_bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(json_bytes);
    let gltf_err = |message: String| SceneError::Gltf {
        path: shown.to_string(),
        message,
    };

    // A required extension we lack is the error, whatever else the file
    // holds that we cannot read (its JSON may not even fit our types).
    let unsupported = |required: &[String]| {
        required
            .iter()
            .find(|e| !SUPPORTED_REQUIRED_EXTENSIONS.contains(&e.as_str()))
            .map(|ext| SceneError::UnsupportedExtension {
                path: shown.to_string(),
                extension: ext.clone(),
            })
    };
    let root: json::Root = match serde_json::from_slice(json_bytes) {
        Ok(root) => root,
        Err(e) => {
            #[derive(serde::Deserialize)]
            struct Required {
                #[serde(default, rename = "extensionsRequired")]
                required: Vec<String>,
            }
            let required = serde_json::from_slice::<Required>(json_bytes).map_or(Vec::new(), |r| r.required);
            return Err(unsupported(&required).unwrap_or_else(|| gltf_err(e.to_string())));
        }
    };
    if let Some(e) = unsupported(&root.extensions_required) {
        return Err(e);
    }

    let mut loader = Loader {
        root: &root,
        shown,
        resources,
        bin,
        glb,
        buffers: HashMap::new(),
        images: HashMap::new(),
        implicit_left: MAX_IMPLICIT_ELEMENTS,
        warnings: Vec::new(),
    };
    let scene = loader.build()?;
    Ok(scene)
}

/// The JSON chunk and the BIN chunk (if any) of a GLB, lengths checked.
fn split_glb<'a>(bytes: &'a [u8], shown: &str) -> Result<(&'a [u8], Option<&'a [u8]>), SceneError> {
    let err = |message: String| SceneError::Glb {
        path: shown.to_string(),
        message,
    };
    let u32_at = |o: usize| {
        bytes
            .get(o..o + 4)
            .map_or(0, |b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    if bytes.len() < 12 {
        return Err(err(format!("{} bytes is shorter than the 12-byte header", bytes.len())));
    }
    let version = u32_at(4);
    if version != 2 {
        return Err(err(format!("version {version} (only glTF 2 is read)")));
    }
    let length = u32_at(8) as usize;
    if length > bytes.len() {
        return Err(err(format!(
            "the header says {length} bytes but the file has {} (truncated?)",
            bytes.len()
        )));
    }
    if length < 20 {
        return Err(err(format!(
            "the header's length of {length} bytes leaves no room for a JSON chunk"
        )));
    }
    let (mut json, mut bin) = (None, None);
    let mut offset = 12;
    let mut index = 0;
    while offset < length {
        if length - offset < 8 {
            return Err(err(format!(
                "{} stray bytes at byte {offset}, too few for a chunk header",
                length - offset
            )));
        }
        let chunk_length = u32_at(offset) as usize;
        let kind = u32_at(offset + 4);
        let start = offset + 8;
        if chunk_length > length - start {
            return Err(err(format!(
                "chunk {index} at byte {offset} says {chunk_length} bytes but {} remain",
                length - start
            )));
        }
        let body = &bytes[start..start + chunk_length];
        match (index, kind) {
            (0, GLB_JSON) => json = Some(body),
            (0, _) => {
                return Err(err(format!("the first chunk is of type {kind:#010x}, not JSON")));
            }
            (_, GLB_JSON) => return Err(err(format!("a second JSON chunk at byte {offset}"))),
            (_, GLB_BIN) if bin.is_none() => bin = Some(body),
            // Unknown chunks are skipped, as the format says.
            _ => {}
        }
        offset = start + chunk_length;
        index += 1;
    }
    match json {
        Some(json) => Ok((json, bin)),
        None => Err(err("no JSON chunk".into())),
    }
}

/// The bytes of one buffer view, checked to lie inside its buffer.
#[derive(Clone, Copy, Debug)]
struct ViewRange {
    buffer: usize,
    start: usize,
    len: usize,
    stride: Option<usize>,
}

/// A material's inputs that go into vertices.
#[derive(Clone, Copy, Debug)]
struct MaterialInputs {
    /// Linear RGB base colour factor.
    factor: Vec3,
    /// Which `TEXCOORD_n` the base colour texture reads.
    tex_coord: u32,
    /// The base colour texture's `KHR_texture_transform` as a 2x3 matrix,
    /// rows `[a, b, c]` with `u' = a u + b v + c` (offset, rotation, scale).
    uv_transform: Option<[[f32; 3]; 2]>,
}

/// `KHR_texture_transform`'s `T * R * S` on UV coordinates as a 2x3 matrix;
/// `None` where a value is not finite.
fn uv_transform(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> Option<[[f32; 3]; 2]> {
    if !(offset.iter().chain(&scale).all(|v| v.is_finite()) && rotation.is_finite()) {
        return None;
    }
    let (sin, cos) = rotation.sin_cos();
    Some([
        [cos * scale[0], sin * scale[1], offset[0]],
        [-sin * scale[0], cos * scale[1], offset[1]],
    ])
}

/// One primitive read in its mesh's own space, before any node places it.
struct Primitive {
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    uvs: Option<Vec<[f32; 2]>>,
    /// Linear RGB, 0..1.
    colors: Option<Vec<Vec3>>,
    /// In the file's winding, indices in range.
    triangles: Vec<[u32; 3]>,
    /// Index into the scene's materials.
    material: u32,
}

struct Loader<'a> {
    root: &'a json::Root,
    shown: &'a str,
    resources: &'a dyn ResourceReader,
    bin: Option<&'a [u8]>,
    /// Whether the file is a GLB (whose buffer 0 may be its BIN chunk).
    glb: bool,
    buffers: HashMap<usize, Cow<'a, [u8]>>,
    images: HashMap<usize, Result<image::RgbaImage, String>>,
    /// What remains of [`MAX_IMPLICIT_ELEMENTS`].
    implicit_left: usize,
    warnings: Vec<String>,
}

fn component_size(c: ComponentType) -> usize {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

fn component_count(t: Type) -> usize {
    match t {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

fn type_name(t: Type) -> &'static str {
    match t {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

/// One component as a float: normalised integers to 0..1 (unsigned) or
/// -1..1 (signed), as glTF says; `b` holds exactly the component's bytes.
fn to_f32(c: ComponentType, normalized: bool, b: &[u8]) -> f32 {
    match c {
        ComponentType::I8 => {
            let v = b[0] as i8 as f32;
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        ComponentType::U8 => {
            let v = b[0] as f32;
            if normalized { v / 255.0 } else { v }
        }
        ComponentType::I16 => {
            let v = i16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized { (v / 32767.0).max(-1.0) } else { v }
        }
        ComponentType::U16 => {
            let v = u16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized { v / 65535.0 } else { v }
        }
        ComponentType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
        ComponentType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

/// One unsigned integer component (indices).
fn to_u32(c: ComponentType, _normalized: bool, b: &[u8]) -> u32 {
    match c {
        ComponentType::U8 | ComponentType::I8 => b[0] as u32,
        ComponentType::U16 | ComponentType::I16 => u16::from_le_bytes([b[0], b[1]]) as u32,
        ComponentType::U32 | ComponentType::F32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

/// Linear 0..1 to the sRGB curve.
fn linear_to_srgb(c: f32) -> f32 {
    let c = if c.is_finite() { c.clamp(0.0, 1.0) } else { 1.0 };
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// `det(m) * inverse(m)^T` scaled to the sign of the determinant: the
/// inverse transpose up to a positive factor, finite even where `m` is
/// singular (normals are renormalised afterwards).
fn normal_matrix(m: &Mat4) -> Mat3 {
    let a = Mat3::from_mat4(*m);
    let (x, y, z) = (a.x_axis, a.y_axis, a.z_axis);
    Mat3::from_cols(y.cross(z), z.cross(x), x.cross(y)) * a.determinant().signum()
}

/// A node's own transform, `None` where it is not finite.
fn local_matrix(node: &json::Node) -> Option<Mat4> {
    let m = match node.matrix {
        Some(m) => Mat4::from_cols_array(&m),
        None => {
            let t = Vec3::from(node.translation.unwrap_or([0.0; 3]));
            let s = Vec3::from(node.scale.unwrap_or([1.0; 3]));
            let r = node.rotation.map_or(Quat::IDENTITY, |q| Quat::from_array(q.0));
            if !r.is_finite() {
                return None;
            }
            let r = if r.length_squared() > 1e-12 {
                r.normalize()
            } else {
                Quat::IDENTITY
            };
            Mat4::from_scale_rotation_translation(s, r, t)
        }
    };
    m.is_finite().then_some(m)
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

/// How the base64 of data URIs is decoded: the standard alphabet (RFC 4648
/// §4, which RFC 2397 data URIs and the glTF specification use), padding
/// optional (none, short or full; `=` only at the end, at most two),
/// non-zero bits after the last byte ignored.
const BASE64: GeneralPurpose = GeneralPurpose::new(
    &base64::alphabet::STANDARD,
    GeneralPurposeConfig::new()
        .with_decode_padding_mode(DecodePaddingMode::Indifferent)
        .with_decode_allow_trailing_bits(true),
);

/// `base64` (standard alphabet, padding optional, ASCII whitespace such as
/// line breaks ignored) to bytes; an error is one line with the offset in
/// `text`.
fn decode_base64(text: &str) -> Result<Vec<u8>, String> {
    let symbols: Cow<'_, [u8]> = if text.bytes().any(|b| b.is_ascii_whitespace()) {
        Cow::Owned(text.bytes().filter(|b| !b.is_ascii_whitespace()).collect())
    } else {
        Cow::Borrowed(text.as_bytes())
    };
    // Where the `n`th symbol (whitespace left out) is in `text`.
    let at = |n: usize| {
        text.bytes()
            .enumerate()
            .filter(|(_, b)| !b.is_ascii_whitespace())
            .nth(n)
            .map_or(text.len(), |(i, _)| i)
    };
    // The character (not just the byte) at a symbol's offset, and the offset.
    let shown = |n: usize| {
        let mut i = at(n);
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        let c = text[i..].chars().next().unwrap_or('?');
        format!("{c:?} at {i}")
    };
    BASE64.decode(&symbols).map_err(|e| match e {
        DecodeError::InvalidByte(n, b'=') => format!("misplaced base64 padding at {}", at(n)),
        DecodeError::InvalidByte(n, _) => format!("invalid base64 character {}", shown(n)),
        DecodeError::InvalidLength(_) => "base64 data ends mid-byte".into(),
        DecodeError::InvalidLastSymbol(n, _) => format!("invalid last base64 character {}", shown(n)),
        DecodeError::InvalidPadding => "invalid base64 padding".into(),
    })
}

/// `%XX` escapes decoded (a `%` without two hex digits after it stays as it
/// is); what they decode to must be UTF-8.
fn percent_decode(uri: &str) -> Result<Cow<'_, str>, std::str::Utf8Error> {
    percent_encoding::percent_decode_str(uri).decode_utf8()
}

/// Whether a URI has a scheme (`http:`, `file:`), not counting a Windows
/// drive letter.
fn has_scheme(uri: &str) -> bool {
    match uri.find(':') {
        Some(i) if i > 1 => {
            let scheme = &uri[..i];
            scheme.starts_with(|c: char| c.is_ascii_alphabetic())
                && scheme
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
        }
        _ => false,
    }
}

impl<'a> Loader<'a> {
    fn err(&self, message: String) -> SceneError {
        SceneError::Gltf {
            path: self.shown.to_string(),
            message,
        }
    }

    fn warn(&mut self, message: String) {
        self.warnings.push(format!("{}: {message}", self.shown));
    }

    fn mesh_label(&self, mesh: usize) -> String {
        match self.root.meshes.get(mesh).and_then(|m| m.name.as_deref()) {
            Some(name) => format!("mesh {mesh} (`{name}`)"),
            None => format!("mesh {mesh}"),
        }
    }

    /// The bytes a URI names: a base64 data URI or a relative path through
    /// the resource reader. `what` is what they are for ("buffer 0").
    fn resolve_uri(&self, uri: &str, what: &str) -> Result<(Vec<u8>, String), SceneError> {
        let resource_err = |what: String, message: String| SceneError::Resource {
            path: self.shown.to_string(),
            what,
            message,
        };
        if uri.len() >= 5 && uri[..5].eq_ignore_ascii_case("data:") {
            let Some((header, payload)) = uri[5..].split_once(',') else {
                return Err(resource_err(
                    format!("{what} (data URI)"),
                    "the data URI has no `,`".into(),
                ));
            };
            if !header.to_ascii_lowercase().ends_with(";base64") {
                return Err(resource_err(
                    format!("{what} (data URI)"),
                    "the data URI is not base64".into(),
                ));
            }
            let bytes = decode_base64(payload).map_err(|e| resource_err(format!("{what} (data URI)"), e))?;
            return Ok((bytes, format!("{} {what} (data URI)", self.shown)));
        }
        let shown_uri = || uri.chars().take(60).collect::<String>();
        if has_scheme(uri) {
            return Err(resource_err(
                format!("{what} `{}`", shown_uri()),
                "only relative paths and data: URIs are read".into(),
            ));
        }
        let relative = percent_decode(uri).map_err(|_| {
            resource_err(
                format!("{what} `{}`", shown_uri()),
                "its %-escapes do not decode to UTF-8 text".into(),
            )
        })?;
        let shown_file = self.resources.shown(&relative);
        let bytes = self
            .resources
            .read(&relative)
            .map_err(|e| resource_err(format!("{what} `{shown_file}`"), e.to_string()))?;
        Ok((bytes, shown_file))
    }

    /// Makes sure buffer `index` is loaded and as long as it says.
    fn load_buffer(&mut self, index: usize) -> Result<(), SceneError> {
        if self.buffers.contains_key(&index) {
            return Ok(());
        }
        let Some(buffer) = self.root.buffers.get(index) else {
            return Err(self.err(format!("buffer {index} does not exist")));
        };
        let data: Cow<'a, [u8]> = match (&buffer.uri, self.bin) {
            (Some(uri), _) => Cow::Owned(self.resolve_uri(uri, &format!("buffer {index}"))?.0),
            (None, Some(bin)) if index == 0 => Cow::Borrowed(bin),
            (None, None) if index == 0 && self.glb => {
                return Err(self.err("buffer 0 refers to the GLB's binary chunk, which the file lacks".into()));
            }
            (None, _) => return Err(self.err(format!("buffer {index} has no uri"))),
        };
        let declared = buffer.byte_length.0;
        if (data.len() as u64) < declared {
            return Err(self.err(format!(
                "buffer {index} holds {} bytes but its byteLength is {declared} (truncated?)",
                data.len()
            )));
        }
        self.buffers.insert(index, data);
        Ok(())
    }

    fn buffer_data(&self, index: usize) -> &[u8] {
        self.buffers.get(&index).map_or(&[], |b| b.as_ref())
    }

    /// Buffer view `index`, loaded and checked to lie inside its buffer.
    fn view_range(&mut self, index: usize, what: &str) -> Result<ViewRange, SceneError> {
        let Some(view) = self.root.buffer_views.get(index) else {
            return Err(self.err(format!("{what}: buffer view {index} does not exist")));
        };
        let buffer = view.buffer.value();
        self.load_buffer(buffer)?;
        let held = self.buffer_data(buffer).len() as u64;
        let start = view.byte_offset.map_or(0, |o| o.0);
        let len = view.byte_length.0;
        let end = start.checked_add(len).filter(|&e| e <= held);
        let Some(end) = end else {
            return Err(self.err(format!(
                "{what}: buffer view {index} covers bytes {start}..{} of buffer {buffer}, which holds {held}",
                start.saturating_add(len)
            )));
        };
        let stride = match view.byte_stride {
            Some(s) if !(4..=252).contains(&s.0) => {
                return Err(self.err(format!(
                    "{what}: buffer view {index} has byteStride {} (it must be 4 to 252)",
                    s.0
                )));
            }
            s => s.map(|s| s.0),
        };
        Ok(ViewRange {
            buffer,
            start: start as usize,
            len: (end - start) as usize,
            stride,
        })
    }

    fn view_bytes(&self, r: &ViewRange) -> &[u8] {
        self.buffer_data(r.buffer).get(r.start..r.start + r.len).unwrap_or(&[])
    }

    /// The element count of accessor `index`, if it exists.
    fn accessor_count(&self, index: usize) -> Option<u64> {
        self.root.accessors.get(index).map(|a| a.count.0)
    }

    /// Accessor `index` as `count * components` values, each component
    /// converted by `convert`; `allowed` are the element types accepted.
    /// Every byte read is checked to lie inside its view first.
    fn read_accessor<T: Copy + Default>(
        &mut self,
        index: usize,
        what: &str,
        allowed: &[Type],
        integer_only: bool,
        convert: fn(ComponentType, bool, &[u8]) -> T,
    ) -> Result<(Vec<T>, usize), SceneError> {
        let root = self.root;
        let Some(acc) = root.accessors.get(index) else {
            return Err(self.err(format!("{what}: accessor {index} does not exist")));
        };
        let what = format!("accessor {index} ({what})");
        let Checked::Valid(json::accessor::GenericComponentType(comp)) = acc.component_type else {
            return Err(self.err(format!("{what}: invalid componentType")));
        };
        let Checked::Valid(ty) = acc.type_ else {
            return Err(self.err(format!("{what}: invalid type")));
        };
        if !allowed.contains(&ty) {
            let names: Vec<&str> = allowed.iter().map(|&t| type_name(t)).collect();
            return Err(self.err(format!(
                "{what}: is {} but must be {}",
                type_name(ty),
                names.join(" or ")
            )));
        }
        if integer_only && !matches!(comp, ComponentType::U8 | ComponentType::U16 | ComponentType::U32) {
            return Err(self.err(format!(
                "{what}: indices must be unsigned bytes, shorts or ints, not {comp:?}"
            )));
        }
        let n = component_count(ty);
        let size = component_size(comp);
        let elem = n * size;
        let count = usize::try_from(acc.count.0).unwrap_or(usize::MAX);
        let normalized = acc.normalized;

        let mut out: Vec<T>;
        if let Some(view) = acc.buffer_view {
            let r = self.view_range(view.value(), &what)?;
            let stride = r.stride.unwrap_or(elem);
            if stride < elem {
                return Err(self.err(format!(
                    "{what}: byteStride {stride} of buffer view {} is less than the {elem} bytes of one element",
                    view.value()
                )));
            }
            let offset = acc.byte_offset.map_or(0, |o| o.0);
            if count > 0 {
                let need = (count as u64 - 1)
                    .checked_mul(stride as u64)
                    .and_then(|v| v.checked_add(offset))
                    .and_then(|v| v.checked_add(elem as u64));
                if need.is_none_or(|need| need > r.len as u64) {
                    return Err(self.err(format!(
                        "{what}: {count} elements from byte {offset} run past the end of buffer view {}, which holds {} bytes",
                        view.value(),
                        r.len
                    )));
                }
            }
            let bytes = self.view_bytes(&r);
            let offset = offset as usize;
            out = Vec::with_capacity(count * n);
            for i in 0..count {
                let at = offset + i * stride;
                for j in 0..n {
                    let b = &bytes[at + j * size..at + (j + 1) * size];
                    out.push(convert(comp, normalized, b));
                }
            }
        } else {
            if acc.sparse.is_none() {
                return Err(self.err(format!("{what}: has neither bufferView nor sparse values")));
            }
            if count > self.implicit_left {
                return Err(self.err(format!(
                    "{what}: {count} elements with no buffer view exceed the limit of {MAX_IMPLICIT_ELEMENTS} for all such accessors"
                )));
            }
            self.implicit_left -= count;
            out = vec![T::default(); count * n];
        }

        if let Some(sparse) = &acc.sparse {
            let s = usize::try_from(sparse.count.0).unwrap_or(usize::MAX);
            if s > count {
                return Err(self.err(format!("{what}: {s} sparse values for {count} elements")));
            }
            let Checked::Valid(json::accessor::IndexComponentType(index_comp)) = sparse.indices.component_type else {
                return Err(self.err(format!("{what}: invalid sparse index componentType")));
            };
            let index_size = component_size(index_comp);
            let ri = self.view_range(sparse.indices.buffer_view.value(), &format!("{what} sparse indices"))?;
            let rv = self.view_range(sparse.values.buffer_view.value(), &format!("{what} sparse values"))?;
            let (io, vo) = (sparse.indices.byte_offset.0, sparse.values.byte_offset.0);
            let fits = |offset: u64, each: usize, r: &ViewRange| {
                (s as u64)
                    .checked_mul(each as u64)
                    .and_then(|v| v.checked_add(offset))
                    .is_some_and(|end| end <= r.len as u64)
            };
            if !fits(io, index_size, &ri) {
                return Err(self.err(format!("{what}: sparse indices run past the end of their buffer view")));
            }
            if !fits(vo, elem, &rv) {
                return Err(self.err(format!("{what}: sparse values run past the end of their buffer view")));
            }
            let (ib, vb) = (self.view_bytes(&ri), self.view_bytes(&rv));
            let (io, vo) = (io as usize, vo as usize);
            for k in 0..s {
                let at = io + k * index_size;
                let target = to_u32(index_comp, false, &ib[at..at + index_size]) as usize;
                if target >= count {
                    return Err(self.err(format!("{what}: sparse index {target} is past its {count} elements")));
                }
                for j in 0..n {
                    let at = vo + k * elem + j * size;
                    out[target * n + j] = convert(comp, normalized, &vb[at..at + size]);
                }
            }
        }
        Ok((out, n))
    }

    fn read_floats(&mut self, index: usize, what: &str, allowed: &[Type]) -> Result<(Vec<f32>, usize), SceneError> {
        self.read_accessor(index, what, allowed, false, to_f32)
    }

    /// The base colour texture of a material as an image and wrap modes;
    /// the error is a message for a warning.
    fn texture(&mut self, texture: usize) -> Result<(image::RgbaImage, [WrapMode; 2]), String> {
        let root = self.root;
        let Some(tex) = root.textures.get(texture) else {
            return Err(format!("texture {texture} does not exist"));
        };
        let mut wrap = [WrapMode::Repeat; 2];
        if let Some(s) = tex.sampler {
            let Some(sampler) = root.samplers.get(s.value()) else {
                return Err(format!("sampler {} does not exist", s.value()));
            };
            for (w, mode) in wrap.iter_mut().zip([sampler.wrap_s, sampler.wrap_t]) {
                *w = match mode {
                    Checked::Valid(json::texture::WrappingMode::ClampToEdge) => WrapMode::ClampToEdge,
                    Checked::Valid(json::texture::WrappingMode::MirroredRepeat) => WrapMode::MirrorRepeat,
                    _ => WrapMode::Repeat,
                };
            }
        }
        let source = tex.source.value();
        if !self.images.contains_key(&source) {
            let decoded = self.decode(source);
            self.images.insert(source, decoded);
        }
        match &self.images[&source] {
            Ok(img) => Ok((img.clone(), wrap)),
            Err(e) => Err(e.clone()),
        }
    }

    fn decode(&mut self, index: usize) -> Result<image::RgbaImage, String> {
        let Some(image) = self.root.images.get(index) else {
            return Err(format!("image {index} does not exist"));
        };
        let what = format!("image {index}");
        let (bytes, shown): (Cow<[u8]>, String) = match (&image.uri, image.buffer_view) {
            (Some(uri), _) => {
                let (bytes, shown) = self.resolve_uri(uri, &what).map_err(|e| {
                    let e = e.to_string();
                    e.strip_prefix(&format!("{}: ", self.shown)).unwrap_or(&e).to_string()
                })?;
                (Cow::Owned(bytes), shown)
            }
            (None, Some(view)) => {
                let r = self.view_range(view.value(), &what).map_err(|e| {
                    let e = e.to_string();
                    e.strip_prefix(&format!("{}: ", self.shown)).unwrap_or(&e).to_string()
                })?;
                (Cow::Borrowed(self.view_bytes(&r)), format!("{} {what}", self.shown))
            }
            (None, None) => return Err(format!("{what} has neither uri nor bufferView")),
        };
        decode_image(&bytes, &shown).map_err(|e| e.to_string())
    }

    /// Our materials (0 the untextured default, glTF's `i` as `i + 1`) and
    /// what each puts into vertices.
    fn materials(&mut self) -> (Vec<Material>, Vec<MaterialInputs>) {
        let white = MaterialInputs {
            factor: Vec3::ONE,
            tex_coord: 0,
            uv_transform: None,
        };
        let mut materials = vec![Material::default()];
        let mut inputs = vec![white];
        for (i, m) in self.root.materials.iter().enumerate() {
            let pbr = &m.pbr_metallic_roughness;
            let f = pbr.base_color_factor.0;
            let factor = Vec3::new(f[0], f[1], f[2]);
            let factor = if factor.is_finite() {
                factor.clamp(Vec3::ZERO, Vec3::ONE)
            } else {
                Vec3::ONE
            };
            let label = match &m.name {
                Some(name) => format!("material {i} (`{name}`)"),
                None => format!("material {i}"),
            };
            let mut material = Material {
                name: m.name.clone().unwrap_or_else(|| format!("material {i}")),
                ..Material::default()
            };
            let mut tex_coord = 0;
            let mut transform = None;
            if let Some(info) = &pbr.base_color_texture {
                match self.texture(info.index.value()) {
                    Ok((img, wrap)) => {
                        material.texture = Some(img);
                        material.wrap = wrap;
                        tex_coord = info.tex_coord;
                        if let Some(t) = info.extensions.as_ref().and_then(|e| e.texture_transform.as_ref()) {
                            transform = uv_transform(t.offset.0, t.rotation.0, t.scale.0);
                            if transform.is_none() {
                                self.warn(format!(
                                    "{label}: KHR_texture_transform has a value that is not finite; the texture is not transformed"
                                ));
                            }
                            tex_coord = t.tex_coord.unwrap_or(tex_coord);
                        }
                    }
                    Err(e) => self.warn(format!(
                        "{label}: base colour texture skipped, its factor alone is used: {e}"
                    )),
                }
            }
            materials.push(material);
            inputs.push(MaterialInputs {
                factor,
                tex_coord,
                uv_transform: transform,
            });
        }
        (materials, inputs)
    }

    /// The nodes to draw from and whether the file named them as a scene.
    fn scene_roots(&mut self) -> Result<Vec<usize>, SceneError> {
        let root = self.root;
        let scene = match root.scene {
            Some(i) => match root.scenes.get(i.value()) {
                Some(s) => Some(s),
                None => return Err(self.err(format!("the default scene {} does not exist", i.value()))),
            },
            None => root.scenes.first(),
        };
        if let Some(scene) = scene {
            return Ok(scene.nodes.iter().map(|n| n.value()).collect());
        }
        if root.nodes.is_empty() {
            return Err(SceneError::NoScene {
                path: self.shown.to_string(),
                message: "the file has no scenes and no nodes, so nothing is placed to be drawn".into(),
            });
        }
        // No scene: draw the nodes that are no node's child.
        let mut is_child = vec![false; root.nodes.len()];
        for node in &root.nodes {
            for c in node.children.iter().flatten() {
                if let Some(slot) = is_child.get_mut(c.value()) {
                    *slot = true;
                }
            }
        }
        let roots: Vec<usize> = (0..root.nodes.len()).filter(|&i| !is_child[i]).collect();
        self.warn(format!(
            "the file has no scenes; drawing its {} root nodes",
            roots.len()
        ));
        Ok(roots)
    }

    /// Every mesh placed by the scene's hierarchy: `(mesh, world matrix)`.
    /// Each node is visited once; a node that is its own ancestor is an
    /// error, one reached through a second parent is drawn once.
    /// Every mesh placed by the scene's nodes: (mesh, world transform, node).
    fn instances(&mut self) -> Result<Vec<(usize, Mat4, usize)>, SceneError> {
        enum Step {
            Enter(usize, Mat4, Option<usize>),
            Exit(usize),
        }
        let root = self.root;
        let roots = self.scene_roots()?;
        let mut state = vec![0u8; root.nodes.len()];
        let mut stack: Vec<Step> = roots
            .iter()
            .rev()
            .map(|&n| Step::Enter(n, Mat4::IDENTITY, None))
            .collect();
        let mut instances = Vec::new();
        let (mut shared, mut bad_transforms) = (Vec::new(), Vec::new());
        while let Some(step) = stack.pop() {
            let (n, parent_world, parent) = match step {
                Step::Exit(n) => {
                    state[n] = 2;
                    continue;
                }
                Step::Enter(n, m, p) => (n, m, p),
            };
            let Some(node) = root.nodes.get(n) else {
                return Err(self.err(match parent {
                    Some(p) => format!("node {p} lists child {n}, which does not exist"),
                    None => format!("the scene lists node {n}, which does not exist"),
                }));
            };
            match state[n] {
                1 => {
                    return Err(self.err(format!("the node hierarchy loops: node {n} is its own ancestor")));
                }
                2 => {
                    shared.push(n);
                    continue;
                }
                _ => {}
            }
            state[n] = 1;
            stack.push(Step::Exit(n));
            let Some(local) = local_matrix(node) else {
                bad_transforms.push(n);
                continue;
            };
            let world = parent_world * local;
            if let Some(mesh) = node.mesh {
                if mesh.value() >= root.meshes.len() {
                    return Err(self.err(format!(
                        "node {n} refers to mesh {}, which does not exist",
                        mesh.value()
                    )));
                }
                instances.push((mesh.value(), world, n));
            }
            for c in node.children.iter().flatten().rev() {
                stack.push(Step::Enter(c.value(), world, Some(n)));
            }
        }
        let list = |v: &[usize]| {
            let named: Vec<String> = v.iter().take(LISTED).map(|n| n.to_string()).collect();
            let more = v.len().saturating_sub(LISTED);
            if more > 0 {
                format!("{} and {more} more", named.join(", "))
            } else {
                named.join(", ")
            }
        };
        if !shared.is_empty() {
            let l = list(&shared);
            self.warn(format!(
                "{} nodes reached a second time (a node has one parent) drawn once: {l}",
                shared.len()
            ));
        }
        if !bad_transforms.is_empty() {
            let l = list(&bad_transforms);
            self.warn(format!(
                "{} nodes with a non-finite transform skipped with their children: {l}",
                bad_transforms.len()
            ));
        }
        Ok(instances)
    }

    /// Whether a primitive is drawn (a triangle mode with positions), and
    /// how many vertices and at most how many triangles it adds.
    fn primitive_size(&self, p: &json::mesh::Primitive) -> Option<(u64, u64)> {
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
    fn primitive(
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

        let material = match p.material {
            Some(m) if m.value() + 1 < inputs.len() => m.value() as u32 + 1,
            Some(m) => {
                self.warn(format!(
                    "{label}: material {} does not exist; the default is used",
                    m.value()
                ));
                0
            }
            None => 0,
        };
        let MaterialInputs {
            tex_coord,
            uv_transform,
            ..
        } = inputs[material as usize];

        // An optional attribute whose count differs from POSITION's is left out.
        let attribute = |this: &mut Self, semantic: Semantic, name: String| -> Option<usize> {
            let a = p.attributes.get(&Checked::Valid(semantic))?.value();
            match this.accessor_count(a) {
                Some(c) if c == count as u64 => Some(a),
                Some(c) => {
                    this.warn(format!(
                        "{label}: {name} has {c} elements but POSITION has {count}; ignored"
                    ));
                    None
                }
                None => Some(a), // read_accessor names the missing accessor
            }
        };
        let normals = match attribute(self, Semantic::Normals, "NORMAL".into()) {
            Some(a) => {
                let (v, _) = self.read_floats(a, &format!("NORMAL of {label}"), &[Type::Vec3])?;
                Some(v.chunks_exact(3).map(Vec3::from_slice).collect())
            }
            None => None,
        };
        let uv_name = format!("TEXCOORD_{tex_coord}");
        let uvs = match attribute(self, Semantic::TexCoords(tex_coord), uv_name.clone()) {
            Some(a) => {
                let (v, _) = self.read_floats(a, &format!("{uv_name} of {label}"), &[Type::Vec2])?;
                Some(
                    v.chunks_exact(2)
                        .map(|c| {
                            let uv = if c[0].is_finite() && c[1].is_finite() {
                                [c[0], c[1]]
                            } else {
                                [0.0, 0.0]
                            };
                            match uv_transform {
                                Some([a, b]) => {
                                    [a[0] * uv[0] + a[1] * uv[1] + a[2], b[0] * uv[0] + b[1] * uv[1] + b[2]]
                                        .map(|v| if v.is_finite() { v } else { 0.0 })
                                }
                                None => uv,
                            }
                        })
                        .collect(),
                )
            }
            None => None,
        };
        let colors = match attribute(self, Semantic::Colors(0), "COLOR_0".into()) {
            Some(a) => {
                // Integer colours are normalised whatever the flag says (glTF allows no other kind).
                let (v, n) = self.read_accessor(
                    a,
                    &format!("COLOR_0 of {label}"),
                    &[Type::Vec3, Type::Vec4],
                    false,
                    |c, _, b| to_f32(c, true, b),
                )?;
                Some(
                    v.chunks_exact(n)
                        .map(|c| {
                            let rgb = Vec3::new(c[0], c[1], c[2]);
                            if rgb.is_finite() {
                                rgb.clamp(Vec3::ZERO, Vec3::ONE)
                            } else {
                                Vec3::ONE
                            }
                        })
                        .collect(),
                )
            }
            None => None,
        };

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
        Ok(Some(Primitive {
            positions,
            normals,
            uvs,
            colors,
            triangles,
            material,
        }))
    }

    fn build(&mut self) -> Result<Scene, SceneError> {
        let root = self.root;
        let instances = self.instances()?;

        // Sizes first, from the counts alone: nothing is allocated for a
        // count until it is known to fit the limits.
        let (mut vertex_total, mut triangle_total) = (0u64, 0u64);
        for &(mesh, _, _) in &instances {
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

        let (materials, inputs) = self.materials();
        // Each mesh is read once however many nodes place it.
        let mut meshes: HashMap<usize, Vec<Primitive>> = HashMap::new();
        for &(mesh, _, _) in &instances {
            if meshes.contains_key(&mesh) {
                continue;
            }
            let mut prims = Vec::new();
            for index in 0..root.meshes[mesh].primitives.len() {
                if let Some(p) = self.primitive(mesh, index, &inputs)? {
                    prims.push(p);
                }
            }
            meshes.insert(mesh, prims);
        }

        let mut vertices: Vec<GpuVertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut chunks = Vec::new();
        let mut non_finite = 0usize;
        let mut water_bodies = Vec::new();
        for (mesh, world, node) in &instances {
            let normal_from_local = normal_matrix(world);
            let mirrored = world.determinant() < 0.0;
            // A node or mesh named `water*`: a body of water, not ground.
            let names = [root.nodes[*node].name.as_deref(), root.meshes[*mesh].name.as_deref()];
            let water_name = names
                .into_iter()
                .flatten()
                .find(|n| crate::bodies::from_mesh::is_water_name(n));
            if let Some(name) = water_name {
                let (mut positions, mut tris) = (Vec::new(), Vec::new());
                for prim in &meshes[mesh] {
                    let base = positions.len() as u32;
                    positions.extend(prim.positions.iter().map(|&p| world.transform_point3(p)));
                    tris.extend(prim.triangles.iter().map(|t| t.map(|i| base + i)));
                }
                tris.retain(|t: &[u32; 3]| t.iter().all(|&i| positions[i as usize].is_finite()));
                match crate::bodies::from_mesh::body_from_mesh(name, &positions, &tris) {
                    Ok(body) => {
                        water_bodies.push(body);
                        continue;
                    }
                    Err(why) => self.warn(format!(
                        "node {node} (`{name}`) is named as water but {why}; drawn as ground"
                    )),
                }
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
                let normals: Vec<Vec3> = match &prim.normals {
                    Some(n) => n
                        .iter()
                        .map(|&n| (normal_from_local * n).normalize_or(Vec3::Y))
                        .collect(),
                    None => {
                        // Area-weighted face normals, from the winding as drawn.
                        let mut sum = vec![Vec3::ZERO; positions.len()];
                        for t in &tris {
                            let [pa, pb, pc] = t.map(|i| positions[i as usize]);
                            let n = (pb - pa).cross(pc - pa);
                            for &i in t {
                                sum[i as usize] += n;
                            }
                        }
                        sum.into_iter().map(|n| n.normalize_or(Vec3::Y)).collect()
                    }
                };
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_with_and_without_padding() {
        assert_eq!(decode_base64("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(decode_base64("aGVsbG8").unwrap(), b"hello");
        assert_eq!(decode_base64("aGVs\nbG8h").unwrap(), b"hello!");
        assert_eq!(decode_base64("").unwrap(), b"");
        assert!(decode_base64("aGVsbG8*").is_err());
        assert!(decode_base64("a").is_err());
        assert!(decode_base64("aGk=aGk=").is_err());
        // Bits after the last byte are ignored, so is short padding; more
        // than two `=` are not base64.
        assert_eq!(decode_base64("aGVsbG9").unwrap(), b"hello");
        assert_eq!(decode_base64("aGVsbA=").unwrap(), b"hell");
        assert!(decode_base64("aGk===").is_err());
        assert!(decode_base64("aGk=\n=").is_err());
        // The standard alphabet only (the URL-safe one is not what data URIs use).
        assert!(decode_base64("aGk-").is_err());
        // Offsets are into the text as given, whitespace included.
        assert_eq!(
            decode_base64("aG\r\nVs*").unwrap_err(),
            "invalid base64 character '*' at 6"
        );
        assert_eq!(
            decode_base64("aGVsbG8\u{e9}").unwrap_err(),
            "invalid base64 character '\u{e9}' at 7"
        );
        assert_eq!(decode_base64("aGk=aGk=").unwrap_err(), "misplaced base64 padding at 3");
        assert_eq!(decode_base64("a").unwrap_err(), "base64 data ends mid-byte");
    }

    #[test]
    fn uris_are_percent_decoded_and_schemes_refused() {
        assert_eq!(percent_decode("my%20model.bin").unwrap(), "my model.bin");
        assert_eq!(percent_decode("100%.bin").unwrap(), "100%.bin");
        assert_eq!(percent_decode("%C3%A9t%c3%a9.bin").unwrap(), "\u{e9}t\u{e9}.bin");
        assert!(percent_decode("a%FF.bin").is_err());
        assert!(has_scheme("http://example.com/a.bin"));
        assert!(has_scheme("file:///a.bin"));
        assert!(!has_scheme("C:/models/a.bin"));
        assert!(!has_scheme("a.bin"));
    }

    #[test]
    fn the_normal_matrix_is_the_inverse_transpose_up_to_scale() {
        let m = Mat4::from_scale_rotation_translation(
            Vec3::new(2.0, -0.5, 3.0),
            Quat::from_rotation_y(0.7) * Quat::from_rotation_x(-0.3),
            Vec3::new(1.0, 2.0, 3.0),
        );
        let expected = Mat3::from_mat4(m).inverse().transpose();
        let got = normal_matrix(&m);
        for n in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(1.0, 2.0, -3.0)] {
            let (a, b) = ((expected * n).normalize(), (got * n).normalize());
            assert!(a.distance(b) < 1e-5, "{a} {b}");
        }
    }

    #[test]
    fn glb_lengths_are_checked() {
        let shown = "x.glb";
        let e = split_glb(b"glTF\x02\0\0\0\x08\0\0\0", shown).unwrap_err().to_string();
        assert!(e.starts_with("x.glb: not a valid GLB file: "), "{e}");
        // A length below the header's own size (the gltf crate underflows here).
        let e = split_glb(b"glTF\x02\0\0\0\x04\0\0\0", shown).unwrap_err().to_string();
        assert!(e.contains("no room"), "{e}");
    }
}
