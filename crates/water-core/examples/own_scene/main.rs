//! An app that draws its own scene, with its own vertex format, material,
//! pipelines, depth buffer and main pass, and puts water-core's water in it.
//!
//! ```sh
//! cargo run -p water-core --example own_scene -- --out own.png      # headless, a PNG
//! cargo run -p water-core --example own_scene -- --window           # a window (winit)
//! cargo run -p water-core --example own_scene -- --window --frames 60  # ... closing after 60 frames
//! ```
//!
//! Each frame: `water.step` (its floaters, our buoy and crate, to the
//! frame's time), our scene placing them, `water.prepare` (our scene drawn
//! into the reflection and refraction), then our own main pass: our scene,
//! the water (depth-tested against what we drew, writing depth), the sky.

#[path = "../common/mod.rs"]
mod common;
mod scene;

use glam::Vec3;
use scene::OwnScene;
use water_core::{Camera, DebugView, DepthConvention, Frame, Water, WaterParams, WaterRendererDescriptor};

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
        // Low swell, for the buoy and the crate to ride.
        wave_amplitude: 0.12,
        wave_length: 9.0,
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
    water: &mut Water,
    scene: &mut OwnScene,
    time_seconds: f32,
    color: &wgpu::TextureView,
    depth: &wgpu::TextureView,
) -> Result<(), water_core::error::RenderError> {
    let frame = Frame {
        camera: camera(),
        params: params(),
        time_seconds,
        view: DebugView::Final,
    };
    // The buoy and the crate: the same poses however many frames led here.
    water.step(queue, &frame)?;
    scene.place(water.floaters().list());
    water.prepare(device, queue, &frame, scene)?;
    let mut encoder = device.create_command_encoder(&Default::default());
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
        water_core::SceneDrawer::draw(scene, &mut pass, &water.main_view());
        water.draw_water(&mut pass);
        water.draw_sky(&mut pass);
    }
    queue.submit([encoder.finish()]);
    Ok(())
}

/// One plane, our buoy and crate floating on it (we draw them, not the water).
fn water(device: &wgpu::Device, queue: &wgpu::Queue, descriptor: &WaterRendererDescriptor) -> Result<Water, String> {
    let mut water = Water::new(device, queue, descriptor).map_err(|e| e.to_string())?;
    water.set_draw_floaters(false);
    for (desc, pose) in OwnScene::floaters() {
        water.floaters_mut().add(desc, pose).map_err(|e| e.to_string())?;
    }
    Ok(water)
}

/// Headless: our own device, target and depth; one frame to a PNG.
fn headless(args: &common::Args) -> Result<(), String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&Default::default())).map_err(|e| e.to_string())?;
    let (device, queue) = pollster::block_on(adapter.request_device(&Default::default())).map_err(|e| e.to_string())?;
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let descriptor = WaterRendererDescriptor::new(format, args.size).with_depth(DEPTH_FORMAT, DepthConvention::Forward);
    let mut water = water(&device, &queue, &descriptor)?;
    let mut scene = OwnScene::new(&device, water.main_renderer());
    let target = water_core::headless::create_target(&device, format, args.size);
    let color = target.create_view(&Default::default());
    let depth = depth_texture(&device, args.size);
    draw_frame(&device, &queue, &mut water, &mut scene, args.time, &color, &depth).map_err(|e| e.to_string())?;
    let image = water_core::headless::read_texture(&device, &queue, &target).map_err(|e| e.to_string())?;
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

/// The same frame in a winit window (the window itself: `common`).
struct Windowed {
    water: Water,
    scene: OwnScene,
    depth: wgpu::TextureView,
}

impl common::WindowApp for Windowed {
    const TITLE: &'static str = "water-core: own scene";

    fn new(device: &wgpu::Device, queue: &wgpu::Queue, config: &wgpu::SurfaceConfiguration) -> Result<Self, String> {
        let size = (config.width, config.height);
        let descriptor =
            WaterRendererDescriptor::new(config.format, size).with_depth(DEPTH_FORMAT, DepthConvention::Forward);
        let water = water(device, queue, &descriptor)?;
        Ok(Windowed {
            scene: OwnScene::new(device, water.main_renderer()),
            depth: depth_texture(device, size),
            water,
        })
    }

    fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<(), String> {
        self.depth = depth_texture(device, size);
        self.water.resize(device, size).map_err(|e| e.to_string())
    }

    fn frame(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &wgpu::TextureView,
        time_seconds: f32,
    ) -> Result<(), String> {
        draw_frame(
            device,
            queue,
            &mut self.water,
            &mut self.scene,
            time_seconds,
            target,
            &self.depth,
        )
        .map_err(|e| e.to_string())
    }

    fn report(&self, config: &wgpu::SurfaceConfiguration) -> String {
        format!(
            "own_scene: drew the requested frames in a {}x{} window",
            config.width, config.height
        )
    }
}

fn main() {
    common::main::<Windowed>("own_scene", "own.png", headless);
}
