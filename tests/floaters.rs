//! Things that float, written as an app would from the README: boxes of
//! several densities settling on still water, one that sinks, one left on
//! calm water for 10,000 steps, one riding waves, one carried by a river.

use glam::{Quat, Vec2, Vec3};
use water_core::{
    WaterBody, WaterParams, WaterShape, bodies::RiverPoint, interact::BodiesSurface, interact::FLOAT_STEP,
    interact::FloaterDesc, interact::Floaters, interact::Hull, interact::Pose,
};

fn still(level: f32) -> WaterParams {
    WaterParams {
        water_height: level,
        ..WaterParams::default()
    }
}

/// Released with its bottom on the surface and left for `seconds`.
fn settle(desc: FloaterDesc, water: &WaterParams, seconds: f32) -> Floaters {
    let mut f = Floaters::new();
    let half = match &desc.hull {
        Hull::Box { half_extents } => half_extents.y,
        Hull::Sphere { radius } => *radius,
        Hull::Probes { radius, .. } => *radius,
    };
    f.add(desc, Pose::at(Vec3::new(3.0, water.water_height + half, -2.0)))
        .unwrap();
    f.advance_to(water, seconds, |_, _| {});
    f
}

#[test]
fn boxes_settle_with_their_density_under_water() {
    let water = still(1.0);
    // A raft half as dense as water: half its height under.
    let raft = settle(FloaterDesc::cube(Vec3::new(2.0, 0.4, 1.6), 0.5), &water, 30.0);
    let p = raft.list()[0].pose();
    let draft = water.water_height - (p.position.y - 0.2);
    println!("raft: draft {draft:.4} of 0.4 m");
    assert!((draft / 0.4 - 0.5).abs() < 0.02 * 0.5, "raft draft {draft}");
    assert!(p.orientation.angle_between(Quat::IDENTITY) < 1e-3);
    // A cube of 0.9: nine tenths of its height under.
    let cube = settle(FloaterDesc::cube(Vec3::splat(1.0), 0.9), &water, 30.0);
    let p = cube.list()[0].pose();
    let draft = water.water_height - (p.position.y - 0.5);
    println!("cube 0.9: draft {draft:.4} of 1 m");
    assert!((draft - 0.9).abs() < 0.02 * 0.9, "cube 0.9 draft {draft}");
    // A cube of 0.5 floats with half its volume under water (a homogeneous
    // cube this light is unstable flat, and may roll onto an edge, as a
    // real one does: its volume under water is half either way).
    let cube = settle(FloaterDesc::cube(Vec3::splat(1.0), 0.5), &water, 30.0);
    let f = &cube.list()[0];
    let under = f.submerged_volume() / f.volume_and_mass().0;
    println!("cube 0.5: {under:.4} of its volume under");
    assert!((under - 0.5).abs() < 0.02 * 0.5, "cube 0.5: {under} under");
    // Denser than water: it sinks, and keeps sinking.
    let stone = settle(FloaterDesc::cube(Vec3::splat(1.0), 1.2), &water, 5.0);
    let (p, (v, _)) = (stone.list()[0].pose(), stone.list()[0].velocity());
    assert!(p.position.y + 0.5 < water.water_height && v.y < -0.1, "{p:?} {v}");
    // A ball of 0.5 floats with half its volume under.
    let ball = settle(
        FloaterDesc {
            hull: Hull::Sphere { radius: 0.6 },
            ..FloaterDesc::cube(Vec3::ONE, 0.5)
        },
        &water,
        30.0,
    );
    let f = &ball.list()[0];
    let under = f.submerged_volume() / f.volume_and_mass().0;
    assert!((under - 0.5).abs() < 0.02 * 0.5, "ball: {under} under");
}

#[test]
fn a_floater_on_calm_water_stays_still_for_ten_thousand_steps() {
    let water = still(0.0);
    let mut f = settle(FloaterDesc::cube(Vec3::new(2.0, 0.4, 1.6), 0.5), &water, 60.0);
    let before = f.list()[0].pose();
    let t0 = f.time_seconds() as f32;
    let mut worst = (0.0f32, 0.0f32);
    f.advance_to(&water, t0 + 10_000.0 * FLOAT_STEP, |_, list| {
        let p = list[0].pose();
        worst.0 = worst.0.max((p.position - before.position).length());
        worst.1 = worst.1.max(p.orientation.angle_between(before.orientation));
    });
    println!("over 10,000 steps: moved {:.2e} m, turned {:.2e} rad", worst.0, worst.1);
    assert!(worst.0 < 1e-4 && worst.1 < 1e-4, "{worst:?}");
    let p = f.list()[0].pose();
    assert_eq!((p.position.x, p.position.z), (3.0, -2.0), "it drifted");
}

#[test]
fn the_same_inputs_give_the_same_pose_however_many_frames_reached_it() {
    let water = WaterParams {
        wave_amplitude: 0.4,
        wave_length: 14.0,
        ..still(0.0)
    };
    let make = || {
        let mut f = Floaters::new();
        f.add(
            FloaterDesc::cube(Vec3::new(1.0, 0.5, 2.0), 0.6),
            Pose {
                position: Vec3::new(0.0, 0.5, 0.0),
                orientation: Quat::from_rotation_y(0.4),
            },
        )
        .unwrap();
        f
    };
    let mut once = make();
    once.advance_to(&water, 7.0, |_, _| {});
    let mut frames = make();
    let mut t = 0.0;
    while t < 7.0 {
        t = (t + 1.0 / 37.0f32).min(7.0);
        frames.advance_to(&water, t, |_, _| {});
    }
    assert_eq!(once.list()[0].pose(), frames.list()[0].pose());
    // Back in time and forward again: the same pose.
    frames.advance_to(&water, 2.0, |_, _| {});
    frames.advance_to(&water, 7.0, |_, _| {});
    assert_eq!(once.list()[0].pose(), frames.list()[0].pose());
}

#[test]
fn a_floater_heaves_pitches_and_rolls_with_the_waves() {
    let water = WaterParams {
        wave_amplitude: 0.5,
        wave_length: 12.0,
        wave_steepness: 0.4,
        ..still(0.0)
    };
    let mut f = Floaters::new();
    // Released on the surface where it is at time 0.
    let start = water_core::interact::wave_surface(&water, Vec2::ZERO, 0.0).height;
    f.add(
        FloaterDesc::cube(Vec3::new(1.2, 0.4, 1.2), 0.5),
        Pose::at(Vec3::new(0.0, start, 0.0)),
    )
    .unwrap();
    f.advance_to(&water, 10.0, |_, _| {});
    let (mut lo, mut hi, mut tilt, mut off) = (f32::MAX, f32::MIN, 0.0f32, 0.0f32);
    let mut surface = (f32::MAX, f32::MIN);
    f.advance_to(&water, 30.0, |t, list| {
        let p = list[0].pose();
        lo = lo.min(p.position.y);
        hi = hi.max(p.position.y);
        tilt = tilt.max(p.orientation.angle_between(Quat::IDENTITY));
        let s = water_core::interact::wave_surface(&water, Vec2::new(p.position.x, p.position.z), t).height;
        surface = (surface.0.min(s), surface.1.max(s));
        off = off.max((p.position.y - s).abs());
    });
    println!(
        "heave {lo:.3}..{hi:.3} m (surface {:.3}..{:.3}), at most {off:.3} m off it, tilt up to {tilt:.3} rad",
        surface.0, surface.1
    );
    assert!(hi - lo > 0.7 * (surface.1 - surface.0), "it does not heave: {lo}..{hi}");
    assert!(off < 0.5, "it leaves the surface by {off} m");
    assert!(
        tilt > 0.05 && tilt < std::f32::consts::FRAC_PI_2,
        "it does not pitch and roll, or it capsizes: {tilt}"
    );
}

#[test]
fn a_river_carries_a_floater_downstream() {
    let river = WaterBody::new(
        "river",
        0.0,
        WaterShape::River(vec![
            RiverPoint {
                position: [-50.0, 0.0],
                width: 12.0,
                speed: 1.5,
            },
            RiverPoint {
                position: [50.0, 0.0],
                width: 12.0,
                speed: 1.5,
            },
        ]),
    );
    let frame = WaterParams::default();
    let bodies = [river];
    let water = BodiesSurface {
        bodies: &bodies,
        frame: &frame,
    };
    let mut f = Floaters::new();
    f.add(
        FloaterDesc::cube(Vec3::new(0.8, 0.4, 0.8), 0.5),
        Pose::at(Vec3::new(-30.0, 0.2, 0.0)),
    )
    .unwrap();
    f.advance_to(&water, 10.0, |_, _| {});
    let a = f.list()[0].pose().position;
    f.advance_to(&water, 20.0, |_, _| {});
    let b = f.list()[0].pose().position;
    let speed = (b.x - a.x) / 10.0;
    println!("carried at {speed:.3} m/s");
    assert!((speed - 1.5).abs() < 0.15, "{speed} m/s");
    assert!((b.z - a.z).abs() < 0.05, "it left the centre line: {a} -> {b}");
}

#[test]
fn bad_floaters_are_refused_by_field() {
    let mut f = Floaters::new();
    let e = f
        .add(FloaterDesc::cube(Vec3::new(1.0, 0.0, 1.0), 0.5), Pose::at(Vec3::ZERO))
        .unwrap_err();
    assert_eq!(e.field, "hull.half_extents");
    let e = f
        .add(FloaterDesc::cube(Vec3::ONE, f32::NAN), Pose::at(Vec3::ZERO))
        .unwrap_err();
    assert!(e.to_string().contains("density"), "{e}");
    let e = f
        .add(
            FloaterDesc {
                hull: Hull::Probes {
                    points: vec![],
                    radius: 0.2,
                },
                ..FloaterDesc::cube(Vec3::ONE, 0.5)
            },
            Pose::at(Vec3::ZERO),
        )
        .unwrap_err();
    assert_eq!(e.field, "hull.points");
    let e = f
        .add(
            FloaterDesc::cube(Vec3::ONE, 0.5),
            Pose::at(Vec3::new(0.0, f32::INFINITY, 0.0)),
        )
        .unwrap_err();
    assert_eq!(e.field, "pose");
    assert!(f.list().is_empty());
}

/// A floater added later catches up: at any time it is where it would be had
/// it been added first, and the others keep their poses. One released at
/// 1 s is held where it was placed until then.
#[test]
fn a_floater_added_later_or_released_later_is_where_its_inputs_say() {
    let water = WaterParams {
        wave_amplitude: 0.3,
        ..still(0.0)
    };
    let a = FloaterDesc::cube(Vec3::new(1.0, 0.6, 1.4), 0.5);
    let b = FloaterDesc::cube(Vec3::splat(0.8), 0.7);
    let mut together = Floaters::new();
    together.add(a.clone(), Pose::at(Vec3::new(0.0, 0.3, 0.0))).unwrap();
    together.add(b.clone(), Pose::at(Vec3::new(5.0, 0.4, 2.0))).unwrap();
    together.advance_to(&water, 6.0, |_, _| {});
    let mut later = Floaters::new();
    later.add(a, Pose::at(Vec3::new(0.0, 0.3, 0.0))).unwrap();
    later.advance_to(&water, 3.0, |_, _| {});
    let first_at_3 = later.list()[0].pose();
    later.add(b, Pose::at(Vec3::new(5.0, 0.4, 2.0))).unwrap();
    assert_eq!(later.list()[0].pose(), first_at_3, "adding one moved another");
    later.advance_to(&water, 6.0, |_, _| {});
    assert_eq!(together.list()[0].pose(), later.list()[0].pose());
    assert_eq!(together.list()[1].pose(), later.list()[1].pose());

    let mut dropped = Floaters::new();
    let held = Pose::at(Vec3::new(0.0, 2.0, 0.0));
    dropped
        .add_released(FloaterDesc::cube(Vec3::ONE, 0.5), held, 1.0)
        .unwrap();
    dropped.advance_to(&water, 0.99, |_, _| {});
    assert_eq!(dropped.list()[0].pose(), held, "it moved before its release");
    dropped.advance_to(&water, 1.5, |_, _| {});
    assert!(dropped.list()[0].pose().position.y < 1.0, "it did not fall when let go");
    // 120 whole steps in a second, not 119.
    assert_eq!(dropped.time_seconds(), 1.5);
    assert!(
        dropped
            .add_released(FloaterDesc::cube(Vec3::ONE, 0.5), held, -1.0)
            .is_err()
    );
}
