//! The app's scene with the world's floaters drawn beside it, borrowed for
//! one call: as [`crate::scene::SceneLayers`] does with owned scenes.

use crate::mesh::props::Props;
use crate::technique::bounds::Aabb;
use crate::technique::params::WaterExtent;
use crate::technique::view::{ClipSupport, FrameViews, PassView, SceneDrawer};

fn both(a: ClipSupport, b: ClipSupport) -> ClipSupport {
    ClipSupport {
        hardware: a.hardware && b.hardware,
        discard: a.discard && b.discard,
    }
}

/// For `prepare`: the scene and the floaters' props, both prepared.
pub(super) struct Preparing<'a> {
    pub scene: &'a mut dyn SceneDrawer,
    pub props: &'a mut Props,
}

/// For `render`: the scene and the floaters' props, drawn in turn.
pub(super) struct Drawing<'a> {
    pub scene: &'a dyn SceneDrawer,
    pub props: &'a Props,
}

/// What both layerings answer alike: both draw the scene, then the props;
/// the scene's clip support with the props', its bounds, extent, revision.
macro_rules! layered {
    () => {
        fn draw(&self, pass: &mut wgpu::RenderPass<'_>, view: &PassView<'_>) {
            self.scene.draw(pass, view);
            self.props.draw(pass, view);
        }

        fn clip_support(&self) -> ClipSupport {
            both(self.scene.clip_support(), self.props.clip_support())
        }

        fn bounds(&self) -> Option<Aabb> {
            self.scene.bounds()
        }

        fn auto_water_extent(&self) -> WaterExtent {
            self.scene.auto_water_extent()
        }

        fn revision(&self) -> u64 {
            self.scene.revision()
        }
    };
}

impl SceneDrawer for Preparing<'_> {
    layered!();

    fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &FrameViews<'_>) {
        self.scene.prepare(device, queue, frame);
        self.props.prepare(device, queue, frame);
    }
}

// (Recording only: `prepare` ran on `Preparing`.)
impl SceneDrawer for Drawing<'_> {
    layered!();
}
