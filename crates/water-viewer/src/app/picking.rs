//! Where the 3D view's rays meet the water, and the selected body's points.

use super::WaterApp;
use water_core::WaterShape;

impl WaterApp {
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
    pub(super) fn point_at_level(&self, rect: egui::Rect, pos: egui::Pos2, level: f32) -> Option<glam::Vec2> {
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
}
