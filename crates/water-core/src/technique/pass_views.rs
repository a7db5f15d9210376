//! The views of a frame, on the CPU: the mirror, the clip planes, the
//! oblique projections, what each scene pass is handed, and the area the
//! water covers. Everything here is plain maths, tested without a GPU.

use crate::gpu::formats::DepthConvention;
use crate::gpu::gpu_types::GpuWaterView;
use crate::technique::bounds::Aabb;
use crate::technique::camera::Camera;
use crate::technique::mirror::{NO_CLIP_PLANE, reflection_clip_plane, refraction_clip_plane, world_from_mirror};
use crate::technique::oblique::oblique_projection;
use crate::technique::params::{WaterExtent, WaterParams};
use crate::technique::view::{ClipMethod, PassView, ScenePass};
use glam::{Mat4, Vec3, Vec4};

/// What the views of a frame are computed from.
#[derive(Clone, Copy, Debug)]
pub struct ViewSetup<'a> {
    pub camera: &'a Camera,
    pub params: &'a WaterParams,
    pub time_seconds: f32,
    pub output_size: (u32, u32),
    pub reflection_size: (u32, u32),
    pub refraction_size: (u32, u32),
    pub output_format: wgpu::TextureFormat,
    /// The colour format of the reflection and refraction targets.
    pub offscreen_format: wgpu::TextureFormat,
    /// The depth format of every pass.
    pub depth_format: wgpu::TextureFormat,
    pub depth: DepthConvention,
    /// Samples per pixel of the main pass (the offscreen passes have one).
    pub sample_count: u32,
    /// How the two offscreen passes are clipped.
    pub clip: ClipMethod,
    /// The water reaches the horizon: the sky below it is open water.
    pub open_water: bool,
    /// How far the simulated water may rise above or sink below the plane
    /// (m): the clip planes reach past it.
    pub crest: f32,
}

/// The three scene passes' views of a frame, and their uniforms.
#[derive(Clone, Copy, Debug)]
pub struct FrameViewData {
    /// Reflection, refraction, main (by [`ScenePass::index`]).
    pub views: [PassView<'static>; 3],
    pub gpu: [GpuWaterView; 3],
    /// The eye is at or below the water (the offscreen passes swap sides).
    pub eye_below_water: bool,
}

/// Pixels covered by one metre at one metre's distance, across a
/// perspective projection, in a target `height` pixels tall.
pub fn projection_scale_px(clip_from_view: &Mat4, height: u32) -> f32 {
    0.5 * height as f32 * clip_from_view.y_axis.y.abs()
}

pub fn compute_views(s: &ViewSetup<'_>) -> FrameViewData {
    let camera = s.camera;
    let p = s.params;
    let water = p.water_height;
    let aspect = s.output_size.0 as f32 / s.output_size.1 as f32;
    // The camera's projection in the frame's depth convention (oblique
    // bending works on the forward one, reversed after).
    let forward_projection = camera.clip_from_view(aspect);
    let reverse = s.depth.clip_from_forward();
    let clip_from_view = reverse * forward_projection;
    let view_from_world = camera.view_from_world();
    let mirror = world_from_mirror(water);
    // Exactly at the surface counts as below: the half under water is fogged.
    let eye_below = camera.eye.y <= water;
    // Crests must never be cut by the clip planes: reach past the highest.
    let clip_offset = p.clip_offset + p.max_wave_height() + s.crest;
    // Above water the mirror shows the world above and the window the world
    // below; from below the roles swap.
    let (above, below) = (
        reflection_clip_plane(water, clip_offset),
        refraction_clip_plane(water, clip_offset),
    );
    let (reflect_plane, refract_plane) = if eye_below { (below, above) } else { (above, below) };
    let offscreen_projection = |plane: Vec4, view: Mat4| match s.clip {
        ClipMethod::Oblique => reverse * oblique_projection(&forward_projection, &view, plane),
        _ => clip_from_view,
    };
    let view = |pass: ScenePass, view_from_world: Mat4, eye: Vec3, plane: Vec4, size: (u32, u32)| {
        let main = pass == ScenePass::Main;
        let projection = if main {
            clip_from_view
        } else {
            offscreen_projection(plane, view_from_world)
        };
        let m = projection * view_from_world;
        PassView {
            pass,
            clip_from_world: m,
            world_from_clip: m.inverse(),
            view_from_world,
            clip_from_view: projection,
            eye,
            clip_plane: plane,
            clip: if main { ClipMethod::None } else { s.clip },
            mirrored: pass == ScenePass::Reflection,
            color_format: if main { s.output_format } else { s.offscreen_format },
            depth_format: s.depth_format,
            depth: s.depth,
            sample_count: if main { s.sample_count } else { 1 },
            size,
            projection_scale_px: projection_scale_px(&forward_projection, size.1),
            bind_group: None,
            simulation: None,
        }
    };
    let views = [
        view(
            ScenePass::Reflection,
            view_from_world * mirror,
            mirror.transform_point3(camera.eye),
            reflect_plane,
            s.reflection_size,
        ),
        view(
            ScenePass::Refraction,
            view_from_world,
            camera.eye,
            refract_plane,
            s.refraction_size,
        ),
        view(
            ScenePass::Main,
            view_from_world,
            camera.eye,
            NO_CLIP_PLANE,
            s.output_size,
        ),
    ];
    let sun = p.sun_unit();
    let gpu = views.map(|v| GpuWaterView {
        clip_from_world: v.clip_from_world.to_cols_array_2d(),
        world_from_clip: v.world_from_clip.to_cols_array_2d(),
        eye_time: v.eye.extend(s.time_seconds).to_array(),
        clip_plane: v.clip_plane.to_array(),
        sun_water_height: sun.extend(water).to_array(),
        sun_color_haze: Vec3::from(p.sun_color).extend(p.haze_density).to_array(),
        pass_info: [
            v.pass.index() as f32,
            f32::from(u8::from(v.mirrored)),
            f32::from(u8::from(eye_below)),
            v.projection_scale_px,
        ],
        flags: view_flags(&v, s.open_water),
    });
    FrameViewData {
        views,
        gpu,
        eye_below_water: eye_below,
    }
}

/// `WaterView.flags` of a pass: open water, reversed depth, sRGB encoding in
/// the shader, sample count.
fn view_flags(v: &PassView<'_>, open_water: bool) -> [f32; 4] {
    let f = |on: bool| f32::from(u8::from(on));
    [
        f(open_water),
        f(v.depth.is_reversed()),
        f(v.shader_encodes_srgb()),
        v.sample_count as f32,
    ]
}

/// The uniform of another pass's view (the ground's), with the frame's sun,
/// time and water height from `like`.
pub fn gpu_view(v: &PassView<'_>, like: &GpuWaterView) -> GpuWaterView {
    GpuWaterView {
        clip_from_world: v.clip_from_world.to_cols_array_2d(),
        world_from_clip: v.world_from_clip.to_cols_array_2d(),
        eye_time: v.eye.extend(like.eye_time[3]).to_array(),
        clip_plane: v.clip_plane.to_array(),
        pass_info: [
            v.pass.index() as f32,
            f32::from(u8::from(v.mirrored)),
            like.pass_info[2],
            v.projection_scale_px,
        ],
        flags: view_flags(v, like.flags[0] > 0.5),
        ..*like
    }
}

/// The area the water covers this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaterArea {
    /// `(min x, min z, max x, max z)`.
    pub extent: [f32; 4],
    /// Distances from the eye (m) over which the surface fades into the sky
    /// (`(0, 0)`: never).
    pub fade: (f32, f32),
    /// The water reaches the horizon.
    pub open_water: bool,
}

/// Resolves `params.water_extent` for a scene (`auto`: what the scene
/// asks for; `bounds`: the scene's, if known) and a camera.
pub fn water_area(params: &WaterParams, auto: WaterExtent, bounds: Option<Aabb>, camera: &Camera) -> WaterArea {
    let kind = match params.water_extent {
        WaterExtent::Auto => auto,
        other => other,
    };
    let horizon = || {
        // A square reaching the far plane, fading out before the far plane cuts it.
        let r = camera.reach();
        let (x, z) = (camera.eye.x, camera.eye.z);
        WaterArea {
            extent: [x - r, z - r, x + r, z + r],
            fade: (0.45 * r, 0.9 * r),
            open_water: true,
        }
    };
    let rect = |extent| WaterArea {
        extent,
        fade: (0.0, 0.0),
        open_water: false,
    };
    match kind {
        WaterExtent::Rect(r) => rect(r),
        WaterExtent::Scene => match bounds.filter(|b| !b.is_empty()) {
            Some(b) => {
                let margin = b.size().max_element() * 0.05;
                rect([b.min.x - margin, b.min.z - margin, b.max.x + margin, b.max.z + margin])
            }
            None => horizon(),
        },
        WaterExtent::Horizon | WaterExtent::Auto => horizon(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::technique::mirror::clip_distance;

    fn setup<'a>(camera: &'a Camera, params: &'a WaterParams, clip: ClipMethod) -> ViewSetup<'a> {
        ViewSetup {
            camera,
            params,
            time_seconds: 0.0,
            output_size: (320, 180),
            reflection_size: (160, 90),
            refraction_size: (160, 90),
            output_format: wgpu::TextureFormat::Rgba8UnormSrgb,
            offscreen_format: wgpu::TextureFormat::Rgba8UnormSrgb,
            depth_format: wgpu::TextureFormat::Depth32Float,
            depth: DepthConvention::Forward,
            sample_count: 1,
            clip,
            open_water: false,
            crest: 0.0,
        }
    }

    fn cam() -> Camera {
        Camera {
            eye: Vec3::new(0.0, 6.0, 20.0),
            target: Vec3::new(0.0, 0.0, 0.0),
            fov_y_degrees: 50.0,
            near: 0.1,
            far: 300.0,
        }
    }

    #[test]
    fn the_reflection_is_mirrored_and_flips_winding() {
        let (c, p) = (cam(), WaterParams::default());
        let f = compute_views(&setup(&c, &p, ClipMethod::Hardware));
        let [r, f_, m] = f.views;
        assert!(r.mirrored && !f_.mirrored && !m.mirrored);
        assert_eq!(r.front_face(wgpu::FrontFace::Ccw), wgpu::FrontFace::Cw);
        assert!((r.eye.y + 6.0).abs() < 1e-5, "the mirrored eye is at -6: {}", r.eye);
        assert!(r.clip_from_world.determinant() * m.clip_from_world.determinant() < 0.0);
        assert_eq!(m.clip, ClipMethod::None);
        assert_eq!(r.color_format, wgpu::TextureFormat::Rgba8UnormSrgb);
        // Projection scale: 90 px tall target, 50° field of view.
        let expected = 45.0 / (25.0f32.to_radians()).tan();
        assert!((r.projection_scale_px - expected).abs() < 1e-3);
    }

    #[test]
    fn clip_planes_keep_each_side_and_swap_below_the_water() {
        let p = WaterParams {
            clip_offset: 0.0,
            ..Default::default()
        };
        let c = cam();
        let f = compute_views(&setup(&c, &p, ClipMethod::Discard));
        let above = Vec3::new(0.0, 1.0, 0.0);
        let below = Vec3::new(0.0, -1.0, 0.0);
        assert!(clip_distance(f.views[0].clip_plane, above) > 0.0 && clip_distance(f.views[0].clip_plane, below) < 0.0);
        assert!(clip_distance(f.views[1].clip_plane, below) > 0.0 && clip_distance(f.views[1].clip_plane, above) < 0.0);
        let under = Camera {
            eye: Vec3::new(0.0, -3.0, 20.0),
            ..c
        };
        let f = compute_views(&setup(&under, &p, ClipMethod::Discard));
        assert!(f.eye_below_water);
        assert!(clip_distance(f.views[0].clip_plane, below) > 0.0);
        assert!(clip_distance(f.views[1].clip_plane, above) > 0.0);
    }

    #[test]
    fn oblique_views_put_the_near_plane_on_the_water() {
        let (c, p) = (cam(), WaterParams::default());
        let f = compute_views(&setup(&c, &p, ClipMethod::Oblique));
        let h = p.water_height - p.clip_offset;
        // A point on the reflection's clip plane, in front of the mirrored eye.
        let m = f.views[0].clip_from_world * Vec4::new(2.0, h, -5.0, 1.0);
        assert!((m.z / m.w).abs() < 1e-3, "{}", m.z / m.w);
        // The main view is not bent.
        let plain = c.clip_from_world(320.0 / 180.0);
        assert!(f.views[2].clip_from_world.abs_diff_eq(plain, 1e-5));
        assert_eq!(f.views[0].clip, ClipMethod::Oblique);
    }

    #[test]
    fn water_extent_resolves() {
        let c = cam();
        let b = Aabb::new(Vec3::new(-10.0, -2.0, -20.0), Vec3::new(10.0, 3.0, 20.0));
        let p = WaterParams::default();
        let scene = water_area(&p, WaterExtent::Scene, Some(b), &c);
        assert_eq!(scene.extent, [-12.0, -22.0, 12.0, 22.0]);
        assert!(!scene.open_water && scene.fade == (0.0, 0.0));
        let horizon = water_area(&p, WaterExtent::Horizon, Some(b), &c);
        assert!(horizon.open_water && horizon.extent[2] - horizon.extent[0] >= 2.0 * c.far * 0.99);
        assert!(horizon.fade.0 < horizon.fade.1 && horizon.fade.1 < c.far);
        let rect = WaterParams {
            water_extent: WaterExtent::Rect([-1.0, -2.0, 3.0, 4.0]),
            ..p
        };
        assert_eq!(
            water_area(&rect, WaterExtent::Scene, Some(b), &c).extent,
            [-1.0, -2.0, 3.0, 4.0]
        );
        // "scene" without known bounds falls back to the horizon.
        let s = WaterParams {
            water_extent: WaterExtent::Scene,
            ..p
        };
        assert!(water_area(&s, WaterExtent::Scene, None, &c).open_water);
    }
}
