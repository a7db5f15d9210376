//! Parameter presets: the same JSON that `render --params` reads, written
//! atomically (a temporary file, then a rename) so a crash never leaves a
//! broken preset.

use std::path::Path;
use water_core::WaterParams;

/// The preset file's text (what `save` writes and a web page downloads), if the parameters are valid.
pub fn to_text(params: &WaterParams) -> Result<String, String> {
    params.validate().map_err(|e| format!("not saved: {e}"))?;
    Ok(params.to_json() + "\n")
}

pub fn save(path: &Path, params: &WaterParams) -> Result<(), String> {
    let text = to_text(params)?;
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: {e}", path.display())
    })
}

pub fn load(path: &Path) -> Result<WaterParams, String> {
    WaterParams::load(path).map(|(p, _)| p).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn save_then_load_gives_the_same_parameters() {
        let dir = std::env::temp_dir().join(format!("water-presets-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.json");
        let p = WaterParams {
            fresnel_power: 2.5,
            sun_color: [0.3, 0.6, 0.9],
            ..Default::default()
        };
        save(&path, &p).unwrap();
        assert_eq!(load(&path).unwrap(), p);
        assert!(!dir.join("p.json.tmp").exists());
        let bad = WaterParams {
            fresnel_power: f32::NAN,
            ..Default::default()
        };
        assert!(save(&path, &bad).is_err());
        assert_eq!(load(&path).unwrap(), p, "a failed save leaves the old preset");
        std::fs::remove_dir_all(&dir).ok();
    }
}
