//! The passes of a frame: the engine path's offscreen targets and views,
//! the offscreen passes drawn through the scene, the water and the sky into
//! the app's pass, and `render` / `render_to` recording them all into the
//! caller's target.

use super::*;

impl WaterRenderer {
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
            TimedPass::Reflection
        } else {
            TimedPass::Refraction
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
    /// the water is not drawn this frame. The pass is trusted to fit; with
    /// [`WaterRenderer::draw_water_checked`] a pass that does not is an error.
    ///
    /// With MSAA the app's pass has the renderer's sample count, and the app
    /// resolves it as it resolves its own scene (a `resolve_target` on its
    /// colour attachment); the water needs nothing resolved of it.
    pub fn draw_water(&self, pass: &mut wgpu::RenderPass<'_>) {
        match self.passes.blit {
            Some(ScenePass::Reflection) => self.blitter.draw(pass, &self.blit_reflection),
            Some(_) => self.blitter.draw(pass, &self.blit_refraction),
            None if self.passes.water => self.water.draw(
                pass,
                self.views.bind_group(ScenePass::Main),
                self.sim_bind_group(),
                self.water_variant,
            ),
            None => {}
        }
    }

    /// [`WaterRenderer::draw_water`] into an app's pass whose formats the
    /// app states (`target`: its colour format, depth format and direction,
    /// sample count; what [`PassView::target_key`] gives for the renderer's
    /// own main pass): a pass the water's pipelines do not fit is refused
    /// with [`RenderError::TargetMismatch`] naming what differs, instead of
    /// wgpu's validation error (a panic under its default handler).
    pub fn draw_water_checked(&self, pass: &mut wgpu::RenderPass<'_>, target: &TargetKey) -> Result<(), RenderError> {
        self.check_main_pass(target, "WaterRenderer::draw_water_checked")?;
        self.draw_water(pass);
        Ok(())
    }

    /// Whether an app's main pass of `target` fits the water's pipelines.
    pub(crate) fn check_main_pass(&self, target: &TargetKey, call: &'static str) -> Result<(), RenderError> {
        let want = self.main_view().target_key();
        // Compared first; the message's strings are made only for a mismatch.
        let samples = |n: u32| format!("{n} sample(s) per pixel");
        let (what, expected, got) = if target.color_format != want.color_format {
            (
                "colour format",
                format!("{:?}", want.color_format),
                format!("{:?}", target.color_format),
            )
        } else if target.depth_format != want.depth_format {
            (
                "depth format",
                format!("{:?}", want.depth_format),
                format!("{:?}", target.depth_format),
            )
        } else if target.depth_compare != want.depth_compare {
            (
                "depth test",
                format!("{:?}", want.depth_compare),
                format!("{:?}", target.depth_compare),
            )
        } else if target.sample_count != want.sample_count {
            ("sample count", samples(want.sample_count), samples(target.sample_count))
        } else {
            return Ok(());
        };
        Err(RenderError::TargetMismatch {
            call,
            what,
            expected,
            got,
        })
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
    pub(super) fn check_target(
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
    pub(super) fn main_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
        color: &wgpu::TextureView,
        resolve: Option<&wgpu::TextureView>,
        depth: &wgpu::TextureView,
        load: bool,
        timed: TimedPass,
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

    pub(super) fn record(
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
                TimedPass::Water,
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
                TimedPass::Main,
            );
            scene.draw(&mut pass, &view.main_view());
            view.draw_sky(&mut pass);
        }
        if surface && !water_first {
            let mut pass = self.main_pass(
                encoder,
                "water::water pass",
                color,
                resolve,
                depth,
                main,
                TimedPass::Water,
            );
            for r in surfaces {
                r.draw_water(&mut pass);
            }
        }
    }
}
