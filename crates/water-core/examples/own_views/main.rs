//! An engine with its own render graph, which renders water-core's
//! reflection and refraction itself from the crate's offscreen views,
//! instead of handing its draws to water-core through `SceneDrawer::draw`.
//! It uses nothing but water-core's public API.
//!
//! ```sh
//! cargo run -p water-core --example own_views -- --out own-views.png [--size WxH]   # headless, a PNG
//! cargo run -p water-core --example own_views -- --window                          # a window (winit)
//! cargo run -p water-core --example own_views -- --window --frames 60              # ... closing after 60 frames
//! ```
//!
//! The engine (`engine.rs`) has its own camera (position, yaw, pitch), its
//! own directional light, its own instanced meshes, its own camera uniform
//! (`clip_from_view`, `view_from_world`, the light: one 256-byte slot per
//! view) and bind group layout, its own WGSL
//! (`shaders/examples/own_views.wgsl`: no `WATER_VIEW`, no clip plane), and
//! draws into an HDR `Rgba16Float` target, 4x MSAA, with reversed
//! `Depth32Float` (cleared to 0, tested `Greater`). The renderer is told so:
//! `WaterRendererDescriptor::new(Rgba16Float, size).with_depth(Depth32Float,
//! Reversed).with_sample_count(4)`.
//!
//! Each frame, the graph:
//!
//! 0. `renderer.prepare` with a [`water_core::SceneInfo`] (the scene's
//!    bounds; clip support "oblique only", so `clip_mode: auto` bends the
//!    offscreen projections' near plane onto the water: the engine's shader
//!    needs no clip plane);
//! 1. for each of `renderer.offscreen_passes()` (reflection, refraction):
//!    `renderer.pass_view(pass)` gives the view's matrices (mirror and
//!    oblique projection included, reversed depth), front face, formats and
//!    sample count; the engine writes them into its camera slot for that
//!    view, culls its instances for it (the side of the water the view keeps,
//!    then its frustum), and records them into its own render pass on
//!    `renderer.offscreen_target(pass)` (cleared as it says), then
//!    `renderer.draw_offscreen_sky`. Pipelines are keyed by
//!    `view.target_key()` and `view.front_face(Ccw)` (the mirror flips the
//!    winding, and every mesh here is back-face culled);
//! 2. the main pass on the multisampled HDR colour and depth, resolved into
//!    a single-sample HDR texture: the engine's objects with
//!    `renderer.main_view()`'s matrices (the water's own, so depths agree),
//!    then `renderer.draw_water`, then `renderer.draw_sky`;
//! 3. its tonemap pass (ACES fit, `shaders/examples/own_views_tonemap.wgsl`)
//!    from the resolved HDR texture into an `Rgba8UnormSrgb` texture saved
//!    as PNG, or the window's surface (encoding sRGB in the shader where the
//!    surface's format is not `*Srgb`); then one submit.

mod engine;

use engine::{DEPTH_FORMAT, Engine, FrameReport, HDR_FORMAT, SAMPLES};
use water_core::{
    DebugView, DepthConvention, Frame, RenderError, SceneInfo, WaterParams, WaterRenderer, WaterRendererDescriptor,
};

/// The renderer for the engine's main pass.
fn descriptor(size: (u32, u32)) -> WaterRendererDescriptor {
    WaterRendererDescriptor::new(HDR_FORMAT, size)
        .with_depth(DEPTH_FORMAT, DepthConvention::Reversed)
        .with_sample_count(SAMPLES)
}

/// One frame: the water's views for the engine's camera, then the graph.
fn draw_frame(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    renderer: &mut WaterRenderer,
    engine: &mut Engine,
    time_seconds: f32,
    output: &wgpu::TextureView,
) -> Result<FrameReport, RenderError> {
    let frame = Frame {
        camera: engine.camera.water_camera(),
        params: WaterParams {
            water_height: 0.0,
            ..WaterParams::default()
        },
        time_seconds,
        view: DebugView::Final,
    };
    renderer.prepare(
        device,
        queue,
        &frame,
        &mut SceneInfo {
            bounds: Some(engine.bounds()),
            ..Default::default()
        },
    )?;
    Ok(engine.render(device, queue, renderer, output))
}

fn describe(report: &FrameReport) -> String {
    let view = |name: &str, s: Option<engine::ViewStats>| match s {
        Some(s) => format!("{name} {}/{}", s.drawn, s.total),
        None => format!("{name} skipped"),
    };
    format!(
        "instances drawn: {}, {}, {}",
        view("reflection", report.reflection),
        view("refraction", report.refraction),
        view("main", Some(report.main))
    )
}

struct Args {
    out: std::path::PathBuf,
    size: (u32, u32),
    time: f32,
    window: bool,
    /// In the window: close after this many frames.
    frames: Option<u64>,
}

const USAGE: &str = "own_views [--out PATH.png] [--size WxH] [--time SECONDS] [--window [--frames N]]";

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        out: "own-views.png".into(),
        size: (960, 540),
        time: 2.0,
        window: false,
        frames: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--out" => args.out = value()?.into(),
            "--time" => {
                let v = value()?;
                args.time = v
                    .parse()
                    .ok()
                    .filter(|t: &f32| t.is_finite())
                    .ok_or(format!("--time: not a number: {v}"))?;
            }
            "--size" => {
                let v = value()?;
                let (w, h) = v.split_once('x').ok_or(format!("--size: expected WxH, got {v}"))?;
                let dim = |s: &str, what: &str| {
                    s.parse::<u32>()
                        .ok()
                        .filter(|&n| n > 0)
                        .ok_or(format!("--size: bad {what} {s}"))
                };
                args.size = (dim(w, "width")?, dim(h, "height")?);
            }
            "--window" => args.window = true,
            "--frames" => {
                let v = value()?;
                args.frames = Some(
                    v.parse()
                        .ok()
                        .filter(|&n: &u64| n > 0)
                        .ok_or(format!("--frames: expected a whole number above 0, got {v}"))?,
                )
            }
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            other => return Err(format!("unknown option {other} (usage: {USAGE})")),
        }
    }
    Ok(args)
}

/// Headless: a device from water-core's `GpuContext`, one frame to a PNG.
fn headless(args: &Args) -> Result<(), String> {
    let ctx = water_core::GpuContext::new(&water_core::HeadlessOptions::default()).map_err(|e| e.to_string())?;
    let (device, queue) = (&ctx.device, &ctx.queue);
    let started = std::time::Instant::now();
    let output_format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let (report, clip_mode, image) = ctx
        .checked(|| {
            let mut renderer = WaterRenderer::new(device, queue, &descriptor(args.size))?;
            let mut engine = Engine::new(device, output_format, args.size);
            // The engine's output: what the tonemap writes and the PNG is read from.
            let target = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("own_views output"),
                size: wgpu::Extent3d {
                    width: args.size.0,
                    height: args.size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: output_format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let view = target.create_view(&Default::default());
            let report = draw_frame(device, queue, &mut renderer, &mut engine, args.time, &view)?;
            let image = water_core::read_texture(device, queue, &target)?;
            Ok((report, renderer.active_clip_mode(), image))
        })
        .map_err(|e| e.to_string())?;
    image
        .save(&args.out)
        .map_err(|e| format!("{}: {e}", args.out.display()))?;
    println!(
        "own_views: wrote {} ({}x{}; HDR {HDR_FORMAT:?} {SAMPLES}x MSAA, reversed {DEPTH_FORMAT:?}, tonemapped; \
         clip mode {}; {}; {} in {:.0} ms)",
        args.out.display(),
        args.size.0,
        args.size.1,
        clip_mode.name(),
        describe(&report),
        ctx.adapter_description(),
        started.elapsed().as_secs_f64() * 1e3,
    );
    Ok(())
}

/// The same graph in a winit window, every frame, time advancing.
mod window {
    use super::*;
    use std::sync::Arc;
    use winit::application::ApplicationHandler;
    use winit::event::WindowEvent;
    use winit::event_loop::{ActiveEventLoop, EventLoop};
    use winit::window::{Window, WindowId};

    struct Gpu {
        window: Arc<Window>,
        surface: wgpu::Surface<'static>,
        device: wgpu::Device,
        queue: wgpu::Queue,
        config: wgpu::SurfaceConfiguration,
        renderer: WaterRenderer,
        engine: Engine,
    }

    struct App {
        size: (u32, u32),
        gpu: Option<Gpu>,
        start: std::time::Instant,
        error: Option<String>,
        frames_left: Option<u64>,
        last_report: Option<FrameReport>,
    }

    impl App {
        fn init(&mut self, event_loop: &ActiveEventLoop) -> Result<Gpu, String> {
            let attributes = Window::default_attributes()
                .with_title("water-core: own views")
                .with_inner_size(winit::dpi::PhysicalSize::new(self.size.0, self.size.1));
            let window = Arc::new(event_loop.create_window(attributes).map_err(|e| e.to_string())?);
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(
                event_loop.owned_display_handle(),
            )));
            let surface = instance.create_surface(window.clone()).map_err(|e| e.to_string())?;
            // WGPU_ADAPTER_NAME picks the adapter where set.
            let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(
                &instance,
                Some(&surface),
            ))
            .map_err(|e| format!("no GPU adapter for the window: {e}"))?;
            let (device, queue) =
                pollster::block_on(adapter.request_device(&Default::default())).map_err(|e| e.to_string())?;
            let size = window.inner_size();
            let config = surface
                .get_default_config(&adapter, size.width.max(1), size.height.max(1))
                .ok_or("the surface does not fit this adapter")?;
            surface.configure(&device, &config);
            let size = (config.width, config.height);
            let renderer = WaterRenderer::new(&device, &queue, &descriptor(size)).map_err(|e| e.to_string())?;
            // The tonemap writes the surface's own format (encoding sRGB
            // itself where that format is not `*Srgb`).
            let engine = Engine::new(&device, config.format, size);
            window.request_redraw();
            Ok(Gpu {
                window,
                surface,
                device,
                queue,
                config,
                renderer,
                engine,
            })
        }
    }

    impl ApplicationHandler for App {
        fn resumed(&mut self, event_loop: &ActiveEventLoop) {
            if self.gpu.is_none() {
                match self.init(event_loop) {
                    Ok(gpu) => self.gpu = Some(gpu),
                    Err(e) => {
                        self.error = Some(e);
                        event_loop.exit();
                    }
                }
            }
        }

        fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
            let Some(gpu) = &mut self.gpu else { return };
            match event {
                WindowEvent::CloseRequested => event_loop.exit(),
                WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                    gpu.config.width = size.width;
                    gpu.config.height = size.height;
                    gpu.surface.configure(&gpu.device, &gpu.config);
                    if let Err(e) = gpu.renderer.resize(&gpu.device, (size.width, size.height)) {
                        self.error = Some(e.to_string());
                        event_loop.exit();
                    }
                    gpu.engine.resize(&gpu.device, (size.width, size.height));
                }
                WindowEvent::RedrawRequested => {
                    let texture = match gpu.surface.get_current_texture() {
                        wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
                        _ => {
                            gpu.surface.configure(&gpu.device, &gpu.config);
                            gpu.window.request_redraw();
                            return;
                        }
                    };
                    let view = texture.texture.create_view(&Default::default());
                    let t = self.start.elapsed().as_secs_f32();
                    match draw_frame(&gpu.device, &gpu.queue, &mut gpu.renderer, &mut gpu.engine, t, &view) {
                        Ok(report) => self.last_report = Some(report),
                        Err(e) => {
                            self.error = Some(e.to_string());
                            event_loop.exit();
                        }
                    }
                    gpu.queue.present(texture);
                    if let Some(n) = &mut self.frames_left {
                        *n = n.saturating_sub(1);
                        if *n == 0 {
                            println!(
                                "own_views: drew the requested frames in a {}x{} window ({:?} surface; clip mode {}; {})",
                                gpu.config.width,
                                gpu.config.height,
                                gpu.config.format,
                                gpu.renderer.active_clip_mode().name(),
                                self.last_report.as_ref().map_or_else(String::new, describe),
                            );
                            event_loop.exit();
                        }
                    }
                    gpu.window.request_redraw();
                }
                _ => {}
            }
        }
    }

    pub fn run(size: (u32, u32), frames: Option<u64>) -> Result<(), String> {
        let event_loop = EventLoop::new().map_err(|e| e.to_string())?;
        let mut app = App {
            size,
            gpu: None,
            start: std::time::Instant::now(),
            error: None,
            frames_left: frames,
            last_report: None,
        };
        event_loop.run_app(&mut app).map_err(|e| e.to_string())?;
        app.error.map_or(Ok(()), Err)
    }
}

fn main() {
    let args = match parse_args() {
        Ok(args) => args,
        Err(e) => {
            eprintln!("own_views: {e}");
            std::process::exit(2);
        }
    };
    let result = if args.window {
        window::run(args.size, args.frames)
    } else {
        headless(&args)
    };
    if let Err(e) = result {
        eprintln!("own_views: error: {e}");
        std::process::exit(1);
    }
}
