//! The egui window: a 3D view and a side panel of every parameter.

use crate::files::{self, Inbox};
use crate::orbit::Orbit;
use crate::presets;
use crate::view3d::{PendingShot, ViewResources, ViewStatus, WaterCallback, WaterInbox};
use egui::{Color32, RichText, Slider};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use water_core::params::range_of;
use water_core::{
    Aabb, ClipMode, DebugView, Frame, FresnelModel, OffscreenDetail, Scene, SpecularModel, WaterBody, WaterExtent,
    WaterParams, WaterShape,
};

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
    gpu_times: VecDeque<water_core::PassTimings>,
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
        let scene = options.scene.unwrap_or_else(water_core::builtin_scene);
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
            level_budget: water_core::DEFAULT_LEVEL_BUDGET,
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

    /// Where the ray through a point of the 3D view meets the water plane,
    /// if in front of the camera.
    pub fn water_point(&self, rect: egui::Rect, pos: egui::Pos2) -> Option<glam::Vec2> {
        self.water_hit(rect, pos).map(|(p, _)| p)
    }

    /// The same, and which body's water it is (`None`: the frame's own plane).
    pub fn water_hit(&self, rect: egui::Rect, pos: egui::Pos2) -> Option<(glam::Vec2, Option<usize>)> {
        let (near, dir) = self.view_ray(rect, pos);
        if dir.y.abs() < 1e-9 {
            return None;
        }
        let hit = |h: f32| Self::ray_hit(near, dir, h);
        if self.bodies.is_empty() {
            return hit(self.params.water_height).map(|(_, p)| (glam::Vec2::new(p.x, p.z), None));
        }
        // The nearest body whose water the ray meets.
        self.bodies
            .iter()
            .enumerate()
            .filter_map(|(i, b)| hit(b.level).filter(|(_, p)| b.contains(p.x, p.z)).map(|h| (i, h)))
            .min_by(|a, b| a.1.0.total_cmp(&b.1.0))
            .map(|(i, (_, p))| (glam::Vec2::new(p.x, p.z), Some(i)))
    }

    /// Where the ray from `near` along `dir` meets the plane `y = h` ahead:
    /// how far along it, and the point.
    fn ray_hit(near: glam::Vec3, dir: glam::Vec3, h: f32) -> Option<(f32, glam::Vec3)> {
        let t = (h - near.y) / dir.y;
        (t > 0.0 && t.is_finite()).then(|| (t, near + dir * t))
    }

    /// Where the ray through a point of the 3D view meets the plane `y = level`.
    fn point_at_level(&self, rect: egui::Rect, pos: egui::Pos2, level: f32) -> Option<glam::Vec2> {
        let (near, dir) = self.view_ray(rect, pos);
        Self::ray_hit(near, dir, level).map(|(_, p)| glam::Vec2::new(p.x, p.z))
    }

    /// The ray through a point of the 3D view: its start on the near plane
    /// and its direction to the far plane.
    fn view_ray(&self, rect: egui::Rect, pos: egui::Pos2) -> (glam::Vec3, glam::Vec3) {
        let camera = self.orbit.camera(&self.bounds);
        let m = camera.clip_from_world(rect.width() / rect.height().max(1.0)).inverse();
        let ndc_x = 2.0 * (pos.x - rect.min.x) / rect.width() - 1.0;
        let ndc_y = 1.0 - 2.0 * (pos.y - rect.min.y) / rect.height();
        let near = m.project_point3(glam::Vec3::new(ndc_x, ndc_y, 0.0));
        let far = m.project_point3(glam::Vec3::new(ndc_x, ndc_y, 1.0));
        (near, far - near)
    }

    /// The selected body's points that can be dragged: a circle's centre, a
    /// polygon's corners, a river's centre line, a rectangle's two corners.
    pub fn body_points(&self) -> Vec<glam::Vec2> {
        let Some(b) = self.bodies.get(self.selected_body) else {
            return Vec::new();
        };
        match &b.shape {
            WaterShape::Circle { center, .. } => vec![glam::Vec2::from(*center)],
            WaterShape::Polygon(p) => p.iter().map(|&p| glam::Vec2::from(p)).collect(),
            WaterShape::River(p) => p.iter().map(|p| glam::Vec2::from(p.position)).collect(),
            WaterShape::Rect(r) => vec![glam::Vec2::new(r[0], r[1]), glam::Vec2::new(r[2], r[3])],
            WaterShape::Horizon => Vec::new(),
        }
    }

    /// Moves point `i` of the selected body (as `body_points` numbers them)
    /// to `to`; a move that would make the body invalid (a polygon crossing
    /// itself) is not made. Sends the bodies when it is.
    pub fn move_body_point(&mut self, i: usize, to: glam::Vec2) -> bool {
        let Some(b) = self.bodies.get(self.selected_body) else {
            return false;
        };
        let mut moved = b.clone();
        match &mut moved.shape {
            WaterShape::Circle { center, .. } if i == 0 => *center = to.to_array(),
            WaterShape::Polygon(p) if i < p.len() => p[i] = to.to_array(),
            WaterShape::River(p) if i < p.len() => p[i].position = to.to_array(),
            WaterShape::Rect(r) if i < 2 => {
                r[2 * i] = to.x;
                r[2 * i + 1] = to.y;
            }
            _ => return false,
        }
        if moved.validate().is_err() {
            return false;
        }
        self.bodies[self.selected_body] = moved;
        // Only a list the renderer takes (every body valid) is sent.
        if self.bodies.iter().all(|b| b.validate().is_ok()) {
            self.send_bodies();
        }
        true
    }

    /// Where the selected body's points are drawn in the 3D view (points;
    /// NaN behind the camera), when they are being edited.
    pub fn handle_positions(&self) -> Vec<egui::Pos2> {
        let (Some(rect), true) = (self.view_rect, self.edit_points) else {
            return Vec::new();
        };
        let level = self.bodies.get(self.selected_body).map_or(0.0, |b| b.level);
        self.body_points()
            .iter()
            .map(|p| self.screen_point(rect, glam::Vec3::new(p.x, level, p.y)))
            .map(|p| p.unwrap_or(egui::pos2(f32::NAN, f32::NAN)))
            .collect()
    }

    /// Where a world point lands in the 3D view, if in front of the camera.
    fn screen_point(&self, rect: egui::Rect, p: glam::Vec3) -> Option<egui::Pos2> {
        let camera = self.orbit.camera(&self.bounds);
        let c = camera.clip_from_world(rect.width() / rect.height().max(1.0)) * p.extend(1.0);
        (c.w > 1e-6).then(|| {
            let ndc = c.truncate() / c.w;
            egui::pos2(
                rect.min.x + (ndc.x * 0.5 + 0.5) * rect.width(),
                rect.min.y + (0.5 - ndc.y * 0.5) * rect.height(),
            )
        })
    }

    /// Pushes the water at a point now (with the next frame): the body
    /// under it (the highest there), or the frame's own plane.
    pub fn push_water(&mut self, at: glam::Vec2) {
        self.push_water_on(at, None);
    }

    /// Pushes body `body`'s water (the one a click's ray met first) at a point.
    pub fn push_water_on(&mut self, at: glam::Vec2, body: Option<usize>) {
        let d = water_core::Disturbance {
            x: at.x,
            z: at.y,
            radius: self.push_radius,
            strength: self.push_strength,
            time_seconds: self.time as f32,
        };
        if let Ok(mut inbox) = self.inbox.lock() {
            inbox.pushes.push((body, d));
        }
        self.last_push = Some((at, self.time));
    }

    /// Drops a crate of the chosen size and density over a point of the water
    /// now: held a quarter of its size above the water there, then let go.
    pub fn drop_crate(&mut self, at: glam::Vec2, level: f32) {
        self.crates.push(crate::view3d::CrateDrop {
            at: glam::Vec3::new(at.x, level + 0.75 * self.crate_size, at.y),
            size: self.crate_size,
            density: self.crate_density,
            time: self.time as f32,
        });
        self.send_crates();
    }

    /// Takes every crate away with the next frame.
    pub fn remove_crates(&mut self) {
        self.crates.clear();
        self.send_crates();
    }

    fn send_crates(&self) {
        if let Ok(mut inbox) = self.inbox.lock() {
            inbox.crates = Some(self.crates.clone());
        }
    }

    /// Clears the pushes and the simulated water with the next frame.
    pub fn reset_water(&mut self) {
        if let Ok(mut inbox) = self.inbox.lock() {
            inbox.pushes.clear();
            inbox.reset = true;
        }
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

    /// Loads a scene file (OBJ, glTF or GLB); on failure the current scene stays and the error is shown.
    pub fn load_scene(&mut self, path: &Path, frame: &eframe::Frame) {
        let loaded = water_core::load_scene(path).map_err(|e| e.to_string());
        self.use_scene(&path.display().to_string(), loaded, frame);
    }

    /// Loads a scene from files given as bytes (dropped on the web page
    /// together: the scene and the files it refers to).
    pub fn load_scene_files(&mut self, files: &[(String, Vec<u8>)], frame: &eframe::Frame) {
        match files::scene_from_files(files) {
            Ok((name, scene)) => {
                self.scene_path = name.clone();
                self.use_scene(&name, Ok(scene), frame);
            }
            Err(e) => self.scene_error = Some(e),
        }
    }

    fn use_scene(&mut self, shown: &str, loaded: Result<Scene, String>, frame: &eframe::Frame) {
        let loaded = loaded.and_then(|scene| match frame.wgpu_render_state() {
            Some(rs) => water_core::internals::check_scene(&rs.device, &scene)
                .map(|_| scene)
                .map_err(|e| format!("{shown}: {e}")),
            None => Ok(scene),
        });
        match loaded {
            Ok(scene) => {
                self.scene_error = None;
                self.scene_warnings = scene.warnings.clone();
                self.scene_label = shown.to_string();
                self.bounds = scene.bounds;
                self.auto_extent = scene.auto_water_extent;
                self.defaults.water_height = scene.default_water_height();
                self.params.water_height = self.defaults.water_height;
                self.default_orbit = Orbit::from_camera(&scene.default_camera(self.orbit.fov_y_degrees));
                self.orbit = self.default_orbit;
                // Pushes on the old scene's water mean nothing on the new one;
                // a scene with bodies of its own has no other water.
                self.reset_water();
                self.set_bodies(scene.water_bodies.clone());
                if let Some(rs) = frame.wgpu_render_state()
                    && let Some(res) = rs.renderer.write().callback_resources.get_mut::<ViewResources>()
                {
                    res.set_scene(scene);
                }
            }
            Err(e) => self.scene_error = Some(e),
        }
    }

    /// Why the 3D view could not be set up, if it could not.
    pub fn setup_error(&self) -> Option<&str> {
        self.setup_error.as_deref()
    }

    /// The scene the 3D view shows, as the panel names it.
    pub fn scene_label(&self) -> &str {
        &self.scene_label
    }

    /// Uses a preset's parameters (a file's bytes); says what happened in the panel.
    pub fn load_preset_bytes(&mut self, name: &str, bytes: &[u8]) {
        self.message = Some(match files::preset_from_bytes(name, bytes) {
            Ok((p, bodies)) => {
                self.params = p;
                if let Some(bodies) = bodies {
                    self.set_bodies(bodies);
                }
                format!("loaded {name}")
            }
            Err(e) => format!("error: {e}"),
        });
    }

    /// Loads what arrived as bytes since the last frame: presets (`.json`),
    /// else a scene with the files it refers to.
    fn take_incoming(&mut self, frame: &eframe::Frame) {
        let batches = match self.incoming.lock() {
            Ok(mut inbox) => std::mem::take(&mut *inbox),
            Err(_) => Vec::new(),
        };
        for batch in batches {
            let mut scene_files = Vec::new();
            for (name, bytes) in batch.files {
                match bytes {
                    Err(e) => self.message = Some(format!("error: {name}: {e}")),
                    Ok(bytes) if files::is_preset(&name) => self.load_preset_bytes(&name, &bytes),
                    Ok(bytes) => scene_files.push((name, bytes)),
                }
            }
            if !scene_files.is_empty() {
                self.load_scene_files(&scene_files, frame);
            }
        }
    }

    /// Starts a screenshot of the 3D view (its pixel size) without waiting
    /// for the GPU; it is written (native) or downloaded (web) once back.
    pub fn start_screenshot(
        &mut self,
        path: PathBuf,
        ctx: &egui::Context,
        frame: &eframe::Frame,
    ) -> Result<(), String> {
        let shot = Self::with_view_target(frame, |rs, target| {
            Ok(PendingShot::start(&rs.device, &rs.queue, target, ctx.clone()))
        })?;
        self.pending_shot = Some((shot, path));
        Ok(())
    }

    /// Calls `f` with the render state and the 3D view's texture.
    fn with_view_target<R>(
        frame: &eframe::Frame,
        f: impl FnOnce(&egui_wgpu::RenderState, &wgpu::Texture) -> Result<R, String>,
    ) -> Result<R, String> {
        let rs = frame.wgpu_render_state().ok_or("no wgpu device")?;
        let renderer = rs.renderer.read();
        let res = renderer
            .callback_resources
            .get::<ViewResources>()
            .ok_or("the 3D view is not set up")?;
        f(rs, res.target())
    }

    /// Writes (or downloads) the screenshot once its pixels are back.
    fn finish_screenshot(&mut self, ctx: &egui::Context, frame: &eframe::Frame) {
        let (Some((shot, path)), Some(rs)) = (&self.pending_shot, frame.wgpu_render_state()) else {
            return;
        };
        let Some(image) = shot.take(&rs.device) else {
            ctx.request_repaint();
            return;
        };
        let path = path.clone();
        self.pending_shot = None;
        self.message = Some(match image.and_then(|img| Self::write_png(&img, &path)) {
            Ok(()) => format!("saved {}", path.display()),
            Err(e) => format!("error: screenshot: {e}"),
        });
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn write_png(image: &image::RgbaImage, path: &Path) -> Result<(), String> {
        image.save(path).map_err(|e| format!("{}: {e}", path.display()))
    }

    #[cfg(target_arch = "wasm32")]
    fn write_png(image: &image::RgbaImage, path: &Path) -> Result<(), String> {
        let mut png = std::io::Cursor::new(Vec::new());
        image
            .write_to(&mut png, image::ImageFormat::Png)
            .map_err(|e| e.to_string())?;
        crate::web::download(&path.display().to_string(), "image/png", png.get_ref())
    }

    /// Reads the 3D view back (its pixel size), waiting for the GPU, and writes a PNG (native only).
    pub fn save_screenshot(&self, path: &Path, frame: &eframe::Frame) -> Result<(), String> {
        let image = Self::with_view_target(frame, |rs, target| {
            water_core::read_texture(&rs.device, &rs.queue, target).map_err(|e| e.to_string())
        })?;
        image.save(path).map_err(|e| format!("{}: {e}", path.display()))
    }

    fn note_button(&mut self, label: &'static str, ui: &egui::Ui, response: &egui::Response) {
        if ui.is_rect_visible(response.rect) && ui.clip_rect().contains_rect(response.rect) {
            self.button_rects.push((label, response.rect));
        }
    }

    /// Save preset: the file at the preset path (native), or a download of that name (web).
    fn save_preset(&mut self) {
        let path = PathBuf::from(self.preset_path.trim());
        #[cfg(not(target_arch = "wasm32"))]
        let saved = presets::save(&path, &self.params, &self.bodies);
        #[cfg(target_arch = "wasm32")]
        let saved = presets::to_text(&self.params, &self.bodies).and_then(|text| {
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
            crate::web::download(
                name.as_deref().unwrap_or("water-preset.json"),
                "application/json",
                text.as_bytes(),
            )
        });
        self.message = Some(match saved {
            Ok(()) => format!("saved {}", path.display()),
            Err(e) => format!("error: {e}"),
        });
    }

    /// Load preset: the file at the preset path (native), or one picked in the browser's file dialog (web).
    fn load_preset(&mut self, ctx: &egui::Context) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let _ = ctx;
            let path = PathBuf::from(self.preset_path.trim());
            self.message = Some(match presets::load(&path) {
                Ok((p, bodies)) => {
                    self.params = p;
                    if let Some(bodies) = bodies {
                        self.set_bodies(bodies);
                    }
                    format!("loaded {}", path.display())
                }
                Err(e) => format!("error: {e}"),
            });
        }
        #[cfg(target_arch = "wasm32")]
        {
            self.message = Some(
                match crate::web::pick_files(".json,application/json", self.incoming.clone(), ctx.clone()) {
                    Ok(()) => "choose a preset file (.json)".into(),
                    Err(e) => format!("error: {e}"),
                },
            );
        }
    }

    fn slider(ui: &mut egui::Ui, value: &mut f32, field: &str, label: &str, unit: &str) {
        let (min, max) = range_of(field).unwrap_or((0.0, 1.0));
        let logarithmic = min > 0.0 && max / min > 100.0;
        ui.add(
            Slider::new(value, min..=max)
                .text(label)
                .suffix(unit)
                .logarithmic(logarithmic)
                .clamping(egui::SliderClamping::Always),
        );
    }

    fn color(ui: &mut egui::Ui, value: &mut [f32; 3], label: &str) {
        // Edit a copy: egui's picker round-trips the colour through HSV each
        // frame, which must not drift a value nobody touched.
        ui.horizontal(|ui| {
            let mut edited = *value;
            if ui.color_edit_button_rgb(&mut edited).changed() {
                *value = edited;
            }
            ui.label(label);
        });
    }

    /// A wrapped coloured line (long paths must not widen the panel).
    fn note(ui: &mut egui::Ui, color: Color32, text: String) {
        ui.add(egui::Label::new(RichText::new(text).color(color)).wrap_mode(egui::TextWrapMode::Wrap));
    }

    /// The bodies of water: a list to select from, add to and remove from,
    /// the selected body's level, outline and look.
    fn bodies_panel(&mut self, ui: &mut egui::Ui) {
        let status = self.status();
        let mut changed = false;
        egui::CollapsingHeader::new("Bodies of water")
            .default_open(false)
            .show(ui, |ui| {
                if self.bodies.is_empty() {
                    ui.label("None: the water is one plane at the water height.");
                }
                for i in 0..self.bodies.len() {
                    let b = &self.bodies[i];
                    let got = status
                        .bodies
                        .as_ref()
                        .and_then(|s| s.bodies.get(i))
                        .map_or(String::new(), |d| format!(" ({d:?})").to_lowercase());
                    let label = format!("{} at {:.2} m{got}", b.name, b.level);
                    if ui.selectable_label(i == self.selected_body, label).clicked() {
                        self.selected_body = i;
                    }
                }
                if let Some(s) = &status.bodies {
                    ui.label(format!(
                        "{} levels, {} offscreen pairs",
                        s.levels.len(),
                        s.offscreen_pairs
                    ));
                }
                let budget = ui
                    .add(egui::Slider::new(&mut self.level_budget, 1..=8).text("Levels with their own passes"))
                    .on_hover_text("Farther levels are drawn without a mirror pass");
                let occlusion = ui
                    .checkbox(&mut self.occlusion_culling, "Skip bodies hidden behind the scene")
                    .on_hover_text(
                        "Occlusion queries: a body whose box showed no pixel last frame runs no pass \
                         (it is drawn plain for a frame or two when it comes out)",
                    );
                if (budget.changed() || occlusion.changed())
                    && let Ok(mut inbox) = self.inbox.lock()
                {
                    inbox.pass_limits = Some((self.level_budget, self.occlusion_culling));
                }
                ui.horizontal(|ui| {
                    let target = self.orbit.target;
                    let size = (self.bounds.size().x.max(self.bounds.size().z) * 0.1).max(1.0);
                    if ui.button("Add pond").clicked() {
                        // The first body keeps the plane there was as a body of its own.
                        if self.bodies.is_empty() {
                            let plane = self.plane_as_body();
                            self.bodies.push(plane);
                        }
                        let n = self.bodies.len();
                        self.bodies.push(WaterBody::new(
                            &format!("pond {}", n + 1),
                            self.params.water_height,
                            WaterShape::Circle {
                                center: [target.x, target.z],
                                radius: size,
                            },
                        ));
                        self.selected_body = n;
                        changed = true;
                    }
                    if ui.button("Add lake").clicked() {
                        let n = self.bodies.len();
                        self.bodies
                            .push(WaterBody::horizon(&format!("lake {}", n + 1), self.params.water_height));
                        self.selected_body = n;
                        changed = true;
                    }
                    if ui.button("Remove body").clicked() && self.selected_body < self.bodies.len() {
                        self.bodies.remove(self.selected_body);
                        self.selected_body = self.selected_body.saturating_sub(1);
                        changed = true;
                    }
                });
                let (lo, hi) = (self.bounds.min.y - 1.0, self.bounds.max.y + 1.0);
                let frame_look = self.params;
                ui.checkbox(&mut self.edit_points, "Drag the points in the 3D view");
                if let Some(b) = self.bodies.get_mut(self.selected_body) {
                    ui.label(format!("Selected: {}", b.name));
                    changed |= ui
                        .add(
                            Slider::new(&mut b.level, lo..=hi)
                                .clamping(egui::SliderClamping::Edits)
                                .text("Body level")
                                .suffix(" m"),
                        )
                        .changed();
                    match &mut b.shape {
                        WaterShape::Circle { center, radius } => {
                            changed |= ui
                                .add(egui::DragValue::new(&mut center[0]).prefix("centre x ").speed(0.5))
                                .changed();
                            changed |= ui
                                .add(egui::DragValue::new(&mut center[1]).prefix("centre z ").speed(0.5))
                                .changed();
                            changed |= ui
                                .add(
                                    Slider::new(radius, 0.5..=500.0)
                                        .clamping(egui::SliderClamping::Edits)
                                        .logarithmic(true)
                                        .text("Body radius")
                                        .suffix(" m"),
                                )
                                .changed();
                        }
                        WaterShape::Rect(r) => {
                            for (i, name) in ["min x", "min z", "max x", "max z"].iter().enumerate() {
                                changed |= ui
                                    .add(egui::DragValue::new(&mut r[i]).prefix(format!("{name} ")).speed(0.5))
                                    .changed();
                            }
                            r[2] = r[2].max(r[0] + 0.01);
                            r[3] = r[3].max(r[1] + 0.01);
                        }
                        WaterShape::Horizon => {
                            ui.label("Open water to the horizon");
                        }
                        WaterShape::Polygon(p) => {
                            ui.label(format!("A polygon of {} points (edit it in the JSON file)", p.len()));
                        }
                        WaterShape::River(p) => {
                            ui.label(format!("A river of {} points", p.len()));
                            for (i, point) in p.iter_mut().enumerate() {
                                changed |= ui
                                    .add(
                                        Slider::new(&mut point.width, 0.1..=200.0)
                                            .clamping(egui::SliderClamping::Edits)
                                            .logarithmic(true)
                                            .text(format!("width {i}"))
                                            .suffix(" m"),
                                    )
                                    .changed();
                                changed |= ui
                                    .add(
                                        Slider::new(&mut point.speed, 0.0..=10.0)
                                            .clamping(egui::SliderClamping::Edits)
                                            .text(format!("speed {i}"))
                                            .suffix(" m/s"),
                                    )
                                    .changed();
                            }
                        }
                    }
                    let mut own = b.look.is_some();
                    if ui.checkbox(&mut own, "Own look").changed() {
                        b.look = own.then_some(frame_look);
                        changed = true;
                    }
                    if let Some(look) = &mut b.look {
                        let before = *look;
                        Self::color(ui, &mut look.water_tint, "Body tint");
                        Self::slider(ui, &mut look.tint_strength, "tint_strength", "Body tint strength", "");
                        Self::color(ui, &mut look.deep_color, "Body deep colour");
                        Self::slider(ui, &mut look.fresnel_power, "fresnel_power", "Body Fresnel power r", "");
                        Self::slider(
                            ui,
                            &mut look.distortion_strength,
                            "distortion_strength",
                            "Body distortion",
                            "",
                        );
                        changed |= *look != before;
                    }
                }
                // (On a page the bodies travel in the preset, downloaded and picked.)
                #[cfg(not(target_arch = "wasm32"))]
                ui.horizontal(|ui| {
                    let label = ui.label("Bodies file:");
                    ui.add(egui::TextEdit::singleline(&mut self.bodies_path).desired_width(150.0))
                        .labelled_by(label.id);
                    if ui.button("Save bodies").clicked() {
                        self.message = Some(self.save_bodies());
                    }
                    if ui.button("Load bodies").clicked() {
                        match self.read_bodies() {
                            Ok(bodies) => {
                                self.message =
                                    Some(format!("loaded {} bodies from {}", bodies.len(), self.bodies_path));
                                self.bodies = bodies;
                                changed = true;
                            }
                            Err(e) => self.message = Some(e),
                        }
                    }
                });
            });
        if changed {
            self.selected_body = self.selected_body.min(self.bodies.len().saturating_sub(1));
            // A body being edited may be briefly invalid (a radius dragged
            // to 0 is clamped by the slider, a polygon is not edited here):
            // only valid lists reach the renderer.
            if self.bodies.iter().all(|b| b.validate().is_ok()) {
                self.send_bodies();
            }
        }
    }

    /// The frame's own plane as a body: its level, its extent.
    fn plane_as_body(&self) -> WaterBody {
        let b = self.bounds;
        let margin = b.size().max_element() * 0.05;
        let scene_rect = [b.min.x - margin, b.min.z - margin, b.max.x + margin, b.max.z + margin];
        let extent = match self.params.water_extent {
            WaterExtent::Auto => self.auto_extent,
            e => e,
        };
        let shape = match extent {
            WaterExtent::Rect(r) => WaterShape::Rect(r),
            WaterExtent::Scene if !b.is_empty() => WaterShape::Rect(scene_rect),
            _ => WaterShape::Horizon,
        };
        WaterBody::new("lake", self.params.water_height, shape)
    }

    /// The bodies as the JSON that `render --water` reads.
    pub fn bodies_json(&self) -> String {
        serde_json::to_string_pretty(&self.bodies).unwrap_or_default() + "\n"
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn save_bodies(&self) -> String {
        let path = std::path::PathBuf::from(&self.bodies_path);
        match std::fs::write(&path, self.bodies_json()) {
            Ok(()) => format!("saved {} bodies to {}", self.bodies.len(), path.display()),
            Err(e) => format!("{}: {e}", path.display()),
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn read_bodies(&self) -> Result<Vec<WaterBody>, String> {
        let text = std::fs::read_to_string(&self.bodies_path).map_err(|e| format!("{}: {e}", self.bodies_path))?;
        water_core::bodies_from_json(&text, &self.params, &self.bodies_path).map_err(|e| e.to_string())
    }

    fn panel(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        let status = self.status();
        ui.heading("Water");
        ui.label(self.backend_line());
        if let Some(e) = &self.setup_error {
            ui.colored_label(Color32::RED, e);
        }
        egui::CollapsingHeader::new("Water").default_open(true).show(ui, |ui| {
            let h = &mut self.params.water_height;
            let (lo, hi) = (self.bounds.min.y.min(*h) - 1.0, self.bounds.max.y.max(*h) + 1.0);
            ui.add(Slider::new(h, lo..=hi).text("Water height").suffix(" m"));
            Self::color(ui, &mut self.params.water_tint, "Water tint");
            Self::slider(ui, &mut self.params.tint_strength, "tint_strength", "Tint strength", "");
            Self::slider(ui, &mut self.params.haze_density, "haze_density", "Haze density", " /m");
            let p = &mut self.params;
            Self::slider(ui, &mut p.shore_softness, "shore_softness", "Shore softness", " m");
            for (i, channel) in ["red", "green", "blue"].iter().enumerate() {
                let label = format!("Absorption {channel}");
                Self::slider(ui, &mut p.absorption[i], "absorption", &label, " /m");
            }
            Self::color(ui, &mut p.deep_color, "Deep colour");
            Self::slider(ui, &mut p.caustic_strength, "caustic_strength", "Caustic strength", "");
            Self::slider(ui, &mut p.underwater_fog, "underwater_fog", "Underwater fog", " /m");
        });
        egui::CollapsingHeader::new("Waves").default_open(true).show(ui, |ui| {
            let p = &mut self.params;
            Self::slider(ui, &mut p.wave_amplitude, "wave_amplitude", "Wave amplitude", " m");
            Self::slider(ui, &mut p.wave_length, "wave_length", "Wave length", " m");
            Self::slider(ui, &mut p.wave_steepness, "wave_steepness", "Wave steepness", "");
        });
        egui::CollapsingHeader::new("Foam").default_open(false).show(ui, |ui| {
            let p = &mut self.params;
            Self::slider(ui, &mut p.foam_strength, "foam_strength", "Foam strength", "");
            Self::slider(
                ui,
                &mut p.foam_threshold,
                "foam_threshold",
                "Foaming crest height",
                " m",
            );
            Self::slider(ui, &mut p.foam_decay, "foam_decay", "Foam decay (to a tenth)", " s");
            Self::slider(ui, &mut p.foam_fold, "foam_fold", "Wave fold foam below", "");
            Self::slider(ui, &mut p.foam_shore, "foam_shore", "Shore foam depth", " m");
        });
        egui::CollapsingHeader::new("Floating crates")
            .default_open(false)
            .show(ui, |ui| {
                ui.checkbox(&mut self.drop_crates, "Clicks drop crates");
                ui.add(
                    Slider::new(&mut self.crate_size, 0.2..=5.0)
                        .text("Crate size")
                        .suffix(" m"),
                );
                ui.add(Slider::new(&mut self.crate_density, 0.05..=2.0).text("Crate density (water: 1)"));
                ui.horizontal(|ui| {
                    ui.label(format!("{} floating", status.crates));
                    if ui.button("Remove crates").clicked() {
                        self.remove_crates();
                    }
                });
                let floats = ui
                    .checkbox(&mut self.float_model, "The model floats")
                    .on_hover_text(
                        "The scene as a whole rides the water, as a box of its bounds as dense as the share of its height under the water (a loaded model: the Duck)",
                    );
                if floats.changed()
                    && let Ok(mut inbox) = self.inbox.lock()
                {
                    inbox.float_model = Some(self.float_model);
                }
            });
        egui::CollapsingHeader::new("Simulation")
            .default_open(true)
            .show(ui, |ui| {
                ui.add(
                    egui::Label::new(
                        RichText::new(
                            "Left-drag on the water pushes it; right-drag orbits (or left-drag off the water); middle- or shift-drag pans.",
                        )
                        .small(),
                    )
                    .wrap_mode(egui::TextWrapMode::Wrap),
                );
                if !status.simulation_available {
                    Self::note(
                        ui,
                        Color32::YELLOW,
                        "The wave simulation needs compute shaders, which this device lacks (WebGL2): the water does not move when pushed.".into(),
                    );
                }
                let p = &mut self.params;
                Self::slider(ui, &mut p.sim_wave_speed, "sim_wave_speed", "Simulated wave speed", " m/s");
                Self::slider(ui, &mut p.sim_damping, "sim_damping", "Simulation damping", " /s");
                ui.add(Slider::new(&mut p.sim_resolution, 64..=1024).text("Simulation cells").suffix(" per side"));
                ui.checkbox(&mut p.sim_shallow_water, "Shallow water slows waves");
                Self::slider(ui, &mut p.rain_rate, "rain_rate", "Rain", " drops/s/m²");
                ui.horizontal(|ui| {
                    ui.add(egui::DragValue::new(&mut p.rain_seed).prefix("rain seed "));
                });
                ui.add(Slider::new(&mut self.push_radius, 0.2..=10.0).text("Push radius").suffix(" m"));
                ui.add(Slider::new(&mut self.push_strength, -2.0..=2.0).text("Push strength").suffix(" m"));
                if ui.button("Reset water").clicked() {
                    self.reset_water();
                }
            });
        egui::CollapsingHeader::new("Ripples")
            .default_open(true)
            .show(ui, |ui| {
                let p = &mut self.params;
                Self::slider(
                    ui,
                    &mut p.distortion_strength,
                    "distortion_strength",
                    "Distortion strength",
                    " uv",
                );
                Self::slider(ui, &mut p.wave_speed, "wave_speed", "Wave speed", " /s");
                Self::slider(ui, &mut p.dudv_tiling, "dudv_tiling", "DU/DV tiling", " /m");
                Self::slider(ui, &mut p.normal_flatness, "normal_flatness", "Normal flatness", "");
                Self::slider(
                    ui,
                    &mut p.normal_map_strength,
                    "normal_map_strength",
                    "Normal map strength",
                    "",
                );
                Self::slider(ui, &mut p.edge_fade, "edge_fade", "Edge fade", " uv");
                ui.checkbox(&mut p.foreground_rejection, "Foreground rejection");
            });
        egui::CollapsingHeader::new("Fresnel and specular")
            .default_open(true)
            .show(ui, |ui| {
                let p = &mut self.params;
                Self::slider(ui, &mut p.fresnel_power, "fresnel_power", "Fresnel power", " (r)");
                Self::slider(
                    ui,
                    &mut p.specular_strength,
                    "specular_strength",
                    "Specular strength",
                    "",
                );
                Self::slider(
                    ui,
                    &mut p.specular_shininess,
                    "specular_shininess",
                    "Specular shininess",
                    "",
                );
                egui::ComboBox::from_label("Fresnel model")
                    .selected_text(match p.fresnel_model {
                        FresnelModel::Power => "(N·V)^r",
                        FresnelModel::Schlick => "Schlick",
                    })
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut p.fresnel_model, FresnelModel::Power, "(N·V)^r");
                        ui.selectable_value(&mut p.fresnel_model, FresnelModel::Schlick, "Schlick");
                    });
                egui::ComboBox::from_label("Specular model")
                    .selected_text(match p.specular_model {
                        SpecularModel::Phong => "Phong",
                        SpecularModel::Blinn => "Blinn-Phong",
                    })
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut p.specular_model, SpecularModel::Phong, "Phong");
                        ui.selectable_value(&mut p.specular_model, SpecularModel::Blinn, "Blinn-Phong");
                    });
            });
        egui::CollapsingHeader::new("Sun").default_open(true).show(ui, |ui| {
            let (mut az, mut el) = sun_angles(self.params.sun_direction);
            let a = ui.add(Slider::new(&mut az, -180.0..=180.0).text("Sun azimuth").suffix("°"));
            let e = ui.add(Slider::new(&mut el, -10.0..=90.0).text("Sun elevation").suffix("°"));
            if a.changed() || e.changed() {
                self.params.sun_direction = sun_vector(az, el);
            }
            Self::color(ui, &mut self.params.sun_color, "Sun colour");
        });
        egui::CollapsingHeader::new("Quality")
            .default_open(true)
            .show(ui, |ui| {
                let p = &mut self.params;
                Self::slider(ui, &mut p.reflection_scale, "reflection_scale", "Reflection scale", "×");
                Self::slider(ui, &mut p.refraction_scale, "refraction_scale", "Refraction scale", "×");
                Self::slider(ui, &mut p.clip_offset, "clip_offset", "Clip offset", " m");
                let auto_pick = if status.hardware_clip_available {
                    "hardware"
                } else {
                    "discard"
                };
                egui::ComboBox::from_label("Clip mode")
                    .selected_text(match p.clip_mode {
                        ClipMode::Auto => format!("auto ({auto_pick})"),
                        m => m.name().to_string(),
                    })
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut p.clip_mode, ClipMode::Auto, format!("auto ({auto_pick})"));
                        ui.add_enabled_ui(status.hardware_clip_available, |ui| {
                            ui.selectable_value(&mut p.clip_mode, ClipMode::Hardware, "hardware");
                        });
                        ui.selectable_value(&mut p.clip_mode, ClipMode::Discard, "discard");
                        ui.selectable_value(&mut p.clip_mode, ClipMode::Oblique, "oblique");
                    });
                egui::ComboBox::from_label("Offscreen detail")
                    .selected_text(p.offscreen_detail.label())
                    .show_ui(ui, |ui| {
                        for (name, d) in OffscreenDetail::PRESETS {
                            ui.selectable_value(&mut p.offscreen_detail, d, name);
                        }
                    })
                    .response
                    .on_hover_text("Mesh detail of the reflection and refraction passes: the largest error their coarser mesh may make");
                Self::slider(
                    ui,
                    &mut p.offscreen_detail.error_texels,
                    "offscreen_detail",
                    "Offscreen LOD error",
                    " texels",
                );
                Self::slider(ui, &mut p.main_detail, "main_detail", "Main pass LOD error", " px");
                let extent_label = |e: WaterExtent| match e {
                    WaterExtent::Auto => "auto (the scene's choice)".to_string(),
                    WaterExtent::Scene => "the scene's bounds".to_string(),
                    WaterExtent::Horizon => "to the horizon".to_string(),
                    WaterExtent::Rect(r) => format!("rectangle {:.0},{:.0} .. {:.0},{:.0}", r[0], r[1], r[2], r[3]),
                };
                egui::ComboBox::from_label("Water extent")
                    .selected_text(extent_label(p.water_extent))
                    .show_ui(ui, |ui| {
                        for e in [WaterExtent::Auto, WaterExtent::Scene, WaterExtent::Horizon] {
                            ui.selectable_value(&mut p.water_extent, e, extent_label(e));
                        }
                        let b = self.bounds;
                        let rect = WaterExtent::Rect([b.min.x, b.min.z, b.max.x, b.max.z]);
                        if ui
                            .selectable_label(matches!(p.water_extent, WaterExtent::Rect(_)), "rectangle (edit below)")
                            .clicked()
                            && !matches!(p.water_extent, WaterExtent::Rect(_))
                        {
                            p.water_extent = rect;
                        }
                    });
                if let WaterExtent::Rect(r) = &mut p.water_extent {
                    for (i, name) in ["min x", "min z", "max x", "max z"].iter().enumerate() {
                        ui.add(egui::DragValue::new(&mut r[i]).prefix(format!("{name} ")).suffix(" m").speed(0.5));
                    }
                    // Keep the rectangle valid while it is dragged.
                    r[2] = r[2].max(r[0] + 0.01);
                    r[3] = r[3].max(r[1] + 0.01);
                }
            });
        self.bodies_panel(ui);
        ui.horizontal(|ui| {
            if ui.button("Reset to defaults").clicked() {
                self.params = self.defaults;
            }
            if ui.button("Paper's look").clicked() {
                self.params = WaterParams {
                    water_height: self.params.water_height,
                    ..WaterParams::paper()
                };
            }
        });

        ui.separator();
        ui.horizontal(|ui| {
            if ui.button(if self.playing { "Pause" } else { "Play" }).clicked() {
                self.playing = !self.playing;
            }
            ui.label(format!("t = {:.2} s", self.time));
        });
        ui.add(Slider::new(&mut self.speed, 0.0..=4.0).text("Speed").suffix("×"));
        egui::ComboBox::from_label("View")
            .selected_text(self.view.name())
            .show_ui(ui, |ui| {
                for v in DebugView::ALL {
                    ui.selectable_value(&mut self.view, v, v.name());
                }
            });
        if ui.button("Reset camera").clicked() {
            self.orbit = self.default_orbit;
        }

        ui.separator();
        ui.label(format!("Scene: {}", self.scene_label));
        ui.horizontal(|ui| {
            let label = ui.label("Scene path");
            ui.add(egui::TextEdit::singleline(&mut self.scene_path).hint_text("path/to/scene.obj, .gltf or .glb"))
                .labelled_by(label.id);
            if ui.button("Load scene").clicked() {
                let path = PathBuf::from(self.scene_path.trim());
                self.load_scene(&path, frame);
            }
        });
        if let Some(e) = &self.scene_error {
            Self::note(ui, Color32::from_rgb(255, 110, 110), format!("error: {e}"));
        }
        for w in &self.scene_warnings {
            Self::note(ui, Color32::YELLOW, format!("warning: {w}"));
        }

        ui.separator();
        ui.horizontal(|ui| {
            let label = ui.label("Preset");
            ui.add(egui::TextEdit::singleline(&mut self.preset_path).desired_width(150.0))
                .labelled_by(label.id);
            let save = ui.button("Save preset");
            self.note_button("Save preset", ui, &save);
            if save.clicked() {
                self.save_preset();
            }
            let load = ui.button("Load preset");
            self.note_button("Load preset", ui, &load);
            if load.clicked() {
                self.load_preset(ui.ctx());
            }
        });
        let shot = ui.button("Screenshot");
        self.note_button("Screenshot", ui, &shot);
        if shot.clicked() {
            let secs = web_time::SystemTime::now()
                .duration_since(web_time::UNIX_EPOCH)
                .map(|d| d.as_secs())
                .unwrap_or(0);
            let path = PathBuf::from(format!("water-{secs}-t{:.2}.png", self.time));
            self.message = Some(match self.start_screenshot(path, ui.ctx(), frame) {
                Ok(()) => "taking a screenshot...".into(),
                Err(e) => format!("error: {e}"),
            });
        }
        if let Some(m) = &self.message {
            Self::note(ui, ui.visuals().text_color(), m.clone());
        }

        ui.separator();
        ui.label(RichText::new(&self.adapter).small());
        let mean = if self.frame_times.is_empty() {
            0.0
        } else {
            self.frame_times.iter().sum::<f32>() / self.frame_times.len() as f32
        };
        ui.label(format!(
            "frame {:.1} ms (CPU), prepare + encode {:.2} ms, {}x{}",
            mean * 1000.0,
            status.encode_ms,
            status.size.0,
            status.size.1
        ));
        if let Some(g) = status.gpu {
            if self.gpu_times.len() == 60 {
                self.gpu_times.pop_front();
            }
            self.gpu_times.push_back(g);
        }
        if self.gpu_times.is_empty() {
            ui.label("GPU time per pass: not available on this adapter");
        } else {
            let n = self.gpu_times.len() as f32;
            let avg = |f: fn(&water_core::PassTimings) -> Option<f32>| {
                let v: Vec<f32> = self.gpu_times.iter().filter_map(f).collect();
                if v.is_empty() {
                    "-".to_string()
                } else {
                    format!("{:.2}", v.iter().sum::<f32>() / v.len() as f32)
                }
            };
            ui.label(format!(
                "GPU ms (mean of {n}): reflection {}, refraction {}, scene {}, water {}, simulation {}",
                avg(|t| t.reflection_ms),
                avg(|t| t.refraction_ms),
                avg(|t| t.scene_ms),
                avg(|t| t.water_ms),
                avg(|t| t.simulation_ms),
            ));
        }
        if let Some(st) = status.stats {
            let passes = [st.reflection, st.refraction, st.water, st.scene];
            let draws: u32 = passes.iter().map(|p| p.draws).sum();
            let triangles = |p: water_core::PassStats| format!("{}k", p.triangles.div_ceil(1000));
            ui.label(format!(
                "{draws} draw calls; triangles: reflection {}, refraction {}, scene {}",
                triangles(st.reflection),
                triangles(st.refraction),
                triangles(st.scene),
            ));
        }
        let behind = if status.sim_behind_s > 0.0 {
            format!(", catching up ({:.1} s behind)", status.sim_behind_s)
        } else {
            String::new()
        };
        ui.label(format!(
            "simulation: {} pushes, {} steps last frame{behind}",
            status.pushes, status.sim_steps
        ));
        if let Some(e) = &status.error {
            Self::note(ui, Color32::from_rgb(255, 110, 110), format!("render error: {e}"));
        }
    }

    fn view_3d(&mut self, ui: &mut egui::Ui) {
        let mut rect = ui.available_rect_before_wrap();
        if let Some((w, h)) = self.view_size {
            let ppp = ui.ctx().pixels_per_point();
            rect = egui::Rect::from_min_size(rect.min, egui::vec2(w as f32 / ppp, h as f32 / ppp)).intersect(rect);
        }
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let shift = ui.input(|i| i.modifiers.shift);
        let delta = response.drag_delta();
        let pointer = response.interact_pointer_pos();
        let primary_down = ui.input(|i| i.pointer.primary_down());
        // The selected body's points, when they are being edited: a press
        // near one drags it over the body's level.
        self.view_rect = Some(rect);
        let handles = self.handle_positions();
        if ui.input(|i| i.pointer.primary_pressed())
            && let Some(p) = pointer
        {
            self.dragging_point = handles.iter().position(|h| h.distance(p) < 8.0);
        }
        if !primary_down {
            self.dragging_point = None;
        }
        if let (Some(i), Some(p)) = (self.dragging_point, pointer) {
            let level = self.bodies.get(self.selected_body).map_or(0.0, |b| b.level);
            if let Some(to) = self.point_at_level(rect, p, level) {
                self.move_body_point(i, to);
            }
        }
        let painter = ui.painter_at(rect);
        // A press on the water pushes it, and so does every step of a drag
        // that started there; a drag started elsewhere orbits.
        if self.dragging_point.is_some() {
            self.pushing = false;
        } else if response.is_pointer_button_down_on() && primary_down && !shift {
            let on_water = pointer.and_then(|p| self.water_hit(rect, p));
            if ui.input(|i| i.pointer.primary_pressed()) {
                self.pushing = on_water.is_some() && !self.drop_crates;
                self.last_push = None;
                if self.drop_crates
                    && let Some((at, body)) = on_water
                {
                    let level = body
                        .and_then(|i| self.bodies.get(i))
                        .map_or(self.params.water_height, |b| b.level);
                    self.drop_crate(at, level);
                }
            }
            if self.pushing
                && let Some((at, body)) = on_water
            {
                let far_enough = self
                    .last_push
                    .is_none_or(|(last, t)| last.distance(at) > self.push_radius * 0.5 || self.time - t > 0.1);
                if far_enough {
                    self.push_water_on(at, body);
                }
            }
        } else if !primary_down {
            self.pushing = false;
        }
        if self.dragging_point.is_some() {
            // The drag moves a body's point, not the camera.
        } else if response.dragged_by(egui::PointerButton::Primary) && !shift && !self.pushing
            || response.dragged_by(egui::PointerButton::Secondary) && !shift
        {
            self.orbit.rotate(delta.x, delta.y);
        } else if response.dragged_by(egui::PointerButton::Middle) || (response.dragged() && shift) {
            self.orbit.pan(delta.x, delta.y, rect.height());
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.orbit.zoom(scroll);
            }
        }
        let ppp = ui.ctx().pixels_per_point();
        let size = (
            (rect.width() * ppp).round() as u32,
            (rect.height() * ppp).round() as u32,
        );
        // Minimised or squeezed to nothing: draw nothing this frame.
        if size.0 == 0 || size.1 == 0 || self.setup_error.is_some() {
            return;
        }
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(
            rect,
            WaterCallback {
                frame: self.frame(),
                size,
            },
        ));
        for (k, h) in handles.iter().enumerate().filter(|(_, h)| h.x.is_finite()) {
            let fill = if self.dragging_point == Some(k) {
                Color32::YELLOW
            } else {
                Color32::WHITE
            };
            painter.circle(*h, 5.0, fill, egui::Stroke::new(1.5, Color32::BLACK));
        }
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
                if files::is_preset(&path.display().to_string()) {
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
