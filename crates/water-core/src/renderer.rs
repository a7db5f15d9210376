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

use crate::gpu::formats::{DepthConvention, offscreen_color_format};
use crate::gpu::gpu_timer::{GpuTimer, Pass, PassTimings};
use crate::gpu::gpu_types::{GpuWater, UNIFORM_ALIGN};
use crate::simulation::{Disturbance, RAIN_STRENGTH, WaterSimulation};
use crate::technique::blit::Blitter;
use crate::technique::bounds::Aabb;
use crate::technique::culling::Frustum;
use crate::technique::frame::{DebugView, Frame, RenderError, check_size};
use crate::technique::params::{ClipMode, FresnelModel, SpecularModel, WaterParams};
use crate::technique::pass_views::{FrameViewData, ViewSetup, WaterArea, compute_views, water_area};
use crate::technique::sky::Sky;
use crate::technique::stats::{FrameStats, PassStats};
use crate::technique::targets::{DEPTH_FORMAT, MainFormats, OffscreenFormats, Targets};
use crate::technique::view::{ClipMethod, FrameViews, PassView, SceneDrawer, ScenePass, ViewUniforms};
use crate::technique::water_pass::{WaterPass, WaterVariant};
use glam::{Vec2, Vec3, Vec4};

/// What a renderer draws into: the app's main pass (colour format, depth
/// format and convention, sample count) and its size. The offscreen passes
/// follow it: HDR colour for a float output, the same depth format and
/// convention, one sample ([`WaterRenderer::offscreen_formats`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaterRendererDescriptor {
    /// Format of the app's colour target: any renderable format, sRGB or
    /// not (`Bgra8Unorm` swapchains), or float (`Rgba16Float` HDR).
    pub color_format: wgpu::TextureFormat,
    /// `Depth32Float` by default; any depth format the app's main pass uses
    /// (`Depth16Unorm`, `Depth24Plus`, `Depth24PlusStencil8`, `Depth32Float`,
    /// `Depth32FloatStencil8` where the device has it).
    pub depth_format: wgpu::TextureFormat,
    /// Forward (cleared to 1, `Less`; the default) or reversed depth
    /// (cleared to 0, `Greater`).
    pub depth: DepthConvention,
    /// Samples per pixel of the app's main pass (1, or 2, 4, 8 where the
    /// formats allow): the water is drawn into its multisampled targets.
    pub sample_count: u32,
    /// Size of the app's target in pixels.
    pub size: (u32, u32),
}

impl WaterRendererDescriptor {
    /// A target of `color_format` and `size`, with a forward `Depth32Float`
    /// depth buffer and one sample.
    pub fn new(color_format: wgpu::TextureFormat, size: (u32, u32)) -> Self {
        Self {
            color_format,
            depth_format: DEPTH_FORMAT,
            depth: DepthConvention::Forward,
            sample_count: 1,
            size,
        }
    }

    /// The same with the app's depth format and convention.
    pub fn with_depth(self, depth_format: wgpu::TextureFormat, depth: DepthConvention) -> Self {
        Self {
            depth_format,
            depth,
            ..self
        }
    }

    /// The same with `sample_count` samples per pixel in the main pass.
    pub fn with_sample_count(self, sample_count: u32) -> Self {
        Self { sample_count, ..self }
    }

    /// The reflection, refraction and main views (by [`ScenePass::index`])
    /// that [`WaterRenderer::prepare`] computes for `frame`, on the CPU
    /// alone: for an engine that must place its offscreen cameras before a
    /// renderer exists where it runs (Bevy's main world, while its render
    /// world draws the previous frame). `clip` is how the offscreen passes
    /// are clipped (`Oblique` for shaders that know no clip plane), and
    /// `max_texture_size` the device's `max_texture_dimension_2d` (the
    /// offscreen sizes are clamped to it, as the renderer's are). The views
    /// carry no bind group, the water is taken to reach the horizon unless
    /// `water_extent` says otherwise, and the clip planes leave out the
    /// wave simulation's crest (the renderer's own views add it: take them
    /// from [`WaterRenderer::pass_view`] where they must match exactly).
    pub fn pass_views(
        &self,
        frame: &Frame,
        clip: ClipMethod,
        max_texture_size: u32,
    ) -> Result<[PassView<'static>; 3], RenderError> {
        let p = &frame.params;
        p.validate()?;
        frame.camera.validate()?;
        let area = water_area(p, crate::WaterExtent::Horizon, None, &frame.camera);
        let scaled = |scale| crate::technique::targets::scaled_size(self.size, scale, max_texture_size);
        let offscreen = self.offscreen();
        Ok(compute_views(&ViewSetup {
            camera: &frame.camera,
            params: p,
            time_seconds: frame.time_seconds,
            output_size: self.size,
            reflection_size: scaled(p.reflection_scale),
            refraction_size: scaled(p.refraction_scale),
            output_format: self.color_format,
            offscreen_format: offscreen.color,
            depth_format: offscreen.depth,
            depth: self.depth,
            sample_count: self.sample_count,
            clip,
            open_water: area.open_water,
            crest: 0.0,
        })
        .views)
    }

    /// The offscreen passes' formats for this output.
    fn offscreen(&self) -> OffscreenFormats {
        OffscreenFormats {
            color: offscreen_color_format(self.color_format),
            depth: self.depth_format,
        }
    }

    fn main(&self) -> MainFormats {
        MainFormats {
            color: self.color_format,
            depth: self.depth_format,
            sample_count: self.sample_count,
        }
    }

    /// Checks the formats and sample count against the device.
    fn validate(&self, device: &wgpu::Device) -> Result<(), RenderError> {
        check_size(device, self.size.0, self.size.1)?;
        if !self.depth_format.has_depth_aspect() {
            return Err(RenderError::NotADepthFormat(self.depth_format));
        }
        let features = device.features();
        for format in [self.color_format, self.depth_format, self.offscreen().color] {
            let needed = format.required_features();
            if !features.contains(needed) {
                return Err(RenderError::FormatNeedsFeatures {
                    format,
                    features: needed - features,
                });
            }
        }
        // Where the app enabled adapter-specific format features, trust its
        // choice (wgpu validates it); else what every adapter guarantees.
        let adapter_specific = features.contains(wgpu::Features::TEXTURE_ADAPTER_SPECIFIC_FORMAT_FEATURES);
        for format in [self.color_format, self.depth_format] {
            let ok = self.sample_count == 1
                || (adapter_specific && matches!(self.sample_count, 2 | 4 | 8 | 16))
                || format
                    .guaranteed_format_features(features)
                    .flags
                    .sample_count_supported(self.sample_count);
            if !ok {
                return Err(RenderError::UnsupportedSampleCount {
                    count: self.sample_count,
                    format,
                });
            }
        }
        Ok(())
    }
}

/// One of the renderer's offscreen targets, for an engine that renders the
/// reflection or the refraction itself ([`WaterRenderer::offscreen_target`]):
/// render the pass's view ([`WaterRenderer::pass_view`]) into these,
/// clearing them as given, then let the water read them.
#[derive(Clone, Copy, Debug)]
pub struct OffscreenTarget<'a> {
    /// The colour attachment (format [`PassView::color_format`], one sample).
    pub color: &'a wgpu::TextureView,
    /// The depth attachment (format [`PassView::depth_format`]).
    pub depth: &'a wgpu::TextureView,
    /// The colour texture behind `color`.
    pub color_texture: &'a wgpu::Texture,
    /// The depth texture behind `depth` (`COPY_DST`: an engine whose camera
    /// renders into its own depth texture copies it here; `water-bevy` does).
    pub depth_texture: &'a wgpu::Texture,
    /// What the colour is cleared to (the sky's colour at the horizon, or
    /// the deep water's), before the scene and the sky.
    pub clear_color: wgpu::Color,
    /// What the depth is cleared to (the far plane: 1, or 0 when reversed).
    pub clear_depth: f32,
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

/// The colour the offscreen targets are cleared to before the scene draws.
pub(crate) const REFLECTION_CLEAR: wgpu::Color = wgpu::Color {
    r: 0.5,
    g: 0.6,
    b: 0.7,
    a: 1.0,
};
pub(crate) const REFRACTION_CLEAR: wgpu::Color = wgpu::Color {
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
    /// A debug view of an offscreen target, drawn where the water would be.
    blit: Option<ScenePass>,
}

/// The planar water renderer. See the module docs for the frame it draws.
pub struct WaterRenderer {
    main_formats: MainFormats,
    offscreen_formats: OffscreenFormats,
    convention: DepthConvention,
    hardware_clip_available: bool,
    views: ViewUniforms,
    view_data: FrameViewData,
    water_uniform: GpuWater,
    water: WaterPass,
    water_variant: WaterVariant,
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
    /// The generation of another renderer's offscreen targets this one
    /// draws its water from (a body at the same level), running no
    /// offscreen passes of its own.
    borrowed: Option<u64>,
    /// The least crest the clip planes allow for (the highest of the bodies
    /// sharing this renderer's level, so their views are the same).
    crest_floor: f32,
    /// The water is cut to a body map (`shaped`) which flows (`flow`).
    body_map: (bool, bool),
    /// Whether this renderer has its own main-pass depth (and MSAA colour):
    /// a body's renderer whose main pass another records has none.
    main_targets: bool,
}

/// One renderer's offscreen targets, lent to another whose water lies at the
/// same level (`bodies`).
#[derive(Clone)]
pub(crate) struct SharedOffscreen {
    pub reflection: crate::technique::targets::ColorDepth,
    pub refraction: crate::technique::targets::ColorDepth,
    pub generation: u64,
}

/// How far from the eye (m) the water grid lays the rows that do not meet the
/// plane: past the extent's farthest corner by 5%, so that the chords
/// between those vertices (cells up to 18 degrees wide around the eye) still
/// pass beyond it and the grid reaches the extent's edge everywhere.
fn grid_reach(extent: [f32; 4], eye: Vec3) -> f32 {
    let [x0, z0, x1, z1] = extent;
    let far = |a: f32, lo: f32, hi: f32| (a - lo).abs().max((a - hi).abs());
    Vec2::new(far(eye.x, x0, x1), far(eye.z, z0, z1)).length() * 1.05 + 1.0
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
        descriptor.validate(device)?;
        let (main, offscreen, convention) = (descriptor.main(), descriptor.offscreen(), descriptor.depth);
        let defaults = WaterParams::default();
        let views = ViewUniforms::new(device);
        let targets = Targets::new(
            device,
            size,
            defaults.reflection_scale,
            defaults.refraction_scale,
            offscreen,
            main,
            true,
        );
        let sim = WaterSimulation::new(device, queue, offscreen, convention);
        let water = WaterPass::new(device, queue, &views.layout, sim.layout(), main, convention, &targets);
        let sky = Sky::new(device, &views.layout, main, offscreen, convention);
        // Debug views of the offscreen targets, drawn inside the main pass.
        let blitter = Blitter::for_target(device, main.color, Some(main.depth), convention, main.sample_count);
        let (blit_reflection, blit_refraction) = Self::blit_bind_groups(device, &blitter, &targets);
        let camera = crate::technique::camera::Camera::framing(&Aabb::new(Vec3::splat(-1.0), Vec3::ONE), 55.0);
        let view_data = compute_views(&ViewSetup {
            camera: &camera,
            params: &defaults,
            time_seconds: 0.0,
            output_size: size,
            reflection_size: size,
            refraction_size: size,
            output_format: main.color,
            offscreen_format: offscreen.color,
            depth_format: main.depth,
            depth: convention,
            sample_count: main.sample_count,
            clip: ClipMethod::Oblique,
            open_water: false,
            crest: 0.0,
        });
        Ok(Self {
            main_formats: main,
            offscreen_formats: offscreen,
            convention,
            hardware_clip_available: device.features().contains(wgpu::Features::CLIP_DISTANCES),
            views,
            view_data,
            water_uniform: GpuWater::default(),
            water,
            water_variant: WaterVariant::default(),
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
            borrowed: None,
            crest_floor: 0.0,
            body_map: (false, false),
            main_targets: true,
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
        self.targets = Targets::new(
            device,
            size,
            reflection_scale,
            refraction_scale,
            self.offscreen_formats,
            self.main_formats,
            self.main_targets,
        );
        self.water.rebuild_bind_group(device, &self.targets);
        (self.blit_reflection, self.blit_refraction) = Self::blit_bind_groups(device, &self.blitter, &self.targets);
        self.borrowed = None;
    }

    // ---- Bodies of water (`bodies::WaterBodies` drives these).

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
    /// flow (`None`: the whole extent, still).
    pub(crate) fn set_body_map(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        map: Option<&crate::bodies::body_map::BodyMap>,
        flows: bool,
    ) {
        let view = map.map(|m| m.upload(device, queue, "water::body map"));
        self.body_map = (map.is_some(), map.is_some() && flows);
        let outline = view
            .clone()
            .unwrap_or_else(|| crate::bodies::body_map::blank_body_map(device, queue));
        self.sim.set_outline(device, outline, self.body_map.1);
        self.water.set_body_map(device, queue, view, &self.targets);
    }

    // ---- What the app builds its pipelines from, before the first frame.

    /// The layout of group 0 of every scene pass: the pass's view as a
    /// [`GpuWaterView`](crate::GpuWaterView) uniform (WGSL: [`crate::shaders::WATER_VIEW`]).
    pub fn view_layout(&self) -> &wgpu::BindGroupLayout {
        &self.views.layout
    }

    /// Format of the caller's colour target (the main pass).
    pub fn output_format(&self) -> wgpu::TextureFormat {
        self.main_formats.color
    }

    /// Format of the depth buffer of the main pass, and of the offscreen passes.
    pub fn depth_format(&self) -> wgpu::TextureFormat {
        self.main_formats.depth
    }

    /// Forward or reversed depth, in every pass.
    pub fn depth_convention(&self) -> DepthConvention {
        self.convention
    }

    /// The renderer's own main depth (what `render` draws into).
    pub(crate) fn main_depth_view(&self) -> &wgpu::TextureView {
        &self.targets.main_depth_view
    }

    /// Samples per pixel of the main pass (the offscreen passes have one).
    pub fn sample_count(&self) -> u32 {
        self.main_formats.sample_count
    }

    /// Formats of the reflection and refraction targets: (colour, depth).
    /// The colour is `Rgba16Float` for a float (HDR) output and
    /// `Rgba8UnormSrgb` otherwise; the depth is the main pass's.
    pub fn offscreen_formats(&self) -> (wgpu::TextureFormat, wgpu::TextureFormat) {
        (self.offscreen_formats.color, self.offscreen_formats.depth)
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
        self.simulated_crest_at(p, self.time_seconds)
    }

    /// The same at time `t`.
    pub(crate) fn simulated_crest_at(&self, p: &WaterParams, t: f32) -> f32 {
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
        // (Borrowed targets are their owner's, made at its scales.)
        if self.borrowed.is_none() {
            self.ensure_targets(device, p);
        }
        self.debug_view = frame.view;
        self.time_seconds = frame.time_seconds;
        self.area = water_area(p, scene.auto_water_extent(), scene.bounds(), &frame.camera);
        // The foam view shows the foam at strength 1 or more: it is simulated then too.
        let sim_params = WaterParams {
            foam_strength: if frame.view == DebugView::Foam {
                p.foam_strength.max(1.0)
            } else {
                p.foam_strength
            },
            ..*p
        };
        let ground_needed = self.sim.configure(
            device,
            &sim_params,
            scene.bounds(),
            self.area.open_water,
            scene.revision(),
        );
        let crest = self.simulated_crest(p).max(self.crest_floor);
        let (reflection_size, refraction_size) = self.offscreen_sizes();
        self.view_data = compute_views(&ViewSetup {
            camera: &frame.camera,
            params: p,
            time_seconds: frame.time_seconds,
            output_size: self.targets.output_size,
            reflection_size,
            refraction_size,
            output_format: self.main_formats.color,
            offscreen_format: self.offscreen_formats.color,
            depth_format: self.main_formats.depth,
            depth: self.convention,
            sample_count: self.main_formats.sample_count,
            clip: self.clip,
            open_water: self.area.open_water,
            crest,
        });
        let ground = if ground_needed { self.sim.ground_view() } else { None };
        let moving = self.sim.moves_by(p, frame.time_seconds, &self.pushes);
        let eye_below = self.view_data.eye_below_water;
        self.passes = self.passes_to_run(frame.view, self.water_in_view(p, crest));
        // A body drawing from another's targets: that one renders them.
        self.passes.offscreen &= self.borrowed.is_none();
        if let Some(timer) = &mut self.timer {
            if self.tuning.gpu_timestamps {
                let Passes {
                    offscreen,
                    main,
                    water,
                    blit,
                } = self.passes;
                timer.begin_frame(device, [offscreen, offscreen, main, water || blit.is_some(), true]);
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
        self.sim_steps_last =
            self.sim
                .advance(device, queue, &sim_params, frame.time_seconds, &self.pushes, timestamps);
        if let Some(timer) = &mut self.timer {
            timer.set_ran(Pass::Simulation, self.sim_steps_last > 0);
        }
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
                        load: wgpu::LoadOp::Clear(self.convention.far()),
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
                blit: Some(if view == DebugView::Reflection {
                    ScenePass::Reflection
                } else {
                    ScenePass::Refraction
                }),
            },
            DebugView::Scene => Passes {
                offscreen: false,
                main: true,
                water: false,
                blit: None,
            },
            DebugView::Final
            | DebugView::Fresnel
            | DebugView::Depth
            | DebugView::Normals
            | DebugView::Height
            | DebugView::Foam => Passes {
                offscreen: water,
                main: true,
                water,
                blit: None,
            },
        }
    }

    fn write_uniforms(&mut self, queue: &wgpu::Queue, p: &WaterParams, view: DebugView, ground: Option<&PassView<'_>>) {
        let mut slots = [0u8; crate::technique::view::VIEW_BUFFER_SIZE as usize];
        let ground_gpu = ground.map(|g| crate::technique::pass_views::gpu_view(g, &self.view_data.gpu[0]));
        for (i, v) in self.view_data.gpu.iter().chain(ground_gpu.as_ref()).enumerate() {
            let bytes = bytemuck::bytes_of(v);
            slots[i * UNIFORM_ALIGN..i * UNIFORM_ALIGN + bytes.len()].copy_from_slice(bytes);
        }
        queue.write_buffer(&self.views.buffer, 0, &slots);
        let depth_row = |pass: ScenePass| {
            crate::technique::oblique::view_depth_row(&self.view_data.views[pass.index()].world_from_clip).to_array()
        };
        let (fade_start, fade_end) = self.area.fade;
        let eye = self.view_data.views[ScenePass::Main.index()].eye;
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
                grid_reach(self.area.extent, eye),
            ],
            shading: Vec4::new(p.normal_map_strength, p.foam_strength, p.foam_fold, p.foam_shore).to_array(),
            refraction_depth_row: depth_row(ScenePass::Refraction),
            reflection_depth_row: depth_row(ScenePass::Reflection),
            grid: self.water.grid().uniform(self.targets.output_size),
        };
    }

    /// Picks the water shader variant, compiling what this frame cannot use
    /// out of it, and makes it if it was not made before.
    fn choose_water_shader(&mut self, device: &wgpu::Device, p: &WaterParams, eye_below: bool, moving: bool) {
        let generic = !self.tuning.specialize_shaders;
        let (fade_start, fade_end) = self.area.fade;
        self.water_variant = WaterVariant {
            // Flat water is one quad; waves, and a moving simulation, need the grid.
            grid: p.wave_amplitude > 0.0 || moving,
            waves: p.wave_amplitude > 0.0,
            horizon_fade: fade_end > fade_start || generic,
            simulation: moving,
            underwater: eye_below,
            blinn: p.specular_model == SpecularModel::Blinn,
            schlick: p.fresnel_model == FresnelModel::Schlick,
            detail_normals: p.normal_map_strength > 0.0 || generic,
            depth_effects: p.shore_softness > 0.0
                || p.absorption.iter().any(|&a| a > 0.0)
                || self.debug_view == DebugView::Depth
                || (p.foam_strength > 0.0 && p.foam_shore > 0.0)
                || generic,
            rejection: p.foreground_rejection || generic,
            shaped: self.body_map.0,
            flow: self.body_map.1,
            foam: p.foam_strength > 0.0 || self.debug_view == DebugView::Foam || generic,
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
        let Passes {
            offscreen, main, water, ..
        } = self.passes;
        let triangles = if self.water_variant.grid {
            u64::from(self.water.grid().triangles())
        } else {
            2
        };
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
                    triangles,
                }
            } else {
                PassStats::default()
            },
            scene: with_sky(ScenePass::Main, true, main),
        }
    }

    // ---- The passes.

    /// The target an offscreen pass renders into, for an engine that renders
    /// the reflection and refraction with its own cameras from
    /// [`WaterRenderer::pass_view`] (`None` for the main and ground passes).
    /// [`WaterRenderer::render_offscreen`] does the same with a
    /// [`SceneDrawer`]; the water pass then reads these targets either way.
    pub fn offscreen_target(&self, pass: ScenePass) -> Option<OffscreenTarget<'_>> {
        let (target, clear_color) = match pass {
            ScenePass::Reflection => (&self.targets.reflection, REFLECTION_CLEAR),
            ScenePass::Refraction => (&self.targets.refraction, REFRACTION_CLEAR),
            ScenePass::Main | ScenePass::Ground => return None,
        };
        Some(OffscreenTarget {
            color: &target.color_view,
            depth: &target.depth_view,
            color_texture: &target.color,
            depth_texture: &target.depth,
            clear_color,
            clear_depth: self.convention.far(),
        })
    }

    /// The offscreen passes this frame needs (none when the water is out of
    /// view): what an engine rendering its own views renders.
    pub fn offscreen_passes(&self) -> impl Iterator<Item = ScenePass> + use<> {
        let run = self.passes.offscreen;
        [ScenePass::Reflection, ScenePass::Refraction]
            .into_iter()
            .filter(move |_| run)
    }

    /// Begins a render pass on an offscreen target, cleared, timed with the
    /// frame's timestamps: the pass [`WaterRenderer::render_offscreen`]
    /// records into, for an engine that records its own draws.
    pub fn begin_offscreen_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        pass: ScenePass,
    ) -> Option<wgpu::RenderPass<'e>> {
        let target = self.offscreen_target(pass)?;
        let timed = if pass == ScenePass::Reflection {
            Pass::Reflection
        } else {
            Pass::Refraction
        };
        Some(encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(if pass == ScenePass::Reflection {
                "water::reflection pass"
            } else {
                "water::refraction pass"
            }),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target.color,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(target.clear_color),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: target.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(target.clear_depth),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: self.timer.as_ref().and_then(|t| t.pass_writes(timed)),
            occlusion_query_set: None,
            multiview_mask: None,
        }))
    }

    /// Records the sky into an offscreen pass after the scene (it fills only
    /// what is still at the far plane). In the reflection always; in the
    /// refraction only when the eye is under water (it then looks up).
    pub fn draw_offscreen_sky(&self, rpass: &mut wgpu::RenderPass<'_>, pass: ScenePass) {
        if pass == ScenePass::Reflection || (pass == ScenePass::Refraction && self.view_data.eye_below_water) {
            self.sky.draw(rpass, self.views.bind_group(pass), true);
        }
    }

    /// Records the reflection and refraction passes (the scene drawing itself
    /// into the offscreen targets), if the frame needs them. With the split
    /// API, call this, then [`WaterRenderer::draw_water`] in your main pass.
    pub fn render_offscreen(&self, encoder: &mut wgpu::CommandEncoder, scene: &dyn SceneDrawer) {
        for pass in self.offscreen_passes() {
            if let Some(mut rpass) = self.begin_offscreen_pass(encoder, pass) {
                scene.draw(&mut rpass, &self.pass_view(pass));
                self.draw_offscreen_sky(&mut rpass, pass);
            }
        }
    }

    /// Records the water surface into the app's own main pass (colour of
    /// [`WaterRenderer::output_format`], depth of [`WaterRenderer::depth_format`],
    /// [`WaterRenderer::sample_count`] samples). It is depth-tested against
    /// what the pass holds and writes depth, so what the app draws after it
    /// is hidden under the surface. In the reflection and refraction debug
    /// views it draws that texture over the whole pass instead. Nothing when
    /// the water is not drawn this frame.
    pub fn draw_water(&self, pass: &mut wgpu::RenderPass<'_>) {
        match self.passes.blit {
            Some(ScenePass::Reflection) => self.blitter.draw(pass, &self.blit_reflection),
            Some(_) => self.blitter.draw(pass, &self.blit_refraction),
            None if self.passes.water => self.water.draw(
                pass,
                self.views.bind_group(ScenePass::Main),
                self.sim.bind_group(),
                self.water_variant,
            ),
            None => {}
        }
    }

    /// Records the sky into the app's main pass, after its scene: it fills
    /// only what is still at the far plane (depth test `LessEqual`, or
    /// `GreaterEqual` under reversed depth).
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

    /// Checks a main-pass target against the descriptor.
    fn check_target(
        &self,
        call: &'static str,
        what: &'static str,
        view: &wgpu::TextureView,
        format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Result<(), RenderError> {
        let texture = view.texture();
        // A view may reinterpret a texture as its sRGB twin (`view_formats`),
        // which a texture does not say: formats equal but for sRGB pass.
        let got = texture.format();
        if got.remove_srgb_suffix() != format.remove_srgb_suffix() {
            return Err(RenderError::TargetMismatch {
                call,
                what,
                expected: format!("{format:?}"),
                got: format!("{got:?}"),
            });
        }
        if texture.sample_count() != sample_count {
            return Err(RenderError::TargetMismatch {
                call,
                what,
                expected: format!("{sample_count} sample(s) per pixel"),
                got: format!("{} sample(s) per pixel", texture.sample_count()),
            });
        }
        let size = (texture.width(), texture.height());
        if size != self.targets.output_size {
            return Err(RenderError::TargetMismatch {
                call,
                what,
                expected: format!("{}x{}", self.targets.output_size.0, self.targets.output_size.1),
                got: format!("{}x{}", size.0, size.1),
            });
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn main_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
        color: &wgpu::TextureView,
        resolve: Option<&wgpu::TextureView>,
        depth: &wgpu::TextureView,
        load: bool,
        timed: Pass,
    ) -> wgpu::RenderPass<'e> {
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target: resolve,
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
                        wgpu::LoadOp::Clear(self.convention.far())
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

    /// Records the whole frame into `target` (the renderer's format and
    /// size, one sample) with the renderer's own depth buffer; with MSAA
    /// into the renderer's own multisampled colour, resolved into `target`.
    /// Never submits.
    pub fn render(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        target: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        self.render_with(encoder, scene, target, None)
    }

    /// `render`, or with `surfaces` the water of each (bodies of water
    /// whose offscreen passes have run) and no offscreen pass here.
    pub(crate) fn render_with(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        target: &wgpu::TextureView,
        surfaces: Option<(&[&WaterRenderer], &WaterRenderer)>,
    ) -> Result<(), RenderError> {
        self.check_target("render", "colour target", target, self.main_formats.color, 1)?;
        let depth = &self.targets.main_depth_view;
        let (color, resolve) = match &self.targets.main_color_view {
            Some(multisampled) => (multisampled, Some(target)),
            None => (target, None),
        };
        match surfaces {
            None => self.record(encoder, scene, color, resolve, depth),
            Some((surfaces, view)) => {
                self.record_main(encoder, scene, color, resolve, depth, surfaces, view);
                self.resolve_timestamps(encoder);
            }
        }
        Ok(())
    }

    /// Records the whole frame into the app's colour target and depth
    /// buffer (cleared here; multisampled when the renderer is, then the
    /// app resolves): the offscreen passes, then the water, then the
    /// scene's main pass and the sky, depth-tested against the water (the
    /// water first, so what lies under the surface is never shaded). A
    /// target of another format, sample count or size than the descriptor's
    /// is refused by name.
    pub fn render_to(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        self.render_to_with(encoder, scene, color, depth, None)
    }

    /// `render_to`, or with `surfaces` as in `render_with`.
    pub(crate) fn render_to_with(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        surfaces: Option<(&[&WaterRenderer], &WaterRenderer)>,
    ) -> Result<(), RenderError> {
        let MainFormats {
            color: color_format,
            depth: depth_format,
            sample_count,
        } = self.main_formats;
        self.check_target("render_to", "colour target", color, color_format, sample_count)?;
        self.check_target("render_to", "depth target", depth, depth_format, sample_count)?;
        match surfaces {
            None => self.record(encoder, scene, color, None, depth),
            Some((surfaces, view)) => {
                self.record_main(encoder, scene, color, None, depth, surfaces, view);
                self.resolve_timestamps(encoder);
            }
        }
        Ok(())
    }

    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        color: &wgpu::TextureView,
        resolve: Option<&wgpu::TextureView>,
        depth: &wgpu::TextureView,
    ) {
        self.render_offscreen(encoder, scene);
        self.record_main(encoder, scene, color, resolve, depth, &[self], self);
        self.resolve_timestamps(encoder);
    }

    /// The water pass (every renderer of `surfaces` drawing its water) and
    /// the scene's main pass with `view`'s main view and sky.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn record_main(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        color: &wgpu::TextureView,
        resolve: Option<&wgpu::TextureView>,
        depth: &wgpu::TextureView,
        surfaces: &[&WaterRenderer],
        view: &WaterRenderer,
    ) {
        let main = view.passes.main;
        let surface = surfaces.iter().any(|r| r.passes.water || r.passes.blit.is_some());
        let water_first = self.tuning.water_first;
        // The last pass resolves the multisampled colour.
        let resolve_water = if main && water_first { None } else { resolve };
        if surface && water_first {
            let mut pass = self.main_pass(
                encoder,
                "water::water pass",
                color,
                resolve_water,
                depth,
                false,
                Pass::Water,
            );
            for r in surfaces {
                r.draw_water(&mut pass);
            }
        }
        if main {
            let resolve_main = if surface && !water_first { None } else { resolve };
            let mut pass = self.main_pass(
                encoder,
                "water::main pass",
                color,
                resolve_main,
                depth,
                surface && water_first,
                Pass::Scene,
            );
            scene.draw(&mut pass, &view.main_view());
            view.draw_sky(&mut pass);
        }
        if surface && !water_first {
            let mut pass = self.main_pass(encoder, "water::water pass", color, resolve, depth, main, Pass::Water);
            for r in surfaces {
                r.draw_water(&mut pass);
            }
        }
    }
}
