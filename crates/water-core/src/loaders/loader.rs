//! One entry point for scene files: OBJ, glTF 2.0 (`.gltf`) and binary
//! glTF (`.glb`), picked by what the bytes are (a GLB header, a JSON
//! object, OBJ text) and by the extension only where the bytes do not say.
//! External files (glTF buffers and images, OBJ material libraries and
//! textures) come through a [`ResourceReader`], so the same loaders read
//! from a folder, from memory (files dropped together on a web page) or
//! from nothing at all.

use crate::mesh::scene::Scene;
use std::path::Path;

pub use crate::error::SceneError;
pub use crate::loaders::resources::{FsResources, MemoryResources, NoResources, ResourceReader};

/// What a scene file's bytes are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Obj,
    Gltf,
    Glb,
}

impl Format {
    fn name(self) -> &'static str {
        match self {
            Format::Obj => "an OBJ",
            Format::Gltf => "a glTF JSON",
            Format::Glb => "a binary glTF (GLB)",
        }
    }

    fn from_extension(shown_path: &str) -> Option<Format> {
        let ext = Path::new(shown_path).extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Some(Format::Obj),
            "gltf" => Some(Format::Gltf),
            "glb" => Some(Format::Glb),
            _ => None,
        }
    }

    /// What the content says, where it says it clearly.
    fn sniff(bytes: &[u8]) -> Option<Format> {
        if bytes.starts_with(b"glTF") {
            return Some(Format::Glb);
        }
        let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
        let first = text.iter().position(|b| !b.is_ascii_whitespace()).map(|i| text[i]);
        if first == Some(b'{') {
            return Some(Format::Gltf);
        }
        // OBJ: the first statement (after blank and comment lines) is an OBJ keyword.
        let head = &text[..text.len().min(4096)];
        let head = match std::str::from_utf8(head) {
            Ok(s) => s,
            Err(e) => std::str::from_utf8(&head[..e.valid_up_to()]).unwrap_or(""),
        };
        let statement = head
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#'))?;
        let keyword = statement.split_whitespace().next()?;
        const OBJ: &[&str] = &[
            "v", "vt", "vn", "vp", "f", "l", "p", "o", "g", "s", "mtllib", "usemtl", "cstype", "deg", "curv", "surf",
        ];
        OBJ.contains(&keyword).then_some(Format::Obj)
    }
}

/// Loads a scene file (`.obj`, `.gltf` or `.glb`) with its external files
/// from beside it. The loader follows the content where the extension is
/// wrong (with a warning). Problems that leave a usable scene (a missing
/// texture, bad triangles, lines and points) are [`Scene::warnings`].
pub fn load_scene(path: &Path) -> Result<Scene, SceneError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: shown.clone(),
        source,
    })?;
    load_scene_bytes(&bytes, &shown, &FsResources::beside(path))
}

/// Loads a scene from memory. `shown_name` names it in messages (and its
/// extension is the fallback where the content is unclear); `resources`
/// gives the files it refers to.
pub fn load_scene_bytes(bytes: &[u8], shown_name: &str, resources: &dyn ResourceReader) -> Result<Scene, SceneError> {
    let by_name = Format::from_extension(shown_name);
    let by_content = Format::sniff(bytes);
    let format = by_content.or(by_name).unwrap_or(Format::Obj);
    let mut scene = match format {
        Format::Obj => crate::loaders::obj::load_obj_from(bytes, shown_name, resources)?,
        Format::Glb if !bytes.starts_with(b"glTF") => {
            return Err(SceneError::Glb {
                path: shown_name.to_string(),
                message: "it does not start with `glTF`".into(),
            });
        }
        Format::Gltf | Format::Glb => crate::loaders::gltf_scene::load_gltf_bytes(bytes, shown_name, resources)?,
    };
    if let (Some(named), Some(is)) = (by_name, by_content)
        && named != is
    {
        let w = format!(
            "{shown_name}: the file is {} file despite its name; read as such",
            is.name()
        );
        log::warn!("{w}");
        scene.warnings.insert(0, w);
    }
    Ok(scene)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn content_decides_where_it_is_clear() {
        assert_eq!(Format::sniff(b"glTF\x02\0\0\0"), Some(Format::Glb));
        assert_eq!(Format::sniff(b"\xef\xbb\xbf \n {\"asset\":{}}"), Some(Format::Gltf));
        assert_eq!(Format::sniff(b"# made by hand\n\nv 0 0 0\n"), Some(Format::Obj));
        assert_eq!(Format::sniff(b"mtllib a.mtl\n"), Some(Format::Obj));
        assert_eq!(Format::sniff(b""), None);
        assert_eq!(Format::sniff(b"\x00\x01garbage"), None);
        assert_eq!(Format::from_extension("a/B.GLB"), Some(Format::Glb));
        assert_eq!(Format::from_extension("a.txt"), None);
    }
}
