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

#[path = "../common/mod.rs"]
mod common;
mod engine;

use engine::{DEPTH_FORMAT, Engine, FrameReport, HDR_FORMAT, SAMPLES};
use water_core::{
    DebugView, DepthConvention, Frame, SceneInfo, WaterParams, WaterRendererDescriptor, error::RenderError,
    low_level::WaterRenderer,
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

/// Headless: a device from water-core's `GpuContext`, one frame to a PNG.
fn headless(args: &common::Args) -> Result<(), String> {
    let ctx = water_core::headless::GpuContext::new(&water_core::headless::HeadlessOptions::default())
        .map_err(|e| e.to_string())?;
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
            let image = water_core::headless::read_texture(device, queue, &target)?;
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

/// The same graph in a winit window, every frame, time advancing (the
/// window itself: `common`).
struct Windowed {
    renderer: WaterRenderer,
    engine: Engine,
    last_report: Option<FrameReport>,
}

impl common::WindowApp for Windowed {
    const TITLE: &'static str = "water-core: own views";

    fn new(device: &wgpu::Device, queue: &wgpu::Queue, config: &wgpu::SurfaceConfiguration) -> Result<Self, String> {
        let size = (config.width, config.height);
        let renderer = WaterRenderer::new(device, queue, &descriptor(size)).map_err(|e| e.to_string())?;
        // The tonemap writes the surface's own format (encoding sRGB
        // itself where that format is not `*Srgb`).
        let engine = Engine::new(device, config.format, size);
        Ok(Windowed {
            renderer,
            engine,
            last_report: None,
        })
    }

    fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<(), String> {
        self.engine.resize(device, size);
        self.renderer.resize(device, size).map_err(|e| e.to_string())
    }

    fn frame(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &wgpu::TextureView,
        time_seconds: f32,
    ) -> Result<(), String> {
        let report = draw_frame(
            device,
            queue,
            &mut self.renderer,
            &mut self.engine,
            time_seconds,
            target,
        )
        .map_err(|e| e.to_string())?;
        self.last_report = Some(report);
        Ok(())
    }

    fn report(&self, config: &wgpu::SurfaceConfiguration) -> String {
        format!(
            "own_views: drew the requested frames in a {}x{} window ({:?} surface; clip mode {}; {})",
            config.width,
            config.height,
            config.format,
            self.renderer.active_clip_mode().name(),
            self.last_report.as_ref().map_or_else(String::new, describe),
        )
    }
}

fn main() {
    common::main::<Windowed>("own_views", "own-views.png", headless);
}
