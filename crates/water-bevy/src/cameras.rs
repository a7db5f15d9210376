//! The main world: a reflection and a refraction camera for each main
//! camera, placed each frame from water-core's offscreen views, and the
//! frame (camera, params, time, pushes) the render world draws.

use crate::{NoWater, NoWaterReflection, PushWater, Water, WaterViewCamera};
use bevy::camera::primitives::Frustum;
use bevy::camera::visibility::{RenderLayers, VisibleEntities};
use bevy::camera::{
    Camera, Camera3d, Camera3dDepthTextureUsage, CameraProjection, ClearColorConfig, Exposure, Hdr,
    ManualTextureViewHandle, Projection, RenderTarget, SubCameraView,
};
use bevy::ecs::prelude::*;
use bevy::light::DirectionalLight;
use bevy::log::warn;
use bevy::math::{Affine3A, Mat4, Vec3, Vec3A, Vec4};
use bevy::render::render_resource::{TextureDescriptor, TextureDimension, TextureFormat, TextureUsages};
use bevy::render::renderer::RenderDevice;
use bevy::render::texture::{ManualTextureView, ManualTextureViews};
use bevy::render::view::{ColorGrading, DebandDither, Msaa, Tonemapping};
use bevy::shape::{HalfSpace, ViewFrustum};
use bevy::time::Time;
use bevy::transform::components::{GlobalTransform, Transform};
use water_core::{
    ClipMethod, DepthConvention, Disturbance, Frame, ScenePass, WaterRendererDescriptor, params::ClipMode,
};

/// Bevy's depth: `Depth32Float`, reversed.
pub(crate) const DEPTH_FORMAT: TextureFormat = TextureFormat::Depth32Float;
/// Bevy's main texture formats.
const HDR_FORMAT: TextureFormat = TextureFormat::Rgba16Float;
const SDR_FORMAT: TextureFormat = TextureFormat::Rgba8UnormSrgb;
/// The first id of the manual texture views the plugin registers ("WA..").
const FIRST_HANDLE: u32 = 0x5741_0000;

/// On a main camera: its two water cameras, and the frame the render world
/// draws its water with (`None` while it has none: no water, no size yet,
/// an unsupported projection).
#[derive(Component, Clone, Debug)]
pub(crate) struct WaterViews {
    pub reflection: Entity,
    pub refraction: Entity,
    pub handles: [ManualTextureViewHandle; 2],
    pub frame: Option<(WaterRendererDescriptor, Frame)>,
}

/// Every push sent so far, stamped with its frame's time (the simulation
/// at time `t` is stepped from 0 with every push before `t`; each renderer
/// takes those it has not seen).
#[derive(Resource, Default, Clone, Debug)]
pub(crate) struct WaterPushes {
    pub all: Vec<Disturbance>,
    next_handle: u32,
}

/// How far past the water plane Bevy's culling keeps objects for an
/// offscreen view (m): the renderer's own view lowers its clip plane by the
/// wave simulation's crest, which the main world does not know; the GPU
/// clips exactly what the culling leaves.
const CULLING_MARGIN: f32 = 2.0;

/// A projection holding a matrix water-core computed: the mirror's, or the
/// refraction's, near plane bent onto the water.
#[derive(Clone, Debug)]
pub(crate) struct WaterProjection {
    clip_from_view: Mat4,
    /// The side of the water the view keeps (world space, `dot(plane, (p,
    /// 1)) >= 0`), moved back by [`CULLING_MARGIN`]: the frustum's near
    /// half-space. (Bevy's own, from the oblique matrix, culls nothing.)
    keep: Vec4,
    /// The main camera's, for Bevy's culling and shadow cascades.
    fov: f32,
    aspect_ratio: f32,
    far: f32,
}

impl CameraProjection for WaterProjection {
    fn get_clip_from_view(&self) -> Mat4 {
        self.clip_from_view
    }

    fn get_clip_from_view_for_sub(&self, _sub_view: &SubCameraView) -> Mat4 {
        self.clip_from_view
    }

    fn update(&mut self, _width: f32, _height: f32) {}

    fn far(&self) -> f32 {
        self.far
    }

    fn compute_frustum(&self, camera_transform: &GlobalTransform) -> Frustum {
        let clip_from_world = self.get_clip_from_view() * camera_transform.affine().inverse();
        let mut frustum = ViewFrustum::from_clip_from_world_custom_far(
            &clip_from_world,
            &camera_transform.translation(),
            &camera_transform.back(),
            self.far(),
        );
        frustum.half_spaces[ViewFrustum::NEAR_PLANE_IDX] = HalfSpace::new(self.keep);
        Frustum(frustum)
    }

    fn get_frustum_corners(&self, z_near: f32, z_far: f32) -> [Vec3A; 8] {
        // The main camera's frustum (the offscreen views see what it sees,
        // mirrored): what Bevy's cascaded shadows fit their cascades to.
        let t = (self.fov * 0.5).tan();
        let (a, b, r) = (z_near.abs() * t, z_far.abs() * t, self.aspect_ratio);
        [
            Vec3A::new(a * r, -a, z_near),
            Vec3A::new(a * r, a, z_near),
            Vec3A::new(-a * r, a, z_near),
            Vec3A::new(-a * r, -a, z_near),
            Vec3A::new(b * r, -b, z_far),
            Vec3A::new(b * r, b, z_far),
            Vec3A::new(-b * r, b, z_far),
            Vec3A::new(-b * r, -b, z_far),
        ]
    }
}

/// Sets a water camera's projection: in place once it is a
/// [`WaterProjection`] (no allocation a frame), boxed the first time.
fn set_water_projection(
    projection: &mut Projection,
    clip_from_view: Mat4,
    plane: Vec4,
    main: &bevy::camera::PerspectiveProjection,
) {
    let new = WaterProjection {
        clip_from_view,
        keep: plane + Vec4::new(0.0, 0.0, 0.0, CULLING_MARGIN),
        fov: main.fov,
        aspect_ratio: main.aspect_ratio,
        far: main.far,
    };
    match projection {
        Projection::Custom(custom) if custom.get::<WaterProjection>().is_some() => {
            *custom.get_mut::<WaterProjection>().expect("checked above") = new;
        }
        other => *other = Projection::custom(new),
    }
}

/// glam 0.34 (water-core) to glam 0.33 (Bevy).
pub(crate) fn to_bevy(m: water_core::glam::Mat4) -> Mat4 {
    Mat4::from_cols_array(&m.to_cols_array())
}

/// The Bevy camera of an offscreen view: where it stands and its
/// projection. The reflection's `view_from_world` holds the mirror
/// (determinant -1), which a `GlobalTransform` must not: it is split into
/// a proper camera `F * V` (F flips view-space y) and the projection
/// `P * F`, whose product is water-core's `P * V` exactly, the winding
/// inverted (`Camera::invert_culling`).
pub(crate) fn camera_of(view: &water_core::PassView<'_>) -> (GlobalTransform, Mat4) {
    let v = to_bevy(view.view_from_world);
    let p = to_bevy(view.clip_from_view);
    let (v, p) = if view.mirrored {
        let f = Mat4::from_scale(Vec3::new(1.0, -1.0, 1.0));
        (f * v, p * f)
    } else {
        (v, p)
    };
    (GlobalTransform::from(Affine3A::from_mat4(v.inverse())), p)
}

/// The cameras that get water and have no water cameras yet.
type NewMainCameras = (
    With<Camera3d>,
    Without<WaterViewCamera>,
    Without<WaterViews>,
    Without<NoWater>,
);

/// Gives every `Camera3d` (not one of ours, not marked [`NoWater`]) its two
/// water cameras, once a [`Water`] exists.
pub(crate) fn attach_water_cameras(
    mut commands: Commands,
    water: Query<(), With<Water>>,
    mains: Query<(Entity, &Camera), NewMainCameras>,
    mut pushes: ResMut<WaterPushes>,
) {
    if water.is_empty() {
        return;
    }
    for (main, camera) in &mains {
        let mut spawn = |pass: ScenePass, order: isize| {
            let handle = ManualTextureViewHandle(FIRST_HANDLE + pushes.next_handle);
            pushes.next_handle += 1;
            let entity = commands
                .spawn((
                    Camera3d {
                        // Its depth is copied into water-core's depth texture.
                        depth_texture_usages: Camera3dDepthTextureUsage::from(
                            TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC,
                        ),
                        ..Default::default()
                    },
                    Camera {
                        order,
                        is_active: false,
                        invert_culling: pass == ScenePass::Reflection,
                        ..Default::default()
                    },
                    RenderTarget::TextureView(handle),
                    Msaa::Off,
                    DebandDither::Disabled,
                    WaterViewCamera { main, pass },
                ))
                .id();
            (entity, handle)
        };
        let (reflection, reflection_handle) = spawn(ScenePass::Reflection, camera.order - 2);
        let (refraction, refraction_handle) = spawn(ScenePass::Refraction, camera.order - 1);
        commands.entity(main).insert(WaterViews {
            reflection,
            refraction,
            handles: [reflection_handle, refraction_handle],
            frame: None,
        });
    }
}

/// The cameras that have water.
type WaterMainCameras = (With<Camera3d>, With<WaterViews>, Without<NoWater>);

/// Despawns the water cameras of a main camera that is gone (or lost its
/// `Camera3d`, or was marked [`NoWater`]), and forgets their texture views.
pub(crate) fn remove_orphaned_cameras(
    mut commands: Commands,
    cameras: Query<(Entity, &WaterViewCamera, &RenderTarget)>,
    mains: Query<(), WaterMainCameras>,
    mut manual_views: ResMut<ManualTextureViews>,
) {
    for (entity, camera, target) in &cameras {
        if mains.contains(camera.main) {
            continue;
        }
        commands.entity(entity).despawn();
        if let RenderTarget::TextureView(handle) = target {
            manual_views.remove(handle);
        }
        if let Ok(mut main) = commands.get_entity(camera.main) {
            main.remove::<WaterViews>();
        }
    }
}

/// A 1x1 texture standing in for water-core's offscreen textures in the
/// main world, where only a manual view's size and format are read (the
/// render world puts the real views in its copy before Bevy reads them).
#[derive(Resource)]
pub(crate) struct Placeholder(bevy::render::render_resource::TextureView);

/// The warnings said once each.
#[derive(Default)]
pub(crate) struct Warned {
    several: bool,
    projection: bool,
    views: bool,
}

/// What the water cameras copy from their main camera each frame, so that
/// what they render looks as it would in the main camera: its exposure
/// (Bevy exposes per view), its colour grading, its render layers.
type MainLook = (
    Option<&'static Exposure>,
    Option<&'static ColorGrading>,
    Option<&'static RenderLayers>,
);

/// A water camera, as [`place_water_cameras`] updates it.
type OffscreenCamera = (
    &'static mut Camera,
    &'static mut Transform,
    &'static mut GlobalTransform,
    &'static mut Projection,
    Has<Hdr>,
    Option<&'static Tonemapping>,
    MainLook,
);

/// Each frame, before Bevy computes its cameras: the frame each main
/// camera's water is drawn with, and its two cameras placed from
/// water-core's views of it.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(crate) fn place_water_cameras(
    mut commands: Commands,
    device: Option<Res<RenderDevice>>,
    placeholder: Option<Res<Placeholder>>,
    time: Res<Time>,
    water: Query<(&Water, &GlobalTransform), Without<WaterViewCamera>>,
    sun: Query<&GlobalTransform, (With<DirectionalLight>, Without<WaterViewCamera>)>,
    mut mains: Query<
        (
            &Camera,
            &GlobalTransform,
            &Projection,
            &mut WaterViews,
            Has<Hdr>,
            Option<&Tonemapping>,
            Option<&Msaa>,
            MainLook,
        ),
        Without<WaterViewCamera>,
    >,
    mut offscreen: Query<OffscreenCamera, With<WaterViewCamera>>,
    mut manual_views: ResMut<ManualTextureViews>,
    mut warned: Local<Warned>,
) {
    let Some(device) = device else { return };
    let placeholder = match placeholder {
        Some(p) => p.0.clone(),
        None => {
            let texture = device.create_texture(&TextureDescriptor {
                label: Some("water-bevy placeholder"),
                size: Default::default(),
                mip_level_count: 1,
                sample_count: 1,
                dimension: TextureDimension::D2,
                format: SDR_FORMAT,
                usage: TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            let view = texture.create_view(&Default::default());
            commands.insert_resource(Placeholder(view.clone()));
            view
        }
    };
    let mut bodies = water.iter();
    let first = bodies.next();
    if bodies.next().is_some() && !warned.several {
        warn!("water-bevy: several Water entities; only the first is drawn (water bodies are not supported yet)");
        warned.several = true;
    }
    let max_texture = device.limits().max_texture_dimension_2d;
    for (camera, transform, projection, mut views, hdr, tonemapping, msaa, look) in &mut mains {
        let frame = first.and_then(|(water, at)| {
            let Projection::Perspective(perspective) = projection else {
                if !warned.projection {
                    warn!("water-bevy: the water is drawn only for perspective cameras");
                    warned.projection = true;
                }
                return None;
            };
            let size = camera.physical_viewport_size().filter(|s| s.x > 0 && s.y > 0)?;
            let mut params = water.frame_params(at.translation());
            // Bevy's shaders know no clip plane: the offscreen projections'
            // near plane is bent onto the water, whatever the params say.
            params.clip_mode = ClipMode::Oblique;
            if let Some(sun) = sun.iter().next() {
                // Towards the sun: against the light's direction of travel.
                let towards = sun.back();
                params.sun_direction = [towards.x, towards.y, towards.z];
            }
            let eye = transform.translation();
            let forward = transform.forward();
            let water_camera = water_core::Camera {
                eye: water_core::glam::Vec3::new(eye.x, eye.y, eye.z),
                target: water_core::glam::Vec3::new(eye.x + forward.x, eye.y + forward.y, eye.z + forward.z),
                fov_y_degrees: perspective.fov.to_degrees(),
                near: perspective.near,
                far: f32::INFINITY,
            };
            let descriptor = WaterRendererDescriptor::new(if hdr { HDR_FORMAT } else { SDR_FORMAT }, (size.x, size.y))
                .with_depth(DEPTH_FORMAT, DepthConvention::Reversed)
                .with_sample_count(msaa.copied().unwrap_or_default().samples());
            let frame = Frame {
                camera: water_camera,
                params,
                time_seconds: time.elapsed_secs(),
                view: water_core::DebugView::Final,
            };
            let pass_views = match descriptor.pass_views(&frame, ClipMethod::Oblique, max_texture) {
                Ok(v) => v,
                Err(e) => {
                    if !warned.views {
                        warn!("water-bevy: no water: {e}");
                        warned.views = true;
                    }
                    return None;
                }
            };
            Some((descriptor, frame, pass_views, perspective.clone()))
        });
        let entities = [views.reflection, views.refraction];
        let passes = [ScenePass::Reflection, ScenePass::Refraction];
        for ((entity, pass), handle) in entities.into_iter().zip(passes).zip(views.handles) {
            let Ok((mut cam, mut local, mut global, mut proj, own_hdr, own_tonemapping, own_look)) =
                offscreen.get_mut(entity)
            else {
                continue;
            };
            let Some((_, _, pass_views, perspective)) = &frame else {
                cam.is_active = false;
                continue;
            };
            let view = &pass_views[pass.index()];
            let (at, clip_from_view) = camera_of(view);
            *global = at;
            *local = at.compute_transform();
            let plane = Vec4::from_array(view.clip_plane.to_array());
            set_water_projection(&mut proj, clip_from_view, plane, perspective);
            cam.is_active = camera.is_active;
            cam.clear_color = match camera.clear_color {
                ClearColorConfig::None => ClearColorConfig::Default,
                other => other,
            };
            // HDR like the main camera, and linear (the main camera
            // tonemaps the water with its scene); without HDR, Bevy
            // tonemaps in its shaders: the same way as the main camera.
            let wanted = if hdr {
                Tonemapping::None
            } else {
                tonemapping.copied().unwrap_or_default()
            };
            let mut entity_commands = commands.entity(entity);
            if hdr != own_hdr {
                if hdr {
                    entity_commands.insert(Hdr);
                } else {
                    entity_commands.remove::<Hdr>();
                }
            }
            if own_tonemapping != Some(&wanted) {
                entity_commands.insert(wanted);
            }
            // Only what differs (a changed component re-specialises a view).
            let ((exposure, grading, layers), (own_exposure, own_grading, own_layers)) = (look, own_look);
            let exposure = exposure.copied().unwrap_or_default();
            if own_exposure.is_none_or(|own| own.ev100 != exposure.ev100) {
                entity_commands.insert(exposure);
            }
            let grading = grading.cloned().unwrap_or_default();
            if own_grading != Some(&grading) {
                entity_commands.insert(grading);
            }
            match layers {
                Some(layers) if own_layers != Some(layers) => {
                    entity_commands.insert(layers.clone());
                }
                None if own_layers.is_some() => {
                    entity_commands.remove::<RenderLayers>();
                }
                _ => {}
            }
            manual_views.insert(
                handle,
                ManualTextureView {
                    texture_view: placeholder.clone(),
                    size: bevy::math::UVec2::new(view.size.0, view.size.1),
                    view_format: view.color_format,
                },
            );
        }
        views.frame = frame.map(|(descriptor, frame, _, _)| (descriptor, frame));
    }
}

/// [`PushWater`] messages, stamped with the frame's time.
pub(crate) fn collect_pushes(mut messages: MessageReader<PushWater>, mut pushes: ResMut<WaterPushes>, time: Res<Time>) {
    for push in messages.read() {
        pushes.all.push(Disturbance {
            x: push.position.x,
            z: push.position.z,
            radius: push.radius,
            strength: push.strength,
            time_seconds: time.elapsed_secs(),
        });
    }
}

/// Takes the entities marked [`NoWaterReflection`] out of what the
/// reflection cameras draw.
pub(crate) fn hide_from_reflections(
    hidden: Query<(), With<NoWaterReflection>>,
    mut cameras: Query<(&WaterViewCamera, &mut VisibleEntities)>,
) {
    if hidden.is_empty() {
        return;
    }
    for (camera, mut visible) in &mut cameras {
        if camera.pass != ScenePass::Reflection {
            continue;
        }
        for list in visible.entities.values_mut() {
            list.retain(|e| !hidden.contains(*e));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mirrored_camera_is_proper_and_gives_water_cores_matrix() {
        let camera = water_core::Camera {
            eye: water_core::glam::Vec3::new(1.0, 4.0, 9.0),
            target: water_core::glam::Vec3::new(-2.0, 0.5, 0.0),
            fov_y_degrees: 45.0,
            near: 0.1,
            far: f32::INFINITY,
        };
        let frame = Frame {
            camera,
            params: water_core::WaterParams {
                water_height: 1.5,
                ..Default::default()
            },
            time_seconds: 0.0,
            view: water_core::DebugView::Final,
        };
        let descriptor = WaterRendererDescriptor::new(HDR_FORMAT, (640, 360))
            .with_depth(DEPTH_FORMAT, DepthConvention::Reversed)
            .with_sample_count(4);
        let views = descriptor.pass_views(&frame, ClipMethod::Oblique, 8192).expect("views");
        for pass in [ScenePass::Reflection, ScenePass::Refraction] {
            let view = &views[pass.index()];
            let (at, clip_from_view) = camera_of(view);
            let clip_from_world = clip_from_view * at.affine().inverse();
            let expected = to_bevy(view.clip_from_world);
            assert!(
                clip_from_world.abs_diff_eq(
                    expected,
                    1e-4 * expected.abs().to_cols_array().iter().fold(1.0f32, |a, b| a.max(*b))
                ),
                "{pass:?}: {clip_from_world:?} vs {expected:?}"
            );
            // A proper rigid camera (what a GlobalTransform can hold), at the
            // view's eye: the mirrored eye below the water for the reflection.
            assert!((at.affine().matrix3.determinant() - 1.0).abs() < 1e-4, "{pass:?}");
            let eye = at.translation();
            assert!((eye - Vec3::new(view.eye.x, view.eye.y, view.eye.z)).length() < 1e-4);
        }
        assert!((camera_of(&views[0]).0.translation().y - (2.0 * 1.5 - 4.0)).abs() < 1e-4);
        // The mirror flips the winding: its projection's determinant is negative.
        assert!(camera_of(&views[0]).1.determinant() < 0.0 && camera_of(&views[1]).1.determinant() > 0.0);
    }
}
