//! One entry point for scene files: OBJ, glTF 2.0 (`.gltf`) and binary
//! glTF (`.glb`), picked by what the bytes are (a GLB header, a JSON
//! object, OBJ text) and by the extension only where the bytes do not say.
//! External files (glTF buffers and images, OBJ material libraries and
//! textures) come through a [`ResourceReader`], so the same loaders read
//! from a folder, from memory (files dropped together on a web page) or
//! from nothing at all.

use crate::scene::Scene;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A scene file that cannot be used. Every message starts with the file's
/// shown path and is one line.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("{path}: not a valid OBJ file: {message}")]
    Parse { path: String, message: String },
    #[error("{path}: no triangles to draw (faces with at least 3 valid vertices)")]
    NoTriangles { path: String },
    #[error("{path}: {count} vertices exceed the limit of {limit}")]
    TooLarge { path: String, count: usize, limit: usize },
    #[error("{path}: {count} triangles exceed the limit of {limit}")]
    TooManyTriangles { path: String, count: usize, limit: usize },
    /// The glTF JSON, or what it says about its buffers, views and accessors, is wrong.
    #[error("{path}: not a valid glTF file: {message}")]
    Gltf { path: String, message: String },
    /// The binary container of a `.glb` is wrong (header or chunk lengths).
    #[error("{path}: not a valid GLB file: {message}")]
    Glb { path: String, message: String },
    /// `extensionsRequired` names an extension this loader does not read.
    #[error("{path}: unsupported required extension `{extension}`")]
    UnsupportedExtension { path: String, extension: String },
    /// The file places nothing in a scene.
    #[error("{path}: no scene: {message}")]
    NoScene { path: String, message: String },
    /// An external or embedded file the scene needs cannot be had.
    #[error("{path}: cannot read {what}: {message}")]
    Resource {
        path: String,
        what: String,
        message: String,
    },
}

/// Where a scene's external files come from: glTF `.bin` buffers and
/// images, OBJ `.mtl` libraries and their textures.
pub trait ResourceReader {
    /// Reads the file at `relative_path`: relative to the scene file's
    /// folder, `/`-separated (glTF URIs are percent-decoded first).
    fn read(&self, relative_path: &str) -> Result<Vec<u8>, std::io::Error>;

    /// How the file is named in messages (a filesystem reader gives the
    /// whole path); by default the relative path itself.
    fn shown(&self, relative_path: &str) -> String {
        relative_path.to_string()
    }
}

/// Files on disk, relative to a folder (the scene file's own).
#[derive(Clone, Debug)]
pub struct FsResources {
    dir: PathBuf,
}

impl FsResources {
    /// Files relative to `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    /// Files relative to the folder that holds `scene_file`.
    pub fn beside(scene_file: &Path) -> Self {
        Self::new(scene_file.parent().map(Path::to_path_buf).unwrap_or_default())
    }
}

impl ResourceReader for FsResources {
    fn read(&self, relative_path: &str) -> Result<Vec<u8>, std::io::Error> {
        std::fs::read(self.dir.join(relative_path))
    }

    fn shown(&self, relative_path: &str) -> String {
        self.dir.join(relative_path).display().to_string()
    }
}

/// No external files: every read fails with `NotFound` (a scene from bytes
/// that must be self-contained, such as a GLB or a glTF with data URIs).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoResources;

impl ResourceReader for NoResources {
    fn read(&self, relative_path: &str) -> Result<Vec<u8>, std::io::Error> {
        Err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("no external files are available (`{relative_path}`)"),
        ))
    }
}

/// Files held in memory by name, such as those dropped together on a web
/// page. A path is looked up as given (normalised: `\` as `/`, `.` and `..`
/// resolved), then, where no file has that path, by its last component if
/// exactly one file has that name (dropped files lose their folders).
#[derive(Clone, Debug, Default)]
pub struct MemoryResources {
    files: HashMap<String, Vec<u8>>,
}

impl MemoryResources {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (or replaces) a file.
    pub fn insert(&mut self, path: &str, bytes: Vec<u8>) {
        self.files.insert(normalize(path), bytes);
    }

    /// With one more file.
    pub fn with(mut self, path: &str, bytes: Vec<u8>) -> Self {
        self.insert(path, bytes);
        self
    }
}

impl<S: AsRef<str>> FromIterator<(S, Vec<u8>)> for MemoryResources {
    fn from_iter<I: IntoIterator<Item = (S, Vec<u8>)>>(iter: I) -> Self {
        let mut m = Self::new();
        for (path, bytes) in iter {
            m.insert(path.as_ref(), bytes);
        }
        m
    }
}

impl ResourceReader for MemoryResources {
    fn read(&self, relative_path: &str) -> Result<Vec<u8>, std::io::Error> {
        let key = normalize(relative_path);
        if let Some(bytes) = self.files.get(&key) {
            return Ok(bytes.clone());
        }
        let name = key.rsplit('/').next().unwrap_or("");
        let mut same_name = self.files.iter().filter(|(k, _)| k.rsplit('/').next() == Some(name));
        match (same_name.next(), same_name.next()) {
            (Some((_, bytes)), None) if !name.is_empty() => Ok(bytes.clone()),
            _ => Err(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("no file `{relative_path}` among the files given"),
            )),
        }
    }
}

/// `\` as `/`, no empty or `.` components, `..` taken off the path before it.
fn normalize(path: &str) -> String {
    let mut parts: Vec<&str> = Vec::new();
    for part in path.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => {
                if parts.last().is_some_and(|p| *p != "..") {
                    parts.pop();
                } else {
                    parts.push("..");
                }
            }
            p => parts.push(p),
        }
    }
    parts.join("/")
}

/// `name` relative to the folder of the relative file `beside` (an absolute
/// `name` stays as it is).
pub(crate) fn sibling(beside: &str, name: &str) -> String {
    let dir = Path::new(beside).parent().unwrap_or(Path::new(""));
    dir.join(name).to_string_lossy().into_owned()
}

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
        Format::Obj => crate::obj::load_obj_from(bytes, shown_name, resources)?,
        Format::Glb if !bytes.starts_with(b"glTF") => {
            return Err(SceneError::Glb {
                path: shown_name.to_string(),
                message: "it does not start with `glTF`".into(),
            });
        }
        Format::Gltf | Format::Glb => crate::gltf_scene::load_gltf_bytes(bytes, shown_name, resources)?,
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
    fn memory_resources_find_files_by_path_then_by_name() {
        let m = MemoryResources::new()
            .with("models/a.bin", vec![1])
            .with("b.png", vec![2])
            .with("x/c.mtl", vec![3])
            .with("y/c.mtl", vec![4]);
        assert_eq!(m.read("models/a.bin").unwrap(), vec![1]);
        assert_eq!(m.read("./models/../models/a.bin").unwrap(), vec![1]);
        assert_eq!(m.read("models\\a.bin").unwrap(), vec![1]);
        // Dropped files lose their folders.
        assert_eq!(m.read("textures/b.png").unwrap(), vec![2]);
        assert_eq!(m.read("a.bin").unwrap(), vec![1]);
        // Ambiguous names are not guessed.
        assert_eq!(m.read("x/c.mtl").unwrap(), vec![3]);
        assert!(m.read("c.mtl").is_err());
        assert!(m.read("").is_err());
        let e = NoResources.read("s.bin").unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::NotFound);
    }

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
        assert_eq!(sibling("mats/m.mtl", "t.png"), "mats/t.png");
        assert_eq!(sibling("m.mtl", "t.png"), "t.png");
    }
}
