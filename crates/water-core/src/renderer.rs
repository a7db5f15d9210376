//! The water technique. Each frame, top to bottom:
//!
//! 1. **inputs**: a [`Frame`] (camera, parameters, time, debug view) and a
//!    scene that draws itself ([`SceneDrawer`]);
//! 2. **views and uniforms** ([`WaterRenderer::prepare`]): the mirror, the
//!    clip planes (or oblique projections), the water's area and
//!    parameters, written once; the scene prepares itself for those views;
//! 3. **the passes** ([`WaterRenderer::render`]): the scene draws itself
//!    into the reflection and refraction targets, then the water and the
//!    scene's main pass go into the caller's target, depth-tested together;
//! 4. **the image**: the caller's target.
//!
//! The renderer knows nothing of meshes or chunks: the scene does.

use crate::blit::Blitter;
use crate::bounds::Aabb;
use crate::culling::Frustum;
use crate::frame::{DebugView, Frame, RenderError, check_size};
use crate::gpu_timer::{GpuTimer, Pass, PassTimings};
use crate::gpu_types::{GpuWater, UNIFORM_ALIGN};
use crate::params::{ClipMode, FresnelModel, SpecularModel, WaterParams};
use crate::pass_views::{FrameViewData, ViewSetup, WaterArea, compute_views, water_area};
use crate::simulation::{Disturbance, RAIN_STRENGTH, WaterSimulation};
use crate::sky::Sky;
use crate::stats::{FrameStats, PassStats};
use crate::targets::{DEPTH_FORMAT, Targets};
use crate::view::{ClipMethod, FrameViews, PassView, SceneDrawer, ScenePass, ViewUniforms};
use crate::water_pass::{WaterPass, WaterVariant};
use glam::{Vec3, Vec4};

/// What a renderer draws into: the format and size of the caller's colour
/// target, and the format of the depth buffer the water is tested against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaterRendererDescriptor {
    pub color_format: wgpu::TextureFormat,
    /// `Depth32Float` by default; any depth format the app's main pass uses.
    pub depth_format: wgpu::TextureFormat,
    pub size: (u32, u32),
}

impl WaterRendererDescriptor {
    /// A target of `color_format` and `size`, with a `Depth32Float` depth buffer.
    pub fn new(color_format: wgpu::TextureFormat, size: (u32, u32)) -> Self {
        Self {
            color_format,
            depth_format: DEPTH_FORMAT,
            size,
        }
    }
}

/// Switches for the renderer's optimisations and its GPU timer, so
/// benchmarks and tests can compare a frame with and without each. None
/// changes the picture. (The mesh scene has its own: [`crate::MeshTuning`].)
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderTuning {
    /// Draw the water before the scene's main pass, so what lies under the
    /// surface fails the depth test and is never shaded. Default on.
    pub water_first: bool,
    /// Compile out of the water shader what its parameters leave unused
    /// (detail normals at strength 0, water depth with no shore softness
    /// or absorption, rejection when off). Default on.
    pub specialize_shaders: bool,
    /// Time each pass with timestamp queries, where the device has
    /// `Features::TIMESTAMP_QUERY` ([`WaterRenderer::pass_timings`]). Default
    /// off: it costs queries, a resolve and a readback every frame.
    pub gpu_timestamps: bool,
}

impl Default for RenderTuning {
    fn default() -> Self {
        Self {
            water_first: true,
            specialize_shaders: true,
            gpu_timestamps: false,
        }
    }
}

/// Cells per side of the water grid when the surface is displaced (Gerstner
/// waves, or the simulation moving); they grow with the distance from the eye.
pub const WAVE_GRID_CELLS: u32 = 128;

/// The colour the offscreen targets are cleared to before the scene draws.
const REFLECTION_CLEAR: wgpu::Color = wgpu::Color {
    r: 0.5,
    g: 0.6,
    b: 0.7,
    a: 1.0,
};
const REFRACTION_CLEAR: wgpu::Color = wgpu::Color {
    r: 0.02,
    g: 0.06,
    b: 0.07,
    a: 1.0,
};

/// What the prepared frame records.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Passes {
    offscreen: bool,
    main: bool,
    water: bool,
}

/// The planar water renderer. See the module docs for the frame it draws.
pub struct WaterRenderer {
    color_format: wgpu::TextureFormat,
    depth_format: wgpu::TextureFormat,
    hardware_clip_available: bool,
    views: ViewUniforms,
    view_data: FrameViewData,
    water_uniform: GpuWater,
    water: WaterPass,
    water_variant: WaterVariant,
    water_grid_cells: u32,
    sky: Sky,
    blitter: Blitter,
    blit_reflection: wgpu::BindGroup,
    blit_refraction: wgpu::BindGroup,
    targets: Targets,
    debug_view: DebugView,
    passes: Passes,
    clip: ClipMethod,
    area: WaterArea,
    timer: Option<GpuTimer>,
    tuning: RenderTuning,
    time_seconds: f32,
    sim: WaterSimulation,
    /// The pushes of the frame's inputs, sorted by time.
    pushes: Vec<Disturbance>,
    /// Steps the last `prepare` simulated (for tests and the readout).
    sim_steps_last: u64,
}

impl WaterRenderer {
    /// Creates the renderer for a target of `descriptor`'s formats and size.
    /// Hardware clip distances are used where the device was created with
    /// `Features::CLIP_DISTANCES` and the scene implements them.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        descriptor: &WaterRendererDescriptor,
    ) -> Result<Self, RenderError> {
        let size = descriptor.size;
        check_size(device, size.0, size.1)?;
        if !descriptor.depth_format.has_depth_aspect() {
            return Err(RenderError::NotADepthFormat(descriptor.depth_format));
        }
        let defaults = WaterParams::default();
        let views = ViewUniforms::new(device);
        let targets = Targets::new(
            device,
            size,
            defaults.reflection_scale,
            defaults.refraction_scale,
            descriptor.depth_format,
        );
        let sim = WaterSimulation::new(device);
        let water = WaterPass::new(
            device,
            queue,
            &views.layout,
            sim.layout(),
            descriptor.color_format,
            descriptor.depth_format,
            &targets,
            WAVE_GRID_CELLS,
        );
        let sky = Sky::new(device, &views.layout, descriptor.color_format, descriptor.depth_format);
        let blitter = Blitter::new(device, descriptor.color_format);
        let (blit_reflection, blit_refraction) = Self::blit_bind_groups(device, &blitter, &targets);
        let camera = crate::camera::Camera::framing(&Aabb::new(Vec3::splat(-1.0), Vec3::ONE), 55.0);
        let view_data = compute_views(&ViewSetup {
            camera: &camera,
            params: &defaults,
            time_seconds: 0.0,
            output_size: size,
            reflection_size: size,
            refraction_size: size,
            output_format: descriptor.color_format,
            depth_format: descriptor.depth_format,
            clip: ClipMethod::Oblique,
            open_water: false,
            crest: 0.0,
        });
        Ok(Self {
            color_format: descriptor.color_format,
            depth_format: descriptor.depth_format,
            hardware_clip_available: device.features().contains(wgpu::Features::CLIP_DISTANCES),
            views,
            view_data,
            water_uniform: GpuWater::default(),
            water,
            water_variant: WaterVariant::default(),
            water_grid_cells: 1,
            sky,
            blitter,
            blit_reflection,
            blit_refraction,
            targets,
            debug_view: DebugView::Final,
            passes: Passes::default(),
            clip: ClipMethod::Oblique,
            area: WaterArea {
                extent: [0.0; 4],
                fade: (0.0, 0.0),
                open_water: false,
            },
            timer: GpuTimer::new(device, queue),
            tuning: RenderTuning::default(),
            time_seconds: 0.0,
            sim,
            pushes: Vec::new(),
            sim_steps_last: 0,
        })
    }

    fn blit_bind_groups(
        device: &wgpu::Device,
        blitter: &Blitter,
        targets: &Targets,
    ) -> (wgpu::BindGroup, wgpu::BindGroup) {
        (
            blitter.bind_group(device, "water::blit reflection", &targets.reflection.color_view),
            blitter.bind_group(device, "water::blit refraction", &targets.refraction.color_view),
        )
    }

    fn rebuild_targets(
        &mut self,
        device: &wgpu::Device,
        size: (u32, u32),
        reflection_scale: f32,
        refraction_scale: f32,
    ) {
        self.targets = Targets::new(device, size, reflection_scale, refraction_scale, self.depth_format);
        self.water.rebuild_bind_group(device, &self.targets);
        (self.blit_reflection, self.blit_refraction) = Self::blit_bind_groups(device, &self.blitter, &self.targets);
    }

    // ---- What the app builds its pipelines from, before the first frame.

    /// The layout of group 0 of every scene pass: the pass's view as a
    /// [`GpuWaterView`] uniform (WGSL: [`crate::shaders::WATER_VIEW`]).
    pub fn view_layout(&self) -> &wgpu::BindGroupLayout {
        &self.views.layout
    }

    /// Format of the caller's colour target (the main pass).
    pub fn output_format(&self) -> wgpu::TextureFormat {
        self.color_format
    }

    /// Format of the depth buffer of the main pass.
    pub fn depth_format(&self) -> wgpu::TextureFormat {
        self.depth_format
    }

    /// Formats of the reflection and refraction targets: (colour, depth).
    pub fn offscreen_formats(&self) -> (wgpu::TextureFormat, wgpu::TextureFormat) {
        (crate::targets::OFFSCREEN_FORMAT, DEPTH_FORMAT)
    }

    /// Output size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.targets.output_size
    }

    /// Sizes of the reflection and refraction targets.
    pub fn offscreen_sizes(&self) -> ((u32, u32), (u32, u32)) {
        let s = |t: &wgpu::Texture| (t.width(), t.height());
        (s(&self.targets.reflection.color), s(&self.targets.refraction.color))
    }

    /// Whether the device offers hardware clip distances.
    pub fn hardware_clip_available(&self) -> bool {
        self.hardware_clip_available
    }

    /// The clip mode the last `prepare` used for the offscreen passes.
    pub fn active_clip_mode(&self) -> ClipMode {
        match self.clip {
            ClipMethod::Hardware => ClipMode::Hardware,
            ClipMethod::Discard => ClipMode::Discard,
            ClipMethod::Oblique | ClipMethod::None => ClipMode::Oblique,
        }
    }

    /// Resizes the output; rebuilds only size-dependent textures and bind groups.
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<(), RenderError> {
        check_size(device, size.0, size.1)?;
        if size != self.targets.output_size {
            let (a, b) = (self.targets.reflection_scale, self.targets.refraction_scale);
            self.rebuild_targets(device, size, a, b);
        }
        Ok(())
    }

    /// Replaces the DU/DV map (RG around 0.5 are the offset; tileable).
    pub fn set_dudv_map(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, image: &image::RgbaImage) {
        self.water.set_dudv_map(device, queue, image, &self.targets);
    }

    /// Replaces the normal map (tangent-space, B up; tileable).
    pub fn set_normal_map(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, image: &image::RgbaImage) {
        self.water.set_normal_map(device, queue, image, &self.targets);
    }

    /// The optimisations in use.
    pub fn tuning(&self) -> RenderTuning {
        self.tuning
    }

    /// Switches optimisations on or off (from the next `prepare`).
    pub fn set_tuning(&mut self, tuning: RenderTuning) {
        self.tuning = tuning;
    }

    // ---- The wave simulation's inputs.

    /// Pushes the water at a point at a time (the frame's inputs include every
    /// push made so far: a frame at time `t` is the simulation stepped from 0
    /// to `t` with them). A push before the simulated time makes the next
    /// frame simulate again from 0.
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
    fn simulated_crest(&self, p: &WaterParams) -> f32 {
        if !self.sim.available() {
            return 0.0;
        }
        let rain = if p.rain_rate > 0.0 { RAIN_STRENGTH } else { 0.0 };
        let t = self.time_seconds;
        2.0 * self
            .pushes
            .iter()
            .filter(|d| d.time_seconds <= t)
            .map(|d| d.strength.abs())
            .fold(rain, f32::max)
    }

    // ---- Views and uniforms.

    /// The clip method of the offscreen passes for this scene and mode.
    fn resolve_clip(&self, mode: ClipMode, scene: &dyn SceneDrawer) -> Result<ClipMethod, RenderError> {
        let support = scene.clip_support();
        let hardware = self.hardware_clip_available && support.hardware;
        match mode {
            ClipMode::Auto if hardware => Ok(ClipMethod::Hardware),
            ClipMode::Auto if support.discard => Ok(ClipMethod::Discard),
            ClipMode::Auto | ClipMode::Oblique => Ok(ClipMethod::Oblique),
            ClipMode::Hardware if !self.hardware_clip_available => Err(RenderError::HardwareClipUnsupported),
            ClipMode::Hardware if !support.hardware => {
                Err(RenderError::ClipModeNotImplementedByScene { mode: "hardware" })
            }
            ClipMode::Hardware => Ok(ClipMethod::Hardware),
            ClipMode::Discard if !support.discard => {
                Err(RenderError::ClipModeNotImplementedByScene { mode: "discard" })
            }
            ClipMode::Discard => Ok(ClipMethod::Discard),
        }
    }

    /// Writes every uniform of the frame and lets the scene prepare its
    /// draws for the frame's views. Rebuilds the offscreen targets only when
    /// a resolution scale changed.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        scene: &mut dyn SceneDrawer,
    ) -> Result<(), RenderError> {
        let p = &frame.params;
        p.validate()?;
        frame.camera.validate()?;
        self.clip = self.resolve_clip(p.clip_mode, scene)?;
        if !self
            .targets
            .matches(self.targets.output_size, p.reflection_scale, p.refraction_scale)
        {
            self.rebuild_targets(device, self.targets.output_size, p.reflection_scale, p.refraction_scale);
        }
        self.debug_view = frame.view;
        self.time_seconds = frame.time_seconds;
        self.area = water_area(p, scene.auto_water_extent(), scene.bounds(), &frame.camera);
        let ground_needed = self
            .sim
            .configure(device, p, scene.bounds(), self.area.open_water, scene.revision());
        let crest = self.simulated_crest(p);
        let (reflection_size, refraction_size) = self.offscreen_sizes();
        self.view_data = compute_views(&ViewSetup {
            camera: &frame.camera,
            params: p,
            time_seconds: frame.time_seconds,
            output_size: self.targets.output_size,
            reflection_size,
            refraction_size,
            output_format: self.color_format,
            depth_format: self.depth_format,
            clip: self.clip,
            open_water: self.area.open_water,
            crest,
        });
        let ground = if ground_needed { self.sim.ground_view() } else { None };
        let moving = self.sim.moves_by(p, frame.time_seconds, &self.pushes);
        let eye_below = self.view_data.eye_below_water;
        self.passes = self.passes_to_run(frame.view, self.water_in_view(p, crest));
        if let Some(timer) = &mut self.timer {
            if self.tuning.gpu_timestamps {
                let Passes { offscreen, main, water } = self.passes;
                timer.begin_frame(device, [offscreen, offscreen, main, water, true]);
            } else {
                timer.pause();
            }
        }
        let views = &self.view_data.views;
        let run = self.passes;
        let frame_views = FrameViews {
            params: p,
            time_seconds: frame.time_seconds,
            eye_below_water: eye_below,
            water_drawn: run.water,
            simulation_moved: moving,
            reflection: run.offscreen.then_some(views[ScenePass::Reflection.index()]),
            refraction: run.offscreen.then_some(views[ScenePass::Refraction.index()]),
            main: run.main.then_some(views[ScenePass::Main.index()]),
            ground,
        };
        scene.prepare(device, queue, &frame_views);
        // The views' uniforms (the ground's too) before the ground pass reads them.
        self.write_uniforms(queue, p, frame.view, ground.as_ref());
        if let Some(ground) = ground {
            self.read_ground(device, queue, scene, ground);
        }
        let timestamps = self
            .timer
            .as_ref()
            .filter(|_| self.tuning.gpu_timestamps)
            .and_then(|t| t.query_indices(Pass::Simulation));
        self.sim_steps_last = self
            .sim
            .advance(device, queue, p, frame.time_seconds, &self.pushes, timestamps);
        if let Some(timer) = &mut self.timer {
            timer.set_ran(Pass::Simulation, self.sim_steps_last > 0);
        }
        // Flat water is one quad; waves, and a moving simulation, need a grid.
        self.water_grid_cells = if p.wave_amplitude > 0.0 || moving {
            WAVE_GRID_CELLS
        } else {
            1
        };
        self.water_uniform.waves[3] = self.water_grid_cells as f32;
        self.water.write(queue, &self.water_uniform);
        self.choose_water_shader(device, p, eye_below, moving);
        Ok(())
    }

    /// The ground under the simulated water: the scene drawn from above into
    /// the simulation's depth target, turned into walls and wave speeds.
    fn read_ground(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &dyn SceneDrawer,
        ground: PassView<'_>,
    ) {
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("water::ground pass"),
        });
        if let Some((color, depth)) = self.sim.ground_targets() {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("water::ground pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: color,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Discard,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let view = PassView {
                bind_group: Some(self.views.bind_group(ScenePass::Ground)),
                simulation: Some(self.sim.bind_group()),
                ..ground
            };
            scene.draw(&mut pass, &view);
        }
        self.sim.finish_ground(queue, &mut encoder);
        queue.submit([encoder.finish()]);
    }

    fn water_in_view(&self, p: &WaterParams, sim_crest: f32) -> bool {
        let e = self.area.extent;
        let h = p.water_height;
        let crest = p.max_wave_height() + sim_crest;
        let water_box = Aabb::new(Vec3::new(e[0], h - crest, e[1]), Vec3::new(e[2], h + crest, e[3]));
        Frustum::from_clip_from_world(&self.view_data.views[ScenePass::Main.index()].clip_from_world)
            .intersects(&water_box)
    }

    fn passes_to_run(&self, view: DebugView, water: bool) -> Passes {
        match view {
            DebugView::Reflection | DebugView::Refraction => Passes {
                offscreen: true,
                main: false,
                water: false,
            },
            DebugView::Scene => Passes {
                offscreen: false,
                main: true,
                water: false,
            },
            DebugView::Final | DebugView::Fresnel | DebugView::Depth | DebugView::Normals | DebugView::Height => {
                Passes {
                    offscreen: water,
                    main: true,
                    water,
                }
            }
        }
    }

    fn write_uniforms(&mut self, queue: &wgpu::Queue, p: &WaterParams, view: DebugView, ground: Option<&PassView<'_>>) {
        let mut slots = [0u8; crate::view::VIEW_BUFFER_SIZE as usize];
        let ground_gpu = ground.map(|g| crate::pass_views::gpu_view(g, &self.view_data.gpu[0]));
        for (i, v) in self.view_data.gpu.iter().chain(ground_gpu.as_ref()).enumerate() {
            let bytes = bytemuck::bytes_of(v);
            slots[i * UNIFORM_ALIGN..i * UNIFORM_ALIGN + bytes.len()].copy_from_slice(bytes);
        }
        queue.write_buffer(&self.views.buffer, 0, &slots);
        let depth_row = |pass: ScenePass| {
            crate::oblique::view_depth_row(&self.view_data.views[pass.index()].world_from_clip).to_array()
        };
        let (fade_start, fade_end) = self.area.fade;
        self.water_uniform = GpuWater {
            tint: Vec3::from(p.water_tint).extend(p.tint_strength).to_array(),
            surface: [p.water_height, p.distortion_strength, p.wave_speed, p.dudv_tiling],
            optics: [
                p.fresnel_power,
                p.specular_shininess,
                p.specular_strength,
                p.normal_flatness,
            ],
            extent: self.area.extent,
            mode: [view.shader_mode(), fade_start, fade_end, 0.0],
            depth: [p.shore_softness, 0.0, 0.0, f32::from(u8::from(p.foreground_rejection))],
            absorption: Vec3::from(p.absorption).extend(p.edge_fade).to_array(),
            deep_color: Vec3::from(p.deep_color).extend(p.underwater_fog).to_array(),
            waves: [
                p.wave_amplitude,
                p.wave_length,
                p.wave_steepness,
                self.water_grid_cells as f32,
            ],
            shading: Vec4::new(p.normal_map_strength, 0.0, 0.0, 0.0).to_array(),
            refraction_depth_row: depth_row(ScenePass::Refraction),
            reflection_depth_row: depth_row(ScenePass::Reflection),
        };
    }

    /// Picks the water shader variant, compiling what this frame cannot use
    /// out of it, and makes it if it was not made before.
    fn choose_water_shader(&mut self, device: &wgpu::Device, p: &WaterParams, eye_below: bool, moving: bool) {
        let generic = !self.tuning.specialize_shaders;
        self.water_variant = WaterVariant {
            simulation: moving,
            underwater: eye_below,
            blinn: p.specular_model == SpecularModel::Blinn,
            schlick: p.fresnel_model == FresnelModel::Schlick,
            detail_normals: p.normal_map_strength > 0.0 || generic,
            depth_effects: p.shore_softness > 0.0
                || p.absorption.iter().any(|&a| a > 0.0)
                || self.debug_view == DebugView::Depth
                || generic,
            rejection: p.foreground_rejection || generic,
        };
        if self.passes.water {
            self.water.ensure(device, self.water_variant);
        }
    }

    /// Water shader variants made so far (each is made once, the first time a frame needs it).
    pub fn pipeline_variants(&self) -> usize {
        self.water.variant_count()
    }

    /// A pass's view for the frame last prepared, with its bind group.
    pub fn pass_view(&self, pass: ScenePass) -> PassView<'_> {
        let i = pass.index().min(self.view_data.views.len() - 1);
        PassView {
            bind_group: Some(self.views.bind_group(pass)),
            simulation: Some(self.sim.bind_group()),
            ..self.view_data.views[i]
        }
    }

    /// The main pass's view: what the app draws its own main pass with.
    pub fn main_view(&self) -> PassView<'_> {
        self.pass_view(ScenePass::Main)
    }

    /// Whether the water surface is drawn this frame.
    pub fn water_drawn(&self) -> bool {
        self.passes.water
    }

    /// The area the water covers this frame: `(min x, min z, max x, max z)`.
    pub fn water_extent(&self) -> [f32; 4] {
        self.area.extent
    }

    /// GPU time of each pass of a recent frame (a frame or two behind), where
    /// the device has `Features::TIMESTAMP_QUERY` and
    /// [`RenderTuning::gpu_timestamps`] is on; `None` otherwise or until the
    /// first results arrive.
    pub fn pass_timings(&self) -> Option<PassTimings> {
        self.timer.as_ref().and_then(GpuTimer::latest)
    }

    /// What the prepared frame records, pass by pass, with the scene's own
    /// draws from `scene_stats` (e.g. [`crate::MeshScene::pass_stats`]).
    pub fn frame_stats(&self, scene_stats: impl Fn(ScenePass) -> PassStats) -> FrameStats {
        let with_sky = |pass: ScenePass, sky: bool, recorded: bool| {
            if !recorded {
                return PassStats::default();
            }
            let mut s = scene_stats(pass);
            s.recorded = true;
            if sky {
                s.pipelines += 1;
                s.bind_groups += 1;
                s.draws += 1;
                s.triangles += 1;
            }
            s
        };
        let Passes { offscreen, main, water } = self.passes;
        let cells = u64::from(self.water_grid_cells);
        FrameStats {
            reflection: with_sky(ScenePass::Reflection, true, offscreen),
            refraction: with_sky(ScenePass::Refraction, self.view_data.eye_below_water, offscreen),
            water: if water {
                PassStats {
                    recorded: true,
                    pipelines: 1,
                    bind_groups: 3,
                    simulation: true,
                    scene_buffers: false,
                    draws: 1,
                    triangles: 2 * cells * cells,
                }
            } else {
                PassStats::default()
            },
            scene: with_sky(ScenePass::Main, true, main),
        }
    }

    // ---- The passes.

    fn offscreen_pass(&self, encoder: &mut wgpu::CommandEncoder, scene: &dyn SceneDrawer, pass: ScenePass) {
        let (target, clear, timed) = match pass {
            ScenePass::Reflection => (&self.targets.reflection, REFLECTION_CLEAR, Pass::Reflection),
            _ => (&self.targets.refraction, REFRACTION_CLEAR, Pass::Refraction),
        };
        let mut rpass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(if pass == ScenePass::Reflection {
                "water::reflection pass"
            } else {
                "water::refraction pass"
            }),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: self.timer.as_ref().and_then(|t| t.pass_writes(timed)),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let view = self.pass_view(pass);
        scene.draw(&mut rpass, &view);
        // The sky fills what the scene left: always in the mirror, and in the
        // refraction only when the eye is under water (it then looks up).
        if pass == ScenePass::Reflection || self.view_data.eye_below_water {
            self.sky.draw(&mut rpass, self.views.bind_group(pass), true);
        }
    }

    /// Records the reflection and refraction passes (the scene drawing itself
    /// into the offscreen targets), if the frame needs them. With the split
    /// API, call this, then [`WaterRenderer::draw_water`] in your main pass.
    pub fn render_offscreen(&self, encoder: &mut wgpu::CommandEncoder, scene: &dyn SceneDrawer) {
        if self.passes.offscreen {
            self.offscreen_pass(encoder, scene, ScenePass::Reflection);
            self.offscreen_pass(encoder, scene, ScenePass::Refraction);
        }
    }

    /// Records the water surface into the app's own main pass (colour of
    /// [`WaterRenderer::output_format`], depth of [`WaterRenderer::depth_format`],
    /// one sample). It is depth-tested against what the pass holds and
    /// writes depth, so what the app draws after it is hidden under the
    /// surface. Nothing when the water is not drawn this frame.
    pub fn draw_water(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.passes.water {
            self.water.draw(
                pass,
                self.views.bind_group(ScenePass::Main),
                self.sim.bind_group(),
                self.water_variant,
                self.water_grid_cells,
            );
        }
    }

    /// Records the sky into the app's main pass, after its scene: it fills
    /// only what is still at the far plane (depth test `LessEqual`).
    pub fn draw_sky(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.sky.draw(pass, self.views.bind_group(ScenePass::Main), false);
    }

    /// Copies this frame's timestamps for reading back (`render` does this;
    /// with the split API, call it once after your passes).
    pub fn resolve_timestamps(&self, encoder: &mut wgpu::CommandEncoder) {
        if let Some(timer) = &self.timer {
            timer.resolve(encoder);
        }
    }

    fn main_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        load: bool,
        timed: Pass,
    ) -> wgpu::RenderPass<'e> {
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: if load {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(wgpu::Color::BLACK)
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: if load {
                        wgpu::LoadOp::Load
                    } else {
                        wgpu::LoadOp::Clear(1.0)
                    },
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: self.timer.as_ref().and_then(|t| t.pass_writes(timed)),
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    fn blit_pass(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView, source: &wgpu::BindGroup) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("water::blit pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.blitter.draw(&mut pass, source);
    }

    /// Records the whole frame into `target` (the renderer's format and
    /// size) with the renderer's own depth buffer. Never submits.
    pub fn render(&self, encoder: &mut wgpu::CommandEncoder, scene: &dyn SceneDrawer, target: &wgpu::TextureView) {
        self.render_to(encoder, scene, target, &self.targets.main_depth_view);
    }

    /// Records the whole frame into the app's colour target and depth
    /// buffer (cleared here): the offscreen passes, then the water, then the
    /// scene's main pass and the sky, depth-tested against the water (the
    /// water first, so what lies under the surface is never shaded).
    pub fn render_to(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) {
        self.render_offscreen(encoder, scene);
        match self.debug_view {
            DebugView::Reflection => self.blit_pass(encoder, color, &self.blit_reflection),
            DebugView::Refraction => self.blit_pass(encoder, color, &self.blit_refraction),
            _ => {}
        }
        let Passes { main, water, .. } = self.passes;
        let water_first = self.tuning.water_first;
        if water && water_first {
            let mut pass = self.main_pass(encoder, "water::water pass", color, depth, false, Pass::Water);
            self.draw_water(&mut pass);
        }
        if main {
            let mut pass = self.main_pass(
                encoder,
                "water::main pass",
                color,
                depth,
                water && water_first,
                Pass::Scene,
            );
            scene.draw(&mut pass, &self.main_view());
            self.draw_sky(&mut pass);
        }
        if water && !water_first {
            let mut pass = self.main_pass(encoder, "water::water pass", color, depth, main, Pass::Water);
            self.draw_water(&mut pass);
        }
        self.resolve_timestamps(encoder);
    }
}
