//! Preparing a frame: the clip method, the views and uniforms, the ground
//! read for the simulation, the passes to run and the water's shader
//! variant; and what a prepared frame tells (its views, extent, statistics).

use super::*;

impl WaterRenderer {
    /// The clip method of the offscreen passes for this scene and mode.
    pub(super) fn resolve_clip(&self, mode: ClipMode, scene: &dyn SceneDrawer) -> Result<ClipMethod, RenderError> {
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
        // (A renderer following another view's simulation reads no ground.)
        let ground_needed = self.follow.is_none()
            && self.sim.configure(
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
        let moving = self.simulation_moves(p, frame.time_seconds);
        let eye_below = self.view_data.eye_below_water;
        self.passes = self.passes_to_run(frame.view, self.water_in_view(p, crest));
        // A body drawing from another's targets: that one renders them.
        self.passes.offscreen &= self.borrowed.is_none();
        if let Some(timer) = &mut self.timer {
            if self.tuning.gpu_timestamps {
                let PassesToRun {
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
            .and_then(|t| t.query_indices(TimedPass::Simulation));
        self.sim_steps_last = if self.follow.is_some() {
            0
        } else {
            self.sim
                .advance(device, queue, &sim_params, frame.time_seconds, &self.pushes, timestamps)
        };
        if let Some(timer) = &mut self.timer {
            timer.set_ran(TimedPass::Simulation, self.sim_steps_last > 0);
        }
        self.forget_spent_pushes(p.sim_damping);
        self.water.write(queue, &self.water_uniform);
        self.choose_water_shader(device, p, eye_below, moving);
        Ok(())
    }

    /// The ground under the simulated water: the scene drawn from above into
    /// the simulation's depth target, turned into walls and wave speeds.
    pub(super) fn read_ground(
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

    pub(super) fn water_in_view(&self, p: &WaterParams, sim_crest: f32) -> bool {
        let e = self.area.extent;
        let h = p.water_height;
        let crest = p.max_wave_height() + sim_crest;
        let water_box = Aabb::new(Vec3::new(e[0], h - crest, e[1]), Vec3::new(e[2], h + crest, e[3]));
        Frustum::from_clip_from_world(&self.view_data.views[ScenePass::Main.index()].clip_from_world)
            .intersects(&water_box)
    }

    pub(super) fn passes_to_run(&self, view: DebugView, water: bool) -> PassesToRun {
        match view {
            DebugView::Reflection | DebugView::Refraction => PassesToRun {
                offscreen: true,
                main: false,
                water: false,
                blit: Some(if view == DebugView::Reflection {
                    ScenePass::Reflection
                } else {
                    ScenePass::Refraction
                }),
            },
            DebugView::Scene => PassesToRun {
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
            | DebugView::Foam => PassesToRun {
                offscreen: water,
                main: true,
                water,
                blit: None,
            },
        }
    }

    pub(super) fn write_uniforms(
        &mut self,
        queue: &wgpu::Queue,
        p: &WaterParams,
        view: DebugView,
        ground: Option<&PassView<'_>>,
    ) {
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
    pub(super) fn choose_water_shader(
        &mut self,
        device: &wgpu::Device,
        p: &WaterParams,
        eye_below: bool,
        moving: bool,
    ) {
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
            simulation: Some(self.sim_bind_group()),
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

    /// Whether the water reaches the horizon (its extent then follows the
    /// camera: there is water beyond it too).
    pub(crate) fn open_water(&self) -> bool {
        self.area.open_water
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
        let PassesToRun {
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
            main: with_sky(ScenePass::Main, true, main),
        }
    }
}
