//! What a URI names: a base64 data URI or a relative path through the resource reader.

use super::Loader;
use crate::error::SceneError;
use base64::DecodeError;
use base64::engine::{DecodePaddingMode, Engine as _, GeneralPurpose, GeneralPurposeConfig};
use std::borrow::Cow;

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

impl Loader<'_> {
    /// The bytes a URI names: a base64 data URI or a relative path through
    /// the resource reader. `what` is what they are for ("buffer 0").
    pub(super) fn resolve_uri(&self, uri: &str, what: &str) -> Result<(Vec<u8>, String), SceneError> {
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
}
