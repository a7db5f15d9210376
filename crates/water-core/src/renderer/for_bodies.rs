//! What `bodies::WaterBodies` drives in each body's renderer: its offscreen
//! targets shared by the bodies at its level, its outline and flow, the
//! crest its clip planes allow for, and the simulation of the same body in
//! another view that it draws.

use super::*;

impl WaterRenderer {
    /// Drops the main pass's own targets (for a body whose main pass
    /// another renderer records): `render` and `render_to` then never run here.
    pub(crate) fn drop_main_targets(&mut self, device: &wgpu::Device) {
        if self.main_targets {
            self.main_targets = false;
            let (size, a, b) = (
                self.targets.output_size,
                self.targets.reflection_scale,
                self.targets.refraction_scale,
            );
            self.rebuild_targets(device, size, a, b);
        }
    }

    /// Rebuilds the offscreen targets when a resolution scale changed (as
    /// `prepare` does first: before another renderer borrows them).
    pub(crate) fn ensure_targets(&mut self, device: &wgpu::Device, p: &WaterParams) {
        if !self
            .targets
            .matches(self.targets.output_size, p.reflection_scale, p.refraction_scale)
        {
            self.rebuild_targets(device, self.targets.output_size, p.reflection_scale, p.refraction_scale);
        }
    }

    /// This renderer's offscreen targets, for a body at the same level.
    pub(crate) fn shared_offscreen(&self) -> SharedOffscreen {
        SharedOffscreen {
            reflection: self.targets.reflection.clone(),
            refraction: self.targets.refraction.clone(),
            generation: self.targets.generation,
        }
    }

    /// Draws the water from `from`'s offscreen targets (running no offscreen
    /// pass), or from its own again (`None`).
    pub(crate) fn borrow_offscreen(&mut self, device: &wgpu::Device, from: Option<&SharedOffscreen>) {
        match from {
            Some(s) if self.borrowed != Some(s.generation) => {
                self.targets.reflection = s.reflection.clone();
                self.targets.refraction = s.refraction.clone();
                self.water.rebuild_bind_group(device, &self.targets);
                (self.blit_reflection, self.blit_refraction) =
                    Self::blit_bind_groups(device, &self.blitter, &self.targets);
                self.borrowed = Some(s.generation);
            }
            None if self.borrowed.is_some() => {
                let (size, a, b) = (
                    self.targets.output_size,
                    self.targets.reflection_scale,
                    self.targets.refraction_scale,
                );
                self.rebuild_targets(device, size, a, b);
            }
            _ => {}
        }
    }

    /// The least crest the clip planes allow for (see `crest_floor`).
    pub(crate) fn set_crest_floor(&mut self, crest: f32) {
        self.crest_floor = crest;
    }

    /// Cuts the water to a body's outline and moves its ripples along its
    /// flow: the body map's texture (`gpu::maps::upload_body_map`; `None`:
    /// the whole extent, still).
    pub(crate) fn set_body_map(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        map: Option<wgpu::TextureView>,
        flows: bool,
    ) {
        let view = map;
        self.body_map = (view.is_some(), view.is_some() && flows);
        let outline = view
            .clone()
            .unwrap_or_else(|| crate::gpu::maps::blank_body_map(device, queue));
        self.sim.set_outline(device, outline, self.body_map.1);
        self.water.set_body_map(device, queue, view, &self.targets);
    }
}

/// What a renderer of another view draws of a body's simulation: its
/// surface (the bind group the water and the scene's caustics read), whether
/// it moves and the crest it may raise, as of the frame its owner was just
/// prepared for. Its follower steps nothing.
#[derive(Clone)]
pub(crate) struct Follow {
    bind_group: wgpu::BindGroup,
    moving: bool,
    pub(super) crest: f32,
}

impl WaterRenderer {
    /// What a renderer of another view follows of this one's simulation at
    /// `t` (this one prepared for it) with the body's parameters `p`.
    pub(crate) fn follow_of(&self, p: &WaterParams, t: f32) -> Follow {
        Follow {
            bind_group: self.sim_bind_group().clone(),
            moving: self.simulation_moves(p, t),
            crest: self.simulated_crest_at(p, t),
        }
    }

    /// Draws `follow`'s simulation from the next `prepare` on, stepping
    /// none of its own (`None`: its own again).
    pub(crate) fn set_follow(&mut self, follow: Option<Follow>) {
        self.follow = follow;
    }

    /// The simulation's bind group the frame reads: the followed one's, or its own.
    pub(super) fn sim_bind_group(&self) -> &wgpu::BindGroup {
        self.follow.as_ref().map_or(self.sim.bind_group(), |f| &f.bind_group)
    }

    /// Whether the simulated water moves at `t` (followed or its own).
    pub(super) fn simulation_moves(&self, p: &WaterParams, t: f32) -> bool {
        match &self.follow {
            Some(f) => f.moving,
            None => self.sim.moves_by(p, t, &self.pushes),
        }
    }
}
