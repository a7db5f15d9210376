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

use crate::error::RenderError;
use crate::gpu::formats::{DepthConvention, offscreen_color_format};
use crate::gpu::gpu_timer::{GpuTimer, PassTimings, TimedPass};
use crate::gpu::gpu_types::{GpuWater, UNIFORM_ALIGN};
use crate::simulation::{Disturbance, RAIN_STRENGTH, WaterSimulation};
use crate::technique::blit::Blitter;
use crate::technique::bounds::Aabb;
use crate::technique::culling::Frustum;
use crate::technique::frame::{DebugView, Frame, check_size};
use crate::technique::params::{ClipMode, FresnelModel, SpecularModel, WaterParams};
use crate::technique::pass_views::{FrameViewData, ViewSetup, WaterArea, compute_views, water_area};
use crate::technique::sky::Sky;
use crate::technique::stats::{FrameStats, PassStats};
use crate::technique::targets::{DEPTH_FORMAT, MainFormats, OffscreenFormats, Targets};
use crate::technique::view::{ClipMethod, FrameViews, PassView, SceneDrawer, ScenePass, TargetKey, ViewUniforms};
use crate::technique::water_pass::{WaterPass, WaterVariant};
use glam::{Vec2, Vec3, Vec4};

mod for_bodies;
pub(crate) use for_bodies::Follow;
mod passes;
mod prepare;
mod pushes;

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
        let area = water_area(p, crate::technique::params::WaterExtent::Horizon, None, &frame.camera);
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
/// changes the picture. (The mesh scene has its own: [`crate::scene::MeshTuning`].)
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
struct PassesToRun {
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
    passes: PassesToRun,
    clip: ClipMethod,
    area: WaterArea,
    timer: Option<GpuTimer>,
    tuning: RenderTuning,
    time_seconds: f32,
    sim: WaterSimulation,
    /// The pushes of the frame's inputs, sorted by time.
    pushes: Vec<Disturbance>,
    /// Pushes before this time were spent and forgotten
    /// ([`WaterRenderer::pushes_kept_since`]).
    kept_since: f32,
    /// Steps the last `prepare` simulated (for tests and the readout).
    sim_steps_last: u64,
    /// The generation of another renderer's offscreen targets this one
    /// draws its water from (a body at the same level), running no
    /// offscreen passes of its own.
    borrowed: Option<u64>,
    /// Another renderer's simulation this one draws (the same body in
    /// another view): it steps none of its own.
    follow: Option<Follow>,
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
            passes: PassesToRun::default(),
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
            kept_since: f32::NEG_INFINITY,
            sim_steps_last: 0,
            borrowed: None,
            follow: None,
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

    // ---- What the app builds its pipelines from, before the first frame.

    /// The layout of group 0 of every scene pass: the pass's view as a
    /// [`GpuWaterView`](crate::low_level::GpuWaterView) uniform (WGSL: [`crate::shaders::WATER_VIEW`]).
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
}
