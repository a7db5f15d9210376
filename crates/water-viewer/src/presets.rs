//! Parameter presets: the same JSON that `render --params` reads, written
//! atomically (a temporary file, then a rename) so a crash never leaves a
//! broken preset.

use std::path::Path;
use water_core::{WaterBody, WaterParams};

/// The preset file's text (what `save` writes and a web page downloads), if
/// the parameters are valid: every parameter, and the bodies of water under
/// `"bodies"` when there are any (`render --params` and `--water` read both).
pub fn to_text(params: &WaterParams, bodies: &[WaterBody]) -> Result<String, String> {
    params.validate().map_err(|e| format!("not saved: {e}"))?;
    if bodies.is_empty() {
        return Ok(params.to_json() + "\n");
    }
    let mut value = serde_json::to_value(params).map_err(|e| format!("not saved: {e}"))?;
    if let Some(o) = value.as_object_mut() {
        o.insert(
            "bodies".into(),
            serde_json::to_value(bodies).map_err(|e| format!("not saved: {e}"))?,
        );
    }
    Ok(serde_json::to_string_pretty(&value).unwrap_or_default() + "\n")
}

pub fn save(path: &Path, params: &WaterParams, bodies: &[WaterBody]) -> Result<(), String> {
    let text = to_text(params, bodies)?;
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: {e}", path.display())
    })
}

/// A preset's parameters and its bodies of water (`None` when it has no
/// `"bodies"`: a preset of parameters alone leaves the bodies as they are).
pub fn load(path: &Path) -> Result<(WaterParams, Option<Vec<WaterBody>>), String> {
    let (params, _) = WaterParams::load(path).map_err(|e| e.to_string())?;
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((params, bodies_of(&text, &params, &path.display().to_string())?))
}

/// The bodies of a preset's text (its `"bodies"`, `None` without), their
/// looks over `params`.
pub fn bodies_of(text: &str, params: &WaterParams, shown: &str) -> Result<Option<Vec<WaterBody>>, String> {
    let has_bodies = serde_json::from_str::<serde_json::Value>(text)
        .ok()
        .is_some_and(|v| v.get("bodies").is_some());
    if !has_bodies {
        return Ok(None);
    }
    water_core::bodies::bodies_from_json(text, params, shown)
        .map(Some)
        .map_err(|e| e.to_string())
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
        save(&path, &p, &[]).unwrap();
        assert_eq!(load(&path).unwrap(), (p, None));
        // With bodies of water: both come back, and `render --params` reads
        // the parameters of the same file.
        let bodies = vec![
            WaterBody::horizon("sea", 0.0),
            WaterBody::new(
                "tarn",
                12.0,
                water_core::WaterShape::Circle {
                    center: [4.0, -2.0],
                    radius: 6.0,
                },
            )
            .with_look(WaterParams {
                water_tint: [0.2, 0.4, 0.1],
                ..p
            }),
        ];
        let with = dir.join("with-bodies.json");
        save(&with, &p, &bodies).unwrap();
        assert_eq!(load(&with).unwrap(), (p, Some(bodies.clone())));
        assert_eq!(WaterParams::load(&with).unwrap().0, p);
        assert!(!dir.join("p.json.tmp").exists());
        let bad = WaterParams {
            fresnel_power: f32::NAN,
            ..Default::default()
        };
        assert!(save(&path, &bad, &[]).is_err());
        assert_eq!(load(&path).unwrap().0, p, "a failed save leaves the old preset");
        std::fs::remove_dir_all(&dir).ok();
    }
}
