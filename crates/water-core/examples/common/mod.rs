//! What the examples share and what has nothing to do with the water: their
//! command line and a winit window that draws a frame each redraw (as
//! wgpu's own examples share a framework). Each example includes it with
//! `#[path = "../common/mod.rs"] mod common;`.

use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

/// An example's command line.
pub struct Args {
    /// Headless: the PNG written.
    pub out: std::path::PathBuf,
    /// Pixels.
    pub size: (u32, u32),
    /// Headless: the animation time of the frame, seconds.
    pub time: f32,
    /// Open a window instead.
    pub window: bool,
    /// In the window: close after this many frames.
    pub frames: Option<u64>,
}

/// `[--out PATH.png] [--size WxH] [--time SECONDS] [--window [--frames N]]`;
/// a bad flag is a one-line message.
pub fn parse_args(name: &str, default_out: &str) -> Result<Args, String> {
    let usage = format!("{name} [--out PATH.png] [--size WxH] [--time SECONDS] [--window [--frames N]]");
    let mut args = Args {
        out: default_out.into(),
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
                println!("{usage}");
                std::process::exit(0);
            }
            other => return Err(format!("unknown option {other} (usage: {usage})")),
        }
    }
    Ok(args)
}

/// Parses the command line and runs the example headless or in a window:
/// exit code 2 for a bad flag, 1 for a failure, with the message on stderr.
pub fn main<A: WindowApp>(name: &str, default_out: &str, headless: impl FnOnce(&Args) -> Result<(), String>) {
    let args = match parse_args(name, default_out) {
        Ok(args) => args,
        Err(e) => {
            eprintln!("{name}: {e}");
            std::process::exit(2);
        }
    };
    let result = if args.window {
        run_window::<A>(args.size, args.frames)
    } else {
        headless(&args)
    };
    if let Err(e) = result {
        eprintln!("{name}: error: {e}");
        std::process::exit(1);
    }
}

/// What an example draws in a window.
pub trait WindowApp: Sized {
    /// The window's title.
    const TITLE: &'static str;
    /// Made once the window's surface is configured.
    fn new(device: &wgpu::Device, queue: &wgpu::Queue, config: &wgpu::SurfaceConfiguration) -> Result<Self, String>;
    /// The surface was resized to `size`.
    fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<(), String>;
    /// Draws a frame at `time_seconds` into the surface's texture.
    fn frame(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &wgpu::TextureView,
        time_seconds: f32,
    ) -> Result<(), String>;
    /// The line printed when the requested frames are drawn.
    fn report(&self, config: &wgpu::SurfaceConfiguration) -> String;
}

struct Gpu<A> {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    app: A,
}

struct Runner<A> {
    size: (u32, u32),
    gpu: Option<Gpu<A>>,
    start: std::time::Instant,
    error: Option<String>,
    frames_left: Option<u64>,
}

impl<A: WindowApp> Runner<A> {
    fn init(&mut self, event_loop: &ActiveEventLoop) -> Result<Gpu<A>, String> {
        let attributes = Window::default_attributes()
            .with_title(A::TITLE)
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
        let app = A::new(&device, &queue, &config)?;
        window.request_redraw();
        Ok(Gpu {
            window,
            surface,
            device,
            queue,
            config,
            app,
        })
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: String) {
        self.error = Some(e);
        event_loop.exit();
    }
}

impl<A: WindowApp> ApplicationHandler for Runner<A> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_none() {
            match self.init(event_loop) {
                Ok(gpu) => self.gpu = Some(gpu),
                Err(e) => self.fail(event_loop, e),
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
                if let Err(e) = gpu.app.resize(&gpu.device, (size.width, size.height)) {
                    self.fail(event_loop, e);
                }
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
                if let Err(e) = gpu.app.frame(&gpu.device, &gpu.queue, &view, t) {
                    self.fail(event_loop, e);
                    return;
                }
                gpu.queue.present(texture);
                if let Some(n) = &mut self.frames_left {
                    *n = n.saturating_sub(1);
                    if *n == 0 {
                        println!("{}", gpu.app.report(&gpu.config));
                        event_loop.exit();
                    }
                }
                gpu.window.request_redraw();
            }
            _ => {}
        }
    }
}

/// Opens a window of `size` and draws `A`'s frames into it until it is
/// closed, or for `frames` frames.
pub fn run_window<A: WindowApp>(size: (u32, u32), frames: Option<u64>) -> Result<(), String> {
    let event_loop = EventLoop::new().map_err(|e| e.to_string())?;
    let mut runner = Runner::<A> {
        size,
        gpu: None,
        start: std::time::Instant::now(),
        error: None,
        frames_left: frames,
    };
    event_loop.run_app(&mut runner).map_err(|e| e.to_string())?;
    runner.error.map_or(Ok(()), Err)
}
