//! What a scene needs to draw itself into the water's passes: which pass,
//! its view (matrices, eye, clip plane, formats, size, winding), and a bind
//! group holding that view as a uniform ([`GpuWaterView`], WGSL `WaterView`
//! in `shaders/water_view.wgsl`, exported as [`crate::shaders::WATER_VIEW`]).
//!
//! The app implements [`SceneDrawer`]; the crate's own mesh scene
//! ([`crate::MeshScene`]) is one implementation among the app's.

use crate::gpu::formats::DepthConvention;
use crate::gpu::gpu_types::{GpuWaterView, UNIFORM_ALIGN};
use crate::technique::params::WaterParams;
use glam::{Mat4, Vec3, Vec4};

/// The scene passes of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ScenePass {
    /// What lies above the water, seen in the mirror (`clip_from_world`
    /// includes `world_from_mirror`; the winding is mirrored). From under
    /// the water, what lies below it.
    Reflection,
    /// What lies below the water, seen through it (from under the water:
    /// what lies above it).
    Refraction,
    /// The app's frame, into which the water is composited.
    Main,
    /// A top-down orthographic view of the whole water area, depth only
    /// matters: the ground under the water for the wave simulation's walls.
    Ground,
}

impl ScenePass {
    /// Index of the pass's slot in the view uniforms and of its bind group.
    pub const fn index(self) -> usize {
        match self {
            ScenePass::Reflection => 0,
            ScenePass::Refraction => 1,
            ScenePass::Main => 2,
            ScenePass::Ground => 3,
        }
    }

    /// Every pass, in [`ScenePass::index`] order.
    pub const ALL: [ScenePass; 4] = [
        ScenePass::Reflection,
        ScenePass::Refraction,
        ScenePass::Main,
        ScenePass::Ground,
    ];

    /// The name written in labels and WGSL comments.
    pub fn name(self) -> &'static str {
        match self {
            ScenePass::Reflection => "reflection",
            ScenePass::Refraction => "refraction",
            ScenePass::Main => "main",
            ScenePass::Ground => "ground",
        }
    }

    /// Whether this is one of the two offscreen passes cut at the water plane.
    pub fn is_clipped(self) -> bool {
        matches!(self, ScenePass::Reflection | ScenePass::Refraction)
    }
}

/// How a pass's draws are cut at the water plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ClipMethod {
    /// Nothing is cut (the main and ground passes).
    None,
    /// The projection is bent so its near plane lies on the water plane:
    /// a shader that multiplies by `clip_from_world` needs to do nothing.
    Oblique,
    /// The vertex stage writes `water_clip_distance(world)` to
    /// `@builtin(clip_distances)[0]` (needs `Features::CLIP_DISTANCES`).
    Hardware,
    /// The fragment stage discards where `water_clip_distance(world) < 0`.
    Discard,
}

/// What a scene's pipelines implement besides oblique clipping, which
/// needs nothing from them and always works.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ClipSupport {
    /// Offscreen pipelines write `water_clip_distance` to `@builtin(clip_distances)`.
    pub hardware: bool,
    /// Offscreen pipelines discard where `water_clip_distance < 0`.
    pub discard: bool,
}

impl ClipSupport {
    /// Shaders that only multiply by `clip_from_world`: oblique clipping.
    pub const OBLIQUE_ONLY: ClipSupport = ClipSupport {
        hardware: false,
        discard: false,
    };
    /// Shaders that implement every clip method.
    pub const ALL: ClipSupport = ClipSupport {
        hardware: true,
        discard: true,
    };
}

/// One pass's view, handed to [`SceneDrawer::draw`] (with its bind group)
/// and to [`SceneDrawer::prepare`] (without); for an engine that renders the
/// offscreen passes with its own cameras, everything such a camera needs
/// ([`crate::low_level::WaterRenderer::pass_view`]).
#[derive(Clone, Copy, Debug)]
pub struct PassView<'a> {
    /// Which pass this is.
    pub pass: ScenePass,
    /// World to clip space of this pass: `clip_from_view * view_from_world`,
    /// the mirror included for the reflection, the projection bent when
    /// `clip` is `Oblique`, in the frame's depth convention.
    pub clip_from_world: Mat4,
    /// Its inverse (for reconstructing world positions from depth).
    pub world_from_clip: Mat4,
    /// World to view space of this pass's camera. For the reflection it
    /// includes the mirror about the water plane (`world_from_mirror`), so
    /// its determinant is negative: the winding flips (`mirrored`).
    pub view_from_world: Mat4,
    /// The projection of this pass's camera: the app camera's, in the
    /// frame's depth convention, its near plane moved onto the water plane
    /// when `clip` is `Oblique` (then depth is no longer near..far: read it
    /// back through `world_from_clip`).
    pub clip_from_view: Mat4,
    /// The eye this pass sees the world from (the mirrored eye for the
    /// reflection), for lighting and level of detail.
    pub eye: Vec3,
    /// `dot(clip_plane, (world, 1)) >= 0` is kept (all of space for the
    /// main and ground passes).
    pub clip_plane: Vec4,
    /// How this pass's draws are cut at the plane.
    pub clip: ClipMethod,
    /// Whether the winding is mirrored (the reflection): a pipeline that
    /// culls back faces needs the other `front_face` here ([`PassView::front_face`]).
    pub mirrored: bool,
    /// Format of the pass's colour target (its encoding:
    /// [`PassView::shader_encodes_srgb`]).
    pub color_format: wgpu::TextureFormat,
    /// Format of the pass's depth target.
    pub depth_format: wgpu::TextureFormat,
    /// How depth runs in this pass: pipelines test with
    /// [`PassView::depth_compare`], the target is cleared to `depth.far()`.
    pub depth: DepthConvention,
    /// Samples per pixel of the pass's targets (pipelines'
    /// `MultisampleState::count`): the app's for the main pass, 1 offscreen.
    pub sample_count: u32,
    /// Size of the pass's target in pixels.
    pub size: (u32, u32),
    /// A length of L metres at a distance of D metres, across the view,
    /// covers about `L * projection_scale_px / D` pixels of the target (for
    /// levels of detail). For the orthographic ground pass: pixels per metre.
    pub projection_scale_px: f32,
    /// Group 0 of the pass's pipelines: the view as a [`GpuWaterView`]
    /// uniform, layout [`crate::low_level::WaterRenderer::view_layout`]. `None` in
    /// [`SceneDrawer::prepare`].
    pub bind_group: Option<&'a wgpu::BindGroup>,
    /// For shaders that read the wave simulation's heights (optional): a
    /// bind group of layout [`crate::low_level::WaterRenderer::simulation_layout`]
    /// (WGSL [`crate::shaders::WATER_SIMULATION`], group 2). `None` in
    /// [`SceneDrawer::prepare`].
    pub simulation: Option<&'a wgpu::BindGroup>,
}

impl PassView<'_> {
    /// The depth test of this pass's pipelines: `Less`, or `Greater` under
    /// reversed depth.
    pub fn depth_compare(&self) -> wgpu::CompareFunction {
        self.depth.compare()
    }

    /// Whether a shader writing linear colour into this pass's target must
    /// encode sRGB itself (a plain `Unorm` target; WGSL `water_encode_color`
    /// does it from the view's uniform).
    pub fn shader_encodes_srgb(&self) -> bool {
        crate::gpu::formats::shader_encodes_srgb(self.color_format)
    }

    /// What a pipeline drawing into this pass must match: colour format,
    /// depth format, depth test, sample count.
    pub fn target_key(&self) -> TargetKey {
        TargetKey {
            color_format: self.color_format,
            depth_format: self.depth_format,
            depth_compare: self.depth_compare(),
            sample_count: self.sample_count,
        }
    }

    /// The front face a pipeline built for `unmirrored` must use in this pass.
    pub fn front_face(&self, unmirrored: wgpu::FrontFace) -> wgpu::FrontFace {
        match (self.mirrored, unmirrored) {
            (false, f) => f,
            (true, wgpu::FrontFace::Ccw) => wgpu::FrontFace::Cw,
            (true, wgpu::FrontFace::Cw) => wgpu::FrontFace::Ccw,
        }
    }
}

/// What a render pipeline drawing into a pass must be made for: key an
/// app's pipelines by it (with the front face, [`PassView::front_face`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TargetKey {
    /// `ColorTargetState::format`.
    pub color_format: wgpu::TextureFormat,
    /// `DepthStencilState::format`.
    pub depth_format: wgpu::TextureFormat,
    /// `DepthStencilState::depth_compare`.
    pub depth_compare: wgpu::CompareFunction,
    /// `MultisampleState::count`.
    pub sample_count: u32,
}

/// The views of a frame and what the scene may want to know about it,
/// handed to [`SceneDrawer::prepare`] once per frame before any draw.
#[derive(Clone, Copy, Debug)]
pub struct FrameViews<'a> {
    /// The frame's water parameters.
    pub params: &'a WaterParams,
    /// The frame's animation time in seconds.
    pub time_seconds: f32,
    /// The eye is at or below the water plane: the reflection and refraction
    /// passes have swapped sides.
    pub eye_below_water: bool,
    /// The water surface is drawn this frame (it is in view, and the debug
    /// view shows it).
    pub water_drawn: bool,
    /// The wave simulation has moved the water (its heights are not all 0).
    pub simulation_moved: bool,
    /// The reflection pass's view, where it will call [`SceneDrawer::draw`]
    /// this frame (`None` when the water is out of view or not shown).
    pub reflection: Option<PassView<'a>>,
    /// The refraction pass's view, likewise.
    pub refraction: Option<PassView<'a>>,
    /// The main pass's view (`None` for the reflection and refraction debug
    /// views, which show an offscreen target instead).
    pub main: Option<PassView<'a>>,
    /// The top-down view the wave simulation reads the ground with, on the
    /// frames it does (scene or water height changed).
    pub ground: Option<PassView<'a>>,
}

impl<'a> FrameViews<'a> {
    /// Every pass that runs this frame.
    pub fn passes(&self) -> impl Iterator<Item = &PassView<'a>> {
        [&self.reflection, &self.refraction, &self.main, &self.ground]
            .into_iter()
            .flatten()
    }
}

/// The app's scene, drawn into every scene pass of the water's frame.
///
/// ```no_run
/// # use water_core::{PassView, SceneDrawer};
/// struct MyScene {
///     pipeline: wgpu::RenderPipeline,
///     vertices: wgpu::Buffer,
///     count: u32,
/// }
///
/// impl SceneDrawer for MyScene {
///     fn draw(&self, pass: &mut wgpu::RenderPass<'_>, view: &PassView<'_>) {
///         pass.set_pipeline(&self.pipeline);
///         pass.set_bind_group(0, view.bind_group, &[]);
///         pass.set_vertex_buffer(0, self.vertices.slice(..));
///         pass.draw(0..self.count, 0..1);
///     }
/// }
/// ```
pub trait SceneDrawer {
    /// Records this pass's draws. Pipelines must match `view.target_key()`
    /// (colour and depth formats, depth test, sample count: they differ
    /// between passes); group 0 is `view.bind_group` where they read the
    /// view. The pass's colour is cleared to the sky's horizon colour and its
    /// depth to the far plane before; the sky is drawn after.
    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, view: &PassView<'_>);

    /// Once per frame, before any draw: culling, levels of detail, uniforms.
    fn prepare(&mut self, _device: &wgpu::Device, _queue: &wgpu::Queue, _frame: &FrameViews<'_>) {}

    /// Which clip methods this scene's offscreen pipelines implement.
    /// Oblique clipping (the default) needs nothing from them.
    fn clip_support(&self) -> ClipSupport {
        ClipSupport::OBLIQUE_ONLY
    }

    /// The scene's bounds, if it knows them: the extent of the water when
    /// `water_extent` is `"scene"`, and of the ground the wave simulation
    /// reads. `None`: unknown.
    fn bounds(&self) -> Option<crate::technique::bounds::Aabb> {
        None
    }

    /// What `water_extent: "auto"` means for this scene. The default, and
    /// `Auto` returned here, is open water to the horizon.
    fn auto_water_extent(&self) -> crate::technique::params::WaterExtent {
        crate::technique::params::WaterExtent::Horizon
    }

    /// Changes whenever the scene's geometry does, so the wave simulation
    /// reads the ground under the water again (and starts over).
    fn revision(&self) -> u64 {
        0
    }
}

/// What the water needs to know of a scene that an engine renders itself
/// with its own cameras ([`crate::low_level::WaterRenderer::offscreen_target`]): a
/// [`SceneDrawer`] that draws nothing, for [`crate::low_level::WaterRenderer::prepare`].
/// (With it the wave simulation sees no ground, so no shore walls: draw the
/// ground pass through a real [`SceneDrawer`] for those.)
///
/// `SceneInfo::default()` knows no bounds and leaves `auto_water_extent` at
/// [`WaterExtent::Auto`](crate::params::WaterExtent::Auto), which for a
/// scene means open water to the horizon (as [`WaterExtent::Horizon`](crate::params::WaterExtent::Horizon)).
/// For water over the scene's box give `bounds` and set `water_extent` to
/// `Scene` (or a `Rect`); the wave simulation's area (`sim_area: "scene"`)
/// is then those bounds too.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneInfo {
    /// The scene's bounds, if known ([`SceneDrawer::bounds`]).
    pub bounds: Option<crate::technique::bounds::Aabb>,
    /// What `water_extent: "auto"` means ([`SceneDrawer::auto_water_extent`]).
    pub auto_water_extent: crate::technique::params::WaterExtent,
    /// The clip methods the engine's offscreen pipelines implement.
    pub clip_support: ClipSupport,
    /// Changes when the scene's geometry does ([`SceneDrawer::revision`]).
    pub revision: u64,
}

impl SceneDrawer for SceneInfo {
    fn draw(&self, _pass: &mut wgpu::RenderPass<'_>, _view: &PassView<'_>) {}

    fn clip_support(&self) -> ClipSupport {
        self.clip_support
    }

    fn bounds(&self) -> Option<crate::technique::bounds::Aabb> {
        self.bounds
    }

    fn auto_water_extent(&self) -> crate::technique::params::WaterExtent {
        self.auto_water_extent
    }

    fn revision(&self) -> u64 {
        self.revision
    }
}

/// The per-pass view uniforms: one buffer, one 256-byte slot and one bind
/// group per [`ScenePass`]; written once per frame.
pub struct ViewUniforms {
    pub layout: wgpu::BindGroupLayout,
    pub buffer: wgpu::Buffer,
    pub bind_groups: [wgpu::BindGroup; 4],
}

/// Bytes of `ViewUniforms::buffer`: one aligned slot per pass.
pub const VIEW_BUFFER_SIZE: u64 = (ScenePass::ALL.len() * UNIFORM_ALIGN) as u64;

impl ViewUniforms {
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = view_layout(device);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::views"),
            size: VIEW_BUFFER_SIZE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_groups = ScenePass::ALL.map(|pass| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(&format!("water::{} view", pass.name())),
                layout: &layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &buffer,
                        offset: (pass.index() * UNIFORM_ALIGN) as u64,
                        size: wgpu::BufferSize::new(std::mem::size_of::<GpuWaterView>() as u64),
                    }),
                }],
            })
        });
        Self {
            layout,
            buffer,
            bind_groups,
        }
    }

    pub fn bind_group(&self, pass: ScenePass) -> &wgpu::BindGroup {
        &self.bind_groups[pass.index()]
    }
}

/// The layout of a pass's view bind group: binding 0, a uniform
/// [`GpuWaterView`] seen by the vertex and fragment stages.
pub fn view_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("water::view layout"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<GpuWaterView>() as u64),
            },
            count: None,
        }],
    })
}
