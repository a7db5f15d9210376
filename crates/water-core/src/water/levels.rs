//! The engine path over every level: what an engine rendering the
//! offscreen passes with its own cameras gets from [`Water::levels`].

use super::Water;
use crate::renderer::{OffscreenTarget, WaterRenderer};
use crate::technique::view::{PassView, ScenePass};

/// One visible level's offscreen passes for the frame last prepared with
/// [`Water::prepare_views`]: the engine renders each of [`LevelView::passes`]
/// from its [`LevelView::pass_view`] into its [`LevelView::offscreen_target`]
/// (cleared as it says), then [`LevelView::draw_offscreen_sky`]. Every body
/// at the level reads them.
#[derive(Clone, Copy)]
pub struct LevelView<'a> {
    level: f32,
    renderer: &'a WaterRenderer,
}

impl<'a> LevelView<'a> {
    /// The water's height at this level (m).
    pub fn level(&self) -> f32 {
        self.level
    }

    /// The offscreen passes the level needs this frame (reflection,
    /// refraction).
    pub fn passes(&self) -> impl Iterator<Item = ScenePass> + use<> {
        self.renderer.offscreen_passes()
    }

    /// The pass's view: matrices (the mirror and oblique projection
    /// included), eye, clip plane, formats, winding, bind group.
    pub fn pass_view(&self, pass: ScenePass) -> PassView<'a> {
        self.renderer.pass_view(pass)
    }

    /// The target the pass renders into (`None` for the main and ground passes).
    pub fn offscreen_target(&self, pass: ScenePass) -> Option<OffscreenTarget<'a>> {
        self.renderer.offscreen_target(pass)
    }

    /// Begins the pass on its target, cleared, timed with the frame's
    /// timestamps (or record into [`LevelView::offscreen_target`] yourself).
    pub fn begin_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        pass: ScenePass,
    ) -> Option<wgpu::RenderPass<'e>> {
        self.renderer.begin_offscreen_pass(encoder, pass)
    }

    /// Draws the sky behind what the engine drew, as the crate's own pass does.
    pub fn draw_offscreen_sky(&self, rpass: &mut wgpu::RenderPass<'_>, pass: ScenePass) {
        self.renderer.draw_offscreen_sky(rpass, pass);
    }
}

impl Water {
    /// Every visible level with offscreen passes this frame, nearest first
    /// (at most the level budget; one for a world without bodies), for the
    /// engine to render after [`Water::prepare_views`]. (After
    /// [`Water::prepare`] the crate renders them itself.)
    pub fn levels(&self) -> impl Iterator<Item = LevelView<'_>> {
        self.bodies
            .level_renderers()
            .map(|(level, renderer)| LevelView { level, renderer })
    }

    /// The main pass's view: what the app or engine draws its main pass
    /// with (the matrices the water's depth agrees with).
    pub fn main_view(&self) -> PassView<'_> {
        self.bodies.main_renderer().main_view()
    }
}
