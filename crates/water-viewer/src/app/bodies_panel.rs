//! The side panel's bodies of water: their list, the selected one's level, outline and look, their file.

use super::WaterApp;
use crate::view3d::ViewStatus;
use egui::Slider;
use water_core::{WaterBody, WaterParams, WaterShape, params::WaterExtent};

impl WaterApp {
    /// The bodies of water: a list to select from, add to and remove from,
    /// the selected body's level, outline and look.
    pub(super) fn bodies_panel(&mut self, ui: &mut egui::Ui) {
        let status = self.status();
        let mut changed = false;
        egui::CollapsingHeader::new("Bodies of water")
            .default_open(false)
            .show(ui, |ui| {
                self.bodies_list(ui, &status);
                changed |= self.body_buttons(ui);
                changed |= self.selected_body_editor(ui);
                // (On a page the bodies travel in the preset, downloaded and picked.)
                #[cfg(not(target_arch = "wasm32"))]
                {
                    changed |= self.bodies_file_row(ui);
                }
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

    /// The list of bodies to select from, the levels and passes they got,
    /// and the limits on those passes.
    fn bodies_list(&mut self, ui: &mut egui::Ui, status: &ViewStatus) {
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
    }

    /// "Add pond", "Add lake", "Remove body"; whether the list changed.
    fn body_buttons(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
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
        changed
    }

    /// The selected body's level, outline and look; whether it changed.
    fn selected_body_editor(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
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
            changed |= Self::body_shape_editor(ui, &mut b.shape);
            changed |= Self::body_look_editor(ui, b, frame_look);
        }
        changed
    }

    /// A body's outline: a circle's centre and radius, a rectangle's
    /// corners, a river's widths and speeds; whether it changed.
    fn body_shape_editor(ui: &mut egui::Ui, shape: &mut WaterShape) -> bool {
        let mut changed = false;
        match shape {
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
        changed
    }

    /// A body's own look (or the frame's); whether it changed.
    fn body_look_editor(ui: &mut egui::Ui, b: &mut WaterBody, frame_look: WaterParams) -> bool {
        let mut changed = false;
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
        changed
    }

    /// The bodies file's path, "Save bodies" and "Load bodies"; whether the list changed.
    #[cfg(not(target_arch = "wasm32"))]
    fn bodies_file_row(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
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
                        self.message = Some(format!("loaded {} bodies from {}", bodies.len(), self.bodies_path));
                        self.bodies = bodies;
                        changed = true;
                    }
                    Err(e) => self.message = Some(e),
                }
            }
        });
        changed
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
        water_core::bodies::bodies_from_json(&text, &self.params, &self.bodies_path).map_err(|e| e.to_string())
    }
}
