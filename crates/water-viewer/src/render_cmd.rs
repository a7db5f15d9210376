//! `water-viewer render`: one frame (or a timed run of frames) offscreen.

use crate::cli::{CliError, RenderArgs};
use crate::setup;
use std::time::Instant;
use water_core::{
    Frame, MeshScene, Water, WaterRendererDescriptor, headless::GpuContext, headless::HEADLESS_FORMAT,
    headless::HeadlessOptions, headless::create_target, headless::read_texture, interact::BodiesSurface,
    interact::FloatSurface, interact::FloaterDesc, interact::Pose,
};

pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    let scene = setup::load_scene(&args.common)?;
    let mut params = setup::load_params(&args.common, &scene)?;
    if let Some(rain) = args.rain {
        params.rain_rate = rain;
    }
    let camera = setup::camera(&args.common, &scene)?;
    let [dudv, normal] = setup::load_maps(&args.common)?;
    // A scene with water planes of its own (meshes named `water*`) has no other water.
    let bodies = setup::load_bodies(&args.common, &scene, &params)?;
    let has_bodies = !bodies.is_empty();
    let ctx = GpuContext::new(&HeadlessOptions::default())?;
    let (w, h) = args.size;
    let descriptor = WaterRendererDescriptor::new(HEADLESS_FORMAT, (w, h));
    let (mut water, mut mesh, target) = ctx.checked(|| {
        let mut water = Water::new(&ctx.device, &ctx.queue, &descriptor)?;
        water
            .set_bodies(&ctx.device, &ctx.queue, bodies)
            .map_err(water_core::error::RenderError::Body)?;
        let mesh = MeshScene::new(&ctx.device, &ctx.queue, water.main_renderer(), &scene)?;
        Ok((water, mesh, create_target(&ctx.device, HEADLESS_FORMAT, (w, h))))
    })?;
    if let Some((path, speed)) = &args.flow_map {
        let image = water_core::scene::load_image(path).map_err(|e| CliError::Input(format!("--flow-map: {e}")))?;
        let bounded: Vec<usize> = (0..water.bodies().len())
            .filter(|&i| water.bodies()[i].bounds().is_some())
            .collect();
        if bounded.is_empty() {
            return Err(CliError::Input(
                "--flow-map: needs a bounded body of water to lay it over (--water, or a scene's meshes named water*)"
                    .into(),
            ));
        }
        for i in bounded {
            water
                .set_flow_map(&ctx.device, &ctx.queue, i, Some((&image, *speed)))
                .map_err(|e| CliError::Input(format!("--flow-map: {e}")))?;
        }
    }
    if let Some(img) = &dudv {
        water.set_dudv_map(&ctx.device, &ctx.queue, img);
    }
    if let Some(img) = &normal {
        water.set_normal_map(&ctx.device, &ctx.queue, img);
    }
    for d in &args.drops {
        let on = water
            .push_disturbance(*d)
            .map_err(|e| CliError::Input(format!("--drop: {e}")))?;
        if on.is_none() {
            eprintln!(
                "warning: --drop {},{} lies on none of the --water bodies; it moves nothing",
                d.x, d.z
            );
        }
    }
    // Crates dropped on the water: held a quarter of their size above it
    // until their time, then floating; the water steps and draws them.
    for f in &args.floats {
        let surface = BodiesSurface {
            bodies: water.bodies(),
            frame: &params,
        };
        let Some((s, _)) = surface.surface(glam::Vec2::new(f.x, f.z), f.time) else {
            eprintln!("warning: --float {},{} lies on no water; it is not dropped", f.x, f.z);
            continue;
        };
        let pose = Pose::at(glam::Vec3::new(f.x, s.height + 0.75 * f.size, f.z));
        water
            .floaters_mut()
            .add_released(FloaterDesc::cube(glam::Vec3::splat(f.size), f.density), pose, f.time)
            .map_err(|e| CliError::Input(format!("--float: {e}")))?;
    }
    let target_view = target.create_view(&Default::default());
    let frames = args.frames.unwrap_or(1);
    let mut times_ms = Vec::with_capacity(frames as usize);
    for i in 0..frames {
        let frame = Frame {
            camera,
            params,
            time_seconds: args.time + i as f32 / 60.0,
            view: args.view,
        };
        let start = Instant::now();
        water_core::headless::render_scene(&ctx, &mut water, &mut mesh, &frame, &target_view)?;
        times_ms.push(start.elapsed().as_secs_f64() * 1000.0);
    }
    let sim = water.main_renderer().simulation();
    if !has_bodies && sim.available() {
        let [x0, z0, x1, z1] = sim.rect();
        for d in args.drops.iter().filter(|d| !sim.reaches(d)) {
            eprintln!(
                "warning: --drop {},{} (radius {}) lies outside the simulated rectangle x {x0:.2}..{x1:.2}, z {z0:.2}..{z1:.2} \
                 (`sim_area` in --params sets it); it moves nothing",
                d.x, d.z, d.radius
            );
        }
    }
    let image = ctx.checked(|| read_texture(&ctx.device, &ctx.queue, &target))?;
    image
        .save_with_format(&args.out, image::ImageFormat::Png)
        .map_err(|e| CliError::Input(format!("--out {}: cannot write: {e}", args.out.display())))?;
    if args.frames.is_some() {
        times_ms.sort_by(f64::total_cmp);
        let pick = |q: f64| times_ms[((times_ms.len() - 1) as f64 * q).round() as usize];
        let line = serde_json::json!({
            "frames": frames,
            "width": w,
            "height": h,
            "view": args.view.name(),
            "median_ms": pick(0.5),
            "p95_ms": pick(0.95),
            "adapter": ctx.adapter_description(),
        });
        println!("{line}");
    } else {
        eprintln!(
            "wrote {} ({w}x{h}, {}, {})",
            args.out.display(),
            args.view.name(),
            ctx.adapter_description()
        );
    }
    Ok(())
}
