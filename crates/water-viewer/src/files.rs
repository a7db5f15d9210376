//! Files handed to the viewer as bytes: dropped on the web page (a browser
//! gives names and contents, never paths) or picked with the page's file
//! dialog. A scene comes with the files it refers to (an OBJ with its MTL
//! and textures, a glTF with its `.bin` and images); `.json` files are
//! parameter presets.

use std::path::Path;
use std::sync::{Arc, Mutex};
use water_core::{Scene, WaterParams, scene::MemoryResources};

/// Files whose bytes were read asynchronously, waiting for the next frame.
#[derive(Debug, Default)]
pub struct Incoming {
    /// `(name, bytes)` of each file, or why it could not be read.
    pub files: Vec<(String, Result<Vec<u8>, String>)>,
}

/// Shared between the app and the tasks reading files.
pub type Inbox = Arc<Mutex<Vec<Incoming>>>;

fn extension(name: &str) -> String {
    Path::new(name)
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Whether a file is a parameter preset (by its name).
pub fn is_preset(name: &str) -> bool {
    extension(name) == "json"
}

/// Parses a preset file's bytes (the `--params` format). Errors name the file.
pub fn preset_from_bytes(
    name: &str,
    bytes: &[u8],
) -> Result<(WaterParams, Option<Vec<water_core::WaterBody>>), String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("{name}: not UTF-8 text: {e}"))?;
    // A preset may hold the viewer's bodies of water under `"bodies"`.
    let mut value: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("{name}: {e}"))?;
    let params_text = match value.as_object_mut().and_then(|o| o.remove("bodies")) {
        Some(_) => value.to_string(),
        None => text.to_string(),
    };
    let params = WaterParams::from_json(&params_text).map_err(|e| format!("{name}: {e}"))?;
    let bodies = crate::presets::bodies_of(text, &params, name)?;
    Ok((params, bodies))
}

/// The scene among files dropped together: the first `.gltf`, `.glb` or
/// `.obj` (or the only file, whatever its name), loaded with the others as
/// the files it refers to. Returns the scene file's name and the scene.
pub fn scene_from_files(files: &[(String, Vec<u8>)]) -> Result<(String, Scene), String> {
    let is_scene = |name: &str| matches!(extension(name).as_str(), "gltf" | "glb" | "obj");
    let main = files
        .iter()
        .position(|(name, _)| is_scene(name))
        .or((files.len() == 1).then_some(0))
        .ok_or_else(|| {
            let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
            format!(
                "none of the files is a scene (.obj, .gltf or .glb): {}",
                if names.is_empty() {
                    "no files".to_string()
                } else {
                    names.join(", ")
                }
            )
        })?;
    let resources: MemoryResources = files
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != main)
        .map(|(_, (name, bytes))| (name.as_str(), bytes.clone()))
        .collect();
    let (name, bytes) = &files[main];
    water_core::scene::load_scene_bytes(bytes, name, &resources)
        .map(|scene| (name.clone(), scene))
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRIANGLE: &[u8] = b"mtllib m.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

    #[test]
    fn an_obj_dropped_with_its_mtl_uses_it() {
        let files = vec![
            ("m.mtl".to_string(), b"newmtl red\nKd 1 0 0\n".to_vec()),
            ("tri.obj".to_string(), TRIANGLE.to_vec()),
        ];
        let (name, scene) = scene_from_files(&files).unwrap();
        assert_eq!(name, "tri.obj");
        assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
        // Alone, the MTL is missing: a warning, and the scene still loads.
        let (_, alone) = scene_from_files(&files[1..]).unwrap();
        assert!(
            alone.warnings.iter().any(|w| w.contains("m.mtl")),
            "{:?}",
            alone.warnings
        );
    }

    #[test]
    fn the_scene_file_is_found_by_extension_or_alone() {
        let named_oddly = vec![("triangle.txt".to_string(), TRIANGLE.to_vec())];
        assert!(
            scene_from_files(&named_oddly).is_ok(),
            "a single file is read by its content"
        );
        let e = scene_from_files(&[("a.png".into(), vec![1]), ("b.bin".into(), vec![2])]).unwrap_err();
        assert!(
            e.contains("none of the files is a scene") && e.contains("a.png, b.bin"),
            "{e}"
        );
        let e = scene_from_files(&[("bad.obj".into(), b"v 1 2\nf 1 2 3\n".to_vec())]).unwrap_err();
        assert!(e.starts_with("bad.obj:"), "{e}");
    }

    #[test]
    fn presets_parse_and_name_their_file() {
        assert!(is_preset("My.JSON") && !is_preset("scene.obj"));
        let p = WaterParams {
            fresnel_power: 3.5,
            ..Default::default()
        };
        assert_eq!(preset_from_bytes("p.json", p.to_json().as_bytes()).unwrap(), (p, None));
        let e = preset_from_bytes("p.json", b"{ \"fresnel_pwr\": 2 }").unwrap_err();
        assert!(e.starts_with("p.json:") && e.contains("fresnel_power"), "{e}");
        assert!(
            preset_from_bytes("p.json", &[0xff, 0xfe])
                .unwrap_err()
                .contains("UTF-8")
        );
    }
}
