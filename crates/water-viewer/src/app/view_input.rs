//! The 3D view and its input: pushes on the water, crates dropped, points dragged, the camera moved.

use super::WaterApp;
use crate::view3d::WaterCallback;
use egui::Color32;

impl WaterApp {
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

    pub(super) fn view_3d(&mut self, ui: &mut egui::Ui) {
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
