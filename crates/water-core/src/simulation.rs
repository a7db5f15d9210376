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
//!   ([`crate::WaterRenderer::set_simulation_step_budget`]): the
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

struct Grid {
    resolution: u32,
    /// Height and velocity, ping-ponged: `state[current]` holds the latest.
    state: [wgpu::Texture; 2],
    state_views: [wgpu::TextureView; 2],
    /// What the drawing shaders read (`sim_surface.wgsl`): height, slope
    /// and curvature per cell, made from `state[current]` after the steps.
    surface_view: wgpu::TextureView,
    /// The foam the water draws (r), made with the surface from the state's w.
    foam_view: wgpu::TextureView,
    speed: wgpu::Texture,
    speed_view: wgpu::TextureView,
    pushed: wgpu::Buffer,
    ground_color: wgpu::TextureView,
    ground_depth: wgpu::TextureView,
    /// The ground's depth aspect, read by `sim_ground.wgsl`.
    ground_depth_sample: wgpu::TextureView,
}

impl Grid {
    fn new(device: &wgpu::Device, resolution: u32, formats: OffscreenFormats) -> Self {
        let texture = |label: &str, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: resolution,
                    height: resolution,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let state_usage =
            wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
        let state = [
            texture("water::sim state a", wgpu::TextureFormat::Rgba32Float, state_usage),
            texture("water::sim state b", wgpu::TextureFormat::Rgba32Float, state_usage),
        ];
        let speed = texture("water::sim speed", wgpu::TextureFormat::Rgba32Float, state_usage);
        let surface = texture("water::sim surface", SURFACE_FORMAT, state_usage);
        let foam = texture("water::sim foam", SURFACE_FORMAT, state_usage);
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let ground_depth = texture("water::sim ground depth", formats.depth, attachment);
        Self {
            resolution,
            state_views: [view(&state[0]), view(&state[1])],
            state,
            surface_view: view(&surface),
            foam_view: view(&foam),
            speed_view: view(&speed),
            speed,
            pushed: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("water::sim pushes"),
                size: 4 * u64::from(resolution) * u64::from(resolution),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            ground_color: view(&texture("water::sim ground color", formats.color, attachment)),
            ground_depth: view(&ground_depth),
            ground_depth_sample: depth_only_view(&ground_depth),
        }
    }
}

/// The pipelines and layouts, made once.
struct Kernels {
    step: wgpu::ComputePipeline,
    clear: wgpu::ComputePipeline,
    push: wgpu::ComputePipeline,
    ground: wgpu::ComputePipeline,
    surface: wgpu::ComputePipeline,
    /// The same, writing the foam texture too.
    surface_foam: wgpu::ComputePipeline,
    /// A step that simulates the foam too.
    step_foam: wgpu::ComputePipeline,
    step_layout: wgpu::BindGroupLayout,
    surface_layout: wgpu::BindGroupLayout,
    push_layout: wgpu::BindGroupLayout,
    ground_layout: wgpu::BindGroupLayout,
    range_layout: wgpu::BindGroupLayout,
}

/// The surface the drawing shaders read: half floats, so that one filtered
/// lookup blends its four cells (32-bit floats cannot be filtered everywhere).
const SURFACE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

fn storage_texture_entry(binding: u32, format: wgpu::TextureFormat) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture {
            access: wgpu::StorageTextureAccess::WriteOnly,
            format,
            view_dimension: wgpu::TextureViewDimension::D2,
        },
        count: None,
    }
}

fn float_texture_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn storage_entry(binding: u32, read_only: bool, dynamic: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: dynamic,
            min_binding_size: None,
        },
        count: None,
    }
}

fn compute_uniform_entry() -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        visibility: wgpu::ShaderStages::COMPUTE,
        ..uniform_entry(0, std::mem::size_of::<GpuSim>())
    }
}

impl Kernels {
    /// `advect`: the step carries the water along the flow (a river).
    fn new(device: &wgpu::Device, convention: DepthConvention, advect: bool) -> Self {
        let layout = |label, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        let step_layout = layout(
            "water::sim step layout",
            &[
                compute_uniform_entry(),
                float_texture_entry(1, wgpu::ShaderStages::COMPUTE),
                storage_texture_entry(2, wgpu::TextureFormat::Rgba32Float),
                float_texture_entry(3, wgpu::ShaderStages::COMPUTE),
                storage_entry(4, false, false),
            ],
        );
        let push_layout = layout(
            "water::sim push layout",
            &[
                compute_uniform_entry(),
                storage_entry(1, true, false),
                storage_entry(2, false, false),
            ],
        );
        let range_layout = layout("water::sim step range layout", &[storage_entry(0, true, true)]);
        let surface_layout = layout(
            "water::sim surface layout",
            &[
                compute_uniform_entry(),
                float_texture_entry(1, wgpu::ShaderStages::COMPUTE),
                storage_texture_entry(2, SURFACE_FORMAT),
                storage_texture_entry(3, SURFACE_FORMAT),
            ],
        );
        let ground_layout = layout(
            "water::sim ground layout",
            &[
                compute_uniform_entry(),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                storage_texture_entry(2, wgpu::TextureFormat::Rgba32Float),
                // The body's outline (`bodies::body_map`): walls outside it.
                float_texture_entry(3, wgpu::ShaderStages::COMPUTE),
            ],
        );
        let pipeline_with = |label: &str,
                             source: &str,
                             entry: &str,
                             layouts: &[&wgpu::BindGroupLayout],
                             extra: &[(&'static str, f64)]| {
            let module = crate::gpu::gpu_util::shader_module(device, label, source);
            let layout = crate::gpu::gpu_util::pipeline_layout(device, label, layouts);
            // The ground's depth runs as the scene's pipelines write it; a
            // flowing body's step advects.
            let constants: Vec<(&str, f64)> = [
                ("REVERSED_DEPTH", f64::from(u8::from(convention.is_reversed()))),
                ("ADVECTION", f64::from(u8::from(advect))),
            ]
            .into_iter()
            .chain(extra.iter().copied())
            .filter(|(name, _)| source.contains(&format!("override {name}")))
            .collect();
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                cache: None,
            })
        };
        let pipeline = |label: &str, source: &str, entry: &str, layouts: &[&wgpu::BindGroupLayout]| {
            pipeline_with(label, source, entry, layouts, &[])
        };
        Self {
            step: pipeline("water::sim step", shaders::SIM_STEP, "step", &[&step_layout]),
            step_foam: pipeline_with(
                "water::sim step with foam",
                shaders::SIM_STEP,
                "step",
                &[&step_layout],
                &[("FOAM", 1.0)],
            ),
            clear: pipeline("water::sim clear", shaders::SIM_STEP, "clear", &[&step_layout]),
            push: pipeline(
                "water::sim push",
                shaders::SIM_PUSH,
                "push",
                &[&push_layout, &range_layout],
            ),
            ground: pipeline("water::sim ground", shaders::SIM_GROUND, "ground", &[&ground_layout]),
            surface: pipeline(
                "water::sim surface",
                shaders::SIM_SURFACE,
                "surface",
                &[&surface_layout],
            ),
            surface_foam: pipeline_with(
                "water::sim surface and foam",
                shaders::SIM_SURFACE,
                "surface",
                &[&surface_layout],
                &[("FOAM", 1.0)],
            ),
            step_layout,
            surface_layout,
            push_layout,
            ground_layout,
            range_layout,
        }
    }
}

/// The wave simulation of one renderer. Made on first use by
/// [`crate::WaterRenderer`]; its state is read through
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
            outline: crate::bodies::body_map::blank_body_map(device, queue),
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

    /// The grid's uniform and its latest state, for reading the surface at
    /// points (`SurfaceQuery`); `None` until the water has moved (the
    /// surface is then the unsimulated one).
    pub(crate) fn query_source(&self) -> Option<(&wgpu::Buffer, &wgpu::TextureView)> {
        if !self.moved {
            return None;
        }
        let g = self.grid.as_ref()?;
        Some((&self.uniform, &g.state_views[self.current]))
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

    /// Reconfigures for this frame's parameters and scene. Returns true when
    /// the ground must be read again (then call [`Self::ground_view`] and
    /// draw the scene into [`Self::ground_targets`], then [`Self::finish_ground`]).
    pub(crate) fn configure(
        &mut self,
        device: &wgpu::Device,
        params: &WaterParams,
        scene_bounds: Option<Aabb>,
        open_water: bool,
        scene_revision: u64,
    ) -> bool {
        if !self.available {
            return false;
        }
        let rect = sim_rect(params, scene_bounds, open_water);
        let resolution = params.sim_resolution.clamp(64, 1024);
        let key = SimKey {
            rect,
            resolution,
            wave_speed: params.sim_wave_speed,
            damping: params.sim_damping,
            shallow: params.sim_shallow_water,
            water_height: params.water_height,
            rain_rate: params.rain_rate,
            rain_seed: params.rain_seed,
            scene_revision,
            scene_bounds: scene_bounds.map(|b| [b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z]),
            foam: params.foam_strength > 0.0,
            foam_threshold: params.foam_threshold,
            foam_decay: params.foam_decay,
        };
        if self.key == Some(key) {
            return !self.ground_ready;
        }
        self.key = Some(key);
        self.ground_ready = false;
        self.rect = rect;
        let kernels_missing = self.kernels.is_none();
        if kernels_missing {
            self.kernels = Some(Kernels::new(device, self.convention, self.advect));
        }
        if self.grid.as_ref().map(|g| g.resolution) != Some(resolution) {
            self.grid = Some(Grid::new(device, resolution, self.formats));
            self.step_groups = None;
        }
        let cell = [
            (rect[2] - rect[0]) / resolution as f32,
            (rect[3] - rect[1]) / resolution as f32,
        ];
        let (steps, speed) = time_step(params.sim_wave_speed, cell[0].min(cell[1]));
        if speed < params.sim_wave_speed {
            log::warn!(
                "sim_wave_speed {} m/s is too fast for {:.3} m cells; simulating at {speed:.2} m/s",
                params.sim_wave_speed,
                cell[0].min(cell[1])
            );
        }
        self.steps_per_second = steps;
        let dt = 1.0 / steps as f32;
        let (top, bottom) = match scene_bounds.filter(|b| !b.is_empty()) {
            Some(b) => (
                b.max.y.max(params.water_height) + 1.0,
                b.min.y.min(params.water_height) - 1.0,
            ),
            None => (params.water_height + 100.0, params.water_height - 100.0),
        };
        self.ground_range = (top, bottom);
        self.gpu = GpuSim {
            rect,
            grid: [resolution as f32, cell[0], cell[1], dt],
            waves: [
                speed,
                (-params.sim_damping * dt).exp(),
                f32::from(u8::from(params.sim_shallow_water)),
                params.water_height,
            ],
            ground: [top, bottom, 1.0, 0.0],
            foam: [
                params.foam_threshold,
                0.1f32.powf(dt / params.foam_decay),
                FOAM_RATE * dt,
                0.0,
            ],
        };
        self.rebuild_groups(device);
        self.needs_clear = true;
        true
    }

    fn rebuild_groups(&mut self, device: &wgpu::Device) {
        let (Some(k), Some(g)) = (&self.kernels, &self.grid) else {
            return;
        };
        let tex = wgpu::BindingResource::TextureView;
        let uniform = || buffer_binding(&self.uniform, 0, std::mem::size_of::<GpuSim>());
        let step = |from: usize| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("water::sim step"),
                layout: &k.step_layout,
                entries: &entries(vec![
                    uniform(),
                    tex(&g.state_views[from]),
                    tex(&g.state_views[1 - from]),
                    tex(&g.speed_view),
                    g.pushed.as_entire_binding(),
                ]),
            })
        };
        self.step_groups = Some([step(0), step(1)]);
        self.surface_groups = Some([0, 1].map(|from| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("water::sim surface"),
                layout: &k.surface_layout,
                entries: &entries(vec![
                    uniform(),
                    tex(&g.state_views[from]),
                    tex(&g.surface_view),
                    tex(&g.foam_view),
                ]),
            })
        }));
        self.push_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::sim push"),
            layout: &k.push_layout,
            entries: &entries(vec![
                uniform(),
                self.drops.as_entire_binding(),
                g.pushed.as_entire_binding(),
            ]),
        }));
        self.range_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::sim step range"),
            layout: &k.range_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &self.ranges,
                    offset: 0,
                    size: wgpu::BufferSize::new(8),
                }),
            }],
        }));
        self.ground_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::sim ground"),
            layout: &k.ground_layout,
            entries: &entries(vec![
                uniform(),
                tex(&g.ground_depth_sample),
                tex(&g.speed_view),
                tex(&self.outline),
            ]),
        }));
        self.render_group = render_group(
            device,
            &self.render_layout,
            [&g.surface_view, &g.foam_view],
            &self.uniform,
            &self.surface_sampler,
        );
    }

    /// Walls outside a body's outline (its map over the simulated rectangle,
    /// which is the body's extent), or none. The ground is read again and
    /// the water starts over.
    pub(crate) fn set_outline(&mut self, device: &wgpu::Device, outline: wgpu::TextureView, flows: bool) {
        self.outline = outline;
        self.ground_ready = false;
        self.needs_clear = true;
        if flows != self.advect {
            // The step kernel is made for one or the other: made again, and
            // the grid configured again, at the next frame.
            self.advect = flows;
            self.kernels = None;
            self.key = None;
        }
        self.rebuild_groups(device);
    }

    /// The top-down orthographic view the ground is read with (no clipping,
    /// depth 0 at the top of the scene, 1 at its bottom).
    pub(crate) fn ground_view(&self) -> Option<PassView<'static>> {
        let g = self.grid.as_ref()?;
        let r = self.rect;
        let (top, bottom) = self.ground_range;
        let centre = Vec3::new((r[0] + r[2]) * 0.5, top, (r[1] + r[3]) * 0.5);
        let view = glam::camera::rh::view::look_at_mat4(centre, centre - Vec3::Y, Vec3::NEG_Z);
        let (hw, hd) = ((r[2] - r[0]) * 0.5, (r[3] - r[1]) * 0.5);
        let forward = glam::camera::rh::proj::directx::orthographic(-hw, hw, -hd, hd, 0.0, top - bottom);
        let proj = self.convention.clip_from_forward() * forward;
        let m: Mat4 = proj * view;
        Some(PassView {
            pass: ScenePass::Ground,
            clip_from_world: m,
            world_from_clip: m.inverse(),
            view_from_world: view,
            clip_from_view: proj,
            eye: centre,
            clip_plane: crate::technique::mirror::NO_CLIP_PLANE,
            clip: ClipMethod::None,
            mirrored: false,
            color_format: self.formats.color,
            depth_format: self.formats.depth,
            depth: self.convention,
            sample_count: 1,
            size: (g.resolution, g.resolution),
            projection_scale_px: g.resolution as f32 / (2.0 * hw).max(1e-6),
            bind_group: None,
            simulation: None,
        })
    }

    /// The colour and depth targets of the ground pass.
    pub(crate) fn ground_targets(&self) -> Option<(&wgpu::TextureView, &wgpu::TextureView)> {
        self.grid.as_ref().map(|g| (&g.ground_color, &g.ground_depth))
    }

    /// After the ground pass: turns its depth into walls and wave speeds.
    pub(crate) fn finish_ground(&mut self, queue: &wgpu::Queue, encoder: &mut wgpu::CommandEncoder) {
        let gpu = self.gpu;
        self.write_uniform(queue, gpu);
        let (Some(k), Some(g), Some(group)) = (&self.kernels, &self.grid, &self.ground_group) else {
            return;
        };
        let groups = g.resolution.div_ceil(8);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("water::sim ground"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&k.ground);
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups(groups, groups, 1);
        self.ground_ready = true;
    }

    /// Forgets the state: the next advance starts again from time 0.
    pub(crate) fn reset(&mut self) {
        self.needs_clear = true;
    }

    /// Steps the simulation to `time_seconds` with `pushes` and the rain,
    /// submitting the work; from 0 again if time went back. `timestamps`:
    /// a query set and the indices the first pass begins and the last ends
    /// with. Returns the steps run.
    pub(crate) fn advance(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        params: &WaterParams,
        time_seconds: f32,
        pushes: &[Disturbance],
        timestamps: Option<(&wgpu::QuerySet, u32, u32)>,
    ) -> u64 {
        if !self.available || self.grid.is_none() || !self.ground_ready {
            return 0;
        }
        let f = self.steps_per_second;
        let step_of = |t: f32| (f64::from(t.max(0.0)) * f64::from(f)).floor() as u64;
        let target = step_of(time_seconds);
        let rain = params.rain_rate > 0.0;
        // The water draws foam: the surface pass writes its texture too.
        let foam = params.foam_strength > 0.0;
        if target < self.steps_done {
            self.needs_clear = true;
        }
        if self.needs_clear {
            self.clear_state(device, queue);
            self.needs_clear = false;
        }
        if !self.moved {
            // Calm water: nothing moves before the first push (or the rain)
            // within the history.
            let events = pushes.iter().map(|p| step_of(p.time_seconds));
            let start = replay_start(target, f, params.sim_damping, events, rain);
            self.steps_done = self.steps_done.max(start);
        }
        let goal = self
            .step_budget
            .map_or(target, |b| target.min(self.steps_done.saturating_add(b.max(1))));
        let dt = 1.0 / f as f32;
        let cell = self.gpu.grid[1].max(self.gpu.grid[2]);
        let rain_radius = RAIN_RADIUS.max(1.5 * cell);
        let mut ran = 0;
        let mut first_pass = true;
        while self.steps_done < goal {
            let count = ((goal - self.steps_done) as usize).min(CHUNK);
            // This chunk's pushes, step by step.
            self.scratch_drops.clear();
            self.scratch_ranges.clear();
            let mut per_step = Vec::with_capacity(count);
            for s in 0..count as u64 {
                let step = self.steps_done + s;
                let first = self.scratch_drops.len();
                // (The pushes are sorted by time: this step's are a run of them.)
                let from = pushes.partition_point(|p| step_of(p.time_seconds) < step);
                for p in pushes[from..].iter().take_while(|p| step_of(p.time_seconds) == step) {
                    if self.scratch_drops.len() - first < MAX_PUSHES_PER_STEP {
                        self.scratch_drops
                            .push([p.x, p.z, p.radius.max(0.5 * cell), p.strength]);
                    }
                }
                if rain {
                    rain_drops(
                        params.rain_seed,
                        step,
                        params.rain_rate,
                        self.rect,
                        dt,
                        rain_radius,
                        &mut self.scratch_drops,
                    );
                }
                let n = self.scratch_drops.len() - first;
                per_step.push(n as u32);
                let mut slot = [0u8; STEP_SLOT as usize];
                slot[..4].copy_from_slice(&(first as u32).to_le_bytes());
                slot[4..8].copy_from_slice(&(n as u32).to_le_bytes());
                self.scratch_ranges.extend_from_slice(&slot);
            }
            self.ensure_drop_capacity(device, self.scratch_drops.len() as u64);
            if !self.scratch_drops.is_empty() {
                queue.write_buffer(&self.drops, 0, bytemuck::cast_slice(&self.scratch_drops));
            }
            queue.write_buffer(&self.ranges, 0, &self.scratch_ranges);
            let mut gpu = self.gpu;
            gpu.ground[3] = 1.0;
            self.write_uniform(queue, gpu);
            let last = self.steps_done + count as u64 >= goal;
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("water::sim steps"),
            });
            {
                let (Some(k), Some(g), Some(steps), Some(push), Some(range), Some(surface)) = (
                    &self.kernels,
                    &self.grid,
                    &self.step_groups,
                    &self.push_group,
                    &self.range_group,
                    &self.surface_groups,
                ) else {
                    return ran;
                };
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("water::sim steps"),
                    timestamp_writes: timestamps.and_then(|(query_set, begin, end)| {
                        (first_pass || last).then_some(wgpu::ComputePassTimestampWrites {
                            query_set,
                            beginning_of_pass_write_index: first_pass.then_some(begin),
                            end_of_pass_write_index: last.then_some(end),
                        })
                    }),
                });
                let groups = g.resolution.div_ceil(8);
                for (s, &n) in per_step.iter().enumerate() {
                    if n > 0 {
                        pass.set_pipeline(&k.push);
                        pass.set_bind_group(0, push, &[]);
                        pass.set_bind_group(1, range, &[(s as u64 * STEP_SLOT) as u32]);
                        pass.dispatch_workgroups(n, 1, 1);
                    }
                    pass.set_pipeline(if foam { &k.step_foam } else { &k.step });
                    pass.set_bind_group(0, &steps[self.current], &[]);
                    pass.dispatch_workgroups(groups, groups, 1);
                    self.current = 1 - self.current;
                }
                if last {
                    // What the water and the scene draw with: once a frame.
                    pass.set_pipeline(if foam { &k.surface_foam } else { &k.surface });
                    pass.set_bind_group(0, &surface[self.current], &[]);
                    pass.dispatch_workgroups(groups, groups, 1);
                }
            }
            queue.submit([encoder.finish()]);
            first_pass = false;
            self.steps_done += count as u64;
            ran += count as u64;
            self.moved = true;
        }
        if ran > 0 {
            self.foam_fresh = foam;
        } else if foam && !self.foam_fresh {
            // Foam switched on with no step to run: its texture from the state.
            self.refresh_surface(device, queue, true);
        }
        self.behind = target.saturating_sub(self.steps_done);
        let mut gpu = self.gpu;
        gpu.ground[3] = f32::from(u8::from(self.moved));
        gpu.ground[2] = 2.0
            * pushes
                .iter()
                .filter(|p| p.time_seconds <= time_seconds)
                .map(|p| p.strength.abs())
                .fold(if rain { RAIN_STRENGTH } else { 0.0 }, f32::max);
        self.write_uniform(queue, gpu);
        ran
    }

    /// Makes the surface (and with `foam`, the foam texture) from the latest state.
    fn refresh_surface(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, foam: bool) {
        let (Some(k), Some(g), Some(surface)) = (&self.kernels, &self.grid, &self.surface_groups) else {
            return;
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("water::sim surface"),
        });
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(if foam { &k.surface_foam } else { &k.surface });
            pass.set_bind_group(0, &surface[self.current], &[]);
            let groups = g.resolution.div_ceil(8);
            pass.dispatch_workgroups(groups, groups, 1);
        }
        queue.submit([encoder.finish()]);
        self.foam_fresh = foam;
    }

    fn ensure_drop_capacity(&mut self, device: &wgpu::Device, needed: u64) {
        if needed <= self.drops_capacity {
            return;
        }
        let capacity = needed.next_power_of_two();
        self.drops = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::sim drops"),
            size: 16 * capacity,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.drops_capacity = capacity;
        self.rebuild_groups(device);
    }

    /// Zeroes both states, the surface and the push sums.
    fn clear_state(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) {
        let gpu = self.gpu;
        self.write_uniform(queue, gpu);
        let (Some(k), Some(g), Some(steps), Some(surface)) =
            (&self.kernels, &self.grid, &self.step_groups, &self.surface_groups)
        else {
            return;
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("water::sim reset"),
        });
        encoder.clear_buffer(&g.pushed, 0, None);
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&k.clear);
            let groups = g.resolution.div_ceil(8);
            for group in steps {
                pass.set_bind_group(0, group, &[]);
                pass.dispatch_workgroups(groups, groups, 1);
            }
            // The surface (and foam) of the zeroed state.
            pass.set_pipeline(&k.surface_foam);
            pass.set_bind_group(0, &surface[0], &[]);
            pass.dispatch_workgroups(groups, groups, 1);
        }
        queue.submit([encoder.finish()]);
        self.foam_fresh = true;
        self.steps_done = 0;
        self.current = 0;
        self.moved = false;
    }

    /// Reads the latest heights and velocities back (blocking; for tests and
    /// tools, never per frame): `resolution * resolution` `[h, v]`, row by row
    /// along +z.
    pub fn read_state(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Vec<[f32; 2]>> {
        let g = self.grid.as_ref()?;
        let texels = crate::readback::read_texture_floats(device, queue, &g.state[self.current]).ok()?;
        Some(texels.into_iter().map(|t| [t[0], t[1]]).collect())
    }

    /// Reads the foam per cell back (0..1; blocking, for tests and tools),
    /// row by row along +z.
    pub fn read_foam(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Vec<f32>> {
        let g = self.grid.as_ref()?;
        let texels = crate::readback::read_texture_floats(device, queue, &g.state[self.current]).ok()?;
        Some(texels.into_iter().map(|t| t[3]).collect())
    }

    /// Reads the wave speed squared and water depth per cell back (blocking;
    /// for tests): `c^2` is 0 on walls.
    pub fn read_speeds(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Vec<[f32; 2]>> {
        let g = self.grid.as_ref()?;
        let texels = crate::readback::read_texture_floats(device, queue, &g.speed).ok()?;
        Some(texels.into_iter().map(|t| [t[0], t[1]]).collect())
    }
}

/// Bind group entries numbered in order.
fn entries(list: Vec<wgpu::BindingResource<'_>>) -> Vec<wgpu::BindGroupEntry<'_>> {
    list.into_iter()
        .enumerate()
        .map(|(i, resource)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource,
        })
        .collect()
}

fn render_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    [state, foam]: [&wgpu::TextureView; 2],
    uniform: &wgpu::Buffer,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("water::simulation"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(state),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: buffer_binding(uniform, 0, std::mem::size_of::<GpuSim>()),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: wgpu::BindingResource::TextureView(foam),
            },
        ],
    })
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
