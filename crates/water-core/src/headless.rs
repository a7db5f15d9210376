//! Rendering without a window: device creation ([`GpuContext`]), offscreen
//! frames ([`HeadlessRenderer`], [`render_image`], [`render_scene`]) and
//! reading textures back ([`read_texture`], [`read_texture_floats`]).

use crate::mesh::mesh_scene::MeshScene;
use crate::mesh::scene::Scene;
use crate::renderer::WaterRendererDescriptor;
use crate::technique::frame::{Frame, check_size};
use crate::technique::stats::FrameStats;
use crate::technique::view::SceneDrawer;
use crate::water::Water;

pub use crate::gpu::readback::{create_target, read_texture, read_texture_floats};
use std::sync::{Arc, Mutex};

/// Format of headless output images.
pub const HEADLESS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

use crate::error::HeadlessError;

/// Which adapter to use.
#[derive(Clone, Debug, Default)]
pub struct HeadlessOptions {
    /// Use only an adapter whose name contains this (case-insensitive).
    /// `None`: the `WGPU_ADAPTER_NAME` environment variable, else the best adapter.
    pub adapter_name: Option<String>,
}

/// A device and queue for offscreen work.
pub struct GpuContext {
    /// The instance the adapter was found through (backends from `WGPU_BACKEND`).
    pub instance: wgpu::Instance,
    /// The adapter chosen: the best kind (discrete GPU first) of those whose
    /// name matches.
    pub adapter: wgpu::Adapter,
    /// The device, with the adapter's limits and `CLIP_DISTANCES` and
    /// `TIMESTAMP_QUERY` where it has them.
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
    /// The adapter's name, backend and kind.
    pub info: wgpu::AdapterInfo,
    lost: Arc<Mutex<Option<String>>>,
    uncaptured: Arc<Mutex<Option<String>>>,
}

fn adapter_rank(info: &wgpu::AdapterInfo) -> u32 {
    match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    }
}

impl GpuContext {
    /// Creates a device: backends from `WGPU_BACKEND`, the adapter chosen
    /// by name (see [`HeadlessOptions`]), with `CLIP_DISTANCES` and
    /// `TIMESTAMP_QUERY` where the adapter has them and the adapter's limits.
    ///
    /// Not on the web (wasm32): this waits for the adapter and the device,
    /// which a browser's main thread cannot do; there the app creates them
    /// asynchronously (eframe does) and this returns an error at once.
    pub fn new(options: &HeadlessOptions) -> Result<Self, HeadlessError> {
        if cfg!(target_arch = "wasm32") {
            return Err(HeadlessError::Device(
                "a blocking device creation is not available on the web (create the device asynchronously)".into(),
            ));
        }
        let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let wanted = options
            .adapter_name
            .clone()
            .or_else(|| std::env::var("WGPU_ADAPTER_NAME").ok())
            .map(|s| s.to_lowercase());
        let mut adapters = pollster::block_on(instance.enumerate_adapters(backends));
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        if let Some(w) = &wanted {
            adapters.retain(|a| a.get_info().name.to_lowercase().contains(w.as_str()));
        }
        adapters.sort_by_key(|a| adapter_rank(&a.get_info()));
        let adapter = adapters.into_iter().next().ok_or_else(|| {
            HeadlessError::NoAdapter(match &wanted {
                Some(w) => format!(
                    " named like \"{w}\" (found: {})",
                    if names.is_empty() {
                        "none".into()
                    } else {
                        names.join(", ")
                    }
                ),
                None => " (is a Vulkan driver such as mesa-vulkan-drivers installed?)".into(),
            })
        })?;
        let info = adapter.get_info();
        let wanted_features = wgpu::Features::CLIP_DISTANCES | wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("water::headless device"),
            required_features: adapter.features() & wanted_features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| HeadlessError::Device(e.to_string()))?;
        let lost = Arc::new(Mutex::new(None));
        let lost_in = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut l) = lost_in.lock() {
                *l = Some(format!("{reason:?}: {message}"));
            }
        });
        let uncaptured = Arc::new(Mutex::new(None));
        let uncaptured_in = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut u) = uncaptured_in.lock() {
                u.get_or_insert_with(|| e.to_string());
            }
        }));
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
            info,
            lost,
            uncaptured,
        })
    }

    /// "name (backend)" of the adapter.
    pub fn adapter_description(&self) -> String {
        format!("{} ({:?})", self.info.name, self.info.backend)
    }

    /// Runs `f` inside validation and out-of-memory error scopes and turns
    /// any GPU error (or a lost device) into an error value.
    pub fn checked<T>(&self, f: impl FnOnce() -> Result<T, HeadlessError>) -> Result<T, HeadlessError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let result = f();
        let v = pollster::block_on(validation.pop());
        let o = pollster::block_on(oom.pop());
        if let Some(msg) = self.lost.lock().ok().and_then(|l| l.clone()) {
            return Err(HeadlessError::DeviceLost(msg));
        }
        if let Some(e) = v.or(o) {
            return Err(HeadlessError::Gpu(e.to_string()));
        }
        if let Some(msg) = self.uncaptured.lock().ok().and_then(|mut u| u.take()) {
            return Err(HeadlessError::Gpu(msg));
        }
        result
    }

    /// Waits until the GPU has finished all submitted work.
    pub fn wait(&self) -> Result<(), HeadlessError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| HeadlessError::Gpu(e.to_string()))
    }
}

/// The water, an uploaded scene and an offscreen target.
pub struct HeadlessRenderer {
    /// The water, made for the target's format and size: one plane until
    /// it is given bodies ([`Water::set_bodies`]), with whatever floats on it.
    pub water: Water,
    /// The scene, uploaded to the device.
    pub scene: MeshScene,
    target: wgpu::Texture,
    target_view: wgpu::TextureView,
}

impl HeadlessRenderer {
    /// Renders into RGBA8 sRGB, what PNG files hold.
    pub fn new(ctx: &GpuContext, scene: &Scene, width: u32, height: u32) -> Result<Self, HeadlessError> {
        Self::with_format(ctx, scene, width, height, HEADLESS_FORMAT)
    }

    /// Renders into another format, e.g. `Rgba32Float` for unclamped linear colour.
    pub fn with_format(
        ctx: &GpuContext,
        scene: &Scene,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Result<Self, HeadlessError> {
        Self::with_descriptor(ctx, scene, &WaterRendererDescriptor::new(format, (width, height)))
    }

    /// Renders as `descriptor` says (its depth format and convention, its
    /// sample count: with MSAA the renderer resolves into the single-sample
    /// target), into a target of its colour format and size.
    pub fn with_descriptor(
        ctx: &GpuContext,
        scene: &Scene,
        descriptor: &WaterRendererDescriptor,
    ) -> Result<Self, HeadlessError> {
        let (width, height) = descriptor.size;
        check_size(&ctx.device, width, height)?;
        ctx.checked(|| {
            let water = Water::new(&ctx.device, &ctx.queue, descriptor)?;
            let gpu_scene = MeshScene::new(&ctx.device, &ctx.queue, water.main_renderer(), scene)?;
            let target = create_target(&ctx.device, descriptor.color_format, (width, height));
            Ok(Self {
                water,
                scene: gpu_scene,
                target_view: target.create_view(&Default::default()),
                target,
            })
        })
    }

    /// Prepares, records and submits one frame, and waits for it.
    pub fn render(&mut self, ctx: &GpuContext, frame: &Frame) -> Result<(), HeadlessError> {
        let Self {
            water,
            scene,
            target_view,
            ..
        } = self;
        render_scene(ctx, water, scene, frame, target_view)
    }

    /// What the last prepared frame records, pass by pass.
    pub fn frame_stats(&self) -> FrameStats {
        self.water.main_renderer().frame_stats(|p| self.scene.pass_stats(p))
    }

    /// The texture frames are rendered into.
    pub fn target_view(&self) -> &wgpu::TextureView {
        &self.target_view
    }

    /// Copies the last frame back as RGBA8 (sRGB); for an RGBA8 format.
    pub fn read_image(&self, ctx: &GpuContext) -> Result<image::RgbaImage, HeadlessError> {
        ctx.checked(|| read_texture(&ctx.device, &ctx.queue, &self.target))
    }

    /// Copies the last frame back as linear RGBA floats; for `Rgba32Float` or `Rgba16Float`.
    pub fn read_floats(&self, ctx: &GpuContext) -> Result<Vec<[f32; 4]>, HeadlessError> {
        ctx.checked(|| crate::gpu::readback::read_texture_floats(&ctx.device, &ctx.queue, &self.target))
    }
}

/// Prepares, records and submits one frame of any scene (an app's
/// [`SceneDrawer`] or a [`MeshScene`]) into `target`, and waits for it.
pub fn render_scene(
    ctx: &GpuContext,
    water: &mut Water,
    scene: &mut dyn SceneDrawer,
    frame: &Frame,
    target: &wgpu::TextureView,
) -> Result<(), HeadlessError> {
    ctx.checked(|| {
        water.prepare(&ctx.device, &ctx.queue, frame, scene)?;
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("water::headless frame"),
        });
        water.render(&mut encoder, scene, target)?;
        ctx.queue.submit([encoder.finish()]);
        ctx.wait()
    })
}

/// Creates a device, renders one frame of `scene` and returns it as RGBA.
pub fn render_image(scene: &Scene, frame: &Frame, width: u32, height: u32) -> Result<image::RgbaImage, HeadlessError> {
    let ctx = GpuContext::new(&HeadlessOptions::default())?;
    let mut r = HeadlessRenderer::new(&ctx, scene, width, height)?;
    r.render(&ctx, frame)?;
    r.read_image(&ctx)
}
