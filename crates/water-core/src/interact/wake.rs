//! Wakes: a floater, or an object the app moves, pushes the water by the
//! change of the volume it holds under the surface, step by step (as Evan
//! Wallace's sphere in WebGL Water does): a box dropped in makes a ring, a
//! bobbing one keeps making small rings, a hull moving along a course
//! leaves a wake. Each step's change becomes pushes of the simulation
//! (cosine bumps over the object's reach whose volume is that change), so a
//! wake is an input like any push: the same inputs, the same water.

use crate::bodies::world::WaterBodies;
use crate::error::RenderError;
use crate::interact::floater::Floaters;
use crate::renderer::WaterRenderer;
use crate::simulation::Disturbance;

/// Where wakes are pushed: a renderer's simulation, or the bodies of water
/// (each push landing on the body under it).
pub trait WakeTarget {
    /// Pushes one wake push; what was stored (widened to the grid's cells
    /// with its volume kept), or `None` where no water is.
    fn push_wake(&mut self, d: Disturbance) -> Result<Option<Disturbance>, RenderError>;
    /// Takes away pushes given before (time went back).
    fn remove_wakes(&mut self, pushes: &[Disturbance]);
    /// Pushes before this time are spent and forgotten by the target, so
    /// the floaters need not keep them to take away
    /// ([`WaterRenderer::pushes_kept_since`]).
    fn kept_since(&self) -> f32 {
        f32::NEG_INFINITY
    }
}

/// At least 2.5 cells wide (a narrower bump is lost between the cells'
/// centres), with its volume kept.
fn widened(d: Disturbance, r: &WaterRenderer) -> Disturbance {
    let sim = r.simulation();
    let rect = sim.rect();
    let n = sim.resolution();
    if n == 0 {
        return d;
    }
    let cell = ((rect[2] - rect[0]) / n as f32).max((rect[3] - rect[1]) / n as f32);
    let least = 2.5 * cell;
    if d.radius >= least {
        return d;
    }
    let k = (d.radius / least).powi(2);
    Disturbance {
        radius: least,
        strength: d.strength * k,
        ..d
    }
}

impl WakeTarget for WaterRenderer {
    fn push_wake(&mut self, d: Disturbance) -> Result<Option<Disturbance>, RenderError> {
        let d = widened(d, self);
        self.push_disturbance(d)?;
        Ok(Some(d))
    }

    fn remove_wakes(&mut self, pushes: &[Disturbance]) {
        self.remove_disturbances(pushes);
    }

    fn kept_since(&self) -> f32 {
        self.pushes_kept_since()
    }
}

impl WakeTarget for WaterBodies {
    fn push_wake(&mut self, d: Disturbance) -> Result<Option<Disturbance>, RenderError> {
        let Some(i) = self.body_at(d.x, d.z) else {
            return Ok(None);
        };
        let r = self.renderer(i).expect("a body's renderer");
        let d = widened(d, r);
        self.push_disturbance_on(i, d)?;
        Ok(Some(d))
    }

    fn remove_wakes(&mut self, pushes: &[Disturbance]) {
        self.remove_disturbances(pushes);
    }

    fn kept_since(&self) -> f32 {
        self.pushes_kept_since()
    }
}

impl Floaters {
    /// Hands the wakes made since the last call to `target` (and first takes
    /// away those that time going back undid). Call it each frame after
    /// [`Floaters::advance_to`], before the water's `prepare`.
    pub fn push_wakes(&mut self, target: &mut dyn WakeTarget) -> Result<(), RenderError> {
        if !self.wakes_undone.is_empty() {
            target.remove_wakes(&self.wakes_undone);
            self.wakes_undone.clear();
        }
        for d in self.wakes_new.drain(..) {
            if let Some(stored) = target.push_wake(d)? {
                self.wakes_sent.push(stored);
            }
        }
        // The pushes the target has forgotten need not be taken away: once
        // a second more of them is spent, they go (a bounded list).
        let since = target.kept_since();
        if since >= self.wakes_forgotten_before + 1.0 {
            self.wakes_sent.retain(|d| d.time_seconds >= since);
            self.wakes_forgotten_before = since;
        }
        Ok(())
    }

    /// The wake pushes made and not yet handed over.
    pub fn pending_wakes(&self) -> &[Disturbance] {
        &self.wakes_new
    }
}
