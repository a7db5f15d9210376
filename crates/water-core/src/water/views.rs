//! Several views of one world a frame (split screen, a second window,
//! both eyes): each view its own offscreen passes and targets, the world
//! (the simulations, the floaters) stepped once, by the main view.

use super::{Drawing, Water, prepare_with_props};
use crate::bodies::stats::BodiesStats;
use crate::bodies::world::WaterBodies;
use crate::error::RenderError;
use crate::renderer::{WaterRenderer, WaterRendererDescriptor};
use crate::technique::frame::Frame;
use crate::technique::view::SceneDrawer;

impl Water {
    /// Adds a view of the same world for targets of `descriptor` (its own
    /// formats and size); its number (1, 2, ...: the main view is 0).
    /// Each frame, after [`Water::prepare`] and the main view's passes,
    /// [`Water::prepare_view`] and [`Water::render_view`] draw it: its
    /// own reflection and refraction per level, the same bodies, waves,
    /// ripples and floaters, nothing stepped again.
    pub fn add_view(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        descriptor: &WaterRendererDescriptor,
    ) -> Result<usize, RenderError> {
        let mut view = WaterBodies::new(device, queue, descriptor)?;
        view.set_bodies(device, queue, self.bodies.bodies().to_vec())?;
        let s = &self.settings;
        if let Some(m) = &s.maps[0] {
            view.set_dudv_map(device, queue, m);
        }
        if let Some(m) = &s.maps[1] {
            view.set_normal_map(device, queue, m);
        }
        if let Some(t) = s.tuning {
            view.set_tuning(t);
        }
        if let Some(l) = s.level_budget {
            view.set_level_budget(l);
        }
        view.set_occlusion_culling(device, s.occlusion);
        for (i, flow) in s.flows.iter().enumerate() {
            if let Some((image, speed)) = flow {
                view.set_flow_map(device, queue, i, Some((image, *speed)))?;
            }
        }
        self.views.push(view);
        Ok(self.views.len())
    }

    /// How many views: the main one and those added.
    pub fn view_count(&self) -> usize {
        1 + self.views.len()
    }

    /// A new target size for `view` (0: the main view).
    pub fn resize_view(&mut self, device: &wgpu::Device, view: usize, size: (u32, u32)) -> Result<(), RenderError> {
        self.view_mut(view)?.resize(device, size)
    }

    /// Prepares `view` for `frame` (its camera, its scene) and renders its
    /// offscreen passes through `scene`, as [`Water::prepare`] does for the
    /// main view, which this frame's time must have been prepared for
    /// first: this view draws the simulations and floaters the main view
    /// stepped, and steps nothing. Prepare and render one view before the
    /// next (a scene keeps the views it prepared last). View 0 is
    /// [`Water::prepare`] itself.
    pub fn prepare_view(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: usize,
        frame: &Frame,
        scene: &mut dyn SceneDrawer,
    ) -> Result<(), RenderError> {
        if view == 0 {
            return self.prepare(device, queue, frame, scene);
        }
        self.view_mut(view)?;
        if self.prepared_at.map(f32::to_bits) != Some(frame.time_seconds.to_bits()) {
            return Err(RenderError::ViewBeforeMain {
                view,
                time: frame.time_seconds,
            });
        }
        let bodies = &mut self.views[view - 1];
        bodies.follow(&self.bodies, frame);
        prepare_with_props(
            bodies,
            &mut self.props,
            !self.shown.is_empty(),
            (device, queue, frame),
            scene,
            true,
        )
    }

    /// Records `view`'s main pass into `target`, as [`Water::render`]
    /// (view 0) does.
    pub fn render_view(
        &self,
        view: usize,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        target: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        let bodies = self.view_ref(view)?;
        if self.shown.is_empty() {
            return bodies.render(encoder, scene, target);
        }
        let layers = Drawing {
            scene,
            props: &self.props,
        };
        bodies.render(encoder, &layers, target)
    }

    /// The same into the app's own colour and depth targets, as
    /// [`Water::render_to`].
    pub fn render_view_to(
        &self,
        view: usize,
        encoder: &mut wgpu::CommandEncoder,
        scene: &dyn SceneDrawer,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        let bodies = self.view_ref(view)?;
        if self.shown.is_empty() {
            return bodies.render_to(encoder, scene, color, depth);
        }
        let layers = Drawing {
            scene,
            props: &self.props,
        };
        bodies.render_to(encoder, &layers, color, depth)
    }

    /// What `view`'s prepared frame draws, body by body and level by level.
    pub fn view_stats(&self, view: usize) -> Result<&BodiesStats, RenderError> {
        Ok(self.view_ref(view)?.stats())
    }

    /// The renderer whose main view draws `view`'s scene (what a
    /// [`crate::MeshScene`] for that view's formats is made for).
    pub fn view_renderer(&self, view: usize) -> Result<&WaterRenderer, RenderError> {
        Ok(self.view_ref(view)?.main_renderer())
    }

    fn view_ref(&self, view: usize) -> Result<&WaterBodies, RenderError> {
        let views = self.view_count();
        match view {
            0 => Ok(&self.bodies),
            v => self.views.get(v - 1).ok_or(RenderError::NoSuchView { view, views }),
        }
    }

    fn view_mut(&mut self, view: usize) -> Result<&mut WaterBodies, RenderError> {
        let views = self.view_count();
        match view {
            0 => Ok(&mut self.bodies),
            v => self.views.get_mut(v - 1).ok_or(RenderError::NoSuchView { view, views }),
        }
    }
}
