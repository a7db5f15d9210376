#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod cameras;
mod render;

use bevy::app::{App, Plugin, PostUpdate};
use bevy::camera::CameraUpdateSystems;
use bevy::camera::visibility::VisibilitySystems;
use bevy::ecs::prelude::*;
use bevy::math::Vec3;
use bevy::transform::TransformSystems;
use bevy::transform::components::Transform;

pub use water_core::{self, Disturbance, ScenePass, WaterParams, params::SimArea, params::WaterExtent};

/// The plugin: the water's cameras, its render passes and its simulation.
pub struct WaterPlugin;

impl Plugin for WaterPlugin {
    fn build(&self, app: &mut App) {
        app.add_message::<PushWater>()
            .init_resource::<cameras::WaterPushes>()
            .add_systems(
                PostUpdate,
                (
                    cameras::remove_orphaned_cameras,
                    cameras::attach_water_cameras,
                    cameras::place_water_cameras,
                    cameras::collect_pushes,
                )
                    .chain()
                    .after(TransformSystems::Propagate)
                    .before(CameraUpdateSystems)
                    .before(VisibilitySystems::UpdateFrusta),
            )
            .add_systems(
                PostUpdate,
                cameras::hide_from_reflections.after(VisibilitySystems::CheckVisibility),
            );
        render::build(app);
    }
}

/// A body of water: its level is the entity's height (`GlobalTransform`'s
/// y), its look every appearance parameter of water-core's [`WaterParams`]
/// (`water_height` is replaced by the level).
#[derive(Component, Clone, Debug, Default)]
#[require(Transform)]
pub struct Water {
    /// Everything about the water's look and the wave simulation. Its
    /// `water_extent` is where it lies unless `size` is given.
    pub params: WaterParams,
    /// A rectangle of this width (x) and depth (z) in metres centred on the
    /// entity; `None`: `params.water_extent` (`Auto`: to the horizon).
    pub size: Option<bevy::math::Vec2>,
}

impl Water {
    /// Water of the default look over `width` x `depth` metres around the entity.
    pub fn sized(width: f32, depth: f32) -> Self {
        Self {
            params: WaterParams::default(),
            size: Some(bevy::math::Vec2::new(width, depth)),
        }
    }

    /// The params a frame uses: the level and the extent from the entity,
    /// and (with `sim_area: Auto`) the wave simulation over the water's
    /// rectangle, or 64 m around the entity for water to the horizon.
    pub fn frame_params(&self, translation: Vec3) -> WaterParams {
        let mut p = self.params;
        p.water_height = translation.y;
        let around = |half: bevy::math::Vec2| {
            [
                translation.x - half.x,
                translation.z - half.y,
                translation.x + half.x,
                translation.z + half.y,
            ]
        };
        if let Some(size) = self.size {
            p.water_extent = WaterExtent::Rect(around(size.abs() * 0.5));
        }
        if p.sim_area == SimArea::Auto {
            p.sim_area = SimArea::Rect(match p.water_extent {
                WaterExtent::Rect(r) => r,
                _ => around(bevy::math::Vec2::splat(32.0)),
            });
        }
        p
    }
}

/// Keeps an entity (a mesh) out of the water's reflection; it still shows
/// through the water and in the main view.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct NoWaterReflection;

/// Keeps a camera without water (no offscreen cameras are made for it).
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct NoWater;

/// One of the two cameras the plugin spawns for a main camera. Query it
/// to give these cameras components of your own (render layers, a skybox).
#[derive(Component, Clone, Copy, Debug)]
pub struct WaterViewCamera {
    /// The camera whose water this renders.
    pub main: Entity,
    /// Which pass: [`ScenePass::Reflection`] (the scene above the water,
    /// mirrored about it) or [`ScenePass::Refraction`] (the scene below the
    /// water, seen through it), by water-core's names for its passes.
    pub pass: ScenePass,
}

/// A push on the water (a stone thrown in, a paddle): rings spread from it
/// through water-core's wave simulation. Send it as a Bevy message.
#[derive(Message, Clone, Copy, Debug)]
pub struct PushWater {
    /// Where, world space (y is ignored).
    pub position: Vec3,
    /// Metres wide.
    pub radius: f32,
    /// Metres of depression at its centre (negative: a bump).
    pub strength: f32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_water_lies_and_simulates_where_its_entity_is() {
        let at = Vec3::new(60.0, 2.5, -40.0);
        let p = Water::sized(20.0, 10.0).frame_params(at);
        assert_eq!(p.water_height, 2.5);
        assert_eq!(p.water_extent, WaterExtent::Rect([50.0, -45.0, 70.0, -35.0]));
        assert_eq!(p.sim_area, SimArea::Rect([50.0, -45.0, 70.0, -35.0]));
        let open = Water::default().frame_params(at);
        assert_eq!(open.water_extent, WaterExtent::Auto);
        assert_eq!(open.sim_area, SimArea::Rect([28.0, -72.0, 92.0, -8.0]));
        // An area the app chose stays.
        let mut own = Water::sized(20.0, 10.0);
        own.params.sim_area = SimArea::Rect([0.0, 0.0, 1.0, 1.0]);
        assert_eq!(own.frame_params(at).sim_area, SimArea::Rect([0.0, 0.0, 1.0, 1.0]));
    }
}
