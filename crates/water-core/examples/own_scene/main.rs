//! An app that draws its own scene, with its own vertex format, material,
//! pipelines, depth buffer and main pass, and puts water-core's water in it.
//!
//! ```sh
//! cargo run -p water-core --example own_scene -- --out own.png      # headless, a PNG
//! cargo run -p water-core --example own_scene -- --window           # a window (winit)
//! cargo run -p water-core --example own_scene -- --window --frames 60  # ... closing after 60 frames
//! ```
//!
//! Each frame: `renderer.prepare` (views, uniforms; our scene moves its
//! buoy), `renderer.render_offscreen` (our scene drawn into the reflection
//! and refraction), then our own main pass: our scene, the water
//! (depth-tested against what we drew, writing depth), the sky.

mod scene;

use glam::Vec3;
use scene::OwnScene;
use water_core::{Camera, DebugView, Frame, WaterParams, WaterRenderer, WaterRendererDescriptor};

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

fn camera() -> Camera {
    Camera {
        eye: Vec3::new(-16.0, 7.5, 24.0),
        target: Vec3::new(0.0, 1.0, -8.0),
        fov_y_degrees: 50.0,
        near: 0.2,
        far: 400.0,
    }
}

fn params() -> WaterParams {
    WaterParams {
        water_height: 0.0,
        ..WaterParams::default()
    }
}

/// Our depth buffer, sized with our target.
fn depth_texture(device: &wgpu::Device, (width, height): (u32, u32)) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("own_scene depth"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&Default::default())
}

/// One frame: the water's passes, then our main pass with the water in it.
fn draw_frame(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    renderer: &mut WaterRenderer,
    scene: &mut OwnScene,
    time_seconds: f32,
    color: &wgpu::TextureView,
    depth: &wgpu::TextureView,
) -> Result<(), water_core::RenderError> {
    let frame = Frame {
        camera: camera(),
        params: params(),
        time_seconds,
        view: DebugView::Final,
    };
    renderer.prepare(device, queue, &frame, scene)?;
    let mut encoder = device.create_command_encoder(&Default::default());
    renderer.render_offscreen(&mut encoder, scene);
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("own_scene main pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        // Our opaque scene first, then the water tested against its depth
        // (anything we drew after the water would be hidden under it), then
        // the sky where nothing was drawn.
        scene_draw(scene, &mut pass, renderer);
        renderer.draw_water(&mut pass);
        renderer.draw_sky(&mut pass);
    }
    queue.submit([encoder.finish()]);
    Ok(())
}

fn scene_draw(scene: &OwnScene, pass: &mut wgpu::RenderPass<'_>, renderer: &WaterRenderer) {
    use water_core::SceneDrawer;
    scene.draw(pass, &renderer.main_view());
}

struct Args {
    out: std::path::PathBuf,
    size: (u32, u32),
    time: f32,
    window: bool,
    /// In the window: close after this many frames.
    frames: Option<u64>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        out: "own.png".into(),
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
            "--time" => args.time = value()?.parse().map_err(|_| "--time: not a number".to_string())?,
            "--size" => {
                let v = value()?;
                let (w, h) = v.split_once('x').ok_or(format!("--size: expected WxH, got {v}"))?;
                args.size = (
                    w.parse().map_err(|_| format!("--size: bad width {w}"))?,
                    h.parse().map_err(|_| format!("--size: bad height {h}"))?,
                );
            }
            "--window" => args.window = true,
            "--frames" => {
                args.frames = Some(
                    value()?
                        .parse()
                        .map_err(|_| "--frames: not a whole number".to_string())?,
                )
            }
            "-h" | "--help" => {
                println!("own_scene [--out PATH.png] [--size WxH] [--time SECONDS] [--window [--frames N]]");
                std::process::exit(0);
            }
            other => return Err(format!("unknown option {other}")),
        }
    }
    Ok(args)
}

/// Headless: our own device, target and depth; one frame to a PNG.
fn headless(args: &Args) -> Result<(), String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&Default::default())).map_err(|e| e.to_string())?;
    let (device, queue) = pollster::block_on(adapter.request_device(&Default::default())).map_err(|e| e.to_string())?;
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let mut descriptor = WaterRendererDescriptor::new(format, args.size);
    descriptor.depth_format = DEPTH_FORMAT;
    let mut renderer = WaterRenderer::new(&device, &queue, &descriptor).map_err(|e| e.to_string())?;
    let mut scene = OwnScene::new(&device, &renderer);
    let target = water_core::create_target(&device, format, args.size);
    let color = target.create_view(&Default::default());
    let depth = depth_texture(&device, args.size);
    draw_frame(&device, &queue, &mut renderer, &mut scene, args.time, &color, &depth).map_err(|e| e.to_string())?;
    let image = water_core::read_texture(&device, &queue, &target).map_err(|e| e.to_string())?;
    image
        .save(&args.out)
        .map_err(|e| format!("{}: {e}", args.out.display()))?;
    eprintln!(
        "wrote {} ({}x{}, {})",
        args.out.display(),
        args.size.0,
        args.size.1,
        adapter.get_info().name
    );
    Ok(())
}

/// The same frame in a winit window.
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
        scene: OwnScene,
        depth: wgpu::TextureView,
    }

    struct App {
        size: (u32, u32),
        gpu: Option<Gpu>,
        start: std::time::Instant,
        error: Option<String>,
        frames_left: Option<u64>,
    }

    impl App {
        fn init(&mut self, event_loop: &ActiveEventLoop) -> Result<Gpu, String> {
            let attributes = Window::default_attributes()
                .with_title("water-core: own scene")
                .with_inner_size(winit::dpi::PhysicalSize::new(self.size.0, self.size.1));
            let window = Arc::new(event_loop.create_window(attributes).map_err(|e| e.to_string())?);
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle(Box::new(
                event_loop.owned_display_handle(),
            )));
            let surface = instance.create_surface(window.clone()).map_err(|e| e.to_string())?;
            let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                compatible_surface: Some(&surface),
                ..Default::default()
            }))
            .map_err(|e| e.to_string())?;
            let (device, queue) =
                pollster::block_on(adapter.request_device(&Default::default())).map_err(|e| e.to_string())?;
            let size = window.inner_size();
            let config = surface
                .get_default_config(&adapter, size.width.max(1), size.height.max(1))
                .ok_or("the surface does not fit this adapter")?;
            surface.configure(&device, &config);
            let mut descriptor = WaterRendererDescriptor::new(config.format, (config.width, config.height));
            descriptor.depth_format = DEPTH_FORMAT;
            let renderer = WaterRenderer::new(&device, &queue, &descriptor).map_err(|e| e.to_string())?;
            let scene = OwnScene::new(&device, &renderer);
            let depth = depth_texture(&device, (config.width, config.height));
            window.request_redraw();
            Ok(Gpu {
                window,
                surface,
                device,
                queue,
                config,
                renderer,
                scene,
                depth,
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
                    gpu.depth = depth_texture(&gpu.device, (size.width, size.height));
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
                    if let Err(e) = draw_frame(
                        &gpu.device,
                        &gpu.queue,
                        &mut gpu.renderer,
                        &mut gpu.scene,
                        t,
                        &view,
                        &gpu.depth,
                    ) {
                        self.error = Some(e.to_string());
                        event_loop.exit();
                    }
                    gpu.queue.present(texture);
                    if let Some(n) = &mut self.frames_left {
                        *n = n.saturating_sub(1);
                        if *n == 0 {
                            eprintln!(
                                "drew the requested frames in a {}x{} window",
                                gpu.config.width, gpu.config.height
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
        };
        event_loop.run_app(&mut app).map_err(|e| e.to_string())?;
        app.error.map_or(Ok(()), Err)
    }
}

fn main() {
    let result = parse_args().and_then(|args| {
        if args.window {
            window::run(args.size, args.frames)
        } else {
            headless(&args)
        }
    });
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
