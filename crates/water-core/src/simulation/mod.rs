//! Water that moves: a height-field wave simulation on the GPU (compute
//! shaders `sim_step.wgsl`, `sim_push.wgsl`, `sim_ground.wgsl`,
//! `sim_surface.wgsl`), over a rectangle of the water, with the shore as
//! walls.
//!
//! - **Grid**: `sim_resolution` x `sim_resolution` cells of height and
//!   vertical velocity over the rectangle (`sim_area`: by default the
//!   scene's bounds), ping-ponged between two `Rgba32Float` textures.
//!   After a frame's last step one more pass writes the surface that the
//!   drawing shaders read: height, slope and curvature per cell, so a pixel
//!   blends four texels instead of computing the slope from sixteen.
//! - **Walls**: a top-down orthographic depth pass of the scene gives the
//!   ground under each cell; where it rises above the water the cell is a
//!   wall that waves reflect from; with `sim_shallow_water` waves run at
//!   `min(sim_wave_speed, sqrt(g * depth))`, so they slow and bend towards
//!   a beach.
//! - **Time**: fixed steps of `1 / steps_per_second` seconds, as many per
//!   second as stability needs: the Courant number `c dt / dx` is kept at
//!   most [`COURANT`] (0.5; the scheme is stable up to `1 / sqrt(2)`). A
//!   frame at time `t` is the simulation after `floor(t * steps_per_second)`
//!   steps from 0 with the disturbances whose time falls in each step: the
//!   same inputs give the same state whatever the frame rate, and going
//!   back in time simulates again from 0.
//! - **History**: simulating again (time went back, a push landed in the
//!   past, a simulation parameter changed) starts calm at most
//!   [`history_seconds`] before the frame: damping has shrunk any wave
//!   older than that to under [`HISTORY_FALLOFF`] of its height, so the
//!   cost of simulating again is bounded however long the water has been
//!   played with. A renderer may also be given a step budget per frame
//!   ([`crate::low_level::WaterRenderer::set_simulation_step_budget`]): the
//!   simulation then catches up over several frames instead of stalling one.
//! - **Volume**: the flux form moves as much water out of a cell as into its
//!   neighbour, and damping acts on velocity, so the sum of heights only
//!   changes by what pushes add.

use crate::gpu::formats::{DepthConvention, depth_only_view};
use crate::gpu::gpu_types::GpuSim;
use crate::gpu::gpu_util::{buffer_binding, sampler_entry, texture_entry, uniform_entry};
use crate::shaders;
use crate::technique::bounds::Aabb;
use crate::technique::params::{SimArea, WaterParams};
use crate::technique::targets::OffscreenFormats;
use crate::technique::view::{ClipMethod, PassView, ScenePass};
use glam::{Mat4, Vec3};

mod kernels;
mod step;

use kernels::*;

/// The largest Courant number `c dt / dx` the simulation steps with.
pub const COURANT: f32 = 0.5;
/// At least one step per frame at 60 frames per second.
pub const MIN_STEPS_PER_SECOND: u32 = 60;
/// At most this many steps per second: where the cells are so small that
/// the wave speed would need more, the speed is lowered to fit (and a
/// warning logged), so the simulation stays stable at any size.
pub const MAX_STEPS_PER_SECOND: u32 = 2400;
/// Steps recorded per submission.
const CHUNK: usize = 256;
/// Pushes applied in one step at most (rain beyond this is thinned).
pub const MAX_PUSHES_PER_STEP: usize = 4096;
/// A raindrop's depression at its centre, metres.
pub const RAIN_STRENGTH: f32 = 0.03;
/// Foam made per second where a crest stands twice the foam threshold above
/// the level (it saturates at 1).
pub const FOAM_RATE: f32 = 20.0;
/// A raindrop's radius: this many metres, or 1.5 cells where cells are larger.
pub const RAIN_RADIUS: f32 = 0.3;
/// Slot of one step's push range in the step buffer (the dynamic-offset alignment).
const STEP_SLOT: u64 = 256;
/// What is left of a wave after [`history_seconds`] of damping: a
/// simulation started calm that long before a frame differs from one run
/// from 0 by less than this fraction of the pushes' heights.
pub const HISTORY_FALLOFF: f32 = 1e-3;

/// Seconds of history a fresh simulation replays before a frame: damping
/// multiplies a wave's height by `exp(-damping t / 2)` (velocity falls by
/// `exp(-damping t)`), so after `2 ln(1 / HISTORY_FALLOFF) / damping`
/// seconds it is under `HISTORY_FALLOFF` of what it was. Unbounded
/// without damping.
pub fn history_seconds(damping: f32) -> f32 {
    if damping > 0.0 {
        2.0 * (1.0 / HISTORY_FALLOFF).ln() / damping
    } else {
        f32::INFINITY
    }
}

/// The step a fresh simulation starts from to reach step `target`:
/// `target` minus the history, never before the first step with something
/// to move (`events`: the steps of the pushes, sorted or not; `rain`: every
/// step has drops). `target` when nothing moves in the window.
pub fn replay_start(
    target: u64,
    steps_per_second: u32,
    damping: f32,
    events: impl IntoIterator<Item = u64>,
    rain: bool,
) -> u64 {
    let history = f64::from(history_seconds(damping)) * f64::from(steps_per_second);
    let earliest = if history.is_finite() {
        target.saturating_sub(history.ceil() as u64)
    } else {
        0
    };
    if rain {
        return earliest;
    }
    events
        .into_iter()
        .filter(|&s| s >= earliest)
        .min()
        .map_or(target, |s| s.min(target))
}

/// A push on the water at a point: a cosine-shaped depression of `strength`
/// metres at its centre and `radius` metres wide, at a time.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Disturbance {
    /// World x of the centre, metres.
    pub x: f32,
    /// World z of the centre, metres.
    pub z: f32,
    /// Metres; at least one cell is reached.
    pub radius: f32,
    /// Metres of depression at the centre (negative: a bump).
    pub strength: f32,
    /// Animation time of the push, seconds.
    pub time_seconds: f32,
}

impl Disturbance {
    /// A push of the default size (3 m wide, 0.5 m deep) at a point and time.
    pub fn at(x: f32, z: f32, time_seconds: f32) -> Self {
        Self {
            x,
            z,
            radius: 3.0,
            strength: 0.5,
            time_seconds,
        }
    }

    /// Why it cannot be used, if it cannot.
    pub fn validate(&self) -> Result<(), String> {
        let fields = [
            ("x", self.x),
            ("z", self.z),
            ("radius", self.radius),
            ("strength", self.strength),
            ("time", self.time_seconds),
        ];
        for (name, v) in fields {
            if !v.is_finite() {
                return Err(format!("disturbance {name} must be finite, got {v}"));
            }
        }
        if !(0.001..=1000.0).contains(&self.radius) {
            return Err(format!(
                "disturbance radius {} is out of range 0.001..=1000",
                self.radius
            ));
        }
        if self.strength.abs() > 100.0 {
            return Err(format!(
                "disturbance strength {} is out of range -100..=100",
                self.strength
            ));
        }
        if self.time_seconds < 0.0 {
            return Err(format!("disturbance time {} must not be negative", self.time_seconds));
        }
        Ok(())
    }
}

/// What the state depends on: when any of it changes, the simulation runs
/// again from time 0.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SimKey {
    rect: [f32; 4],
    resolution: u32,
    wave_speed: f32,
    damping: f32,
    shallow: bool,
    water_height: f32,
    rain_rate: f32,
    rain_seed: u32,
    scene_revision: u64,
    scene_bounds: Option<[f32; 6]>,
    /// Foam is simulated (its history starts over when it is switched on).
    foam: bool,
    foam_threshold: f32,
    foam_decay: f32,
}

/// The rectangle the simulation covers for these parameters and scene.
pub fn sim_rect(params: &WaterParams, scene_bounds: Option<Aabb>, open_water: bool) -> [f32; 4] {
    match params.sim_area {
        SimArea::Rect(r) => r,
        SimArea::Auto => match scene_bounds.filter(|b| !b.is_empty() && b.size().x > 0.0 && b.size().z > 0.0) {
            Some(b) => {
                // Open water around a model: twice its size, so rings fade before the edge.
                let grow = if open_water { 1.0 } else { 0.0 };
                let half = b.size() * 0.5 * (1.0 + grow);
                let c = b.center();
                [c.x - half.x, c.z - half.z, c.x + half.x, c.z + half.z]
            }
            None => [-32.0, -32.0, 32.0, 32.0],
        },
    }
}

/// Steps per second for a wave speed and the smaller cell size, and the
/// wave speed used (lowered where the cells are too small for it).
pub fn time_step(wave_speed: f32, cell: f32) -> (u32, f32) {
    let needed = (wave_speed / (COURANT * cell)).ceil();
    let steps = (needed.max(MIN_STEPS_PER_SECOND as f32) as u32).min(MAX_STEPS_PER_SECOND);
    let speed = wave_speed.min(COURANT * cell * steps as f32);
    (steps, speed)
}

/// A small, fast, seedable hash (splitmix64).
fn mix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

fn uniform01(seed: u64) -> f32 {
    (mix64(seed) >> 40) as f32 / (1u64 << 24) as f32
}

/// The raindrops of one step: a Poisson number of them (mean `rate * area
/// * dt`), placed uniformly over the rectangle, all from `(seed, step)`.
pub fn rain_drops(seed: u32, step: u64, rate: f32, rect: [f32; 4], dt: f32, radius: f32, out: &mut Vec<[f32; 4]>) {
    let area = (rect[2] - rect[0]) * (rect[3] - rect[1]);
    let mean = (rate * area * dt).max(0.0);
    if mean.is_nan() || mean <= 0.0 {
        return;
    }
    let key = (u64::from(seed) << 40) ^ step.wrapping_mul(0x2545_F491_4F6C_DD1D);
    let count = if mean < 30.0 {
        // Knuth: multiply uniforms until below e^-mean.
        let limit = (-mean).exp();
        let (mut k, mut p) = (0u64, 1.0f32);
        loop {
            p *= uniform01(key ^ (k + 1).wrapping_mul(0x9E37));
            if p <= limit || k > 200 {
                break k;
            }
            k += 1;
        }
    } else {
        // Normal approximation (Box-Muller).
        let (u1, u2) = (uniform01(key ^ 1).max(1e-7), uniform01(key ^ 2));
        let g = (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos();
        (mean + mean.sqrt() * g).round().max(0.0) as u64
    };
    for i in 0..count.min(MAX_PUSHES_PER_STEP as u64) {
        let h = key ^ (i + 1).wrapping_mul(0xD6E8_FEB8_6659_FD93);
        let (u, v) = (uniform01(h ^ 0xA5), uniform01(h ^ 0x5A));
        out.push([
            rect[0] + u * (rect[2] - rect[0]),
            rect[1] + v * (rect[3] - rect[1]),
            radius,
            RAIN_STRENGTH,
        ]);
    }
}

/// The wave simulation of one renderer. Made on first use by
/// [`crate::low_level::WaterRenderer`]; its state is read through
/// [`WaterSimulation::bind_group`] (group 2 of the water and the mesh scene).
pub struct WaterSimulation {
    available: bool,
    kernels: Option<Kernels>,
    grid: Option<Grid>,
    uniform: wgpu::Buffer,
    gpu: GpuSim,
    drops: wgpu::Buffer,
    drops_capacity: u64,
    ranges: wgpu::Buffer,
    /// The ground pass's target formats and depth convention.
    formats: OffscreenFormats,
    convention: DepthConvention,
    /// The render bind group: the surface (or a 1x1 zero before the grid).
    render_layout: wgpu::BindGroupLayout,
    /// Bilinear, clamped: one lookup blends the surface's four cells.
    surface_sampler: wgpu::Sampler,
    render_group: wgpu::BindGroup,
    step_groups: Option<[wgpu::BindGroup; 2]>,
    /// `[i]` makes the surface from `state[i]`.
    surface_groups: Option<[wgpu::BindGroup; 2]>,
    push_group: Option<wgpu::BindGroup>,
    range_group: Option<wgpu::BindGroup>,
    ground_group: Option<wgpu::BindGroup>,
    /// The body's map over the simulated rectangle (its coverage in A): the
    /// cells outside the outline are walls. 1x1 and full when there is none.
    outline: wgpu::TextureView,
    /// The body flows: its map's velocity carries the waves (advection).
    advect: bool,
    key: Option<SimKey>,
    ground_ready: bool,
    needs_clear: bool,
    steps_per_second: u32,
    steps_done: u64,
    current: usize,
    /// Whether any step with something to move has run since the reset.
    moved: bool,
    scratch_drops: Vec<[f32; 4]>,
    scratch_ranges: Vec<u8>,
    rect: [f32; 4],
    ground_range: (f32, f32),
    /// What the uniform holds, so an unchanged frame writes nothing.
    written: Option<GpuSim>,
    /// Steps one `advance` may run at most (`None`: all it needs).
    step_budget: Option<u64>,
    /// Steps the last `advance` left for later frames.
    behind: u64,
    /// The foam texture holds the latest state's foam.
    foam_fresh: bool,
}

fn dummy_state(device: &wgpu::Device) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("water::sim state (none)"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SURFACE_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        })
        .create_view(&Default::default())
}

impl WaterSimulation {
    /// `formats` and `convention`: the ground pass's, those of the offscreen
    /// passes (the scene draws it with the same pipelines).
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        formats: OffscreenFormats,
        convention: DepthConvention,
    ) -> Self {
        // wgpu's WebGL2 backend has no compute shaders (its limits say 0).
        let limits = device.limits();
        let available = limits.max_compute_workgroups_per_dimension >= 1024
            && limits.max_storage_textures_per_shader_stage > 0
            && limits.max_storage_buffers_per_shader_stage >= 2;
        let render_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water::simulation layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ..texture_entry(0)
                },
                uniform_entry(1, std::mem::size_of::<GpuSim>()),
                wgpu::BindGroupLayoutEntry {
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ..sampler_entry(2, true)
                },
                wgpu::BindGroupLayoutEntry {
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ..texture_entry(3)
                },
            ],
        });
        let surface_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("water::sim surface sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::sim uniform"),
            size: std::mem::size_of::<GpuSim>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let dummy = dummy_state(device);
        let render_group = render_group(device, &render_layout, [&dummy, &dummy], &uniform, &surface_sampler);
        let buffer = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        Self {
            available,
            formats,
            convention,
            kernels: None,
            grid: None,
            uniform,
            gpu: GpuSim::default(),
            drops: buffer("water::sim drops", 16 * 64, storage),
            drops_capacity: 64,
            ranges: buffer("water::sim step ranges", STEP_SLOT * CHUNK as u64, storage),
            render_layout,
            render_group,
            surface_sampler,
            step_groups: None,
            surface_groups: None,
            push_group: None,
            range_group: None,
            ground_group: None,
            outline: crate::gpu::maps::blank_body_map(device, queue),
            advect: false,
            key: None,
            ground_ready: false,
            needs_clear: true,
            steps_per_second: MIN_STEPS_PER_SECOND,
            steps_done: 0,
            current: 0,
            moved: false,
            scratch_drops: Vec::new(),
            scratch_ranges: Vec::new(),
            rect: [0.0; 4],
            ground_range: (1.0, -1.0),
            written: None,
            step_budget: None,
            behind: 0,
            foam_fresh: false,
        }
    }

    fn write_uniform(&mut self, queue: &wgpu::Queue, gpu: GpuSim) {
        if self.written != Some(gpu) {
            queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&gpu));
            self.written = Some(gpu);
        }
    }

    /// Whether this device can run the simulation (compute shaders and
    /// storage textures; not wgpu's WebGL2 backend).
    pub fn available(&self) -> bool {
        self.available
    }

    /// The layout of group 2 for shaders that read the height field
    /// (`shaders::WATER_SIMULATION`).
    pub fn layout(&self) -> &wgpu::BindGroupLayout {
        &self.render_layout
    }

    /// Group 2: the latest surface (height, slope, curvature) and its grid.
    pub fn bind_group(&self) -> &wgpu::BindGroup {
        &self.render_group
    }

    /// The grid's uniform, its latest state and its wave speeds (0 on
    /// walls: ground above the water, or outside a body's outline), for
    /// reading the surface at points (`SurfaceQuery`); `None` until the
    /// water has moved (the surface is then the unsimulated one).
    pub(crate) fn query_source(&self) -> Option<(&wgpu::Buffer, &wgpu::TextureView, &wgpu::TextureView)> {
        if !self.moved {
            return None;
        }
        let g = self.grid.as_ref()?;
        Some((&self.uniform, &g.state_views[self.current], &g.speed_view))
    }

    /// Whether the water has moved since the last reset (pushes or rain
    /// reached): until then the surface is exactly the unsimulated one.
    pub fn moved(&self) -> bool {
        self.moved
    }

    /// Whether the water will have moved once stepped to `time_seconds`
    /// (after `configure`): a pure function of the inputs, so a
    /// frame's shaders never depend on how it was reached.
    pub fn moves_by(&self, params: &WaterParams, time_seconds: f32, pushes: &[Disturbance]) -> bool {
        if !self.available || self.grid.is_none() {
            return false;
        }
        let f = f64::from(self.steps_per_second);
        let step_of = |t: f32| (f64::from(t.max(0.0)) * f).floor() as u64;
        let target = step_of(time_seconds);
        let first = if params.rain_rate > 0.0 {
            Some(0)
        } else {
            pushes.iter().map(|p| step_of(p.time_seconds)).min()
        };
        first.is_some_and(|s| target > s)
    }

    /// Steps the last advance left for later frames (with a step budget):
    /// the water shown is this many steps behind the frame's time.
    pub fn steps_behind(&self) -> u64 {
        self.behind
    }

    pub(crate) fn set_step_budget(&mut self, budget: Option<u32>) {
        self.step_budget = budget.map(u64::from);
    }

    /// Simulation steps per second of simulated time.
    pub fn steps_per_second(&self) -> u32 {
        self.steps_per_second
    }

    /// Steps taken since time 0 (including idle steps skipped).
    pub fn steps_done(&self) -> u64 {
        self.steps_done
    }

    /// The simulated rectangle `(min x, min z, max x, max z)`.
    pub fn rect(&self) -> [f32; 4] {
        self.rect
    }

    /// Whether a push can move any water: its disc meets the simulated
    /// rectangle (after the first frame has set the rectangle up). Outside
    /// it the surface is the unsimulated one and a push does nothing.
    pub fn reaches(&self, push: &Disturbance) -> bool {
        let [x0, z0, x1, z1] = self.rect;
        self.grid.is_some()
            && push.x + push.radius >= x0
            && push.x - push.radius <= x1
            && push.z + push.radius >= z0
            && push.z - push.radius <= z1
    }

    /// Cells per side.
    pub fn resolution(&self) -> u32 {
        self.grid.as_ref().map_or(0, |g| g.resolution)
    }

    /// The wave speed in use (lowered where cells are too small for the chosen one).
    pub fn wave_speed(&self) -> f32 {
        self.gpu.waves[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_step_keeps_the_courant_number() {
        // 6 m/s on 1 m cells: 12 steps would do, at least 60 are taken.
        assert_eq!(time_step(6.0, 1.0), (60, 6.0));
        // 50 m/s on 10 cm cells: 1000 steps, Courant 0.5.
        let (steps, speed) = time_step(50.0, 0.1);
        assert_eq!((steps, speed), (1000, 50.0));
        assert!(speed / steps as f32 / 0.1 <= COURANT + 1e-6);
        // Too small cells: the speed is lowered, never the stability.
        let (steps, speed) = time_step(50.0, 0.001);
        assert_eq!(steps, MAX_STEPS_PER_SECOND);
        assert!(speed / steps as f32 / 0.001 <= COURANT + 1e-6 && speed < 50.0);
    }

    #[test]
    fn simulating_again_replays_a_bounded_history() {
        // Default damping 0.25/s: a wave falls to 0.1% in 2 ln(1000) / 0.25 = 55.3 s.
        let h = history_seconds(0.25);
        assert!((h - 55.26).abs() < 0.01, "{h}");
        assert!((-0.25 * h / 2.0).exp() <= HISTORY_FALLOFF * 1.0001);
        assert!(history_seconds(0.0).is_infinite());
        let window = (h as f64 * 60.0).ceil() as u64; // 3316 steps at 60 steps per second
        // Ten minutes in, a push at 1 s and one 10 s ago: from the one in the window.
        let target = 600 * 60;
        assert_eq!(replay_start(target, 60, 0.25, [60, target - 600], false), target - 600);
        // Only the old push: nothing moves in the window, nothing to run.
        assert_eq!(replay_start(target, 60, 0.25, [60], false), target);
        // Rain: every step has drops, the whole window runs.
        assert_eq!(replay_start(target, 60, 0.25, [], true), target - window);
        // Early on the window reaches back to the first push, or to 0 for the rain.
        assert_eq!(replay_start(600, 60, 0.25, [120, 300], false), 120);
        assert_eq!(replay_start(600, 60, 0.25, [], true), 0);
        // Without damping nothing fades: from the first push however long ago.
        assert_eq!(replay_start(target, 60, 0.0, [60], false), 60);
        // A push after the frame moves nothing yet.
        assert_eq!(replay_start(100, 60, 0.25, [500], false), 100);
    }

    #[test]
    fn rain_is_seeded_and_has_its_rate() {
        let rect = [0.0, 0.0, 100.0, 100.0];
        let dt = 1.0 / 60.0;
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let mut total = 0usize;
        for step in 0..600 {
            a.clear();
            b.clear();
            rain_drops(7, step, 0.5, rect, dt, 0.3, &mut a);
            rain_drops(7, step, 0.5, rect, dt, 0.3, &mut b);
            assert_eq!(a, b, "same seed and step, same drops");
            total += a.len();
            assert!(
                a.iter()
                    .all(|d| (0.0..=100.0).contains(&d[0]) && (0.0..=100.0).contains(&d[1]))
            );
        }
        // 0.5 drops per second per m² over 10,000 m² for 10 s: 50,000 drops.
        assert!((total as f32 - 50_000.0).abs() < 1500.0, "{total}");
        let mut c = Vec::new();
        rain_drops(8, 5, 0.5, rect, dt, 0.3, &mut c);
        rain_drops(7, 5, 0.5, rect, dt, 0.3, &mut a);
        assert_ne!(a, c, "another seed, other drops");
    }

    #[test]
    fn the_area_follows_the_scene_or_the_parameters() {
        let b = Aabb::new(Vec3::new(-10.0, -1.0, -20.0), Vec3::new(10.0, 2.0, 20.0));
        let p = WaterParams::default();
        assert_eq!(sim_rect(&p, Some(b), false), [-10.0, -20.0, 10.0, 20.0]);
        assert_eq!(sim_rect(&p, Some(b), true), [-20.0, -40.0, 20.0, 40.0]);
        let r = WaterParams {
            sim_area: SimArea::Rect([1.0, 2.0, 3.0, 4.0]),
            ..p
        };
        assert_eq!(sim_rect(&r, Some(b), true), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(sim_rect(&p, None, false), [-32.0, -32.0, 32.0, 32.0]);
    }

    #[test]
    fn disturbances_are_checked() {
        assert!(Disturbance::at(1.0, 2.0, 0.5).validate().is_ok());
        let bad = Disturbance {
            radius: 0.0,
            ..Disturbance::at(0.0, 0.0, 0.0)
        };
        assert!(bad.validate().unwrap_err().contains("radius"));
        let bad = Disturbance {
            time_seconds: f32::NAN,
            ..Disturbance::at(0.0, 0.0, 0.0)
        };
        assert!(bad.validate().unwrap_err().contains("time"));
    }
}
