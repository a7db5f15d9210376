//! The viewer's orbit camera: drag to orbit, scroll to zoom, pan the target.

use glam::Vec3;
use water_core::{Camera, scene::Aabb};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub target: Vec3,
    /// Radians around +Y, 0 looking towards -Z.
    pub yaw: f32,
    /// Radians above the horizon (negative: looking up from below).
    pub pitch: f32,
    pub distance: f32,
    pub fov_y_degrees: f32,
}

const MAX_PITCH: f32 = 1.55;

impl Orbit {
    pub fn from_camera(camera: &Camera) -> Orbit {
        let offset = camera.eye - camera.target;
        let distance = offset.length().max(1e-3);
        Orbit {
            target: camera.target,
            yaw: offset.x.atan2(offset.z),
            pitch: (offset.y / distance).clamp(-1.0, 1.0).asin(),
            distance,
            fov_y_degrees: camera.fov_y_degrees,
        }
    }

    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + Vec3::new(cp * sy, sp, cp * cy) * self.distance
    }

    /// The camera, with near and far fitted to the scene.
    pub fn camera(&self, bounds: &Aabb) -> Camera {
        let mut camera = Camera {
            eye: self.eye(),
            target: self.target,
            fov_y_degrees: self.fov_y_degrees,
            near: 0.1,
            far: 1000.0,
        };
        camera.fit_depth_range(bounds);
        camera
    }

    /// Drag by a number of pixels.
    pub fn rotate(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Scroll: positive zooms in.
    pub fn zoom(&mut self, amount: f32) {
        self.distance = (self.distance * (-amount * 0.002).exp()).clamp(0.05, 1e5);
    }

    /// Moves the target in the view plane by a number of pixels.
    pub fn pan(&mut self, dx: f32, dy: f32, view_height_px: f32) {
        let eye = self.eye();
        let forward = (self.target - eye).normalize_or(Vec3::NEG_Z);
        let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
        let up = right.cross(forward);
        let metres_per_px =
            2.0 * self.distance * (self.fov_y_degrees.to_radians() * 0.5).tan() / view_height_px.max(1.0);
        self.target += (-right * dx + up * dy) * metres_per_px;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_round_trips_a_camera() {
        let cam = Camera {
            eye: Vec3::new(3.0, 5.0, 20.0),
            target: Vec3::new(1.0, 0.0, -2.0),
            fov_y_degrees: 50.0,
            near: 0.1,
            far: 100.0,
        };
        let o = Orbit::from_camera(&cam);
        assert!(o.eye().abs_diff_eq(cam.eye, 1e-4));
    }

    #[test]
    fn orbit_stays_usable_at_its_limits() {
        let mut o = Orbit::from_camera(&Camera {
            eye: Vec3::new(0.0, 5.0, 10.0),
            target: Vec3::ZERO,
            fov_y_degrees: 50.0,
            near: 0.1,
            far: 100.0,
        });
        o.rotate(0.0, 1e6);
        let b = Aabb::new(Vec3::splat(-10.0), Vec3::splat(10.0));
        o.camera(&b).validate().unwrap();
        o.rotate(0.0, -1e6);
        o.zoom(1e9);
        o.camera(&b).validate().unwrap();
        assert!(o.eye().y < 0.0, "can look up from below");
    }
}
