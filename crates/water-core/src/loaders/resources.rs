//! What the scene loaders share: the [`ResourceReader`] through which they
//! read a scene's external files, its implementations, and [`SceneError`](crate::error::SceneError).
//! The OBJ and glTF loaders and the format dispatch in `loader` all use
//! this module; it uses none of them (re-exported from `loader` and the
//! crate root).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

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
    /// No files yet.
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
    fn siblings_are_relative_to_the_folder_of_their_file() {
        assert_eq!(sibling("mats/m.mtl", "t.png"), "mats/t.png");
        assert_eq!(sibling("m.mtl", "t.png"), "t.png");
    }
}
