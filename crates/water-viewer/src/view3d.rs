//! The 3D view inside egui: the water frame is rendered into our own
//! offscreen target in the paint callback's `prepare`, and only blitted in
//! `paint`, so the window shows exactly what the headless path renders.

use egui_wgpu::{CallbackResources, CallbackTrait, ScreenDescriptor};
use std::sync::{Arc, Mutex};
// std::time::Instant panics on wasm32-unknown-unknown; web_time's is std's
// on native and performance.now() in a browser.
use water_core::low_level::Blitter;
use water_core::{
    Frame, MeshScene, Scene, SceneDrawer, Water, WaterBody, WaterRendererDescriptor, interact::BodiesSurface,
    interact::FloatSurface, interact::FloaterDesc, interact::Floaters, interact::Pose, params::ClipMode,
};
use web_time::Instant;

/// Format of the 3D view's own target (what screenshots read back).
pub const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Fewest simulation steps a frame of the viewer may run.
const SIM_STEPS_PER_FRAME: u32 = 256;

/// What the render side reports back to the UI.
#[derive(Clone, Debug, Default)]
pub struct ViewStatus {
    pub hardware_clip_available: bool,
    /// Whether the device runs the wave simulation (compute shaders: not WebGL2).
    pub simulation_available: bool,
    pub active_clip: Option<ClipMode>,
    pub error: Option<String>,
    /// Frames rendered into the view target so far.
    pub frames: u64,
    /// CPU time of the last prepare + encode, in milliseconds.
    pub encode_ms: f32,
    pub size: (u32, u32),
    /// GPU time per pass of a recent frame, where the adapter has timestamps.
    pub gpu: Option<water_core::stats::PassTimings>,
    /// Draw calls and triangles of the last frame, per pass.
    pub stats: Option<water_core::stats::FrameStats>,
    /// Pushes on the water so far.
    pub pushes: usize,
    /// Simulation steps of the last frame.
    pub sim_steps: u64,
    /// Seconds of simulated time the water shown is behind the frame's time
    /// (catching up after a change that simulates again).
    pub sim_behind_s: f32,
    /// What the bodies of water got in the last frame (`None`: the frame's own water).
    pub bodies: Option<water_core::stats::BodiesStats>,
    /// Crates floating.
    pub crates: usize,
}

/// A crate dropped from the viewer: where it is held, its size (m) and
/// density (over water's), and when it is let go (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrateDrop {
    pub at: glam::Vec3,
    pub size: f32,
    pub density: f32,
    pub time: f32,
}

/// What the UI asks of the water besides the frame: pushes made since the
/// last painted frame, and a reset. Shared, so nothing is lost when a frame
/// is laid out but not painted.
#[derive(Debug, Default)]
pub struct WaterInbox {
    /// Each with the body it lands on (`None`: the one under it).
    pub pushes: Vec<(Option<usize>, water_core::Disturbance)>,
    pub reset: bool,
    /// New bodies of water (an empty list: the frame's own water).
    pub bodies: Option<Vec<WaterBody>>,
    /// A new level budget, and whether bodies hidden behind the scene skip
    /// their passes.
    pub pass_limits: Option<(usize, bool)>,
    /// The crates dropped so far (all of them, when they change).
    pub crates: Option<Vec<CrateDrop>>,
    /// The loaded model floats (as a box of its bounds), or stands.
    pub float_model: Option<bool>,
}

/// Lives in egui-wgpu's callback resources for the whole run.
pub struct ViewResources {
    /// The water, and the crates it floats and draws.
    water: Water,
    scene: MeshScene,
    /// The model itself floats (asked), and its floater over its bounds
    /// (the model is drawn where it floats: not one of the water's crates).
    model_floats: bool,
    model_floater: Option<Floaters>,
    blitter: Blitter,
    target: wgpu::Texture,
    target_view: wgpu::TextureView,
    blit_bind_group: wgpu::BindGroup,
    pending_scene: Option<Scene>,
    status: Arc<Mutex<ViewStatus>>,
    inbox: Arc<Mutex<WaterInbox>>,
}

fn create_target(device: &wgpu::Device, size: (u32, u32)) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("water-viewer::view target"),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: VIEW_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

impl ViewResources {
    /// Creates the renderer and view target; `egui_format` is the format of egui's pass.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        egui_format: wgpu::TextureFormat,
        scene: &Scene,
        status: Arc<Mutex<ViewStatus>>,
        inbox: Arc<Mutex<WaterInbox>>,
    ) -> Result<Self, water_core::error::RenderError> {
        let size = (64, 64);
        let mut water = Water::new(device, queue, &WaterRendererDescriptor::new(VIEW_FORMAT, size))?;
        // The readout shows GPU time per pass.
        water.set_tuning(water_core::RenderTuning {
            gpu_timestamps: true,
            ..Default::default()
        });
        let gpu_scene = MeshScene::new(device, queue, water.main_renderer(), scene)?;
        let blitter = Blitter::new(device, egui_format);
        let target = create_target(device, size);
        let target_view = target.create_view(&Default::default());
        let blit_bind_group = blitter.bind_group(device, "water-viewer::view blit", &target_view);
        if let Ok(mut s) = status.lock() {
            s.hardware_clip_available = water.main_renderer().hardware_clip_available();
            s.simulation_available = water.main_renderer().simulation().available();
        }
        Ok(Self {
            water,
            scene: gpu_scene,
            model_floats: false,
            model_floater: None,
            blitter,
            target,
            target_view,
            blit_bind_group,
            pending_scene: None,
            status,
            inbox,
        })
    }

    /// The scene to upload before the next frame.
    pub fn set_scene(&mut self, scene: Scene) {
        self.pending_scene = Some(scene);
    }

    /// The texture holding the last rendered frame.
    pub fn target(&self) -> &wgpu::Texture {
        &self.target
    }

    fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<(), water_core::error::RenderError> {
        self.water.resize(device, size)?;
        self.target = create_target(device, size);
        self.target_view = self.target.create_view(&Default::default());
        self.blit_bind_group = self
            .blitter
            .bind_group(device, "water-viewer::view blit", &self.target_view);
        Ok(())
    }

    /// Uploads a new scene; a new model floats (or not) from where it stands.
    fn use_scene(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<(), water_core::error::RenderError> {
        let mut result = Ok(());
        match MeshScene::new(device, queue, self.water.main_renderer(), scene) {
            Ok(s) => {
                self.scene = s;
                // A new model floats (or not) from where it stands; the
                // old one's wakes go with it.
                if let Some(mut old) = self.model_floater.take() {
                    old.restart();
                    if let Err(e) = old.push_wakes(&mut self.water) {
                        result = Err(e);
                    }
                }
            }
            Err(e) => result = Err(e),
        }
        result
    }

    /// Drops the crates afresh: all of them, held where they are until let go.
    fn drop_crates(&mut self, crates: Vec<CrateDrop>) {
        let floaters = self.water.floaters_mut();
        floaters.clear();
        for c in crates {
            let desc = FloaterDesc::cube(glam::Vec3::splat(c.size), c.density);
            if let Err(e) = floaters.add_released(desc, Pose::at(c.at), c.time) {
                log::warn!("crate not dropped: {e}");
            }
        }
    }

    /// The model floating (asked, or not), moved to this frame's time.
    fn float_model(&mut self, float_model: Option<bool>, frame: &Frame) -> Result<(), water_core::error::RenderError> {
        let mut result = Ok(());
        // The model floating: a box of its bounds, as dense as the share of
        // its height under the water, so it floats where it stands.
        if let Some(on) = float_model {
            self.model_floats = on;
        }
        let model_floats = self.model_floats;
        if model_floats != self.model_floater.is_some() {
            // The old floater's wakes go with it.
            if let Some(mut old) = self.model_floater.take() {
                old.restart();
                if let Err(e) = old.push_wakes(&mut self.water) {
                    result = result.and(Err(e));
                }
            }
            self.model_floater = model_floats.then(|| {
                let b = self.scene.bounds().unwrap_or(water_core::scene::Aabb::EMPTY);
                let level = BodiesSurface {
                    bodies: self.water.bodies(),
                    frame: &frame.params,
                }
                .surface(glam::Vec2::new(b.center().x, b.center().z), 0.0)
                .map_or(frame.params.water_height, |(s, _)| s.height);
                let size = b.size().max(glam::Vec3::splat(0.01));
                let density = ((level - b.min.y) / size.y).clamp(0.05, 0.95);
                let mut f = Floaters::new();
                if let Err(e) = f.add(FloaterDesc::cube(size, density), Pose::at(b.center())) {
                    log::warn!("the model cannot float: {e}");
                }
                f
            });
            if !model_floats {
                self.scene.set_pose(None);
            }
        }
        if let Some(mf) = &mut self.model_floater
            && let Some(centre) = self.scene.bounds().map(|b| b.center())
        {
            let surface = BodiesSurface {
                bodies: self.water.bodies(),
                frame: &frame.params,
            };
            mf.advance_to(&surface, frame.time_seconds, |_, _| {});
            if let Err(e) = mf.push_wakes(&mut self.water) {
                result = result.and(Err(e));
            }
            if let Some(f) = mf.list().first() {
                let p = f.pose();
                let m = glam::Mat4::from_rotation_translation(p.orientation, p.position)
                    * glam::Mat4::from_translation(-centre);
                self.scene.set_pose(Some(m));
            }
        }
        result
    }

    /// Tells the UI how the frame went: its error, or its numbers.
    fn report(&self, result: Result<(), water_core::error::RenderError>, start: Instant, size: (u32, u32)) {
        let ok = result.is_ok();
        if let Ok(mut s) = self.status.lock() {
            s.error = result.err().map(|e| e.to_string());
            if ok {
                s.frames += 1;
                let main = self.water.main_renderer();
                s.active_clip = Some(main.active_clip_mode());
                s.encode_ms = start.elapsed().as_secs_f32() * 1000.0;
                s.size = size;
                // (The first renderer records the main pass and its timestamps.)
                s.gpu = self.water.renderer(0).and_then(|r| r.pass_timings());
                s.stats = Some(main.frame_stats(|p| self.scene.pass_stats(p)));
                s.pushes = self.water.disturbance_count();
                s.sim_steps = main.simulation_steps_last_frame();
                s.bodies = (!self.water.bodies().is_empty()).then(|| self.water.stats().clone());
                s.crates = self.water.floaters().list().len();
                let sim = main.simulation();
                s.sim_behind_s = sim.steps_behind() as f32 / sim.steps_per_second().max(1) as f32;
            }
        }
    }
}

/// One frame of the 3D view, in physical pixels.
pub struct WaterCallback {
    pub frame: Frame,
    pub size: (u32, u32),
}

impl CallbackTrait for WaterCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(res) = resources.get_mut::<ViewResources>() else {
            return Vec::new();
        };
        let start = Instant::now();
        let mut result = Ok(());
        if let Some(scene) = res.pending_scene.take() {
            result = res.use_scene(device, queue, &scene);
        }
        if (res.target.width(), res.target.height()) != self.size {
            result = res.resize(device, self.size);
        }
        let (pushes, reset, bodies, limits, crates, float_model) = match res.inbox.lock() {
            Ok(mut inbox) => (
                std::mem::take(&mut inbox.pushes),
                std::mem::take(&mut inbox.reset),
                inbox.bodies.take(),
                inbox.pass_limits.take(),
                inbox.crates.take(),
                inbox.float_model.take(),
            ),
            Err(_) => (Vec::new(), false, None, None, None, None),
        };
        if let Some(crates) = crates {
            res.drop_crates(crates);
        }
        if let Some((budget, occlusion)) = limits {
            res.water.set_level_budget(budget);
            res.water.set_occlusion_culling(device, occlusion);
        }
        if let Some(bodies) = bodies
            && let Err(e) = res.water.set_bodies(device, queue, bodies)
        {
            result = result.and(Err(water_core::error::RenderError::Body(e)));
        }
        // (The crates are the water's: its prepare floats and draws them.)
        result = result.and(res.float_model(float_model, &self.frame));
        if reset {
            res.water.clear_disturbances();
        }
        for (body, d) in pushes {
            let pushed = match body {
                Some(i) => res.water.push_disturbance_on(i, d),
                None => res.water.push_disturbance(d).map(|_| ()),
            };
            if let Err(e) = pushed {
                result = result.and(Err(e));
            }
        }
        // Simulating again (a slider moved, time went back) catches up over
        // frames instead of stalling one: a second of simulated time (and at
        // least 256 steps) per frame, as much as the clock moves in one at
        // most (a quarter second at 4x speed), so playing never falls behind.
        let steps = res
            .water
            .main_renderer()
            .simulation()
            .steps_per_second()
            .max(SIM_STEPS_PER_FRAME);
        res.water.set_simulation_step_budget(Some(steps));
        let result = result
            .and_then(|_| res.water.prepare(device, queue, &self.frame, &mut res.scene))
            .and_then(|_| res.water.render(encoder, &res.scene, &res.target_view));
        res.report(result, start, self.size);
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        if let Some(res) = resources.get::<ViewResources>() {
            res.blitter.draw(render_pass, &res.blit_bind_group);
        }
    }
}

/// A copy of the 3D view on its way to the CPU without waiting for the GPU:
/// the map completes in the background (on the web a blocking wait would
/// hang the page), and [`PendingShot::take`] returns the image once it has.
pub struct PendingShot {
    buffer: wgpu::Buffer,
    size: (u32, u32),
    padded_row: u32,
    mapped: Arc<Mutex<Option<Result<(), String>>>>,
}

impl PendingShot {
    /// Copies `texture` (RGBA8, `COPY_SRC`) into a buffer and starts mapping
    /// it; `ctx` is asked to repaint when the map is done.
    pub fn start(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture, ctx: egui::Context) -> Self {
        let size = (texture.width(), texture.height());
        let padded_row = (size.0 * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water-viewer::screenshot"),
            size: u64::from(padded_row) * u64::from(size.1),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(size.1),
                },
            },
            texture.size(),
        );
        queue.submit([encoder.finish()]);
        let mapped = Arc::new(Mutex::new(None));
        let slot = mapped.clone();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            if let Ok(mut s) = slot.lock() {
                *s = Some(r.map_err(|e| e.to_string()));
            }
            ctx.request_repaint();
        });
        Self {
            buffer,
            size,
            padded_row,
            mapped,
        }
    }

    /// The image, once the map has completed (`None` until then). Never waits.
    pub fn take(&self, device: &wgpu::Device) -> Option<Result<image::RgbaImage, String>> {
        // Native: lets wgpu run the callback of a finished map (no-op on the web).
        let _ = device.poll(wgpu::PollType::Poll);
        let result = self.mapped.lock().ok()?.take()?;
        Some(result.and_then(|()| {
            let row = self.size.0 as usize * 4;
            let mut pixels = Vec::with_capacity(row * self.size.1 as usize);
            {
                let data = self.buffer.slice(..).get_mapped_range().map_err(|e| e.to_string())?;
                for padded in data.chunks_exact(self.padded_row as usize) {
                    pixels.extend_from_slice(&padded[..row]);
                }
            }
            self.buffer.unmap();
            image::RgbaImage::from_raw(self.size.0, self.size.1, pixels).ok_or_else(|| "short buffer".to_string())
        }))
    }
}
