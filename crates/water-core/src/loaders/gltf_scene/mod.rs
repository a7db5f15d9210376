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

mod accessors;
mod glb;
mod materials;
mod nodes;
mod primitives;
mod scene;
mod uris;

use crate::error::SceneError;
use crate::loaders::resources::ResourceReader;
use crate::mesh::scene::Scene;
use glb::split_glb;
use gltf::json;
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

impl Loader<'_> {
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
}
