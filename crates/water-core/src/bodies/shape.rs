//! Bodies of water: where each lies (its level and its outline in xz), how
//! it looks, and, for a river, how it flows. Checked before anything is
//! drawn: a bad body is refused by its name and field.

use crate::error::{BodiesFileError, BodyError};
use crate::technique::params::WaterParams;
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// One point of a river's centre line.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RiverPoint {
    /// Where the centre line passes, `[x, z]` in metres.
    pub position: [f32; 2],
    /// The river's width there, metres (> 0).
    pub width: f32,
    /// How fast the water flows there, downstream (towards the next point),
    /// in metres per second (≥ 0; 0 is still water).
    #[serde(default)]
    pub speed: f32,
}

/// The outline of a body of water in xz.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WaterShape {
    /// Open water to the horizon (the far plane, fading into the sky).
    /// JSON: `"horizon"`.
    Horizon,
    /// `[min x, min z, max x, max z]` in metres. JSON: `{"rect": [...]}`.
    Rect([f32; 4]),
    /// A disc. JSON: `{"circle": {"center": [x, z], "radius": r}}`.
    Circle {
        /// `[x, z]` in metres.
        center: [f32; 2],
        /// Metres (> 0).
        radius: f32,
    },
    /// A simple polygon (its edges do not cross), `[x, z]` points in order
    /// (either winding), at least three. JSON: `{"polygon": [[x, z], ...]}`.
    Polygon(Vec<[f32; 2]>),
    /// A river: a centre line of at least two points, each with a width and
    /// a speed; the water flows from the first point to the last.
    /// JSON: `{"river": [{"position": [x, z], "width": w, "speed": s}, ...]}`.
    River(Vec<RiverPoint>),
}

/// A body of water: a lake, a pond, a fountain basin, a river.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WaterBody {
    /// Its name, in errors and statistics.
    pub name: String,
    /// The height of its surface, metres.
    pub level: f32,
    /// Its outline.
    pub shape: WaterShape,
    /// How it looks: the appearance parameters of these (colours,
    /// absorption, Fresnel, distortion, highlight, waves, ripples), where
    /// given; the frame's own otherwise. The frame-wide parameters (the
    /// sun, the clip mode, resolutions, detail, the simulation's grid) and
    /// `water_height` / `water_extent` are the frame's or the body's own.
    /// In JSON, an object of just the fields that differ from the frame's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub look: Option<WaterParams>,
}

/// The farthest a body's point may lie from the origin (as `water_extent`'s).
const MAX_COORDINATE: f32 = 100_000.0;

/// Most points of a polygon or a river (its outline is checked edge
/// against edge, and rasterised once per texel).
pub const MAX_POINTS: usize = 1024;

impl WaterBody {
    /// Open water to the horizon at `level`.
    pub fn horizon(name: &str, level: f32) -> Self {
        Self {
            name: name.to_owned(),
            level,
            shape: WaterShape::Horizon,
            look: None,
        }
    }

    /// A body of `shape` at `level`, with the frame's look.
    pub fn new(name: &str, level: f32, shape: WaterShape) -> Self {
        Self {
            name: name.to_owned(),
            level,
            shape,
            look: None,
        }
    }

    /// The same with its own look.
    pub fn with_look(self, look: WaterParams) -> Self {
        Self {
            look: Some(look),
            ..self
        }
    }

    /// Checks the level, the outline and the look; the error names the body
    /// and the field.
    pub fn validate(&self) -> Result<(), BodyError> {
        let err = |field: String, problem: String| BodyError {
            body: self.name.clone(),
            field,
            problem,
        };
        let finite = |field: &str, v: f32| {
            if !v.is_finite() {
                Err(err(field.to_owned(), format!("must be a finite number, got {v}")))
            } else if v.abs() > MAX_COORDINATE {
                Err(err(field.to_owned(), format!("= {v} is beyond ±{MAX_COORDINATE} m")))
            } else {
                Ok(())
            }
        };
        let point = |field: String, p: [f32; 2]| -> Result<(), BodyError> {
            finite(&format!("{field}[0]"), p[0])?;
            finite(&format!("{field}[1]"), p[1])
        };
        finite("level", self.level)?;
        match &self.shape {
            WaterShape::Horizon => {}
            WaterShape::Rect(r) => {
                for (i, &v) in r.iter().enumerate() {
                    finite(&format!("shape.rect[{i}]"), v)?;
                }
                if !(r[0] < r[2] && r[1] < r[3]) {
                    return Err(err(
                        "shape.rect".into(),
                        "must be [min x, min z, max x, max z] with min < max (a body with no area)".into(),
                    ));
                }
            }
            WaterShape::Circle { center, radius } => {
                point("shape.center".into(), *center)?;
                finite("shape.radius", *radius)?;
                if *radius <= 0.0 {
                    return Err(err(
                        "shape.radius".into(),
                        format!("must be > 0, got {radius} (a body with no area)"),
                    ));
                }
            }
            WaterShape::Polygon(points) => {
                for (i, &p) in points.iter().enumerate() {
                    point(format!("shape.polygon[{i}]"), p)?;
                }
                if points.len() < 3 {
                    return Err(err(
                        "shape.polygon".into(),
                        format!("needs at least 3 points, got {}", points.len()),
                    ));
                }
                if points.len() > MAX_POINTS {
                    return Err(err(
                        "shape.polygon".into(),
                        format!("has {} points, at most {MAX_POINTS}", points.len()),
                    ));
                }
                let pts: Vec<Vec2> = points.iter().map(|&p| Vec2::from(p)).collect();
                let span = pts.iter().fold(0.0f32, |m, p| m.max(p.distance(pts[0])));
                let far = pts.iter().copied().fold(
                    pts[0],
                    |f, q| if q.distance(pts[0]) > f.distance(pts[0]) { q } else { f },
                );
                let on_a_line = pts
                    .iter()
                    .all(|p| (far - pts[0]).perp_dot(*p - pts[0]).abs() <= 1e-6 * span * span);
                if on_a_line {
                    return Err(err(
                        "shape.polygon".into(),
                        "has no area (its points are on one line or repeated)".into(),
                    ));
                }
                if let Some((a, b)) = crossing_edges(&pts) {
                    return Err(err(
                        "shape.polygon".into(),
                        format!("intersects itself: edge {a} crosses edge {b}"),
                    ));
                }
                if signed_area(&pts).abs() < 1e-6 {
                    return Err(err(
                        "shape.polygon".into(),
                        "has no area (its points are on one line or repeated)".into(),
                    ));
                }
            }
            WaterShape::River(points) => {
                for (i, p) in points.iter().enumerate() {
                    point(format!("shape.river[{i}].position"), p.position)?;
                    finite(&format!("shape.river[{i}].width"), p.width)?;
                    finite(&format!("shape.river[{i}].speed"), p.speed)?;
                    if p.width <= 0.0 {
                        return Err(err(
                            format!("shape.river[{i}].width"),
                            format!("must be > 0, got {}", p.width),
                        ));
                    }
                    if p.speed < 0.0 || p.speed > 100.0 {
                        return Err(err(
                            format!("shape.river[{i}].speed"),
                            format!("= {} is out of range 0..=100 m/s", p.speed),
                        ));
                    }
                }
                if points.len() < 2 {
                    return Err(err(
                        "shape.river".into(),
                        format!("needs at least 2 points, got {}", points.len()),
                    ));
                }
                if points.len() > MAX_POINTS {
                    return Err(err(
                        "shape.river".into(),
                        format!("has {} points, at most {MAX_POINTS}", points.len()),
                    ));
                }
                for (i, w) in points.windows(2).enumerate() {
                    if Vec2::from(w[0].position).distance(Vec2::from(w[1].position)) < 1e-3 {
                        return Err(err(
                            format!("shape.river[{}].position", i + 1),
                            format!("repeats point {i} (a segment of no length)"),
                        ));
                    }
                }
            }
        }
        if let Some(look) = &self.look {
            look.validate().map_err(|e| err("look".into(), e.to_string()))?;
        }
        Ok(())
    }

    /// The rectangle `[min x, min z, max x, max z]` the body lies in (`None`
    /// for open water, which reaches the horizon).
    pub fn bounds(&self) -> Option<[f32; 4]> {
        let of = |pts: &mut dyn Iterator<Item = (Vec2, f32)>| {
            let (mut lo, mut hi) = (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN));
            for (p, r) in pts {
                lo = lo.min(p - r);
                hi = hi.max(p + r);
            }
            [lo.x, lo.y, hi.x, hi.y]
        };
        match &self.shape {
            WaterShape::Horizon => None,
            WaterShape::Rect(r) => Some(*r),
            WaterShape::Circle { center, radius } => Some(of(&mut std::iter::once((Vec2::from(*center), *radius)))),
            WaterShape::Polygon(p) => Some(of(&mut p.iter().map(|&p| (Vec2::from(p), 0.0)))),
            WaterShape::River(p) => Some(of(&mut p.iter().map(|p| (Vec2::from(p.position), p.width * 0.5)))),
        }
    }

    /// Whether the outline needs a mask (a rectangle or open water is drawn
    /// as its own extent; a circle, polygon or river is cut per pixel).
    pub fn is_masked(&self) -> bool {
        matches!(
            self.shape,
            WaterShape::Circle { .. } | WaterShape::Polygon(_) | WaterShape::River(_)
        )
    }

    /// Whether the body flows (a river with a speed somewhere).
    pub fn flows(&self) -> bool {
        matches!(&self.shape, WaterShape::River(p) if p.iter().any(|p| p.speed > 0.0))
    }

    /// Signed distance (m) from the outline at `p`: positive inside.
    pub fn signed_distance(&self, p: Vec2) -> f32 {
        OutlineSampler::new(self).signed_distance(p)
    }

    /// Whether `(x, z)` lies on this body's water.
    pub fn contains(&self, x: f32, z: f32) -> bool {
        self.signed_distance(Vec2::new(x, z)) >= 0.0
    }

    /// The water's velocity (m/s, in xz) at `p`: along a river's centre line
    /// at the speed there, falling to nothing at its banks; 0 elsewhere.
    pub fn flow(&self, p: Vec2) -> Vec2 {
        OutlineSampler::new(self).flow(p)
    }
}

/// A body's outline made ready for many queries (the body map's texels).
pub(crate) enum OutlineSampler<'a> {
    Everywhere,
    Rect([f32; 4]),
    Circle(Vec2, f32),
    Polygon(Vec<Vec2>),
    River(&'a [RiverPoint]),
}

impl<'a> OutlineSampler<'a> {
    pub fn new(body: &'a WaterBody) -> Self {
        match &body.shape {
            WaterShape::Horizon => Self::Everywhere,
            WaterShape::Rect(r) => Self::Rect(*r),
            WaterShape::Circle { center, radius } => Self::Circle(Vec2::from(*center), *radius),
            WaterShape::Polygon(p) => Self::Polygon(p.iter().map(|&p| Vec2::from(p)).collect()),
            WaterShape::River(p) => Self::River(p),
        }
    }

    pub fn signed_distance(&self, p: Vec2) -> f32 {
        match self {
            Self::Everywhere => f32::MAX,
            Self::Rect(r) => {
                let d = (p - Vec2::new(r[0], r[1])).min(Vec2::new(r[2], r[3]) - p);
                if d.min_element() >= 0.0 {
                    d.min_element()
                } else {
                    -d.min(Vec2::ZERO).length()
                }
            }
            Self::Circle(center, radius) => radius - p.distance(*center),
            Self::Polygon(pts) => {
                let d = (0..pts.len())
                    .map(|i| segment_distance(p, pts[i], pts[(i + 1) % pts.len()]).0)
                    .fold(f32::MAX, f32::min);
                if inside_polygon(pts, p) { d } else { -d }
            }
            Self::River(points) => river_at(points, p).map_or(f32::MIN, |r| r.half_width - r.distance),
        }
    }

    pub fn flow(&self, p: Vec2) -> Vec2 {
        match self {
            Self::River(points) => river_at(points, p).map_or(Vec2::ZERO, |r| {
                let across = (r.distance / r.half_width).min(1.0);
                // A flat middle and slow banks.
                r.direction * r.speed * (1.0 - across.powi(4))
            }),
            _ => Vec2::ZERO,
        }
    }
}

/// The nearest point of a river's centre line to a point.
struct RiverSample {
    distance: f32,
    half_width: f32,
    speed: f32,
    direction: Vec2,
}

fn river_at(points: &[RiverPoint], p: Vec2) -> Option<RiverSample> {
    let mut best: Option<RiverSample> = None;
    for w in points.windows(2) {
        let (a, b) = (Vec2::from(w[0].position), Vec2::from(w[1].position));
        let (distance, t) = segment_distance(p, a, b);
        let half_width = 0.5 * (w[0].width + (w[1].width - w[0].width) * t);
        // Nearest by how far inside the banks, so a wide reach wins over a
        // narrow one whose centre line passes nearer.
        if best
            .as_ref()
            .is_none_or(|s| half_width - distance > s.half_width - s.distance)
        {
            best = Some(RiverSample {
                distance,
                half_width,
                speed: w[0].speed + (w[1].speed - w[0].speed) * t,
                direction: (b - a).normalize_or_zero(),
            });
        }
    }
    best
}

/// Distance from `p` to the segment `a..b`, and where along it (0..1) the
/// nearest point lies.
fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> (f32, f32) {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
    (p.distance(a + ab * t), t)
}

pub(crate) fn signed_area(pts: &[Vec2]) -> f32 {
    (0..pts.len())
        .map(|i| pts[i].perp_dot(pts[(i + 1) % pts.len()]))
        .sum::<f32>()
        * 0.5
}

/// Even-odd rule.
pub(crate) fn inside_polygon(pts: &[Vec2], p: Vec2) -> bool {
    let mut inside = false;
    let n = pts.len();
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            inside = !inside;
        }
    }
    inside
}

/// The first pair of edges of a closed polygon that cross (edges sharing a
/// corner do not count unless they overlap).
fn crossing_edges(pts: &[Vec2]) -> Option<(usize, usize)> {
    let n = pts.len();
    let edge = |i: usize| (pts[i], pts[(i + 1) % n]);
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let (a, b) = edge(i);
            let (c, d) = edge(j);
            if adjacent {
                // Adjacent edges meet at their corner; they cross only by
                // folding back over each other.
                let (shared, p, q) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                let (u, v) = (p - shared, q - shared);
                if u.perp_dot(v).abs() < 1e-9 * u.length() * v.length() && u.dot(v) > 0.0 {
                    return Some((i, j));
                }
                continue;
            }
            if segments_cross(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

fn segments_cross(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let orient = |p: Vec2, q: Vec2, r: Vec2| (q - p).perp_dot(r - p);
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2| {
        orient(p, q, r).abs() < 1e-9
            && r.x >= p.x.min(q.x)
            && r.x <= p.x.max(q.x)
            && r.y >= p.y.min(q.y)
            && r.y <= p.y.max(q.y)
    };
    on(c, d, a) || on(c, d, b) || on(a, b, c) || on(a, b, d)
}

/// Reads a list of bodies from JSON (an array of bodies, or `{"bodies": [...]}`),
/// each body's `look` laid over `frame`'s parameters (so it holds only the
/// fields that differ), and checks each. `source` names the file in errors.
pub fn bodies_from_json(json: &str, frame: &WaterParams, source: &str) -> Result<Vec<WaterBody>, BodiesFileError> {
    let parse = |e: serde_json::Error| BodiesFileError::Parse {
        file: source.to_owned(),
        message: e.to_string(),
    };
    let value: serde_json::Value = serde_json::from_str(json).map_err(parse)?;
    let list = match value {
        serde_json::Value::Array(list) => list,
        serde_json::Value::Object(mut o) => match o.remove("bodies") {
            Some(serde_json::Value::Array(list)) => list,
            _ => {
                return Err(BodiesFileError::Parse {
                    file: source.to_owned(),
                    message: "expected a list of bodies, or an object with a `bodies` list".into(),
                });
            }
        },
        _ => {
            return Err(BodiesFileError::Parse {
                file: source.to_owned(),
                message: "expected a list of bodies".into(),
            });
        }
    };
    let base = serde_json::to_value(frame).map_err(parse)?;
    let mut bodies = Vec::with_capacity(list.len());
    for (i, mut body) in list.into_iter().enumerate() {
        let name = body
            .get("name")
            .and_then(|n| n.as_str())
            .map_or_else(|| format!("#{i}"), str::to_owned);
        if let Some(obj) = body.as_object_mut() {
            obj.entry("name")
                .or_insert_with(|| serde_json::Value::String(name.clone()));
            if let Some(serde_json::Value::Object(look)) = obj.get("look") {
                let mut merged = base.clone();
                if let serde_json::Value::Object(m) = &mut merged {
                    for (k, v) in look {
                        m.insert(k.clone(), v.clone());
                    }
                }
                obj.insert("look".into(), merged);
            }
        }
        let body: WaterBody = serde_json::from_value(body).map_err(|e| BodiesFileError::Body {
            file: source.to_owned(),
            error: BodyError {
                body: name.clone(),
                field: "(json)".into(),
                problem: e.to_string(),
            },
        })?;
        body.validate().map_err(|error| BodiesFileError::Body {
            file: source.to_owned(),
            error,
        })?;
        bodies.push(body);
    }
    Ok(bodies)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(r: f32) -> WaterBody {
        WaterBody::new(
            "pond",
            10.0,
            WaterShape::Circle {
                center: [5.0, 0.0],
                radius: r,
            },
        )
    }

    #[test]
    fn bad_bodies_are_refused_by_name_and_field() {
        let e = circle(0.0).validate().unwrap_err();
        assert_eq!((e.body.as_str(), e.field.as_str()), ("pond", "shape.radius"));
        let e = WaterBody {
            level: f32::NAN,
            ..circle(3.0)
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "level");
        assert!(
            e.to_string()
                .contains("water body `pond`: `level` must be a finite number"),
            "{e}"
        );
        let bowtie = WaterBody::new(
            "bowtie",
            0.0,
            WaterShape::Polygon(vec![[0.0, 0.0], [4.0, 4.0], [4.0, 0.0], [0.0, 4.0]]),
        );
        let e = bowtie.validate().unwrap_err();
        assert_eq!(e.field, "shape.polygon");
        assert!(e.problem.contains("intersects itself"), "{e}");
        let line = WaterBody::new(
            "line",
            0.0,
            WaterShape::Polygon(vec![[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]),
        );
        assert!(line.validate().unwrap_err().problem.contains("no area"));
        let short = WaterBody::new(
            "creek",
            0.0,
            WaterShape::River(vec![RiverPoint {
                position: [0.0, 0.0],
                width: 2.0,
                speed: 1.0,
            }]),
        );
        assert_eq!(short.validate().unwrap_err().field, "shape.river");
        let thin = WaterBody::new(
            "creek",
            0.0,
            WaterShape::River(vec![
                RiverPoint {
                    position: [0.0, 0.0],
                    width: 2.0,
                    speed: 1.0,
                },
                RiverPoint {
                    position: [9.0, 0.0],
                    width: 0.0,
                    speed: 1.0,
                },
            ]),
        );
        assert_eq!(thin.validate().unwrap_err().field, "shape.river[1].width");
        let point = WaterBody::new(
            "p",
            0.0,
            WaterShape::Polygon(vec![[0.0, 0.0], [f32::INFINITY, 0.0], [1.0, 1.0]]),
        );
        assert_eq!(point.validate().unwrap_err().field, "shape.polygon[1][0]");
        let flat = WaterBody::new("r", 0.0, WaterShape::Rect([0.0, 0.0, 0.0, 5.0]));
        assert_eq!(flat.validate().unwrap_err().field, "shape.rect");
        let look = WaterParams {
            fresnel_power: -1.0,
            ..Default::default()
        };
        let e = circle(3.0).with_look(look).validate().unwrap_err();
        assert_eq!(e.field, "look");
        assert!(e.problem.contains("fresnel_power"), "{e}");
        // A square, an L and a concave star are fine.
        WaterBody::new(
            "l",
            0.0,
            WaterShape::Polygon(vec![
                [0.0, 0.0],
                [4.0, 0.0],
                [4.0, 1.0],
                [1.0, 1.0],
                [1.0, 4.0],
                [0.0, 4.0],
            ]),
        )
        .validate()
        .unwrap();
    }

    #[test]
    fn outlines_contain_what_they_should() {
        let pond = circle(3.0);
        assert!(pond.contains(5.0, 2.9) && !pond.contains(5.0, 3.1));
        assert_eq!(pond.bounds(), Some([2.0, -3.0, 8.0, 3.0]));
        let l = WaterBody::new(
            "l",
            0.0,
            WaterShape::Polygon(vec![
                [0.0, 0.0],
                [4.0, 0.0],
                [4.0, 1.0],
                [1.0, 1.0],
                [1.0, 4.0],
                [0.0, 4.0],
            ]),
        );
        assert!(l.contains(0.5, 3.0) && l.contains(3.0, 0.5) && !l.contains(3.0, 3.0));
        assert!((l.signed_distance(Vec2::new(3.0, 3.0)) + 2.0).abs() < 1e-5);
        assert!((l.signed_distance(Vec2::new(0.5, 2.0)) - 0.5).abs() < 1e-5);
    }

    #[test]
    fn a_river_flows_downstream_and_slows_at_its_banks() {
        let river = WaterBody::new(
            "river",
            0.0,
            WaterShape::River(vec![
                RiverPoint {
                    position: [0.0, 0.0],
                    width: 4.0,
                    speed: 1.0,
                },
                RiverPoint {
                    position: [10.0, 0.0],
                    width: 4.0,
                    speed: 3.0,
                },
                RiverPoint {
                    position: [10.0, 10.0],
                    width: 8.0,
                    speed: 3.0,
                },
            ]),
        );
        river.validate().unwrap();
        assert!((river.flow(Vec2::new(5.0, 0.0)) - Vec2::new(2.0, 0.0)).length() < 1e-5);
        assert!((river.flow(Vec2::new(10.0, 5.0)) - Vec2::new(0.0, 3.0)).length() < 1e-5);
        assert!(river.flow(Vec2::new(5.0, 1.9)).length() < 0.5);
        assert!(river.contains(10.0, 9.0) && river.contains(13.5, 10.0) && !river.contains(5.0, 2.5));
        assert!(river.flows());
    }

    #[test]
    fn json_looks_lie_over_the_frames() {
        let frame = WaterParams {
            fresnel_power: 2.5,
            ..Default::default()
        };
        let json = r#"[
            {"name": "lake", "level": 0, "shape": "horizon"},
            {"name": "pond", "level": 10, "shape": {"circle": {"center": [0, 0], "radius": 5}},
             "look": {"water_tint": [0.8, 0.1, 0.1]}},
            {"level": 2, "shape": {"river": [{"position": [0, 0], "width": 3, "speed": 1},
                                             {"position": [20, 0], "width": 3, "speed": 1}]}}
        ]"#;
        let bodies = bodies_from_json(json, &frame, "bodies.json").unwrap();
        assert_eq!(bodies.len(), 3);
        let look = bodies[1].look.unwrap();
        assert_eq!((look.water_tint, look.fresnel_power), ([0.8, 0.1, 0.1], 2.5));
        assert_eq!(bodies[2].name, "#2");
        let bad = r#"[{"name": "moat", "level": 0, "shape": {"circle": {"center": [0, 0], "radius": -1}}}]"#;
        let e = bodies_from_json(bad, &frame, "moat.json").unwrap_err().to_string();
        assert_eq!(
            e,
            "moat.json: water body `moat`: `shape.radius` must be > 0, got -1 (a body with no area)"
        );
        let e = bodies_from_json("{", &frame, "x.json").unwrap_err().to_string();
        assert!(e.starts_with("x.json: "), "{e}");
    }
}
