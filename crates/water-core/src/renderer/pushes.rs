//! The wave simulation's inputs: the pushes (disturbances) a frame is
//! simulated with, the step budget, and the crest the simulation raises.

use super::*;

impl WaterRenderer {
    /// Pushes the water at a point at a time (the frame's inputs include every
    /// push made so far: a frame at time `t` is the simulation stepped from 0
    /// to `t` with them). A push before the simulated time makes the next
    /// frame simulate again from 0.
    ///
    /// A push that lies wholly outside the simulated rectangle (the scene's
    /// bounds or `sim_area`; [`WaterSimulation::rect`] once a frame is
    /// prepared) is kept and moves nothing: [`WaterSimulation::reaches`]
    /// (through [`WaterRenderer::simulation`]) says whether it lands. For an
    /// app's own scene the rectangle is its [`SceneDrawer::bounds`], often
    /// tighter than the water drawn.
    ///
    /// Pushes are kept as inputs until spent: the damping's history
    /// ([`crate::low_level::history_seconds`], 55 s at the default
    /// `sim_damping` 0.25) before the time simulated, after which their
    /// waves are damped to a few thousandths of their height, a fresh simulation
    /// would not replay them, and they are forgotten, so a long run's list
    /// stays bounded. Going back in time simulates again without them: a
    /// frame at `t` after the latest frame at `T` misses the pushes between
    /// `t` minus the history and `T` minus the history (none when going
    /// back less than a frame's worth; an app that rewinds far keeps its
    /// own list and hands it over with [`WaterRenderer::set_disturbances`]).
    pub fn push_disturbance(&mut self, d: Disturbance) -> Result<(), RenderError> {
        d.validate().map_err(RenderError::Disturbance)?;
        let at = self.pushes.partition_point(|p| p.time_seconds <= d.time_seconds);
        if d.time_seconds < self.time_seconds {
            self.sim.reset();
        }
        self.pushes.insert(at, d);
        Ok(())
    }

    /// Replaces every push (the simulation starts over when they differ).
    pub fn set_disturbances(&mut self, pushes: &[Disturbance]) -> Result<(), RenderError> {
        for d in pushes {
            d.validate().map_err(RenderError::Disturbance)?;
        }
        let mut sorted = pushes.to_vec();
        sorted.sort_by(|a, b| a.time_seconds.total_cmp(&b.time_seconds));
        if sorted != self.pushes {
            self.pushes = sorted;
            self.sim.reset();
        }
        Ok(())
    }

    /// Removes the pushes equal to any of `pushes` (a floater's wake that
    /// time going back undid); the simulation starts over when one had
    /// already moved the water. Returns how many went.
    pub fn remove_disturbances(&mut self, pushes: &[Disturbance]) -> usize {
        if pushes.is_empty() {
            return 0;
        }
        let bits = |d: &Disturbance| [d.x, d.z, d.radius, d.strength, d.time_seconds].map(f32::to_bits);
        let removed: std::collections::HashSet<[u32; 5]> = pushes.iter().map(bits).collect();
        let gone = |d: &Disturbance| removed.contains(&bits(d));
        let before = self.pushes.len();
        let earliest = self
            .pushes
            .iter()
            .filter(|d| gone(d))
            .map(|d| d.time_seconds)
            .fold(f32::INFINITY, f32::min);
        self.pushes.retain(|d| !gone(d));
        if earliest < self.time_seconds {
            self.sim.reset();
        }
        before - self.pushes.len()
    }

    /// Forgets the pushes spent: those more than the damping's history
    /// ([`crate::simulation::history_seconds`]: a wave is under
    /// `HISTORY_FALLOFF` of its height after it) before the time simulated.
    /// Stepping on, they move nothing more; a simulation started afresh at
    /// any later time replays from its own history's start and never reads
    /// them; and a long run keeps a bounded list (a floater's wake pushes a
    /// few hundred a second). Without damping nothing is forgotten.
    pub(super) fn forget_spent_pushes(&mut self, damping: f32) {
        let history = crate::simulation::history_seconds(damping);
        if !history.is_finite() {
            return;
        }
        let simulated = self.sim.steps_done() as f64 / f64::from(self.sim.steps_per_second().max(1));
        let horizon = (simulated - f64::from(history)) as f32;
        if horizon <= self.kept_since {
            return;
        }
        self.kept_since = horizon;
        let spent = self.pushes.partition_point(|d| d.time_seconds < horizon);
        self.pushes.drain(..spent);
    }

    /// The time before which pushes were spent and forgotten (see
    /// [`WaterRenderer::push_disturbance`]); minus infinity until then.
    pub fn pushes_kept_since(&self) -> f32 {
        self.kept_since
    }

    /// Forgets every push and the simulated state: calm water again.
    pub fn clear_disturbances(&mut self) {
        self.pushes.clear();
        self.sim.reset();
    }

    /// The pushes so far, by time.
    pub fn disturbances(&self) -> &[Disturbance] {
        &self.pushes
    }

    /// The wave simulation (its grid, time step, state readback for tests).
    pub fn simulation(&self) -> &WaterSimulation {
        &self.sim
    }

    /// Simulation steps the last `prepare` ran.
    pub fn simulation_steps_last_frame(&self) -> u64 {
        self.sim_steps_last
    }

    /// At most `budget` simulation steps per `prepare` (`None`, the default:
    /// every step the frame's time needs, so a frame depends only on its
    /// inputs). For interactive use: after a change that simulates again,
    /// the water catches up over several frames instead of stalling one;
    /// [`WaterSimulation::steps_behind`] says how far it still has to go.
    pub fn set_simulation_step_budget(&mut self, budget: Option<u32>) {
        self.sim.set_step_budget(budget);
    }

    /// The layout of the simulation's bind group (group 2 of shaders that
    /// read the water's heights: [`crate::shaders::WATER_SIMULATION`]).
    pub fn simulation_layout(&self) -> &wgpu::BindGroupLayout {
        self.sim.layout()
    }

    /// How high the simulated water may rise above (or sink below) the plane:
    /// twice the strongest push so far (a ring meeting another), or a
    /// raindrop's. The clip planes reach past it.
    pub(super) fn simulated_crest(&self, p: &WaterParams) -> f32 {
        self.simulated_crest_at(p, self.time_seconds)
    }

    /// The same at time `t`.
    pub(crate) fn simulated_crest_at(&self, p: &WaterParams, t: f32) -> f32 {
        if let Some(f) = &self.follow {
            return f.crest;
        }
        if !self.sim.available() {
            return 0.0;
        }
        let rain = if p.rain_rate > 0.0 { RAIN_STRENGTH } else { 0.0 };
        2.0 * self
            .pushes
            .iter()
            .filter(|d| d.time_seconds <= t)
            .map(|d| d.strength.abs())
            .fold(rain, f32::max)
    }
}
