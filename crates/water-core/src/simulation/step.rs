//! Stepping the simulation: configuring it for a frame's parameters and
//! scene, reading the ground, the steps and pushes recorded into the frame,
//! and the blocking reads tests and tools use.

use super::*;

impl WaterSimulation {
    /// Reconfigures for this frame's parameters and scene. Returns true when
    /// the ground must be read again (then call [`Self::ground_view`] and
    /// draw the scene into [`Self::ground_targets`], then [`Self::finish_ground`]).
    pub(crate) fn configure(
        &mut self,
        device: &wgpu::Device,
        params: &WaterParams,
        scene_bounds: Option<Aabb>,
        open_water: bool,
        scene_revision: u64,
    ) -> bool {
        if !self.available {
            return false;
        }
        let rect = sim_rect(params, scene_bounds, open_water);
        let resolution = params.sim_resolution.clamp(64, 1024);
        let key = SimKey {
            rect,
            resolution,
            wave_speed: params.sim_wave_speed,
            damping: params.sim_damping,
            shallow: params.sim_shallow_water,
            water_height: params.water_height,
            rain_rate: params.rain_rate,
            rain_seed: params.rain_seed,
            scene_revision,
            scene_bounds: scene_bounds.map(|b| [b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z]),
            foam: params.foam_strength > 0.0,
            foam_threshold: params.foam_threshold,
            foam_decay: params.foam_decay,
        };
        if self.key == Some(key) {
            return !self.ground_ready;
        }
        self.key = Some(key);
        self.ground_ready = false;
        self.rect = rect;
        let kernels_missing = self.kernels.is_none();
        if kernels_missing {
            self.kernels = Some(Kernels::new(device, self.convention, self.advect));
        }
        if self.grid.as_ref().map(|g| g.resolution) != Some(resolution) {
            self.grid = Some(Grid::new(device, resolution, self.formats));
            self.step_groups = None;
        }
        let cell = [
            (rect[2] - rect[0]) / resolution as f32,
            (rect[3] - rect[1]) / resolution as f32,
        ];
        let (steps, speed) = time_step(params.sim_wave_speed, cell[0].min(cell[1]));
        if speed < params.sim_wave_speed {
            log::warn!(
                "sim_wave_speed {} m/s is too fast for {:.3} m cells; simulating at {speed:.2} m/s",
                params.sim_wave_speed,
                cell[0].min(cell[1])
            );
        }
        self.steps_per_second = steps;
        let dt = 1.0 / steps as f32;
        let (top, bottom) = match scene_bounds.filter(|b| !b.is_empty()) {
            Some(b) => (
                b.max.y.max(params.water_height) + 1.0,
                b.min.y.min(params.water_height) - 1.0,
            ),
            None => (params.water_height + 100.0, params.water_height - 100.0),
        };
        self.ground_range = (top, bottom);
        self.gpu = GpuSim {
            rect,
            grid: [resolution as f32, cell[0], cell[1], dt],
            waves: [
                speed,
                (-params.sim_damping * dt).exp(),
                f32::from(u8::from(params.sim_shallow_water)),
                params.water_height,
            ],
            ground: [top, bottom, 1.0, 0.0],
            foam: [
                params.foam_threshold,
                0.1f32.powf(dt / params.foam_decay),
                FOAM_RATE * dt,
                0.0,
            ],
        };
        self.rebuild_groups(device);
        self.needs_clear = true;
        true
    }

    pub(super) fn rebuild_groups(&mut self, device: &wgpu::Device) {
        let (Some(k), Some(g)) = (&self.kernels, &self.grid) else {
            return;
        };
        let tex = wgpu::BindingResource::TextureView;
        let uniform = || buffer_binding(&self.uniform, 0, std::mem::size_of::<GpuSim>());
        let step = |from: usize| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("water::sim step"),
                layout: &k.step_layout,
                entries: &entries(vec![
                    uniform(),
                    tex(&g.state_views[from]),
                    tex(&g.state_views[1 - from]),
                    tex(&g.speed_view),
                    g.pushed.as_entire_binding(),
                ]),
            })
        };
        self.step_groups = Some([step(0), step(1)]);
        self.surface_groups = Some([0, 1].map(|from| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("water::sim surface"),
                layout: &k.surface_layout,
                entries: &entries(vec![
                    uniform(),
                    tex(&g.state_views[from]),
                    tex(&g.surface_view),
                    tex(&g.foam_view),
                ]),
            })
        }));
        self.push_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::sim push"),
            layout: &k.push_layout,
            entries: &entries(vec![
                uniform(),
                self.drops.as_entire_binding(),
                g.pushed.as_entire_binding(),
            ]),
        }));
        self.range_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::sim step range"),
            layout: &k.range_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &self.ranges,
                    offset: 0,
                    size: wgpu::BufferSize::new(8),
                }),
            }],
        }));
        self.ground_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::sim ground"),
            layout: &k.ground_layout,
            entries: &entries(vec![
                uniform(),
                tex(&g.ground_depth_sample),
                tex(&g.speed_view),
                tex(&self.outline),
            ]),
        }));
        self.render_group = render_group(
            device,
            &self.render_layout,
            [&g.surface_view, &g.foam_view],
            &self.uniform,
            &self.surface_sampler,
        );
    }

    /// Walls outside a body's outline (its map over the simulated rectangle,
    /// which is the body's extent), or none. The ground is read again and
    /// the water starts over.
    pub(crate) fn set_outline(&mut self, device: &wgpu::Device, outline: wgpu::TextureView, flows: bool) {
        self.outline = outline;
        self.ground_ready = false;
        self.needs_clear = true;
        if flows != self.advect {
            // The step kernel is made for one or the other: made again, and
            // the grid configured again, at the next frame.
            self.advect = flows;
            self.kernels = None;
            self.key = None;
        }
        self.rebuild_groups(device);
    }

    /// The top-down orthographic view the ground is read with (no clipping,
    /// depth 0 at the top of the scene, 1 at its bottom).
    pub(crate) fn ground_view(&self) -> Option<PassView<'static>> {
        let g = self.grid.as_ref()?;
        let r = self.rect;
        let (top, bottom) = self.ground_range;
        let centre = Vec3::new((r[0] + r[2]) * 0.5, top, (r[1] + r[3]) * 0.5);
        let view = glam::camera::rh::view::look_at_mat4(centre, centre - Vec3::Y, Vec3::NEG_Z);
        let (hw, hd) = ((r[2] - r[0]) * 0.5, (r[3] - r[1]) * 0.5);
        let forward = glam::camera::rh::proj::directx::orthographic(-hw, hw, -hd, hd, 0.0, top - bottom);
        let proj = self.convention.clip_from_forward() * forward;
        let m: Mat4 = proj * view;
        Some(PassView {
            pass: ScenePass::Ground,
            clip_from_world: m,
            world_from_clip: m.inverse(),
            view_from_world: view,
            clip_from_view: proj,
            eye: centre,
            clip_plane: crate::technique::mirror::NO_CLIP_PLANE,
            clip: ClipMethod::None,
            mirrored: false,
            color_format: self.formats.color,
            depth_format: self.formats.depth,
            depth: self.convention,
            sample_count: 1,
            size: (g.resolution, g.resolution),
            projection_scale_px: g.resolution as f32 / (2.0 * hw).max(1e-6),
            bind_group: None,
            simulation: None,
        })
    }

    /// The colour and depth targets of the ground pass.
    pub(crate) fn ground_targets(&self) -> Option<(&wgpu::TextureView, &wgpu::TextureView)> {
        self.grid.as_ref().map(|g| (&g.ground_color, &g.ground_depth))
    }

    /// After the ground pass: turns its depth into walls and wave speeds.
    pub(crate) fn finish_ground(&mut self, queue: &wgpu::Queue, encoder: &mut wgpu::CommandEncoder) {
        let gpu = self.gpu;
        self.write_uniform(queue, gpu);
        let (Some(k), Some(g), Some(group)) = (&self.kernels, &self.grid, &self.ground_group) else {
            return;
        };
        let groups = g.resolution.div_ceil(8);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("water::sim ground"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&k.ground);
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups(groups, groups, 1);
        self.ground_ready = true;
    }

    /// Forgets the state: the next advance starts again from time 0.
    pub(crate) fn reset(&mut self) {
        self.needs_clear = true;
    }

    /// Steps the simulation to `time_seconds` with `pushes` and the rain,
    /// submitting the work; from 0 again if time went back. `timestamps`:
    /// a query set and the indices the first pass begins and the last ends
    /// with. Returns the steps run.
    pub(crate) fn advance(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        params: &WaterParams,
        time_seconds: f32,
        pushes: &[Disturbance],
        timestamps: Option<(&wgpu::QuerySet, u32, u32)>,
    ) -> u64 {
        if !self.available || self.grid.is_none() || !self.ground_ready {
            return 0;
        }
        let f = self.steps_per_second;
        let step_of = |t: f32| (f64::from(t.max(0.0)) * f64::from(f)).floor() as u64;
        let target = step_of(time_seconds);
        let rain = params.rain_rate > 0.0;
        // The water draws foam: the surface pass writes its texture too.
        let foam = params.foam_strength > 0.0;
        if target < self.steps_done {
            self.needs_clear = true;
        }
        if self.needs_clear {
            self.clear_state(device, queue);
            self.needs_clear = false;
        }
        if !self.moved {
            // Calm water: nothing moves before the first push (or the rain)
            // within the history.
            let events = pushes.iter().map(|p| step_of(p.time_seconds));
            let start = replay_start(target, f, params.sim_damping, events, rain);
            self.steps_done = self.steps_done.max(start);
        }
        let goal = self
            .step_budget
            .map_or(target, |b| target.min(self.steps_done.saturating_add(b.max(1))));
        let mut ran = 0;
        let mut first_pass = true;
        while self.steps_done < goal {
            let count = ((goal - self.steps_done) as usize).min(CHUNK);
            let per_step = self.stage_drops(device, queue, params, pushes, count);
            let mut gpu = self.gpu;
            gpu.ground[3] = 1.0;
            self.write_uniform(queue, gpu);
            let last = self.steps_done + count as u64 >= goal;
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("water::sim steps"),
            });
            {
                let (Some(k), Some(g), Some(steps), Some(push), Some(range), Some(surface)) = (
                    &self.kernels,
                    &self.grid,
                    &self.step_groups,
                    &self.push_group,
                    &self.range_group,
                    &self.surface_groups,
                ) else {
                    return ran;
                };
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("water::sim steps"),
                    timestamp_writes: timestamps.and_then(|(query_set, begin, end)| {
                        (first_pass || last).then_some(wgpu::ComputePassTimestampWrites {
                            query_set,
                            beginning_of_pass_write_index: first_pass.then_some(begin),
                            end_of_pass_write_index: last.then_some(end),
                        })
                    }),
                });
                let groups = g.resolution.div_ceil(8);
                for (s, &n) in per_step.iter().enumerate() {
                    if n > 0 {
                        pass.set_pipeline(&k.push);
                        pass.set_bind_group(0, push, &[]);
                        pass.set_bind_group(1, range, &[(s as u64 * STEP_SLOT) as u32]);
                        pass.dispatch_workgroups(n, 1, 1);
                    }
                    pass.set_pipeline(if foam { &k.step_foam } else { &k.step });
                    pass.set_bind_group(0, &steps[self.current], &[]);
                    pass.dispatch_workgroups(groups, groups, 1);
                    self.current = 1 - self.current;
                }
                if last {
                    // What the water and the scene draw with: once a frame.
                    pass.set_pipeline(if foam { &k.surface_foam } else { &k.surface });
                    pass.set_bind_group(0, &surface[self.current], &[]);
                    pass.dispatch_workgroups(groups, groups, 1);
                }
            }
            queue.submit([encoder.finish()]);
            first_pass = false;
            self.steps_done += count as u64;
            ran += count as u64;
            self.moved = true;
        }
        if ran > 0 {
            self.foam_fresh = foam;
        } else if foam && !self.foam_fresh {
            // Foam switched on with no step to run: its texture from the state.
            self.refresh_surface(device, queue, true);
        }
        self.behind = target.saturating_sub(self.steps_done);
        let mut gpu = self.gpu;
        gpu.ground[3] = f32::from(u8::from(self.moved));
        gpu.ground[2] = 2.0
            * pushes
                .iter()
                .filter(|p| p.time_seconds <= time_seconds)
                .map(|p| p.strength.abs())
                .fold(if rain { RAIN_STRENGTH } else { 0.0 }, f32::max);
        self.write_uniform(queue, gpu);
        ran
    }

    /// Writes the pushes and rain drops of the `count` steps from
    /// `steps_done` into the drop and range buffers; returns each step's
    /// number of drops.
    fn stage_drops(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        params: &WaterParams,
        pushes: &[Disturbance],
        count: usize,
    ) -> Vec<u32> {
        let f = self.steps_per_second;
        let step_of = |t: f32| (f64::from(t.max(0.0)) * f64::from(f)).floor() as u64;
        let rain = params.rain_rate > 0.0;
        let dt = 1.0 / f as f32;
        let cell = self.gpu.grid[1].max(self.gpu.grid[2]);
        let rain_radius = RAIN_RADIUS.max(1.5 * cell);
        // This chunk's pushes, step by step.
        self.scratch_drops.clear();
        self.scratch_ranges.clear();
        let mut per_step = Vec::with_capacity(count);
        for s in 0..count as u64 {
            let step = self.steps_done + s;
            let first = self.scratch_drops.len();
            // (The pushes are sorted by time: this step's are a run of them.)
            let from = pushes.partition_point(|p| step_of(p.time_seconds) < step);
            for p in pushes[from..].iter().take_while(|p| step_of(p.time_seconds) == step) {
                if self.scratch_drops.len() - first < MAX_PUSHES_PER_STEP {
                    self.scratch_drops
                        .push([p.x, p.z, p.radius.max(0.5 * cell), p.strength]);
                }
            }
            if rain {
                rain_drops(
                    params.rain_seed,
                    step,
                    params.rain_rate,
                    self.rect,
                    dt,
                    rain_radius,
                    &mut self.scratch_drops,
                );
            }
            let n = self.scratch_drops.len() - first;
            per_step.push(n as u32);
            let mut slot = [0u8; STEP_SLOT as usize];
            slot[..4].copy_from_slice(&(first as u32).to_le_bytes());
            slot[4..8].copy_from_slice(&(n as u32).to_le_bytes());
            self.scratch_ranges.extend_from_slice(&slot);
        }
        self.ensure_drop_capacity(device, self.scratch_drops.len() as u64);
        if !self.scratch_drops.is_empty() {
            queue.write_buffer(&self.drops, 0, bytemuck::cast_slice(&self.scratch_drops));
        }
        queue.write_buffer(&self.ranges, 0, &self.scratch_ranges);
        per_step
    }

    /// Makes the surface (and with `foam`, the foam texture) from the latest state.
    pub(super) fn refresh_surface(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, foam: bool) {
        let (Some(k), Some(g), Some(surface)) = (&self.kernels, &self.grid, &self.surface_groups) else {
            return;
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("water::sim surface"),
        });
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(if foam { &k.surface_foam } else { &k.surface });
            pass.set_bind_group(0, &surface[self.current], &[]);
            let groups = g.resolution.div_ceil(8);
            pass.dispatch_workgroups(groups, groups, 1);
        }
        queue.submit([encoder.finish()]);
        self.foam_fresh = foam;
    }

    pub(super) fn ensure_drop_capacity(&mut self, device: &wgpu::Device, needed: u64) {
        if needed <= self.drops_capacity {
            return;
        }
        let capacity = needed.next_power_of_two();
        self.drops = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::sim drops"),
            size: 16 * capacity,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.drops_capacity = capacity;
        self.rebuild_groups(device);
    }

    /// Zeroes both states, the surface and the push sums.
    pub(super) fn clear_state(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) {
        let gpu = self.gpu;
        self.write_uniform(queue, gpu);
        let (Some(k), Some(g), Some(steps), Some(surface)) =
            (&self.kernels, &self.grid, &self.step_groups, &self.surface_groups)
        else {
            return;
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("water::sim reset"),
        });
        encoder.clear_buffer(&g.pushed, 0, None);
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&k.clear);
            let groups = g.resolution.div_ceil(8);
            for group in steps {
                pass.set_bind_group(0, group, &[]);
                pass.dispatch_workgroups(groups, groups, 1);
            }
            // The surface (and foam) of the zeroed state.
            pass.set_pipeline(&k.surface_foam);
            pass.set_bind_group(0, &surface[0], &[]);
            pass.dispatch_workgroups(groups, groups, 1);
        }
        queue.submit([encoder.finish()]);
        self.foam_fresh = true;
        self.steps_done = 0;
        self.current = 0;
        self.moved = false;
    }

    /// Reads the latest heights and velocities back (blocking; for tests and
    /// tools, never per frame): `resolution * resolution` `[h, v]`, row by row
    /// along +z.
    pub fn read_state(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Vec<[f32; 2]>> {
        let g = self.grid.as_ref()?;
        let texels = crate::gpu::readback::read_texture_floats(device, queue, &g.state[self.current]).ok()?;
        Some(texels.into_iter().map(|t| [t[0], t[1]]).collect())
    }

    /// Reads the foam per cell back (0..1; blocking, for tests and tools),
    /// row by row along +z.
    pub fn read_foam(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Vec<f32>> {
        let g = self.grid.as_ref()?;
        let texels = crate::gpu::readback::read_texture_floats(device, queue, &g.state[self.current]).ok()?;
        Some(texels.into_iter().map(|t| t[3]).collect())
    }

    /// Reads the wave speed squared and water depth per cell back (blocking;
    /// for tests): `c^2` is 0 on walls.
    pub fn read_speeds(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Vec<[f32; 2]>> {
        let g = self.grid.as_ref()?;
        let texels = crate::gpu::readback::read_texture_floats(device, queue, &g.speed).ok()?;
        Some(texels.into_iter().map(|t| [t[0], t[1]]).collect())
    }
}
