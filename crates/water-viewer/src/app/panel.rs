//! The side panel, top to bottom: its groups of parameters, then playback, scene, files and the readout.

use super::WaterApp;
use crate::view3d::ViewStatus;
use egui::{Color32, RichText, Slider};
use std::path::PathBuf;
use water_core::{DebugView, WaterParams};

impl WaterApp {
    fn note_button(&mut self, label: &'static str, ui: &egui::Ui, response: &egui::Response) {
        if ui.is_rect_visible(response.rect) && ui.clip_rect().contains_rect(response.rect) {
            self.button_rects.push((label, response.rect));
        }
    }

    /// The whole side panel, in the order it is drawn.
    pub(super) fn panel(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        let status = self.status();
        ui.heading("Water");
        ui.label(self.backend_line());
        if let Some(e) = &self.setup_error {
            ui.colored_label(Color32::RED, e);
        }
        self.water_section(ui);
        self.waves_section(ui);
        self.foam_section(ui);
        self.crates_section(ui, &status);
        self.simulation_section(ui, &status);
        self.ripples_section(ui);
        self.fresnel_section(ui);
        self.sun_section(ui);
        self.quality_section(ui, &status);
        self.bodies_panel(ui);
        self.defaults_row(ui);
        self.playback_section(ui);
        self.scene_section(ui, frame);
        self.files_section(ui, frame);
        self.readout_section(ui, status);
    }

    /// "Reset to defaults" and "Paper's look".
    fn defaults_row(&mut self, ui: &mut egui::Ui) {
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
    }

    /// Play and pause, speed, the debug view, the camera's reset.
    fn playback_section(&mut self, ui: &mut egui::Ui) {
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
    }

    /// The scene shown, its path and loading, its errors and warnings.
    fn scene_section(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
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
    }

    /// The preset file, the screenshot button, and the last message.
    fn files_section(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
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
    }

    /// The adapter, frame and GPU times, draw calls, the simulation, render errors.
    fn readout_section(&mut self, ui: &mut egui::Ui, status: ViewStatus) {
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
            let avg = |f: fn(&water_core::stats::PassTimings) -> Option<f32>| {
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
                avg(|t| t.main_ms),
                avg(|t| t.water_ms),
                avg(|t| t.simulation_ms),
            ));
        }
        if let Some(st) = status.stats {
            let passes = [st.reflection, st.refraction, st.water, st.main];
            let draws: u32 = passes.iter().map(|p| p.draws).sum();
            let triangles = |p: water_core::stats::PassStats| format!("{}k", p.triangles.div_ceil(1000));
            ui.label(format!(
                "{draws} draw calls; triangles: reflection {}, refraction {}, scene {}",
                triangles(st.reflection),
                triangles(st.refraction),
                triangles(st.main),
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
}
