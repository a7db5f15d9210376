//! The render world: a water-core renderer per main camera, its offscreen
//! textures handed to the water cameras, their depth copied back, and the
//! water pass in the main camera's `Core3d` schedule.

use crate::cameras::{WaterPushes, WaterViews, camera_of};
use bevy::app::App;
use bevy::core_pipeline::core_3d::{main_opaque_pass_3d, main_transparent_pass_3d};
use bevy::core_pipeline::schedule::{Core3d, Core3dSystems};
use bevy::ecs::prelude::*;
use bevy::log::warn;
use bevy::pbr::main_transmissive_pass_3d;
use bevy::platform::collections::HashMap;
use bevy::render::camera::ExtractedCamera;
use bevy::render::render_resource::{RenderPassDescriptor, StoreOp};
use bevy::render::renderer::{RenderContext, RenderDevice, RenderQueue, ViewQuery};
use bevy::render::sync_world::MainEntity;
use bevy::render::texture::{ManualTextureView, ManualTextureViews};
use bevy::render::view::{ExtractedView, ViewDepthStencilTexture, ViewTarget};
use bevy::render::{Extract, ExtractSchedule, Render, RenderApp, RenderSystems};
use water_core::{
    ClipSupport, Disturbance, Frame, SceneInfo, ScenePass, WaterRendererDescriptor, low_level::WaterRenderer,
    params::WaterExtent,
};

pub(crate) fn build(app: &mut App) {
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .init_resource::<Renderers>()
        .init_resource::<ExtractedWater>()
        .add_systems(ExtractSchedule, extract_water)
        // Before Bevy looks up the cameras' targets and writes their views.
        .add_systems(Render, prepare_water.in_set(RenderSystems::PrepareAssets))
        // The water after the opaque meshes and before the transmissive ones
        // (which show what is behind them: the water too) and the
        // transparent ones; the offscreen depth once the transmissive
        // meshes wrote theirs.
        .add_systems(
            Core3d,
            (
                draw_water.after(main_opaque_pass_3d).before(main_transmissive_pass_3d),
                copy_water_depth.after(main_transmissive_pass_3d),
            )
                .before(main_transparent_pass_3d)
                .in_set(Core3dSystems::MainPass),
        );
}

/// What the main world said this frame.
#[derive(Resource, Default)]
struct ExtractedWater {
    views: Vec<(Entity, WaterViews)>,
    /// Every push so far (each renderer applies those it has not seen).
    pushes: Vec<Disturbance>,
}

fn extract_water(
    mut extracted: ResMut<ExtractedWater>,
    mains: Extract<Query<(Entity, &WaterViews)>>,
    pushes: Extract<Res<WaterPushes>>,
) {
    extracted.views.clear();
    extracted.views.extend(mains.iter().map(|(e, v)| (e, v.clone())));
    if pushes.all.len() != extracted.pushes.len() {
        extracted.pushes.clone_from(&pushes.all);
    }
}

/// A main camera's water.
struct ViewWater {
    renderer: WaterRenderer,
    descriptor: WaterRendererDescriptor,
    views: WaterViews,
    /// Pushes given to the renderer so far.
    pushes_applied: usize,
    /// The water was prepared this frame and is in view.
    drawn: bool,
}

/// The renderers, by main camera (main world entity).
#[derive(Resource, Default)]
struct Renderers {
    by_camera: HashMap<Entity, ViewWater>,
    warned: bool,
}

impl Renderers {
    /// The water and pass an offscreen camera (main world entity) renders.
    fn offscreen(&self, camera: Entity) -> Option<(&ViewWater, ScenePass)> {
        self.by_camera.values().find_map(|w| {
            if w.views.reflection == camera {
                Some((w, ScenePass::Reflection))
            } else if w.views.refraction == camera {
                Some((w, ScenePass::Refraction))
            } else {
                None
            }
        })
    }
}

/// Makes (or resizes) each main camera's renderer, prepares its frame,
/// gives its offscreen textures to the water cameras, and sets their views
/// to the renderer's own (which include the simulation's crest).
fn prepare_water(
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    extracted: Res<ExtractedWater>,
    mut renderers: ResMut<Renderers>,
    mut manual_views: ResMut<ManualTextureViews>,
    mut views: Query<(&MainEntity, &mut ExtractedView, Option<&ExtractedCamera>)>,
) {
    let device = device.wgpu_device();
    let queue: &water_core::wgpu::Queue = &queue;
    let renderers = &mut *renderers;
    renderers
        .by_camera
        .retain(|camera, _| extracted.views.iter().any(|(e, _)| e == camera));
    for w in renderers.by_camera.values_mut() {
        w.drawn = false;
    }
    for (camera, water_views) in &extracted.views {
        let Some((mut descriptor, frame)) = water_views.frame else {
            continue;
        };
        // The main texture's format is known here: the target's own without
        // HDR (a non-sRGB surface, a float image).
        if let Some((_, view, _)) = views.iter().find(|(m, _, c)| m.id() == *camera && c.is_some()) {
            descriptor.color_format = view.target_format;
        }
        let result = prepare_one(
            device,
            queue,
            &mut renderers.by_camera,
            *camera,
            water_views,
            descriptor,
            &frame,
            &extracted.pushes,
        )
        .and_then(|()| {
            // What the main world told Bevy its cameras render into.
            let w = &renderers.by_camera[camera];
            let announced = |handle| manual_views.get(handle).map(|v| (v.size, v.view_format));
            for (pass, handle) in [ScenePass::Reflection, ScenePass::Refraction]
                .iter()
                .zip(&water_views.handles)
            {
                let view = w.renderer.pass_view(*pass);
                let real = (bevy::math::UVec2::new(view.size.0, view.size.1), view.color_format);
                if announced(handle).is_some_and(|a| a != real) {
                    return Err(format!(
                        "the {} target is {real:?}, not {:?}",
                        pass.name(),
                        announced(handle)
                    ));
                }
            }
            Ok(())
        });
        if let Err(e) = result {
            if !renderers.warned {
                warn!("water-bevy: no water this frame: {e}");
                renderers.warned = true;
            }
            // The water cameras render into the main world's 1x1 stand-in
            // (a valid target: Bevy draws its image into it whole), and no
            // water is drawn from them.
            if let Some(w) = renderers.by_camera.get_mut(camera) {
                w.drawn = false;
            }
            continue;
        }
        let w = &renderers.by_camera[camera];
        for (pass, handle) in [ScenePass::Reflection, ScenePass::Refraction]
            .into_iter()
            .zip(water_views.handles)
        {
            let (Some(target), view) = (w.renderer.offscreen_target(pass), w.renderer.pass_view(pass)) else {
                continue;
            };
            manual_views.insert(
                handle,
                ManualTextureView {
                    texture_view: target.color.clone().into(),
                    size: bevy::math::UVec2::new(view.size.0, view.size.1),
                    view_format: view.color_format,
                },
            );
        }
    }
    for (main_entity, mut view, _) in &mut views {
        let Some((w, pass)) = renderers.offscreen(main_entity.id()) else {
            continue;
        };
        if !w.drawn {
            continue;
        }
        let (at, clip_from_view) = camera_of(&w.renderer.pass_view(pass));
        view.world_from_view = at;
        view.clip_from_view = clip_from_view;
        view.clip_from_world = None;
    }
}

#[allow(clippy::too_many_arguments)]
fn prepare_one(
    device: &water_core::wgpu::Device,
    queue: &water_core::wgpu::Queue,
    by_camera: &mut HashMap<Entity, ViewWater>,
    camera: Entity,
    views: &WaterViews,
    descriptor: WaterRendererDescriptor,
    frame: &Frame,
    pushes: &[Disturbance],
) -> Result<(), String> {
    let failed = |e: water_core::error::RenderError| e.to_string();
    let same_formats = |d: &WaterRendererDescriptor| {
        WaterRendererDescriptor {
            size: descriptor.size,
            ..*d
        } == descriptor
    };
    if !by_camera.get(&camera).is_some_and(|w| same_formats(&w.descriptor)) {
        let renderer = WaterRenderer::new(device, queue, &descriptor).map_err(failed)?;
        by_camera.insert(
            camera,
            ViewWater {
                renderer,
                descriptor,
                views: views.clone(),
                pushes_applied: 0,
                drawn: false,
            },
        );
    }
    let w = by_camera.get_mut(&camera).expect("made above");
    if w.descriptor.size != descriptor.size {
        w.renderer.resize(device, descriptor.size).map_err(failed)?;
        w.descriptor.size = descriptor.size;
    }
    w.views = views.clone();
    if pushes.len() < w.pushes_applied {
        w.renderer.clear_disturbances();
        w.pushes_applied = 0;
    }
    for push in &pushes[w.pushes_applied..] {
        // A bad push (a NaN from a game system) is refused by itself.
        if let Err(e) = w.renderer.push_disturbance(*push) {
            warn!("water-bevy: push ignored: {e}");
        }
    }
    w.pushes_applied = pushes.len();
    w.renderer
        .prepare(
            device,
            queue,
            frame,
            &mut SceneInfo {
                bounds: None,
                auto_water_extent: WaterExtent::Horizon,
                // Bevy's shaders know no clip plane: the offscreen projections'
                // near plane is bent onto the water.
                clip_support: ClipSupport::OBLIQUE_ONLY,
                revision: 0,
            },
        )
        .map_err(failed)?;
    w.drawn = w.renderer.water_drawn();
    Ok(())
}

/// After an offscreen camera's opaque pass: its depth into water-core's
/// depth texture, which the water pass samples.
fn copy_water_depth(
    view: ViewQuery<(&MainEntity, &ViewDepthStencilTexture)>,
    renderers: Res<Renderers>,
    mut ctx: RenderContext,
) {
    let (main_entity, depth) = view.into_inner();
    let Some((w, pass)) = renderers.offscreen(main_entity.id()) else {
        return;
    };
    let Some(target) = w.renderer.offscreen_target(pass).filter(|_| w.drawn) else {
        return;
    };
    let source = depth.texture();
    let destination = target.depth_texture;
    // (Another plugin may have given the camera MSAA, or a new size may not
    // have reached both yet: nothing to copy then.)
    if source.size() != destination.size()
        || source.format() != destination.format()
        || source.sample_count() != destination.sample_count()
    {
        return;
    }
    ctx.command_encoder()
        .copy_texture_to_texture(source.as_image_copy(), destination.as_image_copy(), source.size());
}

/// After the main camera's opaque pass: the water, into its main texture
/// (multisampled where it is), tested against and writing its depth.
fn draw_water(
    view: ViewQuery<(&MainEntity, &ExtractedCamera, &ViewTarget, &ViewDepthStencilTexture)>,
    renderers: Res<Renderers>,
    mut ctx: RenderContext,
) {
    let (main_entity, camera, target, depth) = view.into_inner();
    let Some(w) = renderers.by_camera.get(&main_entity.id()).filter(|w| w.drawn) else {
        return;
    };
    if target.main_texture_format() != w.descriptor.color_format {
        return;
    }
    let mut pass = ctx.command_encoder().begin_render_pass(&RenderPassDescriptor {
        label: Some("water-bevy water pass"),
        color_attachments: &[Some(target.get_color_attachment())],
        depth_stencil_attachment: Some(depth.get_attachment(StoreOp::Store)),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    // Within the camera's viewport (the renderer is made at its size).
    if let Some(v) = &camera.viewport {
        pass.set_viewport(
            v.physical_position.x as f32,
            v.physical_position.y as f32,
            v.physical_size.x as f32,
            v.physical_size.y as f32,
            v.depth.start,
            v.depth.end,
        );
    }
    w.renderer.draw_water(&mut pass);
}
