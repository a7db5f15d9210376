//! Which chunks a pass draws: its side of the water plane and its frustum.

use crate::technique::bounds::Aabb;
use glam::{Mat4, Vec4};

/// The six planes of a clip_from_world matrix (WebGPU 0..1 depth), each
/// `dot(plane, (p, 1)) >= 0` inside. Works for mirrored matrices too.
#[derive(Clone, Copy, Debug)]
pub struct Frustum {
    pub planes: [Vec4; 6],
}

impl Frustum {
    pub fn from_clip_from_world(m: &Mat4) -> Frustum {
        let r0 = m.row(0);
        let r1 = m.row(1);
        let r2 = m.row(2);
        let r3 = m.row(3);
        Frustum {
            planes: [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2],
        }
    }

    /// False only when the box is certainly outside.
    pub fn intersects(&self, b: &Aabb) -> bool {
        self.planes.iter().all(|&p| reaches_positive_side(p, b))
    }
}

/// Whether any point of the box has `dot(plane, (p, 1)) >= 0`.
pub fn reaches_positive_side(plane: Vec4, b: &Aabb) -> bool {
    // The corner furthest along the plane normal.
    let p = glam::Vec3::new(
        if plane.x >= 0.0 { b.max.x } else { b.min.x },
        if plane.y >= 0.0 { b.max.y } else { b.min.y },
        if plane.z >= 0.0 { b.max.z } else { b.min.z },
    );
    plane.dot(p.extend(1.0)) >= 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::technique::camera::Camera;
    use crate::technique::mirror::{reflection_clip_plane, refraction_clip_plane, world_from_mirror};
    use glam::Vec3;

    fn cam() -> Camera {
        Camera {
            eye: Vec3::new(0.0, 5.0, 10.0),
            target: Vec3::new(0.0, 0.0, 0.0),
            fov_y_degrees: 60.0,
            near: 0.1,
            far: 100.0,
        }
    }

    #[test]
    fn frustum_keeps_what_is_in_front() {
        let f = Frustum::from_clip_from_world(&cam().clip_from_world(1.0));
        assert!(f.intersects(&Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0))));
        assert!(!f.intersects(&Aabb::new(Vec3::new(-1.0, 0.0, 20.0), Vec3::new(1.0, 1.0, 22.0))));
        assert!(!f.intersects(&Aabb::new(Vec3::new(50.0, 0.0, 0.0), Vec3::new(52.0, 1.0, 1.0))));
    }

    #[test]
    fn mirrored_frustum_sees_the_mirrored_world() {
        let h = 0.0;
        let m = cam().clip_from_world(1.0) * world_from_mirror(h);
        let f = Frustum::from_clip_from_world(&m);
        // A box high above the lake behind the focus is seen in the mirror.
        assert!(f.intersects(&Aabb::new(Vec3::new(-1.0, 3.0, -6.0), Vec3::new(1.0, 4.0, -5.0))));
        // The eye's own position is behind the mirrored camera.
        assert!(!f.intersects(&Aabb::new(Vec3::new(-0.1, 4.9, 10.5), Vec3::new(0.1, 5.1, 11.0))));
    }

    #[test]
    fn plane_sides() {
        let above = Aabb::new(Vec3::new(0.0, 1.0, 0.0), Vec3::new(1.0, 2.0, 1.0));
        let below = Aabb::new(Vec3::new(0.0, -2.0, 0.0), Vec3::new(1.0, -1.0, 1.0));
        assert!(reaches_positive_side(reflection_clip_plane(0.0, 0.0), &above));
        assert!(!reaches_positive_side(reflection_clip_plane(0.0, 0.0), &below));
        assert!(reaches_positive_side(refraction_clip_plane(0.0, 0.0), &below));
        assert!(!reaches_positive_side(refraction_clip_plane(0.0, 0.0), &above));
    }
}
