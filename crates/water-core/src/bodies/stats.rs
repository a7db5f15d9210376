//! What a prepared frame of bodies draws (body by body, level by level),
//! and the fallback targets the bodies beyond the level budget draw from.

use crate::renderer::{REFLECTION_CLEAR, REFRACTION_CLEAR, SharedOffscreen};
use crate::technique::targets::{ColorDepth, OffscreenFormats};

/// What a body got in the prepared frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyDraw {
    /// Out of view: no pass, not drawn.
    Culled,
    /// Drawn with its level's own reflection and refraction.
    Passes,
    /// Beyond the level budget: drawn without a mirror pass, reflecting the
    /// sky's horizon colour over the deep colour, as open water far away.
    Fallback,
    /// In view but hidden behind the scene in the latest occlusion answer
    /// ([`WaterBodies::set_occlusion_culling`](crate::low_level::WaterBodies::set_occlusion_culling)): no pass, and drawn as
    /// `Fallback` is (so it shows in the frames until the next answer if it
    /// comes out).
    Occluded,
}

/// One distinct visible level of the prepared frame.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelStats {
    /// The level, metres.
    pub level: f32,
    /// The bodies drawn at it (indices into the list given).
    pub bodies: Vec<usize>,
    /// Whether it has its own reflection and refraction (else: fallback).
    pub passes: bool,
}

/// What the prepared frame draws, body by body.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodiesStats {
    /// Per body (in the order given).
    pub bodies: Vec<BodyDraw>,
    /// The distinct visible levels, nearest first.
    pub levels: Vec<LevelStats>,
    /// Reflection + refraction pairs the frame renders.
    pub offscreen_pairs: usize,
}

/// The fallback's 1x1 targets: the reflection the sky's horizon colour, the
/// refraction the deep water's, both depths empty (bottomless water).
pub(crate) fn fallback_targets(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    formats: OffscreenFormats,
    far: f32,
) -> SharedOffscreen {
    let reflection = ColorDepth::new(device, "fallback reflection", 1, 1, formats);
    let refraction = ColorDepth::new(device, "fallback refraction", 1, 1, formats);
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("water::fallback clear"),
    });
    for (t, color) in [(&reflection, REFLECTION_CLEAR), (&refraction, REFRACTION_CLEAR)] {
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("water::fallback clear"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &t.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(color),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &t.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(far),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
    }
    queue.submit([encoder.finish()]);
    // Never 0: no renderer's own targets have generation 0.
    SharedOffscreen {
        reflection,
        refraction,
        generation: 0,
    }
}
