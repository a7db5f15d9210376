//! A body's look over the frame's parameters: what of a body's own
//! [`WaterParams`] its water takes, with its level and extent.

use crate::bodies::body_map::BodyMap;
use crate::bodies::shape::{WaterBody, WaterShape};
use crate::technique::params::{SimArea, WaterExtent, WaterParams};

/// Body `b`'s parameters in a frame of `frame`'s: the frame's, with the
/// appearance of the body's look, its level and its extent.
pub fn body_params(frame: &WaterParams, b: &WaterBody) -> WaterParams {
    let mut p = *frame;
    if let Some(l) = &b.look {
        p.distortion_strength = l.distortion_strength;
        p.wave_speed = l.wave_speed;
        p.dudv_tiling = l.dudv_tiling;
        p.fresnel_power = l.fresnel_power;
        p.fresnel_model = l.fresnel_model;
        p.specular_strength = l.specular_strength;
        p.specular_shininess = l.specular_shininess;
        p.specular_model = l.specular_model;
        p.water_tint = l.water_tint;
        p.tint_strength = l.tint_strength;
        p.normal_flatness = l.normal_flatness;
        p.normal_map_strength = l.normal_map_strength;
        p.shore_softness = l.shore_softness;
        p.absorption = l.absorption;
        p.deep_color = l.deep_color;
        p.foreground_rejection = l.foreground_rejection;
        p.edge_fade = l.edge_fade;
        p.wave_amplitude = l.wave_amplitude;
        p.wave_length = l.wave_length;
        p.wave_steepness = l.wave_steepness;
        p.underwater_fog = l.underwater_fog;
        p.foam_strength = l.foam_strength;
        p.foam_fold = l.foam_fold;
        p.foam_shore = l.foam_shore;
    }
    p.water_height = b.level;
    match (&b.shape, BodyMap::extent_of(b)) {
        (WaterShape::Horizon, _) => p.water_extent = WaterExtent::Horizon,
        (_, Some(e)) => {
            p.water_extent = WaterExtent::Rect(e);
            p.sim_area = SimArea::Rect(e);
        }
        (_, None) => {}
    }
    p
}
