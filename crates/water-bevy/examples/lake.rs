//! A lake in Bevy: PBR meshes (a pier on posts through the waterline, a
//! boat, rocks, the lake's bed and shores), a directional light with
//! shadows, and water-core's water at y = 0 mirroring them, through
//! `WaterPlugin`. Every few seconds a stone drops in beside the boat.
//!
//! ```sh
//! cargo run --example lake --ignore-rust-version                        # a window
//! cargo run --example lake --ignore-rust-version -- --frames 120        # ... closing after 120 frames
//! cargo run --example lake --ignore-rust-version -- --screenshot lake.png [--size 800x450]   # headless, a PNG
//! cargo run --example lake --ignore-rust-version -- --measure 60   # the water's cost, headless (dependencies are optimised in dev builds)
//! ```
//!
//! `--measure N` renders the lake headless without water, with calm water
//! and with the stones' rings, N frames each in turns (each frame waited on
//! until the GPU finished it), and prints the median frame times.

#[path = "../tests/common/mod.rs"]
mod common;

use bevy::light::CascadeShadowConfigBuilder;
use bevy::prelude::*;
use water_bevy::{PushWater, Water, WaterPlugin};

struct Args {
    screenshot: Option<std::path::PathBuf>,
    measure: Option<usize>,
    size: UVec2,
    frames: Option<u32>,
}

fn args() -> Result<Args, String> {
    let mut args = Args {
        screenshot: None,
        measure: None,
        size: UVec2::new(1280, 720),
        frames: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = || it.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--screenshot" => args.screenshot = Some(value()?.into()),
            "--measure" => args.measure = Some(value()?.parse().map_err(|e| format!("--measure: {e}"))?),
            "--frames" => args.frames = Some(value()?.parse().map_err(|e| format!("--frames: {e}"))?),
            "--size" => {
                let v = value()?;
                let (w, h) = v.split_once('x').ok_or(format!("--size {v}: expected WxH"))?;
                let parse = |s: &str| s.parse::<u32>().ok().filter(|v| (16..=8192).contains(v));
                args.size = UVec2::new(
                    parse(w).ok_or(format!("--size {v}: bad width"))?,
                    parse(h).ok_or(format!("--size {v}: bad height"))?,
                );
            }
            other => {
                return Err(format!(
                    "unknown argument {other} (--screenshot PATH, --size WxH, --frames N, --measure N)"
                ));
            }
        }
    }
    Ok(args)
}

fn main() {
    let args = match args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("lake: {e}");
            std::process::exit(2);
        }
    };
    match (&args.screenshot, args.measure) {
        (_, Some(frames)) => measure(frames.max(5), args.size),
        (Some(path), None) => headless(path, args.size),
        (None, None) => windowed(&args),
    }
}

/// The scene: what an app brings, knowing nothing of the water but the
/// `Water` entity.
fn lake(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    target: Option<bevy::camera::RenderTarget>,
    with_water: bool,
) {
    let mut pbr = |color: Color, roughness: f32| {
        materials.add(StandardMaterial {
            base_color: color,
            perceptual_roughness: roughness,
            ..default()
        })
    };
    let sand = pbr(Color::srgb(0.76, 0.66, 0.47), 0.9);
    let wood = pbr(Color::srgb(0.45, 0.30, 0.17), 0.8);
    let paint = pbr(Color::srgb(0.75, 0.12, 0.10), 0.5);
    let white = pbr(Color::srgb(0.9, 0.9, 0.88), 0.6);
    let stone = pbr(Color::srgb(0.42, 0.43, 0.45), 0.95);
    let grass = pbr(Color::srgb(0.25, 0.45, 0.18), 0.9);

    // The camera: Bevy's defaults (MSAA 4x, TonyMcMapface, reversed depth).
    let mut camera = commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(-9.0, 4.5, 15.0).looking_at(Vec3::new(1.5, 0.0, 1.5), Vec3::Y),
    ));
    if let Some(target) = target {
        camera.insert(target);
    }
    commands.insert_resource(ClearColor(Color::srgb(0.55, 0.72, 0.92)));
    commands.insert_resource(GlobalAmbientLight {
        brightness: 600.0,
        ..default()
    });
    commands.spawn((
        DirectionalLight {
            illuminance: 12_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(8.0, 14.0, 6.0).looking_at(Vec3::ZERO, Vec3::Y),
        CascadeShadowConfigBuilder {
            maximum_distance: 60.0,
            ..default()
        }
        .build(),
    ));

    // The lake's bed, 2.5 m down, and its shores rising out of the water.
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(120.0, 0.5, 120.0))),
        MeshMaterial3d(sand.clone()),
        Transform::from_xyz(0.0, -2.75, 0.0),
    ));
    for (x, z, w, d) in [
        (-30.0, 0.0, 20.0, 120.0),
        (0.0, -32.0, 120.0, 20.0),
        (34.0, 0.0, 20.0, 120.0),
    ] {
        commands.spawn((
            Mesh3d(meshes.add(Cuboid::new(w, 4.0, d))),
            MeshMaterial3d(grass.clone()),
            Transform::from_xyz(x, -1.2, z).with_rotation(Quat::from_rotation_z(if x < 0.0 { 0.06 } else { -0.06 })),
        ));
    }

    // The pier: a deck on posts standing in the water.
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(1.8, 0.15, 9.0))),
        MeshMaterial3d(wood.clone()),
        Transform::from_xyz(3.5, 0.9, 5.5),
    ));
    let post = meshes.add(Cylinder::new(0.09, 3.6));
    for i in 0..5 {
        for side in [-0.8, 0.8] {
            commands.spawn((
                Mesh3d(post.clone()),
                MeshMaterial3d(wood.clone()),
                Transform::from_xyz(3.5 + side, -0.9, 1.5 + i as f32 * 2.0),
            ));
        }
    }

    // A boat, floating low, with a mast.
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(1.3, 0.6, 3.4))),
        MeshMaterial3d(paint),
        Transform::from_xyz(-0.5, 0.05, 3.0).with_rotation(Quat::from_rotation_y(0.5)),
    ));
    commands.spawn((
        Mesh3d(meshes.add(Cylinder::new(0.05, 3.0))),
        MeshMaterial3d(white),
        Transform::from_xyz(-0.5, 1.8, 3.0),
    ));

    // Rocks breaking the surface.
    let rock = meshes.add(Sphere::new(1.0).mesh().ico(2).expect("an icosphere"));
    for (x, z, s) in [(-4.0, -2.0, 1.4), (-2.6, -3.4, 0.8), (6.5, -4.0, 1.8), (0.5, -8.0, 1.1)] {
        commands.spawn((
            Mesh3d(rock.clone()),
            MeshMaterial3d(stone.clone()),
            Transform::from_xyz(x, -0.4, z).with_scale(Vec3::new(s, s * 0.8, s)),
        ));
    }

    // The water: an 80 m square lake at y = 0.
    if with_water {
        commands.spawn((Water::sized(80.0, 80.0), Transform::from_xyz(0.0, 0.0, 0.0)));
    }
}

/// A stone every 3 s beside the boat, the first at once (the rings are
/// water-core's simulation).
fn drop_stones(time: Res<Time>, mut last: Local<Option<f32>>, mut pushes: MessageWriter<PushWater>) {
    if last.is_none_or(|t| time.elapsed_secs() - t >= 3.0) {
        *last = Some(time.elapsed_secs());
        pushes.write(PushWater {
            position: Vec3::new(-3.0, 0.0, 8.0),
            radius: 2.0,
            strength: 0.3,
        });
    }
}

fn windowed(args: &Args) {
    let frames = args.frames;
    let size = args.size;
    App::new()
        .add_plugins((
            DefaultPlugins.set(WindowPlugin {
                primary_window: Some(Window {
                    title: "water-bevy: lake".into(),
                    resolution: (size.x, size.y).into(),
                    ..default()
                }),
                ..default()
            }),
            WaterPlugin,
        ))
        .add_systems(
            Startup,
            |mut commands: Commands,
             mut meshes: ResMut<Assets<Mesh>>,
             mut materials: ResMut<Assets<StandardMaterial>>| {
                lake(&mut commands, &mut meshes, &mut materials, None, true);
            },
        )
        .add_systems(Update, drop_stones)
        .add_systems(
            Update,
            move |mut count: Local<u32>, mut exit: MessageWriter<AppExit>| {
                *count += 1;
                if frames.is_some_and(|n| *count >= n) {
                    println!("lake: drew {} frames in a window", *count);
                    exit.write(AppExit::Success);
                }
            },
        )
        .run();
}

/// The lake in a headless app (with or without its water and stones).
fn headless_lake(size: UVec2, with_water: bool, stones: bool) -> common::Headless {
    let mut h = common::Headless::new(size);
    let target = h.camera_target();
    if stones {
        h.app.add_systems(Update, drop_stones);
    }
    let world = h.app.world_mut();
    world.resource_scope(|world, mut meshes: Mut<Assets<Mesh>>| {
        world.resource_scope(|world, mut materials: Mut<Assets<StandardMaterial>>| {
            let mut commands = world.commands();
            lake(&mut commands, &mut meshes, &mut materials, Some(target), with_water);
        });
    });
    world.flush();
    h
}

fn headless(path: &std::path::Path, size: UVec2) {
    if !common::gpu_or_skip("lake") {
        std::process::exit(1);
    }
    let started = std::time::Instant::now();
    let mut h = headless_lake(size, true, true);
    // A third of a second: the first stone's ring spreading.
    h.run(20);
    let image = h.capture_final();
    if let Err(e) = image.save(path) {
        eprintln!("lake: {}: {e}", path.display());
        std::process::exit(1);
    }
    println!(
        "lake: wrote {} ({}x{}) in {:.1} s",
        path.display(),
        size.x,
        size.y,
        started.elapsed().as_secs_f64()
    );
}

fn measure(frames: usize, size: UVec2) {
    if !common::gpu_or_skip("lake") {
        std::process::exit(1);
    }
    let names = ["no water", "calm water", "water with rings"];
    let mut apps = [
        headless_lake(size, false, false),
        headless_lake(size, true, false),
        headless_lake(size, true, true),
    ];
    // Pipelines compiled, shadows and the first rings settled.
    for app in &mut apps {
        app.run(30);
    }
    let rounds = 5;
    let mut times: [Vec<f64>; 3] = Default::default();
    for round in 0..rounds {
        for k in 0..apps.len() {
            // Alternate the order, so no app always follows the same one.
            let i = if round % 2 == 0 { k } else { apps.len() - 1 - k };
            times[i].extend(apps[i].frame_ms(frames.div_ceil(rounds)));
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let medians: Vec<f64> = times.iter_mut().map(median).collect();
    println!(
        "lake, {}x{}, {} frames each in {rounds} turns (median frame, GPU finished):",
        size.x,
        size.y,
        times[0].len()
    );
    for (name, ms) in names.iter().zip(&medians) {
        println!("  {name:>16}: {ms:7.2} ms ({:.2}x no water)", ms / medians[0]);
    }
}
