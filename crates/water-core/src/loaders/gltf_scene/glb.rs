//! The GLB container: its header and its JSON and BIN chunks.

use crate::error::SceneError;

const GLB_JSON: u32 = 0x4E4F_534A;
const GLB_BIN: u32 = 0x004E_4942;

/// The JSON chunk and the BIN chunk (if any) of a GLB, lengths checked.
pub(super) fn split_glb<'a>(bytes: &'a [u8], shown: &str) -> Result<(&'a [u8], Option<&'a [u8]>), SceneError> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
