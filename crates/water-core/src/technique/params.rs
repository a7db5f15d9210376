//! Water parameters: what the viewer's sliders and a preset JSON file set.

use crate::error::ParamsError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How the reflection and refraction passes cut the scene at the water plane.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ClipMode {
    /// For the crate's own scene: hardware clip distances where the device
    /// has `Features::CLIP_DISTANCES`, else discard. For an app's scene: what
    /// its [`crate::SceneDrawer::clip_support`] says it implements, else oblique.
    #[default]
    Auto,
    /// `@builtin(clip_distances)` in the vertex stage (needs `Features::CLIP_DISTANCES`).
    Hardware,
    /// `discard` in the fragment stage; works everywhere.
    Discard,
    /// Oblique near-plane clipping (Lengyel 2005): the offscreen passes'
    /// projections are bent so their near plane lies on the water plane, so
    /// any shader that multiplies by `clip_from_world` is clipped. Works
    /// everywhere and needs nothing from the scene's shaders.
    Oblique,
}

impl ClipMode {
    /// The JSON / command-line name.
    pub fn name(self) -> &'static str {
        match self {
            ClipMode::Auto => "auto",
            ClipMode::Hardware => "hardware",
            ClipMode::Discard => "discard",
            ClipMode::Oblique => "oblique",
        }
    }
}

/// How the reflection/refraction weight is computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FresnelModel {
    /// The paper's `F = (N·V)^r` (weight of the refraction).
    #[default]
    Power,
    /// Schlick's approximation with water's `F0 = 0.02`.
    Schlick,
}

/// The shape of the sun's highlight.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpecularModel {
    /// The paper's Phong: `(R·V)^shininess`.
    #[default]
    Phong,
    /// Blinn-Phong: `(N·H)^(4 shininess)`.
    Blinn,
}

/// The area the water covers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WaterExtent {
    /// What the scene asks for: the built-in terrain its lake (the scene's
    /// bounds), a model or an app's scene open water to the horizon.
    #[default]
    Auto,
    /// The scene's bounding box with a 5% margin.
    Scene,
    /// Open water reaching the camera's far plane in every direction, its
    /// far end fading into the sky's haze rather than ending at a hard edge.
    Horizon,
    /// A rectangle `[min x, min z, max x, max z]` in metres (each within
    /// ±100000, min below max). JSON: `{"rect": [-50, -50, 50, 50]}`.
    Rect([f32; 4]),
}

impl WaterExtent {
    /// The JSON / viewer name of the kind.
    pub fn name(self) -> &'static str {
        match self {
            WaterExtent::Auto => "auto",
            WaterExtent::Scene => "scene",
            WaterExtent::Horizon => "horizon",
            WaterExtent::Rect(_) => "rect",
        }
    }
}

/// The rectangle the wave simulation covers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SimArea {
    /// The scene's bounds (for open water around a model: twice its bounds,
    /// so rings have room to fade before the simulation's edge).
    #[default]
    Auto,
    /// A rectangle `[min x, min z, max x, max z]` in metres. JSON: `{"rect": [...]}`.
    Rect([f32; 4]),
}

/// Mesh detail of the reflection and refraction passes: the largest
/// geometric error their coarser mesh may make, in texels of the offscreen
/// target (see the `lod` module). A chunk is drawn at a coarser level only
/// where that level's error, projected at the chunk's distance, stays
/// within it; 0 draws the full mesh. The main pass has its own budget,
/// [`WaterParams::main_detail`], in pixels.
///
/// In JSON: a number of texels (0..=8), or one of the presets `"full"` (0),
/// `"half"` (1 texel, the default) and `"quarter"` (2 texels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OffscreenDetail {
    /// The error budget in offscreen texels. Range 0..=8.
    pub error_texels: f32,
}

impl Default for OffscreenDetail {
    fn default() -> Self {
        Self::HALF
    }
}

impl OffscreenDetail {
    /// The full mesh (the paper's).
    pub const FULL: Self = Self { error_texels: 0.0 };
    /// At most one offscreen texel of error.
    pub const HALF: Self = Self { error_texels: 1.0 };
    /// At most two offscreen texels of error.
    pub const QUARTER: Self = Self { error_texels: 2.0 };
    /// The named presets.
    pub const PRESETS: [(&'static str, OffscreenDetail); 3] =
        [("full", Self::FULL), ("half", Self::HALF), ("quarter", Self::QUARTER)];

    /// A budget of `error_texels` offscreen texels.
    pub fn texels(error_texels: f32) -> Self {
        Self { error_texels }
    }

    /// The preset's name, if this is one.
    pub fn name(self) -> Option<&'static str> {
        Self::PRESETS.iter().find(|(_, d)| *d == self).map(|(n, _)| *n)
    }

    /// `"half"`, or `"1.5 texels"`.
    pub fn label(self) -> String {
        self.name()
            .map_or_else(|| format!("{} texels", self.error_texels), str::to_string)
    }
}

impl Serialize for OffscreenDetail {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.name() {
            Some(name) => s.serialize_str(name),
            None => s.serialize_f32(self.error_texels),
        }
    }
}

impl<'de> Deserialize<'de> for OffscreenDetail {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Texels(f32),
            Name(String),
        }
        match Raw::deserialize(d)? {
            Raw::Texels(t) => Ok(Self::texels(t)),
            Raw::Name(n) => Self::PRESETS
                .iter()
                .find(|(name, _)| *name == n)
                .map(|(_, d)| *d)
                .ok_or_else(|| {
                    serde::de::Error::custom(format!(
                        "unknown offscreen_detail `{n}`: expected a number of texels (0..=8) or one of `full`, `half`, `quarter`"
                    ))
                }),
        }
    }
}

/// Every tunable of the water. JSON field names are part of the public
/// contract; missing fields take their defaults, unknown fields are an error.
///
/// Ranges are inclusive and checked by [`WaterParams::validate`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WaterParams {
    /// Height `d` of the water plane in world units (metres). Range -10000..=10000.
    pub water_height: f32,
    /// Scale of the DU/DV offset added to both screen-space lookups, in UV units. Range 0..=0.2.
    pub distortion_strength: f32,
    /// Scroll speed of the DU/DV and normal maps, in map repeats per second. Range 0..=2.
    pub wave_speed: f32,
    /// Repeats of the DU/DV and normal maps per metre of water. Range 0.001..=10.
    pub dudv_tiling: f32,
    /// The paper's `r` in `F = (N·V)^r`; larger shows more reflection. Range 0.01..=20.
    pub fresnel_power: f32,
    /// Scale of the Phong highlight `L`. Range 0..=20.
    pub specular_strength: f32,
    /// Phong exponent of the highlight. Range 1..=4096.
    pub specular_shininess: f32,
    /// Direction towards the sun (normalised on use; must not be zero). Each component -1..=1.
    pub sun_direction: [f32; 3],
    /// Linear RGB colour and intensity of the sun. Each channel 0..=20.
    pub sun_color: [f32; 3],
    /// Linear RGB colour the refraction is tinted towards. Each channel 0..=1.
    pub water_tint: [f32; 3],
    /// How far the refraction is mixed towards `water_tint` (0 is the paper's look). Range 0..=1.
    pub tint_strength: f32,
    /// How bent the normal-map normals are: the weight of the map's up axis (larger is flatter). Range 0.1..=50.
    pub normal_flatness: f32,
    /// Aerial-perspective haze per metre of view distance. Range 0..=1.
    pub haze_density: f32,
    /// Resolution of the reflection target relative to the output. Range 0.05..=2.
    pub reflection_scale: f32,
    /// Resolution of the refraction target relative to the output. Range 0.05..=2.
    pub refraction_scale: f32,
    /// Clipping strategy of the offscreen passes.
    pub clip_mode: ClipMode,
    /// Mesh detail of the offscreen passes: an error budget in offscreen texels.
    pub offscreen_detail: OffscreenDetail,
    /// Mesh detail of the main pass: the largest geometric error the mesh
    /// scene's coarser levels may make there, in pixels, as
    /// `offscreen_detail` does for the offscreen passes (chunks the water
    /// plane cuts get half); 0 draws the full mesh (the paper's). Far terrain
    /// of many small triangles is what it saves. Default a quarter pixel
    /// (no visible change; on a terrain of a million triangles the scene
    /// frame is 15% faster, at 1 px twice as fast). Range 0..=8.
    pub main_detail: f32,
    /// The area the water covers.
    pub water_extent: WaterExtent,
    /// Metres the clip planes are moved past the water plane to hide the seam
    /// at the waterline (reflection keeps `y > h - offset`, refraction keeps
    /// `y < h + offset`). Range -10..=10.
    pub clip_offset: f32,
    /// How much the two scrolling detail normal maps add to the ripple normal
    /// (0: the paper's single lookup). Range 0..=2.
    pub normal_map_strength: f32,
    /// Phong (the paper's) or Blinn-Phong highlight.
    pub specular_model: SpecularModel,
    /// `(N·V)^r` (the paper's) or Schlick with F0 = 0.02.
    pub fresnel_model: FresnelModel,
    /// Metres of water over which the surface fades in from the shoreline
    /// (0: a hard edge, the paper's). Also damps distortion and specular in
    /// the shallows. Range 0..=20.
    pub shore_softness: f32,
    /// Per-channel Beer–Lambert absorption of light travelling through the
    /// water, per metre (0: clear, the paper's). Each channel 0..=5.
    pub absorption: [f32; 3],
    /// Linear RGB colour that deep water scatters towards. Each channel 0..=1.
    pub deep_color: [f32; 3],
    /// Reject distorted refraction lookups that land on something in front
    /// of the water (a post, a hill), using the refraction depth.
    pub foreground_rejection: bool,
    /// Width, in UV units, of the band at the offscreen textures' edges
    /// where distortion fades out (0: only clamping). Range 0..=0.5.
    pub edge_fade: f32,
    /// Amplitude in metres of the largest Gerstner wave (0: the flat plane). Range 0..=10.
    pub wave_amplitude: f32,
    /// Wavelength in metres of the largest Gerstner wave. Range 0.5..=500.
    pub wave_length: f32,
    /// Gerstner steepness (0 round, 1 sharp crests). Range 0..=1.
    pub wave_steepness: f32,
    /// Strength of the caustic pattern on the terrain under water (0: none). Range 0..=5.
    pub caustic_strength: f32,
    /// Fog density per metre when the eye is under water. Range 0..=2.
    pub underwater_fog: f32,
    /// Speed of the simulated waves in deep water, metres per second. Range 0.1..=50.
    pub sim_wave_speed: f32,
    /// How fast simulated waves die down: their velocity falls by
    /// `exp(-damping * t)`. Per second. Range 0..=10.
    pub sim_damping: f32,
    /// Cells per side of the simulation grid. Range 64..=1024.
    pub sim_resolution: u32,
    /// The rectangle the simulation covers; outside it the surface is as without it.
    pub sim_area: SimArea,
    /// Waves slow where the water is shallow: speed `min(sim_wave_speed, sqrt(g * depth))`.
    pub sim_shallow_water: bool,
    /// Rain: drops per second per square metre of the simulated area (0: none). Range 0..=20.
    pub rain_rate: f32,
    /// Seed of the rain's drops (the same seed, the same rain).
    pub rain_seed: u32,
    /// How white the foam is drawn (0: no foam, and the frame is as without
    /// it). Range 0..=2.
    pub foam_strength: f32,
    /// Height of a simulated crest above the level (m) at which the water
    /// starts to foam (where rings meet, where waves strike a wall or the
    /// shore). Range 0.01..=5.
    pub foam_threshold: f32,
    /// Seconds the simulated foam takes to fall to a tenth. Range 0.1..=60.
    pub foam_decay: f32,
    /// Gerstner crests foam where the surface folds: where the Jacobian of
    /// the waves' sideways displacement falls below this (1: flat water).
    /// Range 0..=1.
    pub foam_fold: f32,
    /// Water shallower than this (m, straight down) foams along the shore
    /// and around what stands in the water (0: none). Range 0..=10.
    pub foam_shore: f32,
}

impl Default for WaterParams {
    fn default() -> Self {
        Self {
            water_height: 0.0,
            distortion_strength: 0.015,
            wave_speed: 0.03,
            dudv_tiling: 0.06,
            fresnel_power: 0.5,
            specular_strength: 1.2,
            specular_shininess: 200.0,
            sun_direction: [0.42, 0.26, -0.87],
            sun_color: [1.0, 0.93, 0.80],
            water_tint: [0.10, 0.30, 0.34],
            tint_strength: 0.25,
            normal_flatness: 3.0,
            haze_density: 0.0012,
            reflection_scale: 0.5,
            refraction_scale: 0.5,
            clip_mode: ClipMode::Auto,
            offscreen_detail: OffscreenDetail::HALF,
            main_detail: 0.25,
            water_extent: WaterExtent::Auto,
            clip_offset: 0.1,
            normal_map_strength: 0.6,
            specular_model: SpecularModel::Phong,
            fresnel_model: FresnelModel::Power,
            shore_softness: 1.2,
            absorption: [0.45, 0.12, 0.08],
            deep_color: [0.01, 0.07, 0.09],
            foreground_rejection: true,
            edge_fade: 0.04,
            wave_amplitude: 0.0,
            wave_length: 12.0,
            wave_steepness: 0.5,
            caustic_strength: 0.6,
            underwater_fog: 0.12,
            sim_wave_speed: 6.0,
            sim_damping: 0.25,
            sim_resolution: 256,
            sim_area: SimArea::Auto,
            sim_shallow_water: true,
            rain_rate: 0.0,
            rain_seed: 1,
            foam_strength: 0.0,
            foam_threshold: 0.12,
            foam_decay: 4.0,
            foam_fold: 0.7,
            foam_shore: 0.5,
        }
    }
}

/// The Gerstner waves relative to the largest: (direction x, direction z,
/// wavelength factor, amplitude factor). Twin of `WAVES` in `water.wgsl`.
pub const WAVES: [[f32; 4]; 4] = [
    [0.8, -0.6, 1.0, 1.0],
    [-0.4, -0.92, 0.61, 0.55],
    [0.96, 0.28, 0.37, 0.3],
    [-0.7, 0.71, 0.23, 0.18],
];
/// The sum of the amplitude factors of [`WAVES`].
pub const WAVE_AMPLITUDE_SUM: f32 = 1.0 + 0.55 + 0.3 + 0.18;

/// The documented range of every scalar field, in one place.
/// (field, min, max)
pub const RANGES: &[(&str, f32, f32)] = &[
    ("water_height", -10000.0, 10000.0),
    ("distortion_strength", 0.0, 0.2),
    ("wave_speed", 0.0, 2.0),
    ("dudv_tiling", 0.001, 10.0),
    ("fresnel_power", 0.01, 20.0),
    ("specular_strength", 0.0, 20.0),
    ("specular_shininess", 1.0, 4096.0),
    ("sun_direction", -1.0, 1.0),
    ("sun_color", 0.0, 20.0),
    ("water_tint", 0.0, 1.0),
    ("tint_strength", 0.0, 1.0),
    ("normal_flatness", 0.1, 50.0),
    ("haze_density", 0.0, 1.0),
    ("reflection_scale", 0.05, 2.0),
    ("refraction_scale", 0.05, 2.0),
    ("clip_offset", -10.0, 10.0),
    ("normal_map_strength", 0.0, 2.0),
    ("shore_softness", 0.0, 20.0),
    ("absorption", 0.0, 5.0),
    ("deep_color", 0.0, 1.0),
    ("edge_fade", 0.0, 0.5),
    ("wave_amplitude", 0.0, 10.0),
    ("wave_length", 0.5, 500.0),
    ("wave_steepness", 0.0, 1.0),
    ("offscreen_detail", 0.0, 8.0),
    ("main_detail", 0.0, 8.0),
    ("caustic_strength", 0.0, 5.0),
    ("underwater_fog", 0.0, 2.0),
    ("sim_wave_speed", 0.1, 50.0),
    ("sim_damping", 0.0, 10.0),
    ("sim_resolution", 64.0, 1024.0),
    ("rain_rate", 0.0, 20.0),
    ("foam_strength", 0.0, 2.0),
    ("foam_threshold", 0.01, 5.0),
    ("foam_decay", 0.1, 60.0),
    ("foam_fold", 0.0, 1.0),
    ("foam_shore", 0.0, 10.0),
];

/// The documented `(min, max)` of a field of [`WaterParams`] (vectors: of each component).
pub fn range_of(field: &str) -> Option<(f32, f32)> {
    RANGES
        .iter()
        .find(|(name, _, _)| *name == field)
        .map(|&(_, min, max)| (min, max))
}

/// Edit distance between two short names.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The known field nearest to the unknown one a serde message names.
fn suggestion(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    let unknown = &rest[..rest.find('`')?];
    WaterParams::field_names()
        .into_iter()
        .map(|name| (edit_distance(unknown, &name), name))
        .filter(|(d, name)| *d <= (name.len() / 3).max(2))
        .min()
        .map(|(_, name)| name)
}

fn check(field: &'static str, value: f32) -> Result<(), ParamsError> {
    if !value.is_finite() {
        return Err(ParamsError::NotFinite { field, value });
    }
    let (min, max) = range_of(field).unwrap_or((f32::MIN, f32::MAX));
    if value < min || value > max {
        return Err(ParamsError::OutOfRange { field, value, min, max });
    }
    Ok(())
}

impl WaterParams {
    /// Checks every field against its documented range; the error names the field.
    pub fn validate(&self) -> Result<(), ParamsError> {
        let scalars: [(&'static str, f32); 32] = [
            ("water_height", self.water_height),
            ("distortion_strength", self.distortion_strength),
            ("wave_speed", self.wave_speed),
            ("dudv_tiling", self.dudv_tiling),
            ("fresnel_power", self.fresnel_power),
            ("specular_strength", self.specular_strength),
            ("specular_shininess", self.specular_shininess),
            ("tint_strength", self.tint_strength),
            ("normal_flatness", self.normal_flatness),
            ("haze_density", self.haze_density),
            ("reflection_scale", self.reflection_scale),
            ("refraction_scale", self.refraction_scale),
            ("clip_offset", self.clip_offset),
            ("normal_map_strength", self.normal_map_strength),
            ("shore_softness", self.shore_softness),
            ("edge_fade", self.edge_fade),
            ("wave_amplitude", self.wave_amplitude),
            ("wave_length", self.wave_length),
            ("wave_steepness", self.wave_steepness),
            ("caustic_strength", self.caustic_strength),
            ("underwater_fog", self.underwater_fog),
            ("offscreen_detail", self.offscreen_detail.error_texels),
            ("main_detail", self.main_detail),
            ("sim_wave_speed", self.sim_wave_speed),
            ("sim_damping", self.sim_damping),
            ("sim_resolution", self.sim_resolution as f32),
            ("rain_rate", self.rain_rate),
            ("foam_strength", self.foam_strength),
            ("foam_threshold", self.foam_threshold),
            ("foam_decay", self.foam_decay),
            ("foam_fold", self.foam_fold),
            ("foam_shore", self.foam_shore),
        ];
        for (field, value) in scalars {
            check(field, value)?;
        }
        let vectors: [(&'static str, [f32; 3]); 5] = [
            ("sun_direction", self.sun_direction),
            ("sun_color", self.sun_color),
            ("water_tint", self.water_tint),
            ("absorption", self.absorption),
            ("deep_color", self.deep_color),
        ];
        for (field, v) in vectors {
            for c in v {
                check(field, c)?;
            }
        }
        let rects = [
            (
                "water_extent",
                if let WaterExtent::Rect(r) = self.water_extent {
                    Some(r)
                } else {
                    None
                },
            ),
            (
                "sim_area",
                if let SimArea::Rect(r) = self.sim_area {
                    Some(r)
                } else {
                    None
                },
            ),
        ];
        for (field, r) in rects {
            let Some(r) = r else { continue };
            for v in r {
                if !v.is_finite() {
                    return Err(ParamsError::NotFinite { field, value: v });
                }
                if v.abs() > 100_000.0 {
                    return Err(ParamsError::OutOfRange {
                        field,
                        value: v,
                        min: -100_000.0,
                        max: 100_000.0,
                    });
                }
            }
            if !(r[0] < r[2] && r[1] < r[3]) {
                return Err(ParamsError::EmptyRect { field });
            }
        }
        let [x, y, z] = self.sun_direction;
        if x * x + y * y + z * z < 1e-8 {
            return Err(ParamsError::ZeroVector { field: "sun_direction" });
        }
        Ok(())
    }

    /// The paper's look: every addition beyond the paper switched off.
    pub fn paper() -> Self {
        Self {
            normal_map_strength: 0.0,
            specular_model: SpecularModel::Phong,
            fresnel_model: FresnelModel::Power,
            shore_softness: 0.0,
            absorption: [0.0; 3],
            foreground_rejection: false,
            edge_fade: 0.0,
            wave_amplitude: 0.0,
            caustic_strength: 0.0,
            underwater_fog: 0.0,
            offscreen_detail: OffscreenDetail::FULL,
            main_detail: 0.0,
            ..Self::default()
        }
    }

    /// Height of the highest Gerstner crest above the plane (the sum of the wave amplitudes).
    pub fn max_wave_height(&self) -> f32 {
        self.wave_amplitude * crate::technique::params::WAVE_AMPLITUDE_SUM
    }

    /// The unit vector towards the sun.
    pub fn sun_unit(&self) -> glam::Vec3 {
        glam::Vec3::from(self.sun_direction).normalize_or(glam::Vec3::Y)
    }

    /// Parses and validates parameters from JSON text. An unknown field is
    /// an error that suggests the nearest known name.
    pub fn from_json(text: &str) -> Result<Self, ParamsError> {
        match text.trim_start().chars().next() {
            Some('[') => return Err(ParamsError::NotAnObject { found: "an array" }),
            Some('"') => return Err(ParamsError::NotAnObject { found: "a string" }),
            _ => {}
        }
        let params: WaterParams = serde_json::from_str(text).map_err(|e| {
            let message = e.to_string();
            match suggestion(&message) {
                Some(s) => ParamsError::UnknownField {
                    message: format!("{message} (did you mean `{s}`?)"),
                },
                None => ParamsError::Json(e),
            }
        })?;
        params.validate()?;
        Ok(params)
    }

    /// Every JSON field name.
    pub fn field_names() -> Vec<String> {
        match serde_json::to_value(WaterParams::default()) {
            Ok(serde_json::Value::Object(map)) => map.keys().cloned().collect(),
            _ => Vec::new(),
        }
    }

    /// Pretty JSON of every field.
    pub fn to_json(&self) -> String {
        // Serialising plain numbers and enums cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Reads, parses and validates a parameter file. Errors name the file.
    /// Returns the parameters and whether the file set `water_height`. A
    /// preset's `"bodies"` list (the viewer saves its bodies of water there)
    /// is left to [`crate::bodies::bodies_from_json`], which reads it from the same text.
    pub fn load(path: &Path) -> Result<(Self, bool), ParamsError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ParamsError::Io {
            path: shown.clone(),
            source,
        })?;
        let wrap = |e: ParamsError| ParamsError::File {
            path: shown.clone(),
            source: Box::new(e),
        };
        let mut value: serde_json::Value = serde_json::from_str(&text).map_err(|e| wrap(ParamsError::Json(e)))?;
        let sets_height = value.get("water_height").is_some();
        let params = match value.as_object_mut().and_then(|o| o.remove("bodies")) {
            // The parameters without the preset's bodies.
            Some(_) => WaterParams::from_json(&value.to_string()).map_err(wrap)?,
            None => WaterParams::from_json(&text).map_err(wrap)?,
        };
        Ok((params, sets_height))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        WaterParams::default().validate().unwrap();
    }

    #[test]
    fn every_range_is_checked_by_validate() {
        // Push each field past its maximum and expect the error to name it.
        for &(field, _, max) in RANGES {
            let mut json = serde_json::to_value(WaterParams::default()).unwrap();
            let bad = if max.abs() < 1e30 { max * 2.0 + 1.0 } else { f32::MAX };
            json[field] = match json[field] {
                serde_json::Value::Array(_) => serde_json::json!([bad, bad, bad]),
                serde_json::Value::Number(ref n) if n.is_u64() => serde_json::json!(bad as u64),
                _ => serde_json::json!(bad),
            };
            let p: WaterParams = serde_json::from_value(json).unwrap();
            let err = p.validate().unwrap_err().to_string();
            assert!(err.contains(field), "{field}: {err}");
        }
    }

    #[test]
    fn json_round_trip() {
        let p = WaterParams {
            fresnel_power: 3.5,
            clip_mode: ClipMode::Discard,
            sun_color: [0.5, 0.25, 1.0],
            ..Default::default()
        };
        let back = WaterParams::from_json(&p.to_json()).unwrap();
        assert_eq!(p, back);
    }

    #[test]
    fn missing_fields_take_defaults() {
        let p = WaterParams::from_json(r#"{"fresnel_power": 2.0}"#).unwrap();
        assert_eq!(p.fresnel_power, 2.0);
        assert_eq!(p.wave_speed, WaterParams::default().wave_speed);
    }

    #[test]
    fn unknown_fields_are_an_error() {
        let err = WaterParams::from_json(r#"{"fresnel_pwr": 2.0}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("unknown field `fresnel_pwr`"), "{err}");
        assert!(err.contains("did you mean `fresnel_power`?"), "{err}");
        let err = WaterParams::from_json(r#"{"colour": 2.0}"#).unwrap_err().to_string();
        assert!(
            err.contains("unknown field `colour`") && !err.contains("did you mean"),
            "{err}"
        );
    }

    #[test]
    fn json_names_are_the_contract() {
        let json = serde_json::to_value(WaterParams::default()).unwrap();
        for name in [
            "water_height",
            "distortion_strength",
            "wave_speed",
            "dudv_tiling",
            "fresnel_power",
            "specular_strength",
            "specular_shininess",
            "sun_direction",
            "sun_color",
            "water_tint",
            "reflection_scale",
            "refraction_scale",
            "clip_mode",
            "clip_offset",
        ] {
            assert!(json.get(name).is_some(), "missing {name}");
        }
        assert_eq!(json["clip_mode"], "auto");
        let p = WaterParams::from_json(r#"{"clip_mode": "hardware"}"#).unwrap();
        assert_eq!(p.clip_mode, ClipMode::Hardware);
        let p = WaterParams::from_json(r#"{"clip_mode": "oblique"}"#).unwrap();
        assert_eq!(p.clip_mode, ClipMode::Oblique);
        assert!(WaterParams::from_json(r#"{"clip_mode": "bent"}"#).is_err());
    }

    #[test]
    fn offscreen_detail_is_a_texel_budget_or_a_preset() {
        assert_eq!(json_of(OffscreenDetail::HALF), "\"half\"");
        assert_eq!(json_of(OffscreenDetail::texels(1.5)), "1.5");
        let p = WaterParams::from_json(r#"{"offscreen_detail": "quarter"}"#).unwrap();
        assert_eq!(p.offscreen_detail.error_texels, 2.0);
        let p = WaterParams::from_json(r#"{"offscreen_detail": 0.5}"#).unwrap();
        assert_eq!(p.offscreen_detail, OffscreenDetail::texels(0.5));
        let p = WaterParams::from_json(r#"{"offscreen_detail": "full"}"#).unwrap();
        assert_eq!(p.offscreen_detail.error_texels, 0.0);
        let e = WaterParams::from_json(r#"{"offscreen_detail": "fine"}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown offscreen_detail `fine`"), "{e}");
        let e = WaterParams::from_json(r#"{"offscreen_detail": 9}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("offscreen_detail") && e.contains("0..=8"), "{e}");
        assert_eq!(WaterParams::default().offscreen_detail, OffscreenDetail::HALF);
    }

    fn json_of(d: OffscreenDetail) -> String {
        serde_json::to_string(&d).unwrap()
    }

    #[test]
    fn validation_names_the_field() {
        let p = WaterParams {
            sun_direction: [0.0, 0.0, 0.0],
            ..Default::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("sun_direction"));
        let p = WaterParams {
            fresnel_power: f32::NAN,
            ..Default::default()
        };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("fresnel_power") && e.contains("finite"), "{e}");
        let p = WaterParams {
            reflection_scale: 0.0,
            ..Default::default()
        };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("reflection_scale") && e.contains("0.05"), "{e}");
    }

    #[test]
    fn wrong_types_are_an_error() {
        let e = WaterParams::from_json(r#"{"fresnel_power": "high"}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("invalid type"), "{e}");
        let e = WaterParams::from_json("{").unwrap_err().to_string();
        assert!(e.contains("line 1"), "{e}");
    }

    #[test]
    fn only_a_json_object_is_parameters() {
        for (text, found) in [
            ("[0.0, 0.015]", "an array"),
            ("  [1, 2, 3, 4]", "an array"),
            ("\"x\"", "a string"),
        ] {
            let e = WaterParams::from_json(text).unwrap_err().to_string();
            assert!(e.contains("must be a JSON object") && e.contains(found), "{text}: {e}");
        }
        // Numbers, booleans and null fail in serde with its own message.
        for text in ["3", "true", "null"] {
            assert!(WaterParams::from_json(text).is_err(), "{text}");
        }
        assert!(WaterParams::from_json("{}").is_ok());
    }
}
