//! The page: eframe's web runner with water-viewer's app, and the signals a
//! test reads on `document.body.dataset`.

use crate::query::{PageOptions, parse};
use std::sync::atomic::{AtomicBool, Ordering};
use wasm_bindgen::prelude::*;
use water_viewer::app::{ViewerOptions, WaterApp};

fn body() -> Option<web_sys::HtmlElement> {
    web_sys::window()?.document()?.body()
}

/// Sets `document.body.dataset[key]` (`data-<key>` on `<body>`).
fn publish(key: &str, value: &str) {
    if let Some(body) = body() {
        let _ = body.dataset().set(key, value);
    }
}

static FAILED: AtomicBool = AtomicBool::new(false);

/// `ready = "error"` with the message in `dataset.error`; the first failure wins.
fn publish_error(message: &str) {
    log::error!("{message}");
    if !FAILED.swap(true, Ordering::Relaxed) {
        publish("error", message);
        publish("ready", "error");
    }
}

fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map(|p| p.now())
        .unwrap_or(0.0)
}

/// water-viewer's device (the adapter's limits, CLIP_DISTANCES and
/// TIMESTAMP_QUERY where it has them) on the backends the page allows.
/// eframe asks `navigator.gpu` for an adapter first and drops WebGPU when
/// there is none, so `auto` is WebGPU, else WebGL2.
fn wgpu_options(page: &PageOptions) -> egui_wgpu::WgpuConfiguration {
    let mut setup = water_viewer::window::wgpu_setup(false);
    if let egui_wgpu::WgpuSetup::CreateNew(create) = &mut setup {
        create.instance_descriptor.backends = page.backend.backends();
    }
    egui_wgpu::WgpuConfiguration {
        wgpu_setup: setup,
        ..Default::default()
    }
}

/// The app and what the page has been told so far.
struct WebApp {
    inner: WaterApp,
    page: PageOptions,
    ready: bool,
    /// Whether GPU timings are expected (the adapter has timestamps) and not yet seen.
    waiting_for_timings: bool,
    adapter: serde_json::Value,
    published: std::collections::HashMap<&'static str, String>,
    /// Frames still to draw after something the page shows changed (a
    /// paused view repaints only when asked).
    repaint_for: u32,
}

impl WebApp {
    /// Publishes a value when it changed since it was last published.
    fn tell(&mut self, key: &'static str, value: String) {
        if self.published.get(key) != Some(&value) {
            publish(key, &value);
            self.published.insert(key, value);
            if key != "frames" {
                self.repaint_for = 3;
            }
        }
    }

    fn report(&self) -> serde_json::Value {
        let status = self.inner.status();
        serde_json::json!({
            "adapter": self.adapter,
            "frames": status.frames,
            "view_size": [status.size.0, status.size.1],
            "active_clip": status.active_clip.map(|c| c.name()),
            "hardware_clip_available": status.hardware_clip_available,
            "simulation_available": status.simulation_available,
            "encode_ms": status.encode_ms,
            "error": status.error,
            "ready_ms": now_ms(),
        })
    }
}

impl eframe::App for WebApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.inner.ui(ui, frame);
        let status = self.inner.status();
        if !self.ready {
            if let Some(e) = self.inner.setup_error() {
                self.ready = true;
                publish_error(&format!("setup: {e}"));
            } else if let Some(e) = &status.error {
                self.ready = true;
                publish_error(&format!("render error: {e}"));
            } else if status.frames >= self.page.frames {
                self.ready = true;
                let report = self.report();
                log::info!("ready: {report}");
                publish("report", &report.to_string());
                publish("ready", "1");
            }
        }
        if status.gpu.is_some() {
            self.waiting_for_timings = false;
        }
        // A paused view repaints only when asked: keep drawing until the
        // page is ready, until the first GPU timings came back, and for a few
        // frames after anything the page shows changed (a dropped scene).
        let timings = self.waiting_for_timings && status.frames < self.page.frames + 300;
        if !self.ready || timings || self.repaint_for > 0 {
            self.repaint_for = self.repaint_for.saturating_sub(1);
            ui.ctx().request_repaint();
        }
        self.tell("frames", status.frames.to_string());
        self.tell("backend", self.inner.backend_line());
        self.tell("scene", self.inner.scene_label().to_string());
        self.tell("sceneError", self.inner.scene_error.clone().unwrap_or_default());
        self.tell("message", self.inner.message.clone().unwrap_or_default());
        self.tell("pushes", status.pushes.to_string());
        self.tell("simSteps", status.sim_steps.to_string());
        self.tell("simulation", status.simulation_available.to_string());
        self.tell("fresnelPower", self.inner.params.fresnel_power.to_string());
        if let Some(g) = status.gpu {
            let ms = |v: Option<f32>| v.map_or(serde_json::Value::Null, |v| serde_json::json!(v));
            let timings = serde_json::json!({
                "reflection": ms(g.reflection_ms),
                "refraction": ms(g.refraction_ms),
                "main": ms(g.main_ms),
                "water": ms(g.water_ms),
                "simulation": ms(g.simulation_ms),
            });
            self.tell("gpu", timings.to_string());
        }
        let buttons: serde_json::Map<String, serde_json::Value> = self
            .inner
            .button_rects
            .iter()
            .map(|(label, r)| {
                (
                    (*label).to_string(),
                    serde_json::json!([r.min.x, r.min.y, r.width(), r.height()]),
                )
            })
            .collect();
        self.tell("buttons", serde_json::Value::Object(buttons).to_string());
    }
}

/// The page's handle on the app (`web/index.html` makes one and starts it).
#[wasm_bindgen]
pub struct WebHandle {
    runner: eframe::WebRunner,
}

#[wasm_bindgen]
impl WebHandle {
    #[wasm_bindgen(constructor)]
    #[allow(clippy::new_without_default)]
    pub fn new() -> Self {
        eframe::WebLogger::init(log::LevelFilter::Info).ok();
        // Installed before WebRunner::new(), whose hook logs the panic with
        // `console.error` and then calls this one.
        std::panic::set_hook(Box::new(|info| publish_error(&format!("panic: {info}"))));
        Self {
            runner: eframe::WebRunner::new(),
        }
    }

    /// Starts the app on `canvas` with the page's URL parameters.
    pub async fn start(&self, canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
        let search = web_sys::window()
            .and_then(|w| w.location().search().ok())
            .unwrap_or_default();
        let page = match parse(&search) {
            Ok(p) => p,
            Err(e) => {
                publish_error(&e);
                return Err(JsValue::from_str(&e));
            }
        };
        // With `ui=0` the canvas is the 3D view: `size` physical pixels.
        if let (false, Some((w, h))) = (page.ui, page.size) {
            let dpr = web_sys::window().map(|w| w.device_pixel_ratio()).unwrap_or(1.0);
            canvas
                .style()
                .set_property("width", &format!("{}px", f64::from(w) / dpr))?;
            canvas
                .style()
                .set_property("height", &format!("{}px", f64::from(h) / dpr))?;
        }
        let web_options = eframe::WebOptions {
            renderer: eframe::Renderer::Wgpu,
            wgpu_options: wgpu_options(&page),
            ..Default::default()
        };
        let result = self
            .runner
            .start(
                canvas,
                web_options,
                Box::new(move |cc| {
                    let adapter = cc.wgpu_render_state.as_ref().map(|rs| {
                        let info = rs.adapter.get_info();
                        let f = rs.device.features();
                        let limits = rs.device.limits();
                        serde_json::json!({
                            "name": info.name,
                            "backend": format!("{:?}", info.backend),
                            "driver_info": info.driver_info,
                            "device_type": format!("{:?}", info.device_type),
                            "clip_distances": f.contains(wgpu::Features::CLIP_DISTANCES),
                            "timestamp_query": f.contains(wgpu::Features::TIMESTAMP_QUERY),
                            "max_texture_dimension_2d": limits.max_texture_dimension_2d,
                            "max_bind_groups": limits.max_bind_groups,
                            "max_compute_workgroups_per_dimension": limits.max_compute_workgroups_per_dimension,
                            "target_format": format!("{:?}", rs.target_format),
                        })
                    });
                    let scene = water_core::scene::builtin_scene();
                    let args = water_viewer::cli::SceneArgs {
                        eye: page.eye,
                        target: page.target,
                        ..Default::default()
                    };
                    let camera = water_viewer::setup::camera(&args, &scene).map_err(|e| e.message().to_string())?;
                    let mut inner = WaterApp::new(
                        cc,
                        ViewerOptions {
                            scene: Some(scene),
                            camera: Some(camera),
                            ..Default::default()
                        },
                    );
                    inner.show_panel = page.ui;
                    inner.view_size = page.size;
                    if let Some(v) = page.view {
                        inner.view = v;
                    }
                    if let Some(t) = page.time {
                        inner.time = t;
                        inner.playing = false;
                    }
                    let timestamps = adapter
                        .as_ref()
                        .is_some_and(|a| a["timestamp_query"] == serde_json::Value::Bool(true));
                    Ok(Box::new(WebApp {
                        inner,
                        page,
                        ready: false,
                        waiting_for_timings: timestamps,
                        adapter: adapter.unwrap_or_default(),
                        published: Default::default(),
                        repaint_for: 0,
                    }))
                }),
            )
            .await;
        if let Err(e) = &result {
            let message = e.as_string().unwrap_or_else(|| format!("{e:?}"));
            publish_error(&format!("eframe could not start: {message}"));
        }
        result
    }

    /// Stops the app.
    pub fn destroy(&self) {
        self.runner.destroy();
    }

    /// Whether the app has panicked.
    pub fn has_panicked(&self) -> bool {
        self.runner.has_panicked()
    }
}
