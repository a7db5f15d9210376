//! Wakes: a floater, or an object the app moves, pushes the water by the
//! change of the volume it holds under the surface, step by step (as Evan
//! Wallace's sphere in WebGL Water does): a box dropped in makes a ring, a
//! bobbing one keeps making small rings, a hull moving along a course
//! leaves a wake. Each step's change becomes pushes of the simulation
//! (cosine bumps over the object's reach whose volume is that change), so a
//! wake is an input like any push: the same inputs, the same water.

use crate::bodies::world::WaterBodies;
use crate::interact::floater::{Floater, Floaters};
use crate::renderer::WaterRenderer;
use crate::simulation::Disturbance;
use crate::technique::frame::RenderError;
use glam::Vec2;

/// The volume of a push of 1 m strength and 1 m radius (m³): the integral
/// of `(1 + cos(pi r)) / 2` over the unit disc, `pi (1/2 - 2/pi^2)`.
pub const BUMP_VOLUME: f32 = std::f32::consts::PI * (0.5 - 2.0 / (std::f32::consts::PI * std::f32::consts::PI));

/// A change of volume whose push would be shallower than this (m) waits
/// for more: the simulation sums pushes per cell in whole micrometres.
const SHALLOWEST_PUSH: f32 = 1e-5;

/// The pushes of one floater's step, ending at `t`, into `out`.
pub(crate) fn wake_of_step(f: &mut Floater, t: f32, out: &mut Vec<Disturbance>) {
    let wake = f.desc().wake;
    if wake <= 0.0 {
        return;
    }
    let (here, volume) = (f.wet_at, f.submerged_volume());
    let r = f.reach().max(0.05);
    let push = |xz: Vec2, v: f32| Disturbance {
        x: xz.x,
        z: xz.y,
        radius: r,
        strength: (wake * v / (BUMP_VOLUME * r * r)).clamp(-100.0, 100.0),
        time_seconds: t,
    };
    let Some((was_at, was)) = f.last_wake_state() else {
        // Its first step: what it holds under water then was displaced
        // already (placed in the water, as a scene has it); only changes
        // make waves from here on (a crate dropped from above holds none).
        f.set_last_wake(here, volume);
        return;
    };
    if (here - was_at).length() < 0.05 * r {
        // In place (within a twentieth of its reach of where its volume was
        // pushed): the change alone (a bob), kept until it is worth a push.
        let change = volume - was;
        if (change / (BUMP_VOLUME * r * r)).abs() < SHALLOWEST_PUSH {
            return;
        }
        out.push(push(was_at, change));
        // Where the volume under water was pushed stays its place.
        f.set_last_wake(was_at, volume);
        return;
    } else {
        // Moved: the water comes back where it was, and goes where it is.
        if was > 0.0 {
            out.push(push(was_at, -was));
        }
        if volume > 0.0 {
            out.push(push(here, volume));
        }
    }
    f.set_last_wake(here, volume);
}

/// Where wakes are pushed: a renderer's simulation, or the bodies of water
/// (each push landing on the body under it).
pub trait WakeTarget {
    /// Pushes one wake push; what was stored (widened to the grid's cells
    /// with its volume kept), or `None` where no water is.
    fn push_wake(&mut self, d: Disturbance) -> Result<Option<Disturbance>, RenderError>;
    /// Takes away pushes given before (time went back).
    fn remove_wakes(&mut self, pushes: &[Disturbance]);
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
        Ok(())
    }

    /// The wake pushes made and not yet handed over.
    pub fn pending_wakes(&self) -> &[Disturbance] {
        &self.wakes_new
    }
}
