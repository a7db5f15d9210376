//! Things that float and the waves they make: crates dropped into a bay,
//! a buoy, and a hull driven across it at twice the waves' speed, leaving
//! a Mach cone; foam where the rings meet and along the shore.
//!
//! ```sh
//! cargo run -p water-core --example floating -- --out floating.png [--size 960x540] [--time 8]
//! ```
//!
//! The floaters are the water's own: each frame steps them to its time on
//! the water's level and waves, pushes their wakes into its simulation and
//! draws them as boxes and balls beside the scene.

use glam::{Quat, Vec2, Vec3};
use water_core::{
    Camera, DebugView, Frame, MeshScene, Water, WaterParams, WaterRendererDescriptor, headless::GpuContext,
    headless::create_target, headless::read_texture, interact::FloaterDesc, interact::Hull, interact::Pose,
    params::SimArea, scene::load_obj_bytes,
};

const SIZE: f32 = 200.0;
const CELLS: usize = 120;
/// The simulated waves' speed, and the hull's: twice it.
const WAVE_SPEED: f32 = 3.0;
const HULL_SPEED: f32 = 2.0 * WAVE_SPEED;

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A bay 6 m deep, shelving up to a beach and hills, with a rocky islet.
fn height(p: Vec2) -> f32 {
    let shore = smoothstep(45.0, 85.0, (p * Vec2::new(1.0, 1.3)).length());
    let islet = 7.0 * (-(p - Vec2::new(24.0, -18.0)).length_squared() / 30.0).exp();
    -6.0 + 14.0 * shore + islet
}

fn bay_obj() -> String {
    let mut obj = String::from("# a bay, written as a modelling tool would\no bay\n");
    let step = SIZE / CELLS as f32;
    for j in 0..=CELLS {
        for i in 0..=CELLS {
            let p = Vec2::new(-SIZE / 2.0 + i as f32 * step, -SIZE / 2.0 + j as f32 * step);
            let h = height(p);
            let sand = [0.78, 0.7, 0.5];
            let grass = [0.32, 0.5, 0.22];
            let t = smoothstep(1.0, 3.0, h);
            let c = [0, 1, 2].map(|k| sand[k] + (grass[k] - sand[k]) * t);
            obj += &format!("v {} {h} {} {} {} {}\n", p.x, p.y, c[0], c[1], c[2]);
        }
    }
    let id = |i: usize, j: usize| j * (CELLS + 1) + i + 1;
    for j in 0..CELLS {
        for i in 0..CELLS {
            obj += &format!("f {} {} {}\n", id(i, j), id(i, j + 1), id(i + 1, j + 1));
            obj += &format!("f {} {} {}\n", id(i, j), id(i + 1, j + 1), id(i + 1, j));
        }
    }
    obj
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let out = arg("--out").unwrap_or_else(|| "floating.png".into());
    let (w, h) = arg("--size")
        .and_then(|s| {
            s.split_once('x')
                .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
        })
        .unwrap_or((960u32, 540u32));
    let time: f32 = arg("--time").and_then(|s| s.parse().ok()).unwrap_or(8.0);

    let scene = load_obj_bytes(bay_obj().as_bytes(), "bay.obj", std::path::Path::new("."))?;
    let params = WaterParams {
        water_height: 0.0,
        wave_amplitude: 0.06,
        wave_length: 7.0,
        sim_wave_speed: WAVE_SPEED,
        sim_damping: 0.1,
        sim_resolution: 512,
        sim_area: SimArea::Rect([-60.0, -50.0, 60.0, 50.0]),
        foam_strength: 1.0,
        foam_threshold: 0.1,
        ..WaterParams::default()
    };

    let ctx = GpuContext::new(&Default::default())?;
    let descriptor = WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, (w, h));
    let mut water = Water::new(&ctx.device, &ctx.queue, &descriptor)?;
    let mut mesh = MeshScene::new(&ctx.device, &ctx.queue, water.main_renderer(), &scene)?;

    // Crates dropped one after another, a buoy, and a hull driven along x:
    // the water steps them to each frame's time, pushes their wakes and
    // draws them beside the scene.
    let floaters = water.floaters_mut();
    for (x, z, size, density, at) in [
        (-8.0, 6.0, 2.0, 0.5, 0.4),
        (2.0, 14.0, 1.5, 0.7, 1.2),
        (10.0, 4.0, 1.2, 0.35, 2.0),
    ] {
        let pose = Pose::at(Vec3::new(x, 0.75 * size, z));
        floaters.add_released(FloaterDesc::cube(Vec3::splat(size), density), pose, at)?;
    }
    let buoy = FloaterDesc {
        hull: Hull::Sphere { radius: 0.6 },
        ..FloaterDesc::cube(Vec3::ONE, 0.3)
    };
    floaters.add(buoy, Pose::at(Vec3::new(-18.0, 0.0, 12.0)))?;
    floaters.add_moving(FloaterDesc::cube(Vec3::new(4.0, 1.0, 1.6), 0.5), |t| Pose {
        position: Vec3::new(-50.0 + HULL_SPEED * t, 0.0, -14.0),
        orientation: Quat::IDENTITY,
    })?;
    // The first crate keeps the default look (brown, checkered).
    for (i, color, checker) in [
        (1, [0.5, 0.33, 0.2], 1.0),
        (2, [0.6, 0.42, 0.22], 1.0),
        (3, [1.0, 0.4, 0.05], 1.0),
        (4, [0.85, 0.85, 0.8], 0.0),
    ] {
        water.set_floater_look(i, color, checker);
    }
    let target = create_target(&ctx.device, descriptor.color_format, (w, h));
    let view = target.create_view(&Default::default());
    let frame = Frame {
        camera: Camera {
            eye: Vec3::new(-14.0, 24.0, 42.0),
            target: Vec3::new(-2.0, 0.0, -6.0),
            fov_y_degrees: 55.0,
            near: 0.3,
            far: 800.0,
        },
        params,
        time_seconds: time,
        view: DebugView::Final,
    };
    // One frame at `time`: every wake push since 0, each at its own time,
    // is simulated in it.
    water_core::headless::render_scene(&ctx, &mut water, &mut mesh, &frame, &view)?;
    let image = read_texture(&ctx.device, &ctx.queue, &target)?;
    image.save(&out)?;
    let hull = water
        .floaters()
        .list()
        .last()
        .map(|f| f.pose().position)
        .unwrap_or_default();
    eprintln!(
        "wrote {out} ({w}x{h}): {} floaters, {} wake pushes, the hull at x {:.1} (its cone's half-angle asin(c / v) = {:.1} deg)",
        water.floaters().list().len(),
        water.disturbance_count(),
        hull.x,
        (WAVE_SPEED / HULL_SPEED).asin().to_degrees()
    );
    Ok(())
}
