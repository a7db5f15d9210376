//! Command-line parsing shared by `render` and the window.

use glam::Vec3;
use std::path::PathBuf;
use water_core::DebugView;

/// A failure of the command: bad input (exit 2) or a failure of the machine (exit 1).
#[derive(Debug)]
pub enum CliError {
    Input(String),
    Runtime(String),
}

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Runtime(_) => 1,
        }
    }

    pub fn message(&self) -> &str {
        match self {
            CliError::Input(m) | CliError::Runtime(m) => m,
        }
    }
}

impl From<water_core::error::HeadlessError> for CliError {
    fn from(e: water_core::error::HeadlessError) -> Self {
        use water_core::{error::HeadlessError, error::RenderError};
        match e {
            HeadlessError::Render(RenderError::TooLarge { .. } | RenderError::ZeroSize { .. }) => {
                CliError::Input(format!("--size: {e}"))
            }
            HeadlessError::Render(_) => CliError::Input(e.to_string()),
            _ => CliError::Runtime(e.to_string()),
        }
    }
}

/// Options common to `render` and the window.
#[derive(Clone, Debug, Default)]
pub struct SceneArgs {
    pub scene: Option<PathBuf>,
    pub params: Option<PathBuf>,
    pub dudv: Option<PathBuf>,
    pub normal_map: Option<PathBuf>,
    pub eye: Option<Vec3>,
    pub target: Option<Vec3>,
    pub fov_deg: Option<f32>,
    /// `--water`: a JSON list of bodies of water.
    pub water: Option<PathBuf>,
}

#[derive(Clone, Debug)]
pub struct RenderArgs {
    pub common: SceneArgs,
    pub out: PathBuf,
    pub size: (u32, u32),
    pub time: f32,
    pub view: DebugView,
    pub frames: Option<u32>,
    /// `--drop`: pushes on the water, simulated from time 0.
    pub drops: Vec<water_core::Disturbance>,
    /// `--rain`: drops per second per square metre.
    pub rain: Option<f32>,
    /// `--flow-map PATH.png[,SPEED]`: the flow of every bounded body of water.
    pub flow_map: Option<(PathBuf, f32)>,
    /// `--float`: crates dropped on the water.
    pub floats: Vec<FloatArg>,
}

/// `--float X,Z,SIZE[,DENSITY[,TIME]]`: a crate of SIZE metres dropped at
/// (X, Z) at TIME seconds, DENSITY times as dense as water.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloatArg {
    pub x: f32,
    pub z: f32,
    pub size: f32,
    pub density: f32,
    pub time: f32,
}

/// `X,Z,SIZE[,DENSITY[,TIME]]`.
pub fn parse_float(s: &str) -> Result<FloatArg, CliError> {
    let parts: Vec<&str> = s.split(',').collect();
    if !(3..=5).contains(&parts.len()) {
        return Err(CliError::Input(format!(
            "--float: expected X,Z,SIZE or X,Z,SIZE,DENSITY or X,Z,SIZE,DENSITY,TIME, got `{s}`"
        )));
    }
    let n = |i: usize| number("--float", parts[i]);
    let f = FloatArg {
        x: n(0)?,
        z: n(1)?,
        size: n(2)?,
        density: if parts.len() >= 4 { n(3)? } else { 0.5 },
        time: if parts.len() == 5 { n(4)? } else { 0.0 },
    };
    if !(f.size > 0.0 && f.size <= 100.0) {
        return Err(CliError::Input(format!(
            "--float: SIZE {} is out of range (0, 100] metres",
            f.size
        )));
    }
    if f.time < 0.0 {
        return Err(CliError::Input(format!(
            "--float: TIME {} must not be negative",
            f.time
        )));
    }
    water_core::interact::FloaterDesc::cube(glam::Vec3::splat(f.size), f.density)
        .validate()
        .map_err(|e| CliError::Input(format!("--float: {e}")))?;
    Ok(f)
}

pub const RENDER_HELP: &str = "\
water-viewer render: draw one frame offscreen (no window or display needed) and write a PNG

USAGE:
    water-viewer render [OPTIONS]

OPTIONS:
    --out PATH          output PNG (default: water.png)
    --size WxH          output size in pixels (default: 1280x720)
    --scene PATH        scene file (.obj, .gltf or .glb; default: the built-in procedural terrain)
    --params PATH.json  water parameters; missing fields take their defaults
    --time SECONDS      animation time (default: 0)
    --eye X,Y,Z         camera position (default: framed from the scene)
    --target X,Y,Z      point the camera looks at (default: framed from the scene)
    --fov-deg DEGREES   vertical field of view, 1..170 (default: 55)
    --view VIEW         final | scene | reflection | refraction | fresnel | depth | normals | height | foam
                        (default: final; height: the simulated surface as grey; foam: the
                        foam as grey, at foam_strength 1 or more)
    --drop X,Z[,RADIUS,STRENGTH[,TIME]]
                        push the water at (X, Z): RADIUS metres wide (default 3),
                        STRENGTH metres deep (default 0.5), at TIME seconds (default 0);
                        repeatable. The frame at --time is the simulation stepped
                        from 0 with every push
    --float X,Z,SIZE[,DENSITY[,TIME]]
                        drop a crate SIZE metres wide at (X, Z) at TIME seconds
                        (default 0), DENSITY times as dense as water (default 0.5);
                        repeatable. It floats on the waves and the flow, and its wake
                        rings the water
    --rain RATE         raindrops per second per square metre (default: the parameters')
    --water PATH.json   bodies of water, each at its own level with its own look
                        (docs/bodies.md); replaces the parameters' one plane
    --flow-map PATH.png[,SPEED]
                        the flow of every bounded body (--water, or the scene's
                        water meshes): R, G the flow along +x and up the image
                        (-z), 0.5 still, SPEED m/s at 0 and 1 (default 1)
    --frames N          render N frames, time advancing 1/60 s each, waiting for the GPU
                        each frame; write the last and print one JSON line with
                        frames, width, height, view, median_ms, p95_ms, adapter
    --dudv PATH.png     DU/DV map replacing the procedural one
    --normal-map PATH   normal map replacing the procedural one
    -h, --help          this help

Bad input exits with code 2 and one `error: ...` line on stderr.
";

fn value<'a>(flag: &str, it: &mut impl Iterator<Item = &'a String>) -> Result<&'a String, CliError> {
    it.next()
        .ok_or_else(|| CliError::Input(format!("{flag} needs a value")))
}

fn number(flag: &str, s: &str) -> Result<f32, CliError> {
    let v: f32 = s
        .trim()
        .parse()
        .map_err(|_| CliError::Input(format!("{flag}: `{s}` is not a number")))?;
    if !v.is_finite() {
        return Err(CliError::Input(format!("{flag}: `{s}` must be finite")));
    }
    Ok(v)
}

pub fn parse_vec3(flag: &str, s: &str) -> Result<Vec3, CliError> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(CliError::Input(format!("{flag}: expected X,Y,Z, got `{s}`")));
    }
    Ok(Vec3::new(
        number(flag, parts[0])?,
        number(flag, parts[1])?,
        number(flag, parts[2])?,
    ))
}

pub fn parse_size(s: &str) -> Result<(u32, u32), CliError> {
    let bad = || CliError::Input(format!("--size: expected WxH such as 1280x720, got `{s}`"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(CliError::Input(format!("--size: {w}x{h} must be at least 1x1")));
    }
    Ok((w, h))
}

/// Parses a flag shared by every command; `Ok(false)` when `flag` is not one.
pub fn parse_scene_flag<'a>(
    args: &mut SceneArgs,
    flag: &str,
    it: &mut impl Iterator<Item = &'a String>,
) -> Result<bool, CliError> {
    match flag {
        "--scene" => args.scene = Some(value(flag, it)?.into()),
        "--params" => args.params = Some(value(flag, it)?.into()),
        "--dudv" => args.dudv = Some(value(flag, it)?.into()),
        "--normal-map" => args.normal_map = Some(value(flag, it)?.into()),
        "--water" => args.water = Some(value(flag, it)?.into()),
        "--eye" => args.eye = Some(parse_vec3(flag, value(flag, it)?)?),
        "--target" => args.target = Some(parse_vec3(flag, value(flag, it)?)?),
        "--fov-deg" => {
            let v = number(flag, value(flag, it)?)?;
            if !(1.0..=170.0).contains(&v) {
                return Err(CliError::Input(format!("--fov-deg: {v} is out of range 1..=170")));
            }
            args.fov_deg = Some(v);
        }
        _ => return Ok(false),
    }
    Ok(true)
}

/// `X,Z[,RADIUS,STRENGTH[,TIME]]`.
pub fn parse_drop(s: &str) -> Result<water_core::Disturbance, CliError> {
    let parts: Vec<&str> = s.split(',').collect();
    if !(2..=5).contains(&parts.len()) || parts.len() == 3 {
        return Err(CliError::Input(format!(
            "--drop: expected X,Z or X,Z,RADIUS,STRENGTH or X,Z,RADIUS,STRENGTH,TIME, got `{s}`"
        )));
    }
    let n = |i: usize| number("--drop", parts[i]);
    let mut d = water_core::Disturbance::at(n(0)?, n(1)?, 0.0);
    if parts.len() >= 4 {
        d.radius = n(2)?;
        d.strength = n(3)?;
    }
    if parts.len() == 5 {
        d.time_seconds = n(4)?;
    }
    d.validate().map_err(|e| CliError::Input(format!("--drop: {e}")))?;
    Ok(d)
}

/// `Ok(None)` means help was asked for.
pub fn parse_render(args: &[String]) -> Result<Option<RenderArgs>, CliError> {
    let mut r = RenderArgs {
        common: SceneArgs::default(),
        out: PathBuf::from("water.png"),
        size: (1280, 720),
        time: 0.0,
        view: DebugView::Final,
        frames: None,
        drops: Vec::new(),
        rain: None,
        flow_map: None,
        floats: Vec::new(),
    };
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let flag = flag.as_str();
        if parse_scene_flag(&mut r.common, flag, &mut it)? {
            continue;
        }
        match flag {
            "-h" | "--help" => return Ok(None),
            "--out" => r.out = value(flag, &mut it)?.into(),
            "--size" => r.size = parse_size(value(flag, &mut it)?)?,
            "--time" => r.time = number(flag, value(flag, &mut it)?)?,
            "--view" => {
                let v = value(flag, &mut it)?;
                r.view = DebugView::from_name(v).ok_or_else(|| {
                    let names: Vec<_> = DebugView::ALL.iter().map(|v| v.name()).collect();
                    CliError::Input(format!(
                        "--view: unknown view `{v}` (expected one of: {})",
                        names.join(", ")
                    ))
                })?;
            }
            "--drop" => r.drops.push(parse_drop(value(flag, &mut it)?)?),
            "--float" => r.floats.push(parse_float(value(flag, &mut it)?)?),
            "--flow-map" => {
                let v = value(flag, &mut it)?;
                let (path, speed) = match v.rsplit_once(',') {
                    Some((p, s)) if s.trim().parse::<f32>().is_ok() => (p, number(flag, s)?),
                    _ => (v.as_str(), 1.0),
                };
                r.flow_map = Some((PathBuf::from(path), speed));
            }
            "--rain" => {
                let v = number(flag, value(flag, &mut it)?)?;
                if !(0.0..=20.0).contains(&v) {
                    return Err(CliError::Input(format!("--rain: {v} is out of range 0..=20")));
                }
                r.rain = Some(v);
            }
            "--frames" => {
                let v = value(flag, &mut it)?;
                let n: u32 = v
                    .parse()
                    .map_err(|_| CliError::Input(format!("--frames: `{v}` is not a whole number")))?;
                if n == 0 {
                    return Err(CliError::Input("--frames: must be at least 1".into()));
                }
                r.frames = Some(n);
            }
            other => {
                return Err(CliError::Input(format!(
                    "unknown option `{other}` (see `water-viewer render --help`)"
                )));
            }
        }
    }
    Ok(Some(r))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn parses_every_flag() {
        let r = parse_render(&args(
            "--out a.png --size 64x32 --time 2.5 --eye 1,2,3 --target 0,0,0 --fov-deg 40 --view fresnel --frames 3 --scene s.obj --params p.json --drop 1,2 --drop 3,4,2,0.25,1.5 --rain 0.5",
        ))
        .unwrap()
        .unwrap();
        assert_eq!(r.drops.len(), 2);
        assert_eq!((r.drops[0].x, r.drops[0].z, r.drops[0].radius), (1.0, 2.0, 3.0));
        assert_eq!(
            (r.drops[1].radius, r.drops[1].strength, r.drops[1].time_seconds),
            (2.0, 0.25, 1.5)
        );
        assert_eq!(r.rain, Some(0.5));
        assert_eq!(r.size, (64, 32));
        assert_eq!(r.view, DebugView::Fresnel);
        assert_eq!(r.frames, Some(3));
        assert_eq!(r.common.eye, Some(Vec3::new(1.0, 2.0, 3.0)));
        assert_eq!(r.common.fov_deg, Some(40.0));
        assert!(parse_render(&args("--help")).unwrap().is_none());
    }

    #[test]
    fn bad_flags_name_themselves() {
        for (input, needle) in [
            ("--size 0x0", "--size"),
            ("--size big", "--size"),
            ("--eye 1,2", "--eye"),
            ("--eye nan,0,0", "--eye"),
            ("--view sideways", "--view: unknown view `sideways`"),
            ("--time", "--time needs a value"),
            ("--frames 0", "--frames"),
            ("--fov-deg 500", "--fov-deg"),
            ("--drop 1", "--drop: expected X,Z"),
            ("--drop 1,2,3", "--drop: expected X,Z"),
            ("--drop 1,2,0,0.5", "--drop: disturbance radius"),
            ("--drop 1,2,1,1,-3", "--drop: disturbance time"),
            ("--rain 50", "--rain"),
            ("--bogus", "unknown option `--bogus`"),
        ] {
            let e = parse_render(&args(input)).unwrap_err();
            assert_eq!(e.exit_code(), 2);
            assert!(e.message().contains(needle), "{input}: {}", e.message());
        }
    }
}
