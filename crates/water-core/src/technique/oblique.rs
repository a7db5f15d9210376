//! Oblique near-plane clipping (Eric Lengyel, "Oblique View Frustum Depth
//! Projection and Clipping", Journal of Game Development 1(2), 2005): the
//! projection's near plane is moved onto an arbitrary plane, so geometry on
//! the plane's negative side is clipped by the rasterizer with no help from
//! the shader. Written here for WebGPU's 0..1 depth.
//!
//! The far plane is bent as a result: depth no longer runs from `near` to
//! `far`, so anything that reads this pass's depth must linearise it
//! through the pass's own inverse matrix (see [`view_depth_row`]).

use glam::{Mat4, Vec4};

/// The plane `plane_world` (kept where `dot(plane, (p, 1)) >= 0`) in the
/// view space of `view_from_world`: `transpose(inverse(V)) * plane`.
pub fn plane_in_view(view_from_world: &Mat4, plane_world: Vec4) -> Vec4 {
    view_from_world.inverse().transpose() * plane_world
}

/// `clip_from_view` with its near plane replaced by `plane_view` (a plane
/// in view space whose kept side faces away from the eye; the eye, at the
/// view-space origin, must lie on its negative side: `plane_view.w < 0`).
///
/// `Q = inverse(P) * (sign(C.x), sign(C.y), 1, 1)` is the frustum corner
/// opposite the plane; the third row of `P` becomes `C * dot(P_row4, Q) /
/// dot(C, Q)`, so that depth is 0 on the plane and 1 at `Q`.
pub fn oblique_clip_from_view(clip_from_view: &Mat4, plane_view: Vec4) -> Mat4 {
    let q_clip = Vec4::new(plane_view.x.signum(), plane_view.y.signum(), 1.0, 1.0);
    let q = clip_from_view.inverse() * q_clip;
    let denominator = plane_view.dot(q);
    if !denominator.is_finite() || denominator.abs() <= f32::EPSILON {
        return *clip_from_view;
    }
    let row = plane_view * (clip_from_view.row(3).dot(q) / denominator);
    let mut m = clip_from_view.transpose();
    // Rows of `clip_from_view` are columns of its transpose.
    m.z_axis = row;
    m.transpose()
}

/// How far inside the kept side the eye may be before the plane is moved
/// back behind it (an oblique near plane cannot pass through the eye).
pub const EYE_CLEARANCE: f32 = 1e-3;

/// The oblique `clip_from_world` of a pass: `clip_from_view * view_from_world`
/// with the near plane on `plane_world`. When the eye is not clearly on the
/// plane's negative side (it stands in the clip offset band, or on the
/// plane), the plane is moved back to pass just behind the eye, so it still
/// clips everything the pass must not show beyond that band.
pub fn oblique_clip_from_world(clip_from_view: &Mat4, view_from_world: &Mat4, plane_world: Vec4) -> Mat4 {
    oblique_projection(clip_from_view, view_from_world, plane_world) * *view_from_world
}

/// The bent projection of [`oblique_clip_from_world`] alone (what an engine
/// puts in its camera beside `view_from_world`).
pub fn oblique_projection(clip_from_view: &Mat4, view_from_world: &Mat4, plane_world: Vec4) -> Mat4 {
    let mut plane = plane_in_view(view_from_world, plane_world);
    let normal_length = plane.truncate().length();
    if !plane.is_finite() || normal_length <= 0.0 {
        return *clip_from_view;
    }
    plane /= normal_length;
    // The eye is the view-space origin: its signed distance is plane.w.
    if plane.w > -EYE_CLEARANCE {
        plane.w = -EYE_CLEARANCE;
    }
    oblique_clip_from_view(clip_from_view, plane)
}

/// The fourth row of `world_from_clip` of a pass: for a texel of that pass's
/// depth texture at `ndc = (x, y)` holding depth `d`,
/// `1 / dot(row, (x, y, d, 1))` is the view depth (`w` in clip space) of
/// what it holds. Exact under any projection, oblique or not.
pub fn view_depth_row(world_from_clip: &Mat4) -> Vec4 {
    world_from_clip.row(3)
}

/// CPU twin of the water shader's depth linearisation.
pub fn view_depth(row: Vec4, ndc_x: f32, ndc_y: f32, depth: f32) -> f32 {
    1.0 / row.dot(Vec4::new(ndc_x, ndc_y, depth, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::technique::camera::Camera;
    use crate::technique::mirror::{linear_depth, reflection_clip_plane, refraction_clip_plane, world_from_mirror};
    use glam::Vec3;

    fn cam() -> Camera {
        Camera {
            eye: Vec3::new(4.0, 9.0, 30.0),
            target: Vec3::new(-3.0, 0.0, -10.0),
            fov_y_degrees: 55.0,
            near: 0.2,
            far: 600.0,
        }
    }

    fn ndc(m: &Mat4, p: Vec3) -> Vec3 {
        let c = *m * p.extend(1.0);
        c.truncate() / c.w
    }

    #[test]
    fn the_near_plane_lies_on_the_clip_plane() {
        let c = cam();
        let aspect = 16.0 / 9.0;
        let h = 0.5;
        // Refraction: keeps y < h, seen from the camera.
        let plane = refraction_clip_plane(h, 0.0);
        let m = oblique_clip_from_world(&c.clip_from_view(aspect), &c.view_from_world(), plane);
        for p in [
            Vec3::new(0.0, h, 0.0),
            Vec3::new(-8.0, h, -20.0),
            Vec3::new(5.0, h, 3.0),
        ] {
            assert!(ndc(&m, p).z.abs() < 1e-4, "{p}: {}", ndc(&m, p).z);
        }
        // Below the plane (kept): depth in 0..1; above it (dropped): negative.
        let kept = ndc(&m, Vec3::new(0.0, h - 2.0, -5.0)).z;
        let dropped = ndc(&m, Vec3::new(0.0, h + 2.0, -5.0)).z;
        assert!((0.0..=1.0).contains(&kept) && dropped < 0.0, "{kept} {dropped}");
        // x, y and w are untouched: the image does not move.
        let plain = c.clip_from_world(aspect);
        let p = Vec3::new(-2.0, -1.0, -7.0);
        let (a, b) = (m * p.extend(1.0), plain * p.extend(1.0));
        assert!((a.x - b.x).abs() < 1e-4 && (a.y - b.y).abs() < 1e-4 && (a.w - b.w).abs() < 1e-4);
    }

    #[test]
    fn the_mirrored_pass_clips_below_the_water() {
        let c = cam();
        let h = -1.0;
        let mirror = world_from_mirror(h);
        let view = c.view_from_world() * mirror;
        let m = oblique_clip_from_world(&c.clip_from_view(1.0), &view, reflection_clip_plane(h, 0.0));
        // A point above the water in front of the mirrored eye is kept, below is dropped.
        let kept = ndc(&m, Vec3::new(-3.0, h + 3.0, -10.0));
        let dropped = ndc(&m, Vec3::new(-3.0, h - 3.0, -10.0));
        assert!((0.0..=1.0).contains(&kept.z) && dropped.z < 0.0, "{kept} {dropped}");
    }

    #[test]
    fn depth_linearises_through_the_pass_matrix() {
        let c = cam();
        let aspect = 1.5;
        let plain = c.clip_from_world(aspect);
        let bent = oblique_clip_from_world(
            &c.clip_from_view(aspect),
            &c.view_from_world(),
            refraction_clip_plane(0.0, 0.1),
        );
        let plain_row = view_depth_row(&plain.inverse());
        let bent_row = view_depth_row(&bent.inverse());
        for p in [
            Vec3::new(0.0, -3.0, -10.0),
            Vec3::new(6.0, -0.5, 2.0),
            Vec3::new(-40.0, -9.0, -200.0),
        ] {
            let w = (plain * p.extend(1.0)).w;
            let a = ndc(&plain, p);
            let b = ndc(&bent, p);
            // The usual formula and the matrix row agree without bending...
            assert!((view_depth(plain_row, a.x, a.y, a.z) - w).abs() / w < 1e-3);
            assert!((linear_depth(a.z, c.near, c.far) - w).abs() / w < 1e-3);
            // ... and the row stays right where the formula would not.
            assert!((view_depth(bent_row, b.x, b.y, b.z) - w).abs() / w < 1e-3, "{p}");
            assert!(
                (linear_depth(b.z, c.near, c.far) - w).abs() / w > 1e-2,
                "{p}: bending changes depth"
            );
        }
    }

    #[test]
    fn an_eye_in_the_kept_band_is_kept_behind_the_plane() {
        // The eye 5 cm above the water with a 10 cm clip offset: the
        // refraction plane y < 0.1 has the eye on its kept side.
        let c = Camera {
            eye: Vec3::new(0.0, 0.05, 10.0),
            target: Vec3::new(0.0, -1.0, 0.0),
            ..cam()
        };
        let m = oblique_clip_from_world(
            &c.clip_from_view(1.0),
            &c.view_from_world(),
            refraction_clip_plane(0.0, 0.1),
        );
        assert!(m.is_finite());
        // What lies under the water in front of the eye is still kept.
        let kept = ndc(&m, Vec3::new(0.0, -2.0, 0.0));
        assert!((0.0..=1.0).contains(&kept.z), "{kept}");
    }
}
