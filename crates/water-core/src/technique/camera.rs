//! The viewer's camera and the projection it implies.

use crate::error::CameraError;
use crate::technique::bounds::Aabb;
use glam::{Mat4, Vec3};

/// A perspective camera looking from `eye` at `target`, world up +Y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Position of the eye in world space, metres.
    pub eye: Vec3,
    /// The point looked at, world space; must differ from `eye`.
    pub target: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_degrees: f32,
    /// Distance to the near clip plane in metres, `0 < near < far`.
    pub near: f32,
    /// Distance to the far clip plane in metres; `f32::INFINITY` makes an
    /// infinite perspective (Bevy's cameras: reversed depth then reaches 0
    /// only at infinity). Water to the horizon reaches [`Camera::reach`].
    pub far: f32,
}

impl Camera {
    /// Frames a bounding box: looks at its centre from the front (+Z side),
    /// somewhat above, at a distance that fits it in view.
    pub fn framing(bounds: &Aabb, fov_y_degrees: f32) -> Camera {
        let center = bounds.center();
        let radius = (bounds.size().length() * 0.5).max(1e-3);
        let half = (fov_y_degrees.to_radians() * 0.5).max(0.05);
        let distance = radius / half.sin() * 1.05;
        let dir = Vec3::new(0.0, 0.45, 1.0).normalize();
        Camera {
            eye: center + dir * distance,
            target: center,
            fov_y_degrees,
            near: (distance - radius).max(radius * 1e-3) * 0.5,
            far: distance + radius * 4.0,
        }
    }

    /// Sets near and far so that `bounds` is seen whole from the eye.
    pub fn fit_depth_range(&mut self, bounds: &Aabb) {
        let radius = (bounds.size().length() * 0.5).max(1e-3);
        let distance = (bounds.center() - self.eye).length();
        self.far = (distance + radius) * 2.0 + 1.0;
        self.near = (self.far * 2e-5).max((distance - radius) * 0.5).max(self.far * 1e-5);
        if self.near.partial_cmp(&self.far) != Some(std::cmp::Ordering::Less) || !self.near.is_finite() {
            self.near = 0.1;
            self.far = 1000.0;
        }
        // Keep close geometry: never further than a tenth of the radius.
        self.near = self.near.min(radius * 0.1).max(self.far * 1e-6);
    }

    /// Checks that the camera can make a projection: finite, distinct eye
    /// and target, field of view 1..=170 degrees, `0 < near < far`, `near`
    /// finite (`far` may be infinite).
    pub fn validate(&self) -> Result<(), CameraError> {
        if !self.eye.is_finite() {
            return Err(CameraError::NotFinite("eye"));
        }
        if !self.target.is_finite() {
            return Err(CameraError::NotFinite("target"));
        }
        if (self.target - self.eye).length_squared() < 1e-12 {
            return Err(CameraError::EyeEqualsTarget);
        }
        if !(1.0..=170.0).contains(&self.fov_y_degrees) {
            return Err(CameraError::FieldOfView(self.fov_y_degrees));
        }
        if !(self.near > 0.0 && self.near.is_finite() && self.far > self.near) {
            return Err(CameraError::DepthRange {
                near: self.near,
                far: self.far,
            });
        }
        Ok(())
    }

    /// The up vector used for the view: world +Y, or +Z/-Z when looking
    /// (almost) straight down/up, so the look-at is never degenerate.
    pub fn up(&self) -> Vec3 {
        let forward = (self.target - self.eye).normalize_or(Vec3::NEG_Z);
        if forward.y.abs() > 0.999 {
            Vec3::NEG_Z * forward.y.signum()
        } else {
            Vec3::Y
        }
    }

    /// World to view space: right-handed look-at from `eye` to `target`
    /// with [`Camera::up`].
    pub fn view_from_world(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up())
    }

    /// How far the camera sees, metres: `far`, or for an infinite
    /// perspective 10,000 times `near` (1 km at Bevy's default near of
    /// 0.1 m, its default `far`). Water to the horizon reaches this far.
    pub fn reach(&self) -> f32 {
        if self.far.is_finite() {
            self.far
        } else {
            self.near * 1e4
        }
    }

    /// WebGPU convention: right-handed, depth 0..1, y up in NDC; infinite
    /// when `far` is.
    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        let (fov, aspect) = (self.fov_y_degrees.to_radians(), aspect.max(1e-6));
        if self.far.is_finite() {
            glam::camera::rh::proj::directx::perspective(fov, aspect, self.near, self.far)
        } else {
            glam::camera::rh::proj::directx::perspective_infinite(fov, aspect, self.near)
        }
    }

    /// World to clip space: [`Camera::clip_from_view`] after
    /// [`Camera::view_from_world`], for a width / height `aspect`.
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        self.clip_from_view(aspect) * self.view_from_world()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn looking_straight_down_or_up_is_not_degenerate() {
        for target_y in [-10.0, 10.0] {
            let cam = Camera {
                eye: Vec3::ZERO,
                target: Vec3::new(0.0, target_y, 0.0),
                fov_y_degrees: 60.0,
                near: 0.1,
                far: 100.0,
            };
            let m = cam.clip_from_world(1.5);
            assert!(m.is_finite() && m.determinant().abs() > 1e-9);
            // The target projects to the centre of the screen.
            let c = m.project_point3(cam.target * 0.5);
            assert!(c.x.abs() < 1e-4 && c.y.abs() < 1e-4, "{c}");
        }
    }

    #[test]
    fn depth_is_zero_to_one() {
        let cam = Camera {
            eye: Vec3::new(0.0, 0.0, 10.0),
            target: Vec3::ZERO,
            fov_y_degrees: 60.0,
            near: 1.0,
            far: 100.0,
        };
        let m = cam.clip_from_world(1.0);
        let near = m.project_point3(Vec3::new(0.0, 0.0, 9.0));
        let far = m.project_point3(Vec3::new(0.0, 0.0, -90.0));
        assert!(near.z.abs() < 1e-5 && (far.z - 1.0).abs() < 1e-5);
        // +Y in the world is up on screen.
        assert!(m.project_point3(Vec3::new(0.0, 1.0, 0.0)).y > 0.0);
    }

    #[test]
    fn framing_sees_the_whole_box() {
        let b = Aabb {
            min: Vec3::new(-5.0, 0.0, -3.0),
            max: Vec3::new(15.0, 4.0, 7.0),
        };
        let cam = Camera::framing(&b, 45.0);
        cam.validate().unwrap();
        let m = cam.clip_from_world(1.0);
        for corner in b.corners() {
            let p = m * corner.extend(1.0);
            let ndc = p.truncate() / p.w;
            assert!(p.w > 0.0 && ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0 && (0.0..=1.0).contains(&ndc.z));
        }
    }

    #[test]
    fn invalid_cameras_are_rejected() {
        let ok = Camera::framing(&Aabb::new(Vec3::ZERO, Vec3::ONE), 50.0);
        let same = Camera { target: ok.eye, ..ok };
        assert_eq!(same.validate(), Err(CameraError::EyeEqualsTarget));
        let nan = Camera { eye: Vec3::NAN, ..ok };
        assert_eq!(nan.validate(), Err(CameraError::NotFinite("eye")));
        let behind = Camera {
            far: ok.near * 0.5,
            ..ok
        };
        assert!(matches!(behind.validate(), Err(CameraError::DepthRange { .. })));
        let nan_far = Camera { far: f32::NAN, ..ok };
        assert!(matches!(nan_far.validate(), Err(CameraError::DepthRange { .. })));
    }

    #[test]
    fn an_infinite_far_plane_is_bevys_perspective() {
        let c = Camera {
            eye: Vec3::new(0.0, 2.0, 5.0),
            target: Vec3::ZERO,
            fov_y_degrees: 45.0,
            near: 0.1,
            far: f32::INFINITY,
        };
        assert_eq!(c.validate(), Ok(()));
        assert_eq!(c.reach(), 1000.0);
        let m = crate::DepthConvention::Reversed.clip_from_forward() * c.clip_from_view(16.0 / 9.0);
        // Bevy's `perspective_infinite_reverse_rh`: near at depth 1, depth = near / z.
        let bevy = glam::camera::rh::proj::directx::perspective_infinite_reverse(45f32.to_radians(), 16.0 / 9.0, 0.1);
        assert!(m.abs_diff_eq(bevy, 1e-6), "{m:?} vs {bevy:?}");
        for z in [0.1f32, 1.0, 100.0, 1e6] {
            let d = m.project_point3(Vec3::new(0.0, 0.0, -z)).z;
            assert!((d - 0.1 / z).abs() < 1e-6, "depth at {z} m: {d}");
        }
    }
}
