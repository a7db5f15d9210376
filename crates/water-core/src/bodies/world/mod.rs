//! Several bodies of water in one frame, each at its own level with its own
//! look: one [`WaterRenderer`] per body, and one reflection and refraction
//! per distinct visible level (the bodies at a level share the first one's).

use crate::bodies::body_map::BodyMap;
use crate::bodies::look::body_params;
use crate::bodies::occlusion::OcclusionQueries;
use crate::bodies::shape::WaterBody;
use crate::bodies::stats::{BodiesStats, LevelStats, fallback_targets};
use crate::error::{BodyError, RenderError};
use crate::gpu::limits::MAX_BODIES;
use crate::renderer::{SharedOffscreen, WaterRenderer, WaterRendererDescriptor};
use crate::simulation::Disturbance;
use crate::technique::frame::Frame;
use crate::technique::params::WaterParams;
use crate::technique::targets::OffscreenFormats;
use crate::technique::view::SceneDrawer;
use plan::{Plan, Sight, Source};

mod plan;

/// Distinct visible levels that get their own reflection and refraction by
/// default ([`WaterBodies::set_level_budget`]).
pub const DEFAULT_LEVEL_BUDGET: usize = 4;

/// Bodies whose levels differ by less than this (m) share their passes.
const SAME_LEVEL: f32 = 1e-3;

/// Water of several bodies in one frame, without what floats on them (what
/// [`crate::Water`] is made of; an app uses `Water`). With no bodies given
/// it is one body from the frame's own `water_height` and `water_extent`:
/// exactly a [`WaterRenderer`]'s frame.
///
/// ```no_run
/// use water_core::{low_level::WaterBodies, WaterBody, WaterShape, WaterRendererDescriptor};
/// # fn run(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<(), Box<dyn std::error::Error>> {
/// let descriptor = WaterRendererDescriptor::new(wgpu::TextureFormat::Rgba8UnormSrgb, (1280, 720));
/// let mut water = WaterBodies::new(device, queue, &descriptor)?;
/// water.set_bodies(device, queue, vec![
///     WaterBody::horizon("sea", 0.0),
///     WaterBody::new("tarn", 12.0, WaterShape::Circle { center: [40.0, -20.0], radius: 8.0 }),
/// ])?;
/// // Each frame: water.prepare(device, queue, &frame, &mut scene)?; then
/// // water.render(&mut encoder, &scene, &target)?;
/// # Ok(()) }
/// ```
pub struct WaterBodies {
    descriptor: WaterRendererDescriptor,
    bodies: Vec<WaterBody>,
    /// One per body (one for the frame's own water when there are none).
    renderers: Vec<WaterRenderer>,
    /// 1x1 targets of the sky's and the deep water's colours, for bodies
    /// beyond the budget.
    fallback: SharedOffscreen,
    level_budget: usize,
    stats: BodiesStats,
    /// The renderer whose main view draws the scene.
    main: usize,
    /// Renderers whose water the prepared frame draws.
    drawn: Vec<usize>,
    /// The DU/DV and normal maps replacing the procedural ones, for every body.
    maps: [Option<image::RgbaImage>; 2],
    /// The simulation's step budget, for every body.
    step_budget: Option<u32>,
    /// Occlusion queries of the bodies' boxes, when culling is on.
    occlusion: Option<OcclusionQueries>,
}

impl WaterBodies {
    /// Water for targets of `descriptor`, with no bodies yet (the frame's own water).
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        descriptor: &WaterRendererDescriptor,
    ) -> Result<Self, RenderError> {
        let first = WaterRenderer::new(device, queue, descriptor)?;
        let (color, depth) = first.offscreen_formats();
        let fallback = fallback_targets(
            device,
            queue,
            OffscreenFormats { color, depth },
            first.depth_convention().far(),
        );
        Ok(Self {
            descriptor: *descriptor,
            bodies: Vec::new(),
            renderers: vec![first],
            fallback,
            level_budget: DEFAULT_LEVEL_BUDGET,
            stats: BodiesStats::default(),
            main: 0,
            drawn: Vec::new(),
            maps: [None, None],
            step_budget: None,
            occlusion: None,
        })
    }

    /// Replaces the bodies (an empty list: the frame's own water). Each is
    /// checked first; on an error nothing changes.
    pub fn set_bodies(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bodies: Vec<WaterBody>,
    ) -> Result<(), BodyError> {
        for b in &bodies {
            b.validate()?;
        }
        if bodies.len() > MAX_BODIES {
            return Err(BodyError {
                body: bodies[MAX_BODIES].name.clone(),
                field: "(list)".into(),
                problem: format!("is one of {} bodies; at most {MAX_BODIES} are drawn", bodies.len()),
            });
        }
        let had = self.renderers.len();
        let wanted = bodies.len().max(1);
        while self.renderers.len() < wanted {
            match WaterRenderer::new(device, queue, &self.descriptor) {
                Ok(mut r) => {
                    // The first renderer records the main pass into its own
                    // depth (and MSAA colour): the others need none.
                    r.drop_main_targets(device);
                    let size = self.renderers[0].size();
                    // The first renderer may have been resized since.
                    let _ = r.resize(device, size);
                    r.set_tuning(self.renderers[0].tuning());
                    r.set_simulation_step_budget(self.step_budget);
                    if let Some(m) = &self.maps[0] {
                        r.set_dudv_map(device, queue, m);
                    }
                    if let Some(m) = &self.maps[1] {
                        r.set_normal_map(device, queue, m);
                    }
                    self.renderers.push(r);
                }
                Err(e) => {
                    // Nothing changes: the renderers made for this list go.
                    let failed = self.renderers.len();
                    self.renderers.truncate(had);
                    return Err(BodyError {
                        body: bodies[failed].name.clone(),
                        field: "(renderer)".into(),
                        problem: e.to_string(),
                    });
                }
            }
        }
        self.renderers.truncate(wanted);
        // Until the next `prepare`: the first renderer, drawing nothing.
        self.main = 0;
        self.drawn.clear();
        for (i, r) in self.renderers.iter_mut().enumerate() {
            let body = bodies.get(i);
            // A body whose outline stays keeps its map and its rings (a
            // viewer moving a slider of its look sets the bodies each frame;
            // a new level simulates again by itself).
            let old = self.bodies.get(i);
            let same = match (old, body) {
                (Some(a), Some(b)) => a.shape == b.shape,
                (None, None) => true,
                _ => false,
            };
            if !same {
                let map = body.and_then(BodyMap::new);
                let map = map.map(|m| m.upload(device, queue, "water::body map"));
                r.set_body_map(device, queue, map, body.is_some_and(WaterBody::flows));
                r.borrow_offscreen(device, None);
                r.clear_disturbances();
            }
        }
        if let Some(o) = &mut self.occlusion {
            let moved = self.bodies.len() != bodies.len()
                || self
                    .bodies
                    .iter()
                    .zip(&bodies)
                    .any(|(a, b)| a.shape != b.shape || a.level != b.level);
            if moved {
                o.reset(bodies.len());
            }
        }
        self.bodies = bodies;
        Ok(())
    }

    /// Skips the passes of bodies hidden behind the scene (off by default).
    /// After each frame drawn with [`WaterBodies::render`] or
    /// [`WaterBodies::render_to`], the box of each bounded body in view is
    /// tested against the frame's depth with an occlusion query; a body
    /// whose box showed no sample runs no pass in the frames after the
    /// answer comes back (one to two frames later: it is mapped, never
    /// waited for), and is drawn as [`BodyDraw::Occluded`](crate::stats::BodyDraw::Occluded) until a later
    /// answer shows it again. With it on, a frame depends on the frames
    /// before it: a body coming out from behind a hill is drawn with the
    /// fallback look for a frame or two. Frames drawn with
    /// [`WaterBodies::draw_water`] (the app's pass) record no queries.
    pub fn set_occlusion_culling(&mut self, device: &wgpu::Device, on: bool) {
        match (on, self.occlusion.is_some()) {
            (true, false) => {
                let r = &self.renderers[0];
                let mut o = OcclusionQueries::new(device, r.depth_format(), r.sample_count(), r.depth_convention());
                o.reset(self.bodies.len());
                self.occlusion = Some(o);
            }
            (false, true) => self.occlusion = None,
            _ => {}
        }
    }

    /// Whether bodies hidden behind the scene skip their passes.
    pub fn occlusion_culling(&self) -> bool {
        self.occlusion.is_some()
    }

    /// Replaces the DU/DV map of every body (as [`WaterRenderer::set_dudv_map`]).
    pub fn set_dudv_map(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, image: &image::RgbaImage) {
        for r in &mut self.renderers {
            r.set_dudv_map(device, queue, image);
        }
        self.maps[0] = Some(image.clone());
    }

    /// Replaces the normal map of every body (as [`WaterRenderer::set_normal_map`]).
    pub fn set_normal_map(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, image: &image::RgbaImage) {
        for r in &mut self.renderers {
            r.set_normal_map(device, queue, image);
        }
        self.maps[1] = Some(image.clone());
    }

    /// Switches the renderers' optimisations and timer (as [`WaterRenderer::set_tuning`]).
    pub fn set_tuning(&mut self, tuning: crate::renderer::RenderTuning) {
        for r in &mut self.renderers {
            r.set_tuning(tuning);
        }
    }

    /// At most `budget` simulation steps per `prepare` for each body (as
    /// [`WaterRenderer::set_simulation_step_budget`]).
    pub fn set_simulation_step_budget(&mut self, budget: Option<u32>) {
        self.step_budget = budget;
        for r in &mut self.renderers {
            r.set_simulation_step_budget(budget);
        }
    }

    /// Pushes made so far, on every body.
    pub fn disturbance_count(&self) -> usize {
        self.renderers.iter().map(|r| r.disturbances().len()).sum()
    }

    /// Gives body `i` the flow of a flow-map image (see
    /// [`BodyMap::with_flow_image`]): its ripples and waves move along it.
    /// `None` goes back to the body's own flow (a river's, or none). Kept
    /// until the body's outline or level changes.
    pub fn set_flow_map(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        i: usize,
        flow: Option<(&image::RgbaImage, f32)>,
    ) -> Result<(), BodyError> {
        let body = self.bodies.get(i).ok_or_else(|| BodyError {
            body: format!("#{i}"),
            field: "flow_map".into(),
            problem: format!("there are {} bodies", self.bodies.len()),
        })?;
        let map = match flow {
            Some((image, speed)) => {
                Some(
                    BodyMap::with_flow_image(body, image, speed).map_err(|problem| BodyError {
                        body: body.name.clone(),
                        field: "flow_map".into(),
                        problem,
                    })?,
                )
            }
            None => BodyMap::new(body),
        };
        let flows = flow.is_some() || body.flows();
        // The water is drawn over the map's rectangle.
        let map = map.map(|m| m.upload(device, queue, "water::body map"));
        self.renderers[i].set_body_map(device, queue, map, flows);
        self.renderers[i].clear_disturbances();
        Ok(())
    }

    /// The bodies, as given.
    pub fn bodies(&self) -> &[WaterBody] {
        &self.bodies
    }

    /// At most `levels` distinct visible levels render their own reflection
    /// and refraction each frame (at least 1; default 4); the bodies at the
    /// farther levels are drawn as [`BodyDraw::Fallback`](crate::stats::BodyDraw::Fallback).
    pub fn set_level_budget(&mut self, levels: usize) {
        self.level_budget = levels.max(1);
    }

    /// The renderer of body `i` (of the frame's own water, `0`, when there
    /// are no bodies): its views, simulation and statistics.
    pub fn renderer(&self, i: usize) -> Option<&WaterRenderer> {
        self.renderers.get(i)
    }

    /// The renderer whose main view the prepared frame draws the scene with.
    pub fn main_renderer(&self) -> &WaterRenderer {
        self.renderers.get(self.main).unwrap_or(&self.renderers[0])
    }

    /// Resizes every body's renderer.
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<(), RenderError> {
        for r in &mut self.renderers {
            r.resize(device, size)?;
            r.borrow_offscreen(device, None);
        }
        Ok(())
    }

    /// Pushes the water of the body under `(d.x, d.z)` (the highest there):
    /// its own simulation makes the rings, which no other body sees. Returns
    /// the body's index, or `None` when no water lies there.
    pub fn push_disturbance(&mut self, d: Disturbance) -> Result<Option<usize>, RenderError> {
        let under = self.body_at(d.x, d.z);
        if let Some(i) = under {
            self.renderers[i].push_disturbance(d)?;
        }
        Ok(under)
    }

    /// The body whose water lies over the point `(x, z)`: the highest whose
    /// outline holds it (with no bodies: 0, the frame's own water). Its
    /// renderer ([`WaterBodies::renderer`]) and parameters
    /// ([`WaterBodies::body_params`]) are what a [`crate::interact::SurfaceQuery`]
    /// asks about the point.
    pub fn body_at(&self, x: f32, z: f32) -> Option<usize> {
        if self.bodies.is_empty() {
            return Some(0);
        }
        self.bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.contains(x, z))
            .max_by(|a, b| a.1.level.total_cmp(&b.1.level))
            .map(|(i, _)| i)
    }

    /// Removes the pushes equal to any of `pushes` from every body (as
    /// [`WaterRenderer::remove_disturbances`]).
    pub fn remove_disturbances(&mut self, pushes: &[Disturbance]) -> usize {
        self.renderers.iter_mut().map(|r| r.remove_disturbances(pushes)).sum()
    }

    /// The earliest of [`WaterRenderer::pushes_kept_since`] over the bodies
    /// that keep pushes: every body has forgotten the pushes before it
    /// (minus infinity while none keeps any).
    pub fn pushes_kept_since(&self) -> f32 {
        let since = self
            .renderers
            .iter()
            .filter(|r| !r.disturbances().is_empty())
            .map(WaterRenderer::pushes_kept_since)
            .fold(f32::INFINITY, f32::min);
        if since.is_finite() { since } else { f32::NEG_INFINITY }
    }

    /// Pushes body `i`'s water (a viewer pushing the body its cursor ray
    /// met first, where outlines overlap at different levels).
    pub fn push_disturbance_on(&mut self, i: usize, d: Disturbance) -> Result<(), RenderError> {
        let i = if self.bodies.is_empty() { 0 } else { i };
        match self
            .renderers
            .get_mut(i)
            .filter(|_| self.bodies.is_empty() || i < self.bodies.len())
        {
            Some(r) => r.push_disturbance(d),
            None => Ok(()),
        }
    }

    /// Replaces every push: each to the body under it (for no bodies,
    /// the frame's own water), those on none dropped; as
    /// [`WaterRenderer::set_disturbances`] on each body.
    pub fn set_disturbances(&mut self, pushes: &[Disturbance]) -> Result<(), RenderError> {
        for d in pushes {
            d.validate().map_err(RenderError::Disturbance)?;
        }
        if self.bodies.is_empty() {
            return self.renderers[0].set_disturbances(pushes);
        }
        let mut each = vec![Vec::new(); self.bodies.len()];
        for d in pushes {
            if let Some(i) = self.body_at(d.x, d.z) {
                each[i].push(*d);
            }
        }
        for (r, list) in self.renderers.iter_mut().zip(&each) {
            r.set_disturbances(list)?;
        }
        Ok(())
    }

    /// Calm water on every body.
    pub fn clear_disturbances(&mut self) {
        for r in &mut self.renderers {
            r.clear_disturbances();
        }
    }

    /// What the prepared frame draws, body by body and level by level.
    pub fn stats(&self) -> &BodiesStats {
        &self.stats
    }

    /// The parameters body `i` is drawn with in `frame`.
    pub fn body_params(&self, i: usize, frame: &WaterParams) -> Option<WaterParams> {
        self.bodies.get(i).map(|b| body_params(frame, b))
    }

    /// Prepares every body's water for `frame` and renders the offscreen
    /// passes of each visible level (submitted here, in order; the scene
    /// prepares itself for each level's views just before they are drawn).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        scene: &mut dyn SceneDrawer,
    ) -> Result<(), RenderError> {
        self.prepare_frame(device, queue, frame, scene, true)
    }

    /// [`WaterBodies::prepare`]; with `record_offscreen` false each
    /// visible level's offscreen passes are left for an engine to render
    /// from [`WaterBodies::level_renderers`].
    pub(crate) fn prepare_frame(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        scene: &mut dyn SceneDrawer,
        record_offscreen: bool,
    ) -> Result<(), RenderError> {
        frame.params.validate()?;
        frame.camera.validate()?;
        if self.bodies.is_empty() {
            return self.prepare_plane(device, queue, frame, scene, record_offscreen);
        }
        let params: Vec<WaterParams> = self.bodies.iter().map(|b| body_params(&frame.params, b)).collect();
        let crests: Vec<f32> = self
            .renderers
            .iter()
            .zip(&params)
            .map(|(r, p)| r.simulated_crest_at(p, frame.time_seconds) + p.max_wave_height())
            .collect();
        let sight = self.sight(device, frame, &crests);
        let Sight {
            boxes,
            visible,
            queried,
            ..
        } = &sight;
        let Plan {
            plan,
            order,
            main,
            stats,
        } = self.plan(frame, &sight);
        // The crest of a level: the highest of its bodies' (waves and
        // simulation), so they share views. Each renderer adds its own waves'
        // height to its floor: the floor is the rest.
        let level_crest = |i: usize| {
            let level = self.bodies[i].level;
            let highest = (0..self.bodies.len())
                .filter(|&j| (self.bodies[j].level - level).abs() < SAME_LEVEL)
                .map(|j| crests[j])
                .fold(0.0, f32::max);
            (highest - params[i].max_wave_height()).max(0.0)
        };
        let floors: Vec<f32> = (0..self.bodies.len()).map(level_crest).collect();
        // Each level's first body has its own targets, at this frame's
        // scales, before the others at its level borrow them.
        for &(i, from) in &plan {
            if from == Source::Own {
                let r = &mut self.renderers[i];
                r.borrow_offscreen(device, None);
                r.ensure_targets(device, &params[i]);
            }
        }
        self.drawn.clear();
        for (i, from) in order {
            let shared = match from {
                Source::Own | Source::Keep => None,
                Source::Level(primary) => Some(self.renderers[primary].shared_offscreen()),
                Source::Fallback => Some(self.fallback.clone()),
            };
            let r = &mut self.renderers[i];
            if from != Source::Keep {
                r.borrow_offscreen(device, shared.as_ref());
            }
            r.set_crest_floor(floors[i]);
            let body_frame = Frame {
                params: params[i],
                ..*frame
            };
            r.prepare(device, queue, &body_frame, scene)?;
            if record_offscreen && r.offscreen_passes().next().is_some() {
                let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("water::body offscreen passes"),
                });
                r.render_offscreen(&mut encoder, scene);
                queue.submit([encoder.finish()]);
            }
            if visible[i] && r.water_drawn() {
                self.drawn.push(i);
            }
        }
        if let Some(o) = &mut self.occlusion {
            // Through the main view's own projection (reversed, jittered).
            let clip_from_world = self.renderers[main].main_view().clip_from_world;
            o.set_boxes(
                queue,
                clip_from_world,
                queried.iter().filter_map(|&i| boxes[i].map(|(lo, hi)| (i, lo, hi))),
            );
        }
        self.main = main;
        self.stats = stats;
        // The debug views of an offscreen target show the main view's.
        if matches!(
            frame.view,
            crate::technique::frame::DebugView::Reflection | crate::technique::frame::DebugView::Refraction
        ) {
            self.drawn = vec![main];
        }
        Ok(())
    }

    /// Draws `primary`'s simulation of each body at the frame's time (the
    /// same bodies in another view): the next `prepare` steps none here.
    /// `primary` was just prepared for `frame`.
    pub(crate) fn follow(&mut self, primary: &WaterBodies, frame: &Frame) {
        let t = frame.time_seconds;
        for (i, r) in self.renderers.iter_mut().enumerate() {
            let Some(own) = primary.renderers.get(i) else {
                r.set_follow(None);
                continue;
            };
            let p = self
                .bodies
                .get(i)
                .map_or(frame.params, |b| body_params(&frame.params, b));
            r.set_follow(Some(own.follow_of(&p, t)));
        }
    }

    /// Each visible level that has its own offscreen passes this frame,
    /// nearest first: its level and the renderer whose targets and views
    /// they are (the first body's at it; one plane's without bodies).
    pub(crate) fn level_renderers(&self) -> impl Iterator<Item = (f32, &WaterRenderer)> {
        self.stats
            .levels
            .iter()
            .filter(|l| l.passes)
            .filter_map(|l| Some((l.level, self.renderers.get(*l.bodies.first()?)?)))
    }

    /// A frame without bodies: the frame's own water, one plane.
    fn prepare_plane(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        scene: &mut dyn SceneDrawer,
        record_offscreen: bool,
    ) -> Result<(), RenderError> {
        self.main = 0;
        // (Every frame alike: the lists are kept, not made again.)
        self.drawn.clear();
        self.drawn.push(0);
        let r = &mut self.renderers[0];
        r.borrow_offscreen(device, None);
        r.set_crest_floor(0.0);
        r.prepare(device, queue, frame, scene)?;
        // Its offscreen passes submitted here, as every level's are: the
        // frame is the same whether `render` or the app's own main pass
        // (`draw_water`) follows.
        if record_offscreen && r.offscreen_passes().next().is_some() {
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("water::offscreen passes"),
            });
            r.render_offscreen(&mut encoder, scene);
            queue.submit([encoder.finish()]);
        }
        let stats = &mut self.stats;
        stats.bodies.clear();
        stats.offscreen_pairs = usize::from(r.offscreen_passes().next().is_some());
        if !r.water_drawn() {
            stats.levels.clear();
        } else if let [one] = &mut stats.levels[..]
            && one.bodies == [0]
        {
            one.level = frame.params.water_height;
            one.passes = true;
        } else {
            stats.levels.clear();
            stats.levels.push(LevelStats {
                level: frame.params.water_height,
                bodies: vec![0],
                passes: true,
            });
        }
        Ok(())
    }

    /// Records the water of every body drawn (or the one plane's), then the
    /// scene's main pass and the sky, into `target` (as
    /// [`WaterRenderer::render`]). The offscreen passes ran in `prepare`.
    pub fn render(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        target: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        let first = &self.renderers[0];
        if self.bodies.is_empty() {
            // The frame's own water: its offscreen passes ran in `prepare`.
            return first.render_with(encoder, scene, target, Some((&[first], first)));
        }
        // Into the first renderer's main targets, the scene with the main view.
        first.render_with(encoder, scene, target, Some((&self.surfaces(), self.main_renderer())))?;
        if let Some(o) = &self.occlusion {
            o.record(encoder, first.main_depth_view());
        }
        Ok(())
    }

    /// The same into the app's own colour and depth targets (as
    /// [`WaterRenderer::render_to`]).
    pub fn render_to(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        let first = &self.renderers[0];
        if self.bodies.is_empty() {
            return first.render_to_with(encoder, scene, color, depth, Some((&[first], first)));
        }
        first.render_to_with(
            encoder,
            scene,
            color,
            depth,
            Some((&self.surfaces(), self.main_renderer())),
        )?;
        if let Some(o) = &self.occlusion {
            o.record(encoder, depth);
        }
        Ok(())
    }

    /// Records every drawn body's water into the app's own main pass (as
    /// [`WaterRenderer::draw_water`]); draw the scene with
    /// [`WaterBodies::main_renderer`]'s main view.
    pub fn draw_water(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.bodies.is_empty() {
            self.renderers[0].draw_water(pass);
            return;
        }
        for r in self.surfaces() {
            r.draw_water(pass);
        }
    }

    /// [`WaterBodies::draw_water`] into an app's pass whose formats the app
    /// states: a pass the water does not fit is refused as
    /// [`WaterRenderer::draw_water_checked`] refuses it.
    pub fn draw_water_checked(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        target: &crate::technique::view::TargetKey,
    ) -> Result<(), RenderError> {
        self.renderers[0].check_main_pass(target, "WaterBodies::draw_water_checked")?;
        self.draw_water(pass);
        Ok(())
    }

    fn surfaces(&self) -> Vec<&WaterRenderer> {
        self.drawn.iter().filter_map(|&i| self.renderers.get(i)).collect()
    }
}
