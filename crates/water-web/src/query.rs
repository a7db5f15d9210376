//! The page's URL parameters. Parsed on every target, so they are tested natively.
//!
//! | parameter | meaning |
//! |---|---|
//! | `view=NAME` | debug view: final, scene, reflection, refraction, fresnel, depth, normals, height |
//! | `time=T` | animation time in seconds, paused there |
//! | `eye=X,Y,Z`, `target=X,Y,Z` | the camera (as `render --eye/--target`) |
//! | `size=WxH` | the 3D view's size in pixels |
//! | `ui=0` | the 3D view alone, filling the page (`ui=1`: with the side panel, the default) |
//! | `backend=gl` | force WebGL2 (`webgpu`: WebGPU only; default `auto`: WebGPU, else WebGL2) |
//! | `frames=N` | frames of the 3D view before `document.body.dataset.ready = "1"` (default 5) |

use glam::Vec3;
use water_core::DebugView;

/// Which wgpu backends the page may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// WebGPU where the browser gives an adapter, else WebGL2.
    Auto,
    WebGpu,
    Gl,
}

impl BackendChoice {
    pub fn backends(self) -> wgpu::Backends {
        match self {
            BackendChoice::Auto => wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL,
            BackendChoice::WebGpu => wgpu::Backends::BROWSER_WEBGPU,
            BackendChoice::Gl => wgpu::Backends::GL,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct PageOptions {
    pub view: Option<DebugView>,
    pub time: Option<f64>,
    pub eye: Option<Vec3>,
    pub target: Option<Vec3>,
    pub size: Option<(u32, u32)>,
    pub ui: bool,
    pub backend: BackendChoice,
    pub frames: u64,
}

impl Default for PageOptions {
    fn default() -> Self {
        Self {
            view: None,
            time: None,
            eye: None,
            target: None,
            size: None,
            ui: true,
            backend: BackendChoice::Auto,
            frames: 5,
        }
    }
}

/// `%XX` and `+` of a query string's value.
fn decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let hex = |b: u8| (b as char).to_digit(16);
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'+' => out.push(b' '),
            b'%' => {
                match (
                    bytes.get(i + 1).and_then(|&b| hex(b)),
                    bytes.get(i + 2).and_then(|&b| hex(b)),
                ) {
                    (Some(hi), Some(lo)) => {
                        out.push((hi * 16 + lo) as u8);
                        i += 2;
                    }
                    _ => out.push(b'%'),
                }
            }
            b => out.push(b),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Parses `location.search` (with or without its `?`). Unknown parameters
/// are ignored; a bad value is an error naming the parameter.
pub fn parse(search: &str) -> Result<PageOptions, String> {
    let mut o = PageOptions::default();
    let search = search.strip_prefix('?').unwrap_or(search);
    for pair in search.split('&').filter(|p| !p.is_empty()) {
        let (key, value) = pair.split_once('=').unwrap_or((pair, ""));
        let value = decode(value);
        let bad = |what: &str| format!("?{key}={value}: {what}");
        match decode(key).as_str() {
            "view" => {
                o.view = Some(DebugView::from_name(&value).ok_or_else(|| {
                    let names: Vec<_> = DebugView::ALL.iter().map(|v| v.name()).collect();
                    bad(&format!("unknown view (expected one of: {})", names.join(", ")))
                })?)
            }
            "time" => {
                let t: f64 = value.trim().parse().map_err(|_| bad("not a number"))?;
                if !t.is_finite() || t < 0.0 {
                    return Err(bad("must be a finite time of at least 0 seconds"));
                }
                o.time = Some(t);
            }
            "eye" => o.eye = Some(water_viewer::cli::parse_vec3("eye", &value).map_err(|e| bad(e.message()))?),
            "target" => o.target = Some(water_viewer::cli::parse_vec3("target", &value).map_err(|e| bad(e.message()))?),
            "size" => o.size = Some(water_viewer::cli::parse_size(&value).map_err(|e| bad(e.message()))?),
            "ui" => {
                o.ui = match value.as_str() {
                    "0" | "false" | "off" => false,
                    "1" | "true" | "on" | "" => true,
                    _ => return Err(bad("expected 0 or 1")),
                }
            }
            "backend" => {
                o.backend = match value.to_ascii_lowercase().as_str() {
                    "auto" | "" => BackendChoice::Auto,
                    "webgpu" => BackendChoice::WebGpu,
                    "gl" | "webgl" | "webgl2" => BackendChoice::Gl,
                    _ => return Err(bad("expected auto, webgpu or gl")),
                }
            }
            "frames" => {
                o.frames = value
                    .trim()
                    .parse()
                    .ok()
                    .filter(|&n| n > 0)
                    .ok_or_else(|| bad("expected a whole number above 0"))?
            }
            _ => {}
        }
    }
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_what_the_browser_test_uses() {
        let o = parse("?ui=0&size=640x360&time=1.25&frames=5&view=reflection&backend=gl").unwrap();
        assert_eq!(o.size, Some((640, 360)));
        assert_eq!(o.time, Some(1.25));
        assert_eq!(o.frames, 5);
        assert_eq!(o.view, Some(DebugView::Reflection));
        assert_eq!(o.backend, BackendChoice::Gl);
        assert!(!o.ui);
        let o = parse("eye=1%2C2%2C3&target=0,0.5,-1").unwrap();
        assert_eq!(o.eye, Some(Vec3::new(1.0, 2.0, 3.0)));
        assert_eq!(o.target, Some(Vec3::new(0.0, 0.5, -1.0)));
        assert_eq!(parse("").unwrap(), PageOptions::default());
        assert_eq!(parse("?other=1&ui=1").unwrap(), PageOptions::default());
        assert_eq!(BackendChoice::Gl.backends(), wgpu::Backends::GL);
    }

    #[test]
    fn bad_values_name_their_parameter() {
        for (q, needle) in [
            ("view=sideways", "?view=sideways: unknown view"),
            ("time=-1", "?time=-1"),
            ("time=soon", "?time=soon: not a number"),
            ("eye=1,2", "?eye=1,2"),
            ("size=0x10", "?size=0x10"),
            ("frames=0", "?frames=0"),
            ("backend=dx12", "?backend=dx12"),
            ("ui=maybe", "?ui=maybe"),
        ] {
            let e = parse(q).unwrap_err();
            assert!(e.contains(needle), "{q}: {e}");
        }
        assert_eq!(decode("a%2Cb+c%zz%4"), "a,b c%zz%4");
    }
}
