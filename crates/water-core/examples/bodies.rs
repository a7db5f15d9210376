//! Bodies of water in a valley: a lake, a tarn in a hollow on the hills
//! (carried by the scene file as a mesh named `water_tarn`), and a river
//! cut into the valley floor, flowing into the lake (given in code).
//!
//! ```sh
//! cargo run -p water-core --example bodies -- --out bodies.png [--size 960x540] [--time 2.0]
//! ```
//!
//! The valley is written as an OBJ, as a modelling tool would, and loaded
//! with `load_obj_bytes`: its `water_tarn` object becomes a body at its own
//! height, its outline the disc's; the lake and the river are added here.

use glam::{Vec2, Vec3};
use water_core::{
    Camera, DebugView, Frame, MeshScene, Water, WaterBody, WaterParams, WaterRendererDescriptor, WaterShape,
    bodies::RiverPoint, headless::GpuContext, headless::create_target, headless::read_texture, scene::load_obj_bytes,
};

const SIZE: f32 = 220.0;
const CELLS: usize = 150;
/// The tarn's hollow on the hills, and its water's level.
const TARN: Vec2 = Vec2::new(42.0, -40.0);
const TARN_RADIUS: f32 = 18.0;

/// The river's centre line, from the hills down into the lake.
fn river_line() -> Vec<Vec2> {
    vec![
        Vec2::new(-78.0, -70.0),
        Vec2::new(-56.0, -48.0),
        Vec2::new(-46.0, -24.0),
        Vec2::new(-30.0, -8.0),
        Vec2::new(-16.0, 6.0),
    ]
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn distance_to_line(p: Vec2, line: &[Vec2]) -> f32 {
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            p.distance(a + (b - a) * t)
        })
        .fold(f32::MAX, f32::min)
}

/// The hills without the tarn's hollow or the river's bed.
fn hills(p: Vec2) -> f32 {
    let lake = (p - Vec2::new(0.0, 30.0)).length() / 52.0;
    let basin = -6.0 * (1.0 - smoothstep(0.2, 1.0, lake)) + 1.0;
    let rolling = 0.75 + 0.25 * (p.x * 0.06).sin() * (p.y * 0.045).cos();
    basin + 22.0 * smoothstep(0.95, 2.4, lake) * rolling
}

fn tarn_level() -> f32 {
    hills(TARN) - 0.8
}

fn height(p: Vec2) -> f32 {
    let mut h = hills(p);
    // The tarn: a bowl 4 m under its level, inside a low rim.
    let d = p.distance(TARN);
    let bowl = tarn_level() - 4.0 * (1.0 - (d / TARN_RADIUS).powi(2)).max(0.0);
    let rim = tarn_level() + 1.2 * (-((d - TARN_RADIUS) / 4.0).powi(2)).exp();
    if d < TARN_RADIUS * 1.6 {
        let outside = smoothstep(TARN_RADIUS * 1.1, TARN_RADIUS * 1.6, d);
        h = (if d < TARN_RADIUS { bowl } else { rim.max(bowl) }) * (1.0 - outside) + h * outside;
    }
    // The river: its bed 1.5 m under the lake's level, its banks sloping up.
    let r = distance_to_line(p, &river_line());
    let bank = smoothstep(4.0, 9.0, r);
    h.min(-1.5 * (1.0 - bank) + h * bank)
}

fn color(h: f32, slope: f32) -> [f32; 3] {
    let mix = |a: [f32; 3], b: [f32; 3], t: f32| {
        let t = t.clamp(0.0, 1.0);
        [
            a[0] + (b[0] - a[0]) * t,
            a[1] + (b[1] - a[1]) * t,
            a[2] + (b[2] - a[2]) * t,
        ]
    };
    let bed = [0.35, 0.3, 0.22];
    let sand = [0.78, 0.7, 0.5];
    let grass = [0.3, 0.5, 0.2];
    let rock = [0.45, 0.43, 0.4];
    let mut c = mix(bed, sand, smoothstep(-1.2, 0.2, h));
    c = mix(c, grass, smoothstep(0.8, 2.0, h));
    mix(c, rock, smoothstep(0.45, 0.8, slope))
}

/// The valley as an OBJ: the terrain, then the tarn's water as a disc.
fn valley_obj() -> String {
    let mut obj = String::from("# a valley with a tarn, written as a modelling tool would\no valley\n");
    let step = SIZE / CELLS as f32;
    let at = |i: usize, j: usize| Vec2::new(-SIZE / 2.0 + i as f32 * step, -SIZE / 2.0 + j as f32 * step);
    for j in 0..=CELLS {
        for i in 0..=CELLS {
            let p = at(i, j);
            let h = height(p);
            let e = 0.5;
            let n = Vec3::new(
                height(p - Vec2::X * e) - height(p + Vec2::X * e),
                2.0 * e,
                height(p - Vec2::Y * e) - height(p + Vec2::Y * e),
            )
            .normalize();
            let c = color(h, 1.0 - n.y);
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
    // The tarn's water, a disc of 48 sides at its level.
    obj += "o water_tarn\n";
    let first = (CELLS + 1) * (CELLS + 1) + 1;
    let level = tarn_level();
    obj += &format!("v {} {level} {} 0 0 1\n", TARN.x, TARN.y);
    for k in 0..48 {
        let a = k as f32 / 48.0 * std::f32::consts::TAU;
        let p = TARN + Vec2::new(a.cos(), a.sin()) * TARN_RADIUS * 1.05;
        obj += &format!("v {} {level} {} 0 0 1\n", p.x, p.y);
    }
    for k in 0..48 {
        obj += &format!("f {} {} {}\n", first, first + 1 + (k + 1) % 48, first + 1 + k);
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
    let out = arg("--out").unwrap_or_else(|| "bodies.png".into());
    let (w, h) = arg("--size")
        .and_then(|s| {
            s.split_once('x')
                .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
        })
        .unwrap_or((960u32, 540u32));
    let time: f32 = arg("--time").and_then(|s| s.parse().ok()).unwrap_or(2.0);

    let scene = load_obj_bytes(valley_obj().as_bytes(), "valley.obj", std::path::Path::new("."))?;
    for warning in &scene.warnings {
        eprintln!("warning: {warning}");
    }
    let params = WaterParams::default();
    let mut bodies = scene.water_bodies.clone();
    // The tarn's own look: a peaty green-brown, clearer than the lake.
    if let Some(tarn) = bodies.first_mut() {
        tarn.look = Some(WaterParams {
            water_tint: [0.25, 0.35, 0.15],
            tint_strength: 0.35,
            deep_color: [0.05, 0.08, 0.03],
            ..params
        });
    }
    bodies.push(WaterBody::new(
        "lake",
        0.0,
        WaterShape::Rect([-110.0, -40.0, 110.0, 110.0]),
    ));
    let reach = |p: Vec2, width: f32, speed: f32| RiverPoint {
        position: p.to_array(),
        width,
        speed,
    };
    let line = river_line();
    let widths = [7.0, 8.0, 9.0, 10.0, 12.0];
    let speeds = [2.5, 2.2, 1.8, 1.4, 0.8];
    bodies.push(WaterBody::new(
        "river",
        0.0,
        WaterShape::River((0..line.len()).map(|i| reach(line[i], widths[i], speeds[i])).collect()),
    ));

    let ctx = GpuContext::new(&Default::default())?;
    let descriptor = WaterRendererDescriptor::new(water_core::headless::HEADLESS_FORMAT, (w, h));
    let mut water = Water::new(&ctx.device, &ctx.queue, &descriptor)?;
    water.set_bodies(&ctx.device, &ctx.queue, bodies)?;
    let mut mesh = MeshScene::new(&ctx.device, &ctx.queue, water.main_renderer(), &scene)?;
    let target = create_target(&ctx.device, descriptor.color_format, (w, h));
    let view = target.create_view(&Default::default());
    let frame = Frame {
        camera: Camera {
            eye: Vec3::new(18.0, 40.0, 70.0),
            target: Vec3::new(8.0, 2.0, -40.0),
            fov_y_degrees: 55.0,
            near: 0.3,
            far: 800.0,
        },
        params,
        time_seconds: time,
        view: DebugView::Final,
    };
    water_core::headless::render_scene(&ctx, &mut water, &mut mesh, &frame, &view)?;
    let image = read_texture(&ctx.device, &ctx.queue, &target)?;
    image.save(&out)?;
    let stats = water.stats();
    eprintln!(
        "wrote {out} ({w}x{h}): {} bodies, {} levels, {} offscreen pairs",
        water.bodies().len(),
        stats.levels.len(),
        stats.offscreen_pairs
    );
    Ok(())
}
