//! The egui window: a 3D view and a side panel of every parameter.
//!
//! The app's methods are split by what they do: the side panel
//! (`panel`, `params_panel`, `bodies_panel`), the 3D view's input
//! (`view_input`, `picking`), files (`loading`) and `screenshot`s.

mod bodies_panel;
mod loading;
mod panel;
mod params_panel;
mod picking;
mod screenshot;
mod view_input;

use crate::files::Inbox;
use crate::orbit::Orbit;
use crate::view3d::{PendingShot, ViewResources, ViewStatus, WaterInbox};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use water_core::{DebugView, Frame, Scene, WaterBody, WaterParams, params::WaterExtent, scene::Aabb};

/// What the window is started with.
#[derive(Clone, Debug, Default)]
pub struct ViewerOptions {
    pub scene: Option<Scene>,
    pub scene_label: String,
    pub params: Option<WaterParams>,
    pub camera: Option<water_core::Camera>,
    /// `--screenshot PATH --frames N`: save the 3D view after N frames and exit.
    pub screenshot: Option<(PathBuf, u64)>,
    /// `--water PATH.json`: bodies of water (else the scene's own, if any).
    pub bodies: Option<Vec<WaterBody>>,
}

pub struct WaterApp {
    pub params: WaterParams,
    defaults: WaterParams,
    pub orbit: Orbit,
    default_orbit: Orbit,
    bounds: Aabb,
    pub time: f64,
    pub playing: bool,
    pub speed: f32,
    pub view: DebugView,
    pub scene_path: String,
    scene_label: String,
    pub scene_error: Option<String>,
    scene_warnings: Vec<String>,
    pub preset_path: String,
    pub message: Option<String>,
    status: Arc<Mutex<ViewStatus>>,
    adapter: String,
    frame_times: VecDeque<f32>,
    gpu_times: VecDeque<water_core::stats::PassTimings>,
    screenshot: Option<(PathBuf, u64)>,
    setup_error: Option<String>,
    /// Pushes and resets for the renderer, taken with the next painted frame.
    inbox: Arc<Mutex<WaterInbox>>,
    /// Size of the pushes a click makes.
    pub push_radius: f32,
    pub push_strength: f32,
    /// Whether the primary drag in progress pushes the water (it started on it).
    pushing: bool,
    /// Where and when the last push of a drag landed.
    last_push: Option<(glam::Vec2, f64)>,
    /// The side panel is shown (off: the 3D view alone fills the window).
    pub show_panel: bool,
    /// The 3D view's size in physical pixels, at the top left of its area;
    /// `None`: all of its area.
    pub view_size: Option<(u32, u32)>,
    /// The wgpu backend the device runs on.
    pub backend: Option<wgpu::Backend>,
    /// Files read asynchronously (dropped on the web page, or picked in its
    /// file dialog), loaded at the next frame.
    incoming: Inbox,
    /// A Screenshot on its way back from the GPU, and the file it goes to.
    pending_shot: Option<(PendingShot, PathBuf)>,
    /// Where some buttons were drawn this frame, when visible (a page test
    /// clicks them there: a browser has no accessibility tree of egui).
    pub button_rects: Vec<(&'static str, egui::Rect)>,
    /// The bodies of water (empty: the frame's own plane, `water_height`).
    pub bodies: Vec<WaterBody>,
    /// The body the panel edits.
    pub selected_body: usize,
    /// Levels a frame gives their own passes.
    pub level_budget: usize,
    /// Bodies hidden behind the scene skip their passes.
    pub occlusion_culling: bool,
    /// A click on the water drops a crate there (instead of pushing it).
    pub drop_crates: bool,
    /// The next crate's size (m) and density (over water's).
    pub crate_size: f32,
    pub crate_density: f32,
    /// The crates dropped so far.
    pub crates: Vec<crate::view3d::CrateDrop>,
    /// The loaded model floats on the water.
    pub float_model: bool,
    /// Where "Save bodies" and "Load bodies" go.
    pub bodies_path: String,
    /// What `water_extent: "auto"` means for the scene shown.
    auto_extent: WaterExtent,
    /// The selected body's points are shown, and dragged, in the 3D view.
    pub edit_points: bool,
    /// The point being dragged (its index in `body_points`).
    dragging_point: Option<usize>,
    /// Where the 3D view was laid out last, in points.
    pub view_rect: Option<egui::Rect>,
}

fn sun_angles(dir: [f32; 3]) -> (f32, f32) {
    let v = glam::Vec3::from(dir).normalize_or(glam::Vec3::Y);
    (v.x.atan2(-v.z).to_degrees(), v.y.clamp(-1.0, 1.0).asin().to_degrees())
}

fn sun_vector(azimuth_deg: f32, elevation_deg: f32) -> [f32; 3] {
    let (a, e) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
    [a.sin() * e.cos(), e.sin(), -a.cos() * e.cos()]
}

impl WaterApp {
    pub fn new(cc: &eframe::CreationContext<'_>, options: ViewerOptions) -> Self {
        let scene = options.scene.unwrap_or_else(water_core::scene::builtin_scene);
        let defaults = WaterParams {
            water_height: scene.default_water_height(),
            ..Default::default()
        };
        let params = options.params.unwrap_or(defaults);
        let bodies = options.bodies.unwrap_or_else(|| scene.water_bodies.clone());
        let camera = options
            .camera
            .unwrap_or_else(|| scene.default_camera(crate::setup::DEFAULT_FOV_DEG));
        let orbit = Orbit::from_camera(&camera);
        let status = Arc::new(Mutex::new(ViewStatus::default()));
        let inbox = Arc::new(Mutex::new(WaterInbox::default()));
        let mut adapter = String::from("no wgpu device");
        let mut backend = None;
        let mut setup_error = None;
        match &cc.wgpu_render_state {
            Some(rs) => {
                let info = rs.adapter.get_info();
                backend = Some(info.backend);
                // (A browser's WebGPU hides the adapter's name.)
                adapter = if info.name.is_empty() {
                    format!("{:?}", info.backend)
                } else {
                    format!("{} ({:?})", info.name, info.backend)
                };
                match ViewResources::new(
                    &rs.device,
                    &rs.queue,
                    rs.target_format,
                    &scene,
                    status.clone(),
                    inbox.clone(),
                ) {
                    Ok(res) => {
                        rs.renderer.write().callback_resources.insert(res);
                    }
                    Err(e) => setup_error = Some(e.to_string()),
                }
            }
            None => setup_error = Some("eframe was started without the wgpu renderer".into()),
        }
        Self {
            params,
            defaults,
            orbit,
            default_orbit: orbit,
            bounds: scene.bounds,
            time: 0.0,
            playing: true,
            speed: 1.0,
            view: DebugView::Final,
            scene_path: String::new(),
            scene_label: if options.scene_label.is_empty() {
                "built-in terrain".into()
            } else {
                options.scene_label
            },
            scene_error: None,
            scene_warnings: scene.warnings.clone(),
            preset_path: "water-preset.json".into(),
            message: None,
            status,
            adapter,
            frame_times: VecDeque::with_capacity(120),
            gpu_times: VecDeque::with_capacity(60),
            screenshot: options.screenshot,
            setup_error,
            inbox,
            push_radius: 3.0,
            push_strength: 0.5,
            pushing: false,
            last_push: None,
            show_panel: true,
            view_size: None,
            backend,
            incoming: Inbox::default(),
            pending_shot: None,
            button_rects: Vec::new(),
            bodies: Vec::new(),
            selected_body: 0,
            level_budget: water_core::bodies::DEFAULT_LEVEL_BUDGET,
            occlusion_culling: false,
            drop_crates: false,
            crate_size: 1.0,
            crate_density: 0.5,
            crates: Vec::new(),
            float_model: false,
            bodies_path: "water-bodies.json".into(),
            auto_extent: scene.auto_water_extent,
            edit_points: false,
            dragging_point: None,
            view_rect: None,
        }
        .with_bodies(bodies)
    }

    fn with_bodies(mut self, bodies: Vec<WaterBody>) -> Self {
        self.set_bodies(bodies);
        self
    }

    /// Replaces the bodies of water (with the next frame).
    pub fn set_bodies(&mut self, bodies: Vec<WaterBody>) {
        self.bodies = bodies;
        self.selected_body = self.selected_body.min(self.bodies.len().saturating_sub(1));
        self.send_bodies();
    }

    fn send_bodies(&self) {
        if let Ok(mut inbox) = self.inbox.lock() {
            inbox.bodies = Some(self.bodies.clone());
        }
    }

    /// What the backend line of the panel says: the API and the clipping in use.
    pub fn backend_line(&self) -> String {
        let api = match self.backend {
            Some(wgpu::Backend::BrowserWebGpu) => "WebGPU (browser)",
            Some(wgpu::Backend::Gl) if cfg!(target_arch = "wasm32") => "WebGL2",
            Some(wgpu::Backend::Gl) => "OpenGL",
            Some(wgpu::Backend::Vulkan) => "Vulkan",
            Some(wgpu::Backend::Metal) => "Metal",
            Some(wgpu::Backend::Dx12) => "DirectX 12",
            Some(wgpu::Backend::Noop) => "no-op",
            None => "no device",
        };
        let clip = self.status().active_clip.map(|c| c.name()).unwrap_or("-");
        format!("backend: {api}, clipping: {clip}")
    }

    /// The frame the 3D view shows now.
    pub fn frame(&self) -> Frame {
        Frame {
            camera: self.orbit.camera(&self.bounds),
            params: self.params,
            time_seconds: self.time as f32,
            view: self.view,
        }
    }

    pub fn status(&self) -> ViewStatus {
        self.status.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// Why the 3D view could not be set up, if it could not.
    pub fn setup_error(&self) -> Option<&str> {
        self.setup_error.as_deref()
    }

    /// The scene the 3D view shows, as the panel names it.
    pub fn scene_label(&self) -> &str {
        &self.scene_label
    }
}

impl eframe::App for WaterApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let dt = ui.input(|i| i.unstable_dt);
        if self.frame_times.len() == 120 {
            self.frame_times.pop_front();
        }
        self.frame_times.push_back(dt);
        if self.playing {
            // A stalled frame (a window hidden for a while) moves the clock by at most
            // a quarter second, so the simulation never has hours to catch up on.
            self.time += (dt.min(0.25) * self.speed) as f64;
            ui.ctx().request_repaint();
        }
        self.button_rects.clear();
        self.take_incoming(frame);
        self.finish_screenshot(ui.ctx(), frame);
        // Files dropped on the window: paths natively (a scene with the files
        // beside it, or a `.json` preset); on the web only names and bytes,
        // read asynchronously and loaded at a later frame.
        #[cfg(not(target_arch = "wasm32"))]
        {
            let dropped: Vec<PathBuf> = ui.input(|i| {
                i.raw
                    .dropped_files
                    .iter()
                    .map(|f| f.path().to_path_buf())
                    .filter(|p| !p.as_os_str().is_empty())
                    .collect()
            });
            if let Some(path) = dropped.first() {
                if crate::files::is_preset(&path.display().to_string()) {
                    self.preset_path = path.display().to_string();
                    self.load_preset(ui.ctx());
                } else {
                    self.scene_path = path.display().to_string();
                    self.load_scene(path, frame);
                }
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            let dropped = ui.input(|i| i.raw.dropped_files.clone());
            if !dropped.is_empty() {
                crate::web::read_dropped(dropped, self.incoming.clone(), ui.ctx().clone());
            }
        }
        if let Some((path, after)) = self.screenshot.clone() {
            let frames = self.status().frames;
            if frames >= after {
                match self.save_screenshot(&path, frame) {
                    Ok(()) => eprintln!("wrote {} after {frames} frames", path.display()),
                    Err(e) => {
                        eprintln!("error: screenshot: {e}");
                        crate::EXIT_CODE.store(1, std::sync::atomic::Ordering::Relaxed);
                    }
                }
                self.screenshot = None;
                ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
            }
            ui.ctx().request_repaint();
        }
        if self.show_panel {
            egui::Panel::left("controls")
                .resizable(true)
                .default_size(320.0)
                .max_size(480.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| self.panel(ui, frame));
                });
        }
        egui::CentralPanel::no_frame().show(ui, |ui| self.view_3d(ui));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sun_angles_round_trip() {
        for dir in [[0.42, 0.26, -0.87], [-0.3, 0.8, 0.2], [0.0, 0.9, 0.1]] {
            let (a, e) = sun_angles(dir);
            let back = glam::Vec3::from(sun_vector(a, e));
            let want = glam::Vec3::from(dir).normalize();
            assert!(back.abs_diff_eq(want, 1e-4), "{back} {want}");
        }
    }
}
