//! The water of a world, one type for every host: its bodies (levels,
//! shapes, rivers) and their simulation, the things floating on it and the
//! wakes they make, drawn beside the app's scene. One plane is the world
//! without bodies.
//!
//! Each frame, [`Water::prepare`] steps the world to the frame's time (the
//! floaters on the waves and the flow, their wakes pushed into the
//! simulation, their props placed), then prepares every body and renders
//! each visible level's offscreen passes through the app's
//! [`SceneDrawer`]; [`Water::render`] / [`Water::render_to`] record the main
//! pass, the water and the sky. An engine that renders the offscreen passes
//! with its own cameras calls [`Water::prepare_views`] instead, renders
//! each of [`Water::levels`], and draws the water into its own pass with
//! [`Water::draw_water`].

mod layers;
mod levels;
mod views;

pub use levels::LevelView;

use crate::bodies::shape::WaterBody;
use crate::bodies::stats::BodiesStats;
use crate::bodies::world::WaterBodies;
use crate::error::{BodyError, RenderError};
use crate::interact::floater::{BodiesSurface, Floaters};
use crate::interact::wake::WakeTarget;
use crate::mesh::props::{Prop, Props};
use crate::renderer::{RenderTuning, WaterRenderer, WaterRendererDescriptor};
use crate::simulation::Disturbance;
use crate::technique::frame::Frame;
use crate::technique::params::WaterParams;
use crate::technique::view::{PassView, SceneDrawer, SceneInfo, TargetKey};
use layers::{Drawing, Preparing};

/// A floater's colour unless the app sets one: a wooden crate's (linear RGB).
const FLOATER_COLOR: [f32; 3] = [0.55, 0.36, 0.18];

/// The water of a world, and its frame.
///
/// ```no_run
/// use water_core::{Water, WaterBody, WaterShape, WaterRendererDescriptor};
/// use water_core::interact::{FloaterDesc, Pose};
/// # fn run(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<(), Box<dyn std::error::Error>> {
/// let descriptor = WaterRendererDescriptor::new(wgpu::TextureFormat::Rgba8UnormSrgb, (1280, 720));
/// let mut water = Water::new(device, queue, &descriptor)?;
/// water.set_bodies(device, queue, vec![
///     WaterBody::horizon("sea", 0.0),
///     WaterBody::new("tarn", 12.0, WaterShape::Circle { center: [40.0, -20.0], radius: 8.0 }),
/// ])?;
/// let size = glam::Vec3::splat(1.0);
/// water.floaters_mut().add(FloaterDesc::cube(size, 0.5), Pose::at(glam::Vec3::new(0.0, 1.0, 0.0)))?;
/// // Each frame: water.prepare(device, queue, &frame, &mut scene)?; then
/// // water.render(&mut encoder, &scene, &target)?;
/// # Ok(()) }
/// ```
pub struct Water {
    /// The main view's bodies: their simulations are the world's.
    bodies: WaterBodies,
    /// The other views' (1, 2, ...): the same bodies, drawing the main
    /// view's simulations ([`Water::add_view`]).
    views: Vec<WaterBodies>,
    /// The time the main view was last prepared at.
    prepared_at: Option<f32>,
    /// What every view is drawn with, for views added later.
    settings: Settings,
    floaters: Floaters,
    /// Each floater's colour and checker, where the app set one.
    looks: Vec<Option<([f32; 3], f32)>>,
    draw_floaters: bool,
    props: Props,
    shown: Vec<Prop>,
}

impl Water {
    /// Water for targets of `descriptor`: no bodies yet (one plane, the
    /// frame's `water_height` and `water_extent`), nothing floating.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        descriptor: &WaterRendererDescriptor,
    ) -> Result<Self, RenderError> {
        let bodies = WaterBodies::new(device, queue, descriptor)?;
        let props = Props::new(device, bodies.main_renderer());
        Ok(Self {
            bodies,
            views: Vec::new(),
            prepared_at: None,
            settings: Settings::default(),
            floaters: Floaters::new(),
            looks: Vec::new(),
            draw_floaters: true,
            props,
            shown: Vec::new(),
        })
    }

    // ---- The world: bodies, pushes, floaters.

    /// Replaces the bodies (an empty list: one plane). Each is checked
    /// first; on an error nothing changes.
    pub fn set_bodies(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bodies: Vec<WaterBody>,
    ) -> Result<(), BodyError> {
        // A body whose outline changes loses its flow map, as in each view.
        let old = self.bodies.bodies().to_vec();
        self.bodies.set_bodies(device, queue, bodies.clone())?;
        for view in &mut self.views {
            view.set_bodies(device, queue, bodies.clone())?;
        }
        for (i, flow) in self.settings.flows.iter_mut().enumerate() {
            if old.get(i).map(|b| &b.shape) != bodies.get(i).map(|b| &b.shape) {
                *flow = None;
            }
        }
        self.settings.flows.truncate(bodies.len());
        Ok(())
    }

    /// The bodies.
    pub fn bodies(&self) -> &[WaterBody] {
        self.bodies.bodies()
    }

    /// The body whose water is at (x, z): the highest over it.
    pub fn body_at(&self, x: f32, z: f32) -> Option<usize> {
        self.bodies.body_at(x, z)
    }

    /// The parameters body `i` is drawn with in a frame of `frame`.
    pub fn body_params(&self, i: usize, frame: &WaterParams) -> Option<WaterParams> {
        self.bodies.body_params(i, frame)
    }

    /// Lays a flow map over bounded body `i` (`None`: its river's own flow, or none).
    pub fn set_flow_map(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        i: usize,
        flow: Option<(&image::RgbaImage, f32)>,
    ) -> Result<(), BodyError> {
        self.bodies.set_flow_map(device, queue, i, flow)?;
        for view in &mut self.views {
            view.set_flow_map(device, queue, i, flow)?;
        }
        if self.settings.flows.len() <= i {
            self.settings.flows.resize(i + 1, None);
        }
        self.settings.flows[i] = flow.map(|(image, speed)| (image.clone(), speed));
        Ok(())
    }

    /// Pushes the water under the push's point (the body under it); which
    /// body took it, `None` where no water is (as
    /// [`WaterBodies::push_disturbance`]).
    pub fn push_disturbance(&mut self, d: Disturbance) -> Result<Option<usize>, RenderError> {
        self.bodies.push_disturbance(d)
    }

    /// Pushes body `i`'s water.
    pub fn push_disturbance_on(&mut self, i: usize, d: Disturbance) -> Result<(), RenderError> {
        self.bodies.push_disturbance_on(i, d)
    }

    /// Replaces every push (the app's own history of them): each goes to
    /// the body under it, as [`Water::push_disturbance`] sends it; those on
    /// no body are dropped. A body simulates again when its pushes differ.
    pub fn set_disturbances(&mut self, pushes: &[Disturbance]) -> Result<(), RenderError> {
        self.bodies.set_disturbances(pushes)
    }

    /// Calm water on every body (the floaters float on).
    pub fn clear_disturbances(&mut self) {
        self.bodies.clear_disturbances();
    }

    /// The pushes every body keeps as inputs (the app's and the wakes').
    pub fn disturbance_count(&self) -> usize {
        self.bodies.disturbance_count()
    }

    /// The things floating, and those the app moves that make wakes.
    pub fn floaters(&self) -> &Floaters {
        &self.floaters
    }

    /// Adds, drops or removes floaters: [`Floaters::add`],
    /// [`Floaters::add_released`], [`Floaters::add_moving`],
    /// [`Floaters::clear`]. Each frame's [`Water::prepare`] steps them.
    pub fn floaters_mut(&mut self) -> &mut Floaters {
        &mut self.floaters
    }

    /// Draws floater `i` in `color` (linear RGB) with a checker of
    /// `checker` (0 plain, 1 full) that shows it turn; a wooden crate's
    /// brown with a checker by default.
    pub fn set_floater_look(&mut self, i: usize, color: [f32; 3], checker: f32) {
        if self.looks.len() <= i {
            self.looks.resize(i + 1, None);
        }
        self.looks[i] = Some((color, checker));
    }

    /// Whether `prepare` draws the floaters as boxes and balls beside the
    /// scene (on by default). Off: the app draws its own meshes at each
    /// floater's [`crate::interact::Floater::pose`].
    pub fn set_draw_floaters(&mut self, on: bool) {
        self.draw_floaters = on;
    }

    // ---- How it is drawn.

    /// Replaces the procedural DU/DV map on every body.
    pub fn set_dudv_map(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, image: &image::RgbaImage) {
        for b in std::iter::once(&mut self.bodies).chain(&mut self.views) {
            b.set_dudv_map(device, queue, image);
        }
        self.settings.maps[0] = Some(image.clone());
    }

    /// Replaces the procedural normal map on every body.
    pub fn set_normal_map(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, image: &image::RgbaImage) {
        for b in std::iter::once(&mut self.bodies).chain(&mut self.views) {
            b.set_normal_map(device, queue, image);
        }
        self.settings.maps[1] = Some(image.clone());
    }

    /// The renderer's switches, for every body.
    pub fn set_tuning(&mut self, tuning: RenderTuning) {
        for b in std::iter::once(&mut self.bodies).chain(&mut self.views) {
            b.set_tuning(tuning);
        }
        self.settings.tuning = Some(tuning);
    }

    /// At most `budget` simulation steps per frame (`None`: every step).
    pub fn set_simulation_step_budget(&mut self, budget: Option<u32>) {
        self.bodies.set_simulation_step_budget(budget);
    }

    /// Distinct visible levels that get their own offscreen passes.
    pub fn set_level_budget(&mut self, levels: usize) {
        for b in std::iter::once(&mut self.bodies).chain(&mut self.views) {
            b.set_level_budget(levels);
        }
        self.settings.level_budget = Some(levels);
    }

    /// Skips the passes of bodies hidden behind the scene (off by default;
    /// [`WaterBodies::set_occlusion_culling`]).
    pub fn set_occlusion_culling(&mut self, device: &wgpu::Device, on: bool) {
        for b in std::iter::once(&mut self.bodies).chain(&mut self.views) {
            b.set_occlusion_culling(device, on);
        }
        self.settings.occlusion = on;
    }

    /// A new target size for the main view.
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<(), RenderError> {
        self.bodies.resize(device, size)
    }

    // ---- Each frame.

    /// Steps the world to the frame's time (floaters, their wakes, their
    /// props), prepares every body and renders each visible level's
    /// offscreen passes through `scene` (submitted here, in order).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        scene: &mut dyn SceneDrawer,
    ) -> Result<(), RenderError> {
        self.step_world(queue, frame)?;
        self.prepare_bodies(device, queue, frame, scene, true)?;
        self.prepared_at = Some(frame.time_seconds);
        Ok(())
    }

    /// The engine path: steps the world and prepares every body as
    /// [`Water::prepare`] does, but leaves each visible level's offscreen
    /// passes ([`Water::levels`]) for the engine to render with its own
    /// cameras; the scene is what `info` says of it.
    pub fn prepare_views(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        mut info: SceneInfo,
    ) -> Result<(), RenderError> {
        self.step_world(queue, frame)?;
        self.prepare_bodies(device, queue, frame, &mut info, false)?;
        self.prepared_at = Some(frame.time_seconds);
        Ok(())
    }

    /// Steps the world to the frame's time: the floaters on the bodies'
    /// waves and flow, their wakes handed to the bodies, their props placed.
    /// [`Water::prepare`] does this first itself; an app that draws its own
    /// meshes at the floaters' poses calls it before, places them, then
    /// prepares (which steps nothing again).
    pub fn step(&mut self, queue: &wgpu::Queue, frame: &Frame) -> Result<(), RenderError> {
        self.step_world(queue, frame)
    }

    /// The floaters stepped to the frame's time on the bodies' waves and
    /// flow, their wakes handed to the bodies, their props placed.
    fn step_world(&mut self, queue: &wgpu::Queue, frame: &Frame) -> Result<(), RenderError> {
        frame.params.validate()?;
        if self.floaters.list().is_empty() && self.shown.is_empty() && self.floaters.wakes_undone.is_empty() {
            return Ok(());
        }
        let surface = BodiesSurface {
            bodies: self.bodies.bodies(),
            frame: &frame.params,
        };
        self.floaters.advance_to(&surface, frame.time_seconds, |_, _| {});
        self.floaters.push_wakes(&mut self.bodies)?;
        self.shown.clear();
        if self.draw_floaters {
            for (i, f) in self.floaters.list().iter().enumerate() {
                let (color, checker) = self.looks.get(i).copied().flatten().unwrap_or((FLOATER_COLOR, 1.0));
                Prop::of_floater(f, color, checker, &mut self.shown);
            }
        }
        self.props.set(queue, &self.shown);
        Ok(())
    }

    fn prepare_bodies(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        scene: &mut dyn SceneDrawer,
        record_offscreen: bool,
    ) -> Result<(), RenderError> {
        prepare_with_props(
            &mut self.bodies,
            &mut self.props,
            !self.shown.is_empty(),
            (device, queue, frame),
            scene,
            record_offscreen,
        )
    }

    /// Records the main pass into `target`: the scene with the main view,
    /// the water of every body drawn, the sky (the offscreen passes ran in
    /// `prepare`, one plane's too). `scene` is the one given to `prepare`.
    /// Or record the app's own main pass: its scene with
    /// [`Water::main_view`], [`Water::draw_water`], [`Water::draw_sky`].
    pub fn render(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        target: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        if self.shown.is_empty() {
            return self.bodies.render(encoder, scene, target);
        }
        let layers = Drawing {
            scene,
            props: &self.props,
        };
        self.bodies.render(encoder, &layers, target)
    }

    /// The same into the app's own colour and depth targets.
    pub fn render_to(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        if self.shown.is_empty() {
            return self.bodies.render_to(encoder, scene, color, depth);
        }
        let layers = Drawing {
            scene,
            props: &self.props,
        };
        self.bodies.render_to(encoder, &layers, color, depth)
    }

    /// Records every drawn body's water into the app's own main pass, after
    /// its scene drawn with [`Water::main_view`]; the sky after with
    /// [`Water::draw_sky`]. The pass must fit the descriptor's formats:
    /// [`Water::draw_water_checked`] says so when it does not.
    pub fn draw_water(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.bodies.draw_water(pass);
    }

    /// [`Water::draw_water`] into a pass whose formats the app states: a
    /// pass the water does not fit is refused with
    /// [`RenderError::TargetMismatch`].
    pub fn draw_water_checked(&self, pass: &mut wgpu::RenderPass<'_>, target: &TargetKey) -> Result<(), RenderError> {
        self.bodies.draw_water_checked(pass, target)
    }

    /// Records the sky into the app's main pass, after its scene and the water.
    pub fn draw_sky(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.bodies.main_renderer().draw_sky(pass);
    }

    /// Draws the floaters' boxes and balls into an engine's own pass of
    /// `view` (one of a level's offscreen passes, or the main view).
    pub fn draw_floaters(&self, pass: &mut wgpu::RenderPass<'_>, view: &PassView<'_>) {
        if !self.shown.is_empty() {
            self.props.draw(pass, view);
        }
    }

    // ---- Read back.

    /// What the prepared frame draws, body by body and level by level.
    pub fn stats(&self) -> &BodiesStats {
        self.bodies.stats()
    }

    /// The renderer whose main view draws the scene: the technique for one
    /// level underneath (its timings, simulation, sizes; what
    /// [`crate::MeshScene::new`] makes its pipelines for).
    pub fn main_renderer(&self) -> &WaterRenderer {
        self.bodies.main_renderer()
    }

    /// Body `i`'s renderer (the world's own for one plane: `0`).
    pub fn renderer(&self, i: usize) -> Option<&WaterRenderer> {
        self.bodies.renderer(i)
    }
}

/// An app's own wakes ([`Floaters::push_wakes`] of floaters it keeps
/// itself) land on the body under each push, as the world's own do.
impl WakeTarget for Water {
    fn push_wake(&mut self, d: Disturbance) -> Result<Option<Disturbance>, RenderError> {
        self.bodies.push_wake(d)
    }

    fn remove_wakes(&mut self, pushes: &[Disturbance]) {
        self.bodies.remove_wakes(pushes);
    }

    fn kept_since(&self) -> f32 {
        self.bodies.kept_since()
    }
}

/// What every view is drawn with, kept for views added later.
#[derive(Default)]
struct Settings {
    maps: [Option<image::RgbaImage>; 2],
    tuning: Option<RenderTuning>,
    level_budget: Option<usize>,
    occlusion: bool,
    flows: Vec<Option<(image::RgbaImage, f32)>>,
}

/// Prepares `bodies` for the frame with the floaters' props beside the
/// scene when there are any.
fn prepare_with_props(
    bodies: &mut WaterBodies,
    props: &mut Props,
    with_props: bool,
    (device, queue, frame): (&wgpu::Device, &wgpu::Queue, &Frame),
    scene: &mut dyn SceneDrawer,
    record_offscreen: bool,
) -> Result<(), RenderError> {
    if !with_props {
        return bodies.prepare_frame(device, queue, frame, scene, record_offscreen);
    }
    let mut layers = Preparing { scene, props };
    bodies.prepare_frame(device, queue, frame, &mut layers, record_offscreen)
}
