//! The planar-reflection maths: the mirror matrix, the paper's mirrored
//! camera, clip planes and the projective lookup.

use crate::technique::camera::Camera;
use glam::{Mat4, Vec2, Vec3, Vec4};

/// Mirror about the plane `y = h`: `translate(0, 2h, 0) * scale(1, -1, 1)`.
/// Its own inverse, determinant -1.
pub fn world_from_mirror(h: f32) -> Mat4 {
    Mat4::from_translation(Vec3::new(0.0, 2.0 * h, 0.0)) * Mat4::from_scale(Vec3::new(1.0, -1.0, 1.0))
}

/// The paper's reflection camera: eye height `C_y' = C_y - 2(C_y - h)`, pitch
/// inverted (the target mirrored too). Its image is the one drawn with
/// [`world_from_mirror`] flipped vertically.
pub fn mirrored_camera(camera: &Camera, h: f32) -> Camera {
    let mirror = |p: Vec3| Vec3::new(p.x, p.y - 2.0 * (p.y - h), p.z);
    Camera {
        eye: mirror(camera.eye),
        target: mirror(camera.target),
        ..*camera
    }
}

/// Clip plane of the reflection pass: keeps `y > h - offset`.
pub fn reflection_clip_plane(h: f32, offset: f32) -> Vec4 {
    Vec4::new(0.0, 1.0, 0.0, -(h - offset))
}

/// Clip plane of the refraction pass: keeps `y < h + offset` (the sign flipped).
pub fn refraction_clip_plane(h: f32, offset: f32) -> Vec4 {
    Vec4::new(0.0, -1.0, 0.0, h + offset)
}

/// A plane that keeps everything (the main pass).
pub const NO_CLIP_PLANE: Vec4 = Vec4::new(0.0, 0.0, 0.0, 1.0);

/// `dot(plane, (p, 1))`: kept where `>= 0`.
pub fn clip_distance(plane: Vec4, p: Vec3) -> f32 {
    plane.dot(p.extend(1.0))
}

/// Projective texture coordinate of a clip-space position (twin of
/// `projective_uv` in `common.wgsl`).
pub fn projective_uv(clip: Vec4) -> Vec2 {
    let ndc = Vec2::new(clip.x, clip.y) / clip.w;
    ndc * Vec2::new(0.5, -0.5) + Vec2::splat(0.5)
}

/// The paper's Fresnel term `F = (N·V)^r`, the weight of the refraction
/// (twin of `fresnel_power` in `common.wgsl`).
pub fn fresnel(n_dot_v: f32, r: f32) -> f32 {
    n_dot_v.abs().clamp(0.0, 1.0).powf(r)
}

/// Linear view depth of a 0..1 depth value (twin of `linear_depth` in `common.wgsl`).
pub fn linear_depth(d: f32, near: f32, far: f32) -> f32 {
    near * far / (far - d * (far - near))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> Camera {
        Camera {
            eye: Vec3::new(3.0, 12.0, 40.0),
            target: Vec3::new(-2.0, 1.0, -5.0),
            fov_y_degrees: 50.0,
            near: 0.1,
            far: 500.0,
        }
    }

    #[test]
    fn mirror_is_its_own_inverse_with_negative_determinant() {
        for h in [0.0, 2.5, -7.0] {
            let m = world_from_mirror(h);
            assert!((m * m).abs_diff_eq(Mat4::IDENTITY, 1e-5));
            assert!((m.determinant() + 1.0).abs() < 1e-6);
            // Points on the plane stay, others swap sides at equal distance.
            assert!(
                m.transform_point3(Vec3::new(1.0, h, 2.0))
                    .abs_diff_eq(Vec3::new(1.0, h, 2.0), 1e-5)
            );
            let p = m.transform_point3(Vec3::new(1.0, h + 3.0, 2.0));
            assert!(p.abs_diff_eq(Vec3::new(1.0, h - 3.0, 2.0), 1e-5));
        }
    }

    #[test]
    fn mirrored_camera_follows_the_paper() {
        let h = 2.0;
        let c = cam();
        let m = mirrored_camera(&c, h);
        // C_y' = C_y - 2 (C_y - d) = 2d - C_y
        assert!((m.eye.y - (2.0 * h - c.eye.y)).abs() < 1e-6);
        assert_eq!((m.eye.x, m.eye.z), (c.eye.x, c.eye.z));
        // Pitch inverted, heading kept.
        let f = (c.target - c.eye).normalize();
        let fm = (m.target - m.eye).normalize();
        assert!((fm.y + f.y).abs() < 1e-6 && (fm.x - f.x).abs() < 1e-6 && (fm.z - f.z).abs() < 1e-6);
    }

    #[test]
    fn mirror_matrix_equals_the_papers_camera_up_to_a_v_flip() {
        let h = 1.5;
        let c = cam();
        let aspect = 16.0 / 9.0;
        let ours = c.clip_from_world(aspect) * world_from_mirror(h);
        let paper = mirrored_camera(&c, h).clip_from_world(aspect);
        let flip_v = Mat4::from_scale(Vec3::new(1.0, -1.0, 1.0));
        assert!(paper.abs_diff_eq(flip_v * ours, 1e-4), "{paper}\n{ours}");
        // So a point above the water lands at the same u and at 1 - v.
        let p = Vec3::new(-4.0, 6.0, -10.0);
        let uv_ours = projective_uv(ours * p.extend(1.0));
        let uv_paper = projective_uv(paper * p.extend(1.0));
        assert!((uv_ours.x - uv_paper.x).abs() < 1e-5 && (uv_ours.y - (1.0 - uv_paper.y)).abs() < 1e-5);
    }

    #[test]
    fn reflection_of_a_point_is_seen_where_the_water_reflects_it() {
        // The water point between eye and the mirrored point has the same
        // screen position as the point drawn through the mirror matrix.
        let h = 0.5;
        let c = cam();
        let m = c.clip_from_world(1.0);
        let p = Vec3::new(-6.0, 9.0, -20.0);
        let p_mirror = world_from_mirror(h).transform_point3(p);
        let t = (c.eye.y - h) / (c.eye.y - p_mirror.y);
        let on_water = c.eye + (p_mirror - c.eye) * t;
        assert!((on_water.y - h).abs() < 1e-4);
        let a = projective_uv(m * on_water.extend(1.0));
        let b = projective_uv(m * world_from_mirror(h) * p.extend(1.0));
        assert!(a.abs_diff_eq(b, 1e-4));
    }

    #[test]
    fn clip_planes_keep_the_right_side() {
        let h = 3.0;
        let above = Vec3::new(0.0, 4.0, 0.0);
        let below = Vec3::new(0.0, 2.0, 0.0);
        assert!(clip_distance(reflection_clip_plane(h, 0.0), above) > 0.0);
        assert!(clip_distance(reflection_clip_plane(h, 0.0), below) < 0.0);
        assert!(clip_distance(refraction_clip_plane(h, 0.0), above) < 0.0);
        assert!(clip_distance(refraction_clip_plane(h, 0.0), below) > 0.0);
        // The paper's plane p = (0, 1, 0, -d), sign flipped for refraction.
        assert_eq!(reflection_clip_plane(h, 0.0), Vec4::new(0.0, 1.0, 0.0, -h));
        assert_eq!(refraction_clip_plane(h, 0.0), -reflection_clip_plane(h, 0.0));
        // The offset lets a thin band past the plane through on both sides.
        let at = Vec3::new(0.0, h - 0.05, 0.0);
        assert!(clip_distance(reflection_clip_plane(h, 0.1), at) > 0.0);
        assert!(clip_distance(refraction_clip_plane(h, 0.1), Vec3::new(0.0, h + 0.05, 0.0)) > 0.0);
        assert!(clip_distance(NO_CLIP_PLANE, Vec3::splat(1e6)) > 0.0);
    }

    #[test]
    fn projective_uv_maps_ndc_corners() {
        assert_eq!(projective_uv(Vec4::new(-2.0, 2.0, 0.0, 2.0)), Vec2::new(0.0, 0.0));
        assert_eq!(projective_uv(Vec4::new(3.0, -3.0, 1.0, 3.0)), Vec2::new(1.0, 1.0));
        assert_eq!(projective_uv(Vec4::new(0.0, 0.0, 0.5, 5.0)), Vec2::new(0.5, 0.5));
    }

    #[test]
    fn fresnel_is_the_papers_power_law() {
        assert_eq!(fresnel(1.0, 3.0), 1.0);
        assert!(fresnel(0.0, 1.0).abs() < 1e-7);
        assert!((fresnel(0.5, 2.0) - 0.25).abs() < 1e-6);
        // Larger r moves towards reflection (smaller F) at any angle.
        assert!(fresnel(0.7, 4.0) < fresnel(0.7, 1.0));
    }

    #[test]
    fn linear_depth_inverts_the_projection() {
        let (near, far) = (0.5, 300.0);
        let proj = glam::camera::rh::proj::directx::perspective(1.0, 1.0, near, far);
        for z in [0.5f32, 1.0, 17.0, 299.0] {
            let p = proj * Vec4::new(0.0, 0.0, -z, 1.0);
            let d = p.z / p.w;
            assert!((linear_depth(d, near, far) - z).abs() / z < 1e-3, "{z}");
        }
    }
}
