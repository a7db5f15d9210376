//! The water's surface at a point, as it is drawn: the level and the
//! Gerstner waves from the CPU (the twin of `gerstner` in `water.wgsl`), to
//! which [`crate::interact::SurfaceQuery`] adds the wave simulation's part.

use crate::technique::params::{WAVES, WaterParams};
use glam::{Vec2, Vec3};

/// The surface at one point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceSample {
    /// World height of the surface over the point, metres.
    pub height: f32,
    /// The surface's unit normal there (the waves' and the simulation's
    /// shape; without the detail ripples of the DU/DV and normal maps).
    pub normal: Vec3,
    /// How fast the surface over the point rises, metres per second.
    pub vertical_velocity: f32,
}

/// One wave of the sum at the plane point `xz` and time `t` (twin of
/// `wave_term` in `water.wgsl`).
struct WaveTerm {
    d: Vec2,
    k: f32,
    a: f32,
    omega: f32,
    q: f32,
    phase: f32,
}

fn wave_terms(params: &WaterParams, xz: Vec2, t: f32) -> impl Iterator<Item = WaveTerm> + '_ {
    WAVES.iter().map(move |w| {
        let d = Vec2::new(w[0], w[1]).normalize();
        let k = std::f32::consts::TAU / (params.wave_length * w[2]);
        let a = params.wave_amplitude * w[3];
        let omega = (9.81 * k).sqrt();
        let phase = k * d.dot(xz) - omega * t;
        let q = params.wave_steepness / (k * a * 4.0).max(1e-6);
        WaveTerm {
            d,
            k,
            a,
            omega,
            q,
            phase,
        }
    })
}

/// The Gerstner waves' displaced point and normal for the undisplaced plane
/// point `xz` at time `t` (the level included): `gerstner` of `water.wgsl`.
pub fn gerstner(params: &WaterParams, xz: Vec2, t: f32) -> (Vec3, Vec3) {
    let mut p = Vec3::new(xz.x, params.water_height, xz.y);
    let mut n = Vec3::Y;
    if params.wave_amplitude <= 0.0 {
        return (p, n);
    }
    for WaveTerm { d, k, a, q, phase, .. } in wave_terms(params, xz, t) {
        let (s, c) = phase.sin_cos();
        p += Vec3::new(q * a * d.x * c, a * s, q * a * d.y * c);
        n -= Vec3::new(d.x * k * a * c, q * k * a * s, d.y * k * a * c);
    }
    (p, n.normalize())
}

/// The undisplaced plane point whose waves carry it over `xz` (the waves
/// move points sideways too): fixed-point steps until a step moves it less
/// than 0.01 mm, at most 12 (they contract while the crests do not fold:
/// steepness under 1).
fn plane_point(params: &WaterParams, xz: Vec2, t: f32) -> Vec2 {
    let mut p = xz;
    if params.wave_amplitude <= 0.0 {
        return p;
    }
    for _ in 0..12 {
        let (d, _) = gerstner(params, p, t);
        let next = xz - (Vec2::new(d.x, d.z) - p);
        let moved = (next - p).length_squared();
        p = next;
        if moved < 1e-10 {
            break;
        }
    }
    p
}

/// How fast the height over a fixed world point rises (m/s), at the plane
/// point `p` carried over it: the height's own rate plus its slope along
/// the plane point's drift, `dp/dt = -(I + J)^-1 dD/dt` (J: the Jacobian of
/// the sideways displacement D).
fn gerstner_rise(params: &WaterParams, p: Vec2, t: f32) -> f32 {
    let (mut rate, mut slope, mut drift) = (0.0, Vec2::ZERO, Vec2::ZERO);
    let (mut jxx, mut jzz, mut jxz) = (1.0, 1.0, 0.0);
    for WaveTerm {
        d,
        k,
        a,
        omega,
        q,
        phase,
    } in wave_terms(params, p, t)
    {
        let (s, c) = phase.sin_cos();
        rate -= a * omega * c;
        slope += d * (a * k * c);
        drift += d * (q * a * omega * s);
        let fold = q * a * k * s;
        jxx -= fold * d.x * d.x;
        jzz -= fold * d.y * d.y;
        jxz -= fold * d.x * d.y;
    }
    let det = jxx * jzz - jxz * jxz;
    if det.abs() < 1e-6 {
        // A folding crest: the plane point does not follow.
        return rate;
    }
    let dp = -Vec2::new(jzz * drift.x - jxz * drift.y, jxx * drift.y - jxz * drift.x) / det;
    rate + slope.dot(dp)
}

/// The level and the Gerstner waves over the world point `xz` at time `t`
/// (what the water shows without its simulation): the height, the normal,
/// and the height's rate of change over the point.
pub fn wave_surface(params: &WaterParams, xz: Vec2, t: f32) -> SurfaceSample {
    let p = plane_point(params, xz, t);
    let (d, normal) = gerstner(params, p, t);
    let vertical_velocity = if params.wave_amplitude > 0.0 {
        gerstner_rise(params, p, t)
    } else {
        0.0
    };
    SurfaceSample {
        height: d.y,
        normal,
        vertical_velocity,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn waves() -> WaterParams {
        WaterParams {
            water_height: 2.0,
            wave_amplitude: 0.4,
            wave_length: 10.0,
            wave_steepness: 0.8,
            ..WaterParams::default()
        }
    }

    #[test]
    fn a_calm_surface_is_the_level() {
        let p = WaterParams {
            water_height: 1.5,
            ..WaterParams::default()
        };
        let s = wave_surface(&p, Vec2::new(3.0, -7.0), 12.0);
        assert_eq!(
            s,
            SurfaceSample {
                height: 1.5,
                normal: Vec3::Y,
                vertical_velocity: 0.0
            }
        );
    }

    #[test]
    fn the_plane_point_is_carried_over_the_asked_point() {
        let p = waves();
        for (i, xz) in [Vec2::new(0.3, 0.2), Vec2::new(-17.0, 4.5), Vec2::new(40.0, -33.0)]
            .into_iter()
            .enumerate()
        {
            let t = i as f32 * 1.7;
            let (d, _) = gerstner(&p, plane_point(&p, xz, t), t);
            assert!((Vec2::new(d.x, d.z) - xz).length() < 1e-4, "{xz}: {d}");
        }
    }

    #[test]
    fn the_vertical_velocity_is_the_heights_rate_of_change() {
        let p = waves();
        let xz = Vec2::new(5.0, 2.0);
        let dt = 1.0 / 240.0;
        for t in [0.0f32, 1.3, 7.9] {
            let a = wave_surface(&p, xz, t);
            let b = wave_surface(&p, xz, t + dt);
            let rate = (b.height - a.height) / dt;
            let mean = 0.5 * (a.vertical_velocity + b.vertical_velocity);
            assert!((rate - mean).abs() < 0.02, "t {t}: {rate} against {mean}");
            assert!(a.normal.is_normalized() && a.normal.y > 0.5);
        }
    }
}
