//! Where the surface is: height, normal and vertical velocity at up to
//! [`MAX_QUERY_POINTS`] points a request, as the water draws it. The level
//! and the Gerstner waves come from the CPU (the shader's formula); the wave
//! simulation's part is read on the GPU from its latest state and mapped
//! back asynchronously, never waited for in a frame.

use crate::error::QueryError;
use crate::gpu::limits::{MAX_QUERY_POINTS, QUERY_SLOTS};
use crate::interact::surface::{SurfaceSample, wave_surface};
use crate::renderer::WaterRenderer;
use crate::shaders;
use crate::technique::frame::Frame;
use crate::technique::params::WaterParams;
use glam::{Vec2, Vec3};
use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

/// A slot's mapping: not yet, mapped, or failed.
const WAITING: u8 = 0;
const MAPPED: u8 = 1;
const FAILED: u8 = 2;

/// The answer to one request.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceAnswer {
    /// The number [`SurfaceQuery::request`] returned for it.
    pub request: u64,
    /// The animation time of the frame it was asked in.
    pub time_seconds: f32,
    /// One per point, in the order asked: `None` where there is no water
    /// (beyond a bounded water's extent; with the simulation running, on a wall
    /// of it too: inside ground that stands at or above the surface, such
    /// as a pillar, or outside a body's outline).
    pub samples: Vec<Option<SurfaceSample>>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum SlotState {
    Free,
    /// Recorded into the app's encoder, its readback mapped when that is
    /// submitted (`map_buffer_on_submit`); or answered from the CPU alone.
    Pending,
}

struct Slot {
    state: SlotState,
    points: wgpu::Buffer,
    answers: wgpu::Buffer,
    readback: wgpu::Buffer,
    count_uniform: wgpu::Buffer,
    mapped: Arc<AtomicU8>,
    /// The last bind groups made (state texture and uniform they bind).
    groups: Vec<(wgpu::TextureView, wgpu::Buffer, wgpu::BindGroup)>,
    request: u64,
    params: WaterParams,
    time_seconds: f32,
    xz: Vec<Vec2>,
    /// The water's drawn extent when asked (x0, z0, x1, z1).
    extent: [f32; 4],
    /// Whether the GPU reads the simulation's part.
    simulated: bool,
}

/// Surface queries for one renderer's water (for several bodies of water,
/// ask each body's renderer about the points over it:
/// [`crate::low_level::WaterBodies::body_at`]).
///
/// Each frame, after `prepare`: [`SurfaceQuery::request`] records the
/// request into the frame's encoder; once that is submitted, the answer
/// comes from [`SurfaceQuery::poll`], one or two frames later (it is
/// mapped, never waited for). [`SurfaceQuery::query_blocking`] waits, for
/// tests and headless tools.
pub struct SurfaceQuery {
    /// The simulation's sampler (`None` without compute shaders, as on
    /// WebGL2, where no simulation runs either).
    gpu: Option<(wgpu::ComputePipeline, wgpu::BindGroupLayout)>,
    slots: Vec<Slot>,
    next_request: u64,
    /// Answers complete and not yet taken, oldest first.
    done: Vec<SurfaceAnswer>,
}

fn entry(binding: u32, ty: wgpu::BindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty,
        count: None,
    }
}

fn storage(read_only: bool) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only },
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

fn uniform() -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Uniform,
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

impl SurfaceQuery {
    /// Queries on `device` (which needs compute shaders for the simulation's
    /// part; without them, as on WebGL2, the answers are the level and the
    /// waves alone, and the simulation does not run there either).
    pub fn new(device: &wgpu::Device) -> Self {
        let limits = device.limits();
        let compute = limits.max_compute_workgroups_per_dimension > 0
            && limits.max_storage_buffers_per_shader_stage >= 2
            && limits.max_compute_invocations_per_workgroup >= 64;
        let gpu = compute.then(|| Self::sampler(device));
        let buffer = |label: &str, size: u64, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let n = if compute { MAX_QUERY_POINTS as u64 } else { 1 };
        let storage = if compute {
            wgpu::BufferUsages::STORAGE
        } else {
            wgpu::BufferUsages::empty()
        };
        let slots = (0..QUERY_SLOTS)
            .map(|_| Slot {
                state: SlotState::Free,
                points: buffer("water::query points", n * 8, storage | wgpu::BufferUsages::COPY_DST),
                answers: buffer("water::query answers", n * 32, storage | wgpu::BufferUsages::COPY_SRC),
                readback: buffer(
                    "water::query readback",
                    n * 32,
                    wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                ),
                count_uniform: buffer(
                    "water::query count",
                    16,
                    wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                ),
                mapped: Arc::new(AtomicU8::new(WAITING)),
                groups: Vec::new(),
                request: 0,
                params: WaterParams::default(),
                time_seconds: 0.0,
                xz: Vec::with_capacity(MAX_QUERY_POINTS),
                extent: [f32::NEG_INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::INFINITY],
                simulated: false,
            })
            .collect();
        Self {
            gpu,
            slots,
            next_request: 0,
            done: Vec::new(),
        }
    }

    /// The compute pipeline reading the simulation at points, and its layout.
    fn sampler(device: &wgpu::Device) -> (wgpu::ComputePipeline, wgpu::BindGroupLayout) {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water::surface query"),
            entries: &[
                entry(0, uniform()),
                entry(
                    1,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                ),
                entry(2, storage(true)),
                entry(3, storage(false)),
                entry(4, uniform()),
                entry(
                    5,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                ),
            ],
        });
        let module = crate::gpu::gpu_util::shader_module(device, "water::surface query", shaders::SIM_QUERY);
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("water::surface query"),
            layout: Some(&crate::gpu::gpu_util::pipeline_layout(
                device,
                "water::surface query",
                &[&layout],
            )),
            module: &module,
            entry_point: Some("sample_points"),
            compilation_options: Default::default(),
            cache: None,
        });
        (pipeline, layout)
    }

    /// Asks where the surface of `renderer`'s water is over `points` (x, z)
    /// in `frame` (the frame it was just prepared for), recording the GPU's
    /// part into `encoder`. Returns the request's number; its answer comes
    /// from [`SurfaceQuery::poll`] after the encoder is submitted.
    pub fn request(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        renderer: &WaterRenderer,
        frame: &Frame,
        points: &[Vec2],
    ) -> Result<u64, QueryError> {
        if points.len() > MAX_QUERY_POINTS {
            return Err(QueryError::TooMany { count: points.len() });
        }
        if let Some((index, p)) = points.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(QueryError::NotFinite { index, x: p.x, z: p.y });
        }
        let i = self
            .slots
            .iter()
            .position(|s| s.state == SlotState::Free)
            .ok_or(QueryError::Busy)?;
        let request = self.next_request;
        self.next_request += 1;
        let slot = &mut self.slots[i];
        slot.state = SlotState::Pending;
        slot.request = request;
        slot.params = frame.params;
        slot.time_seconds = frame.time_seconds;
        slot.xz.clear();
        slot.xz.extend_from_slice(points);
        // (Open water reaches past the drawn square that follows the camera.)
        slot.extent = if renderer.open_water() {
            [f32::NEG_INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::INFINITY]
        } else {
            renderer.water_extent()
        };
        let source = renderer.simulation().query_source();
        let Some(((sim_uniform, state, speeds), (pipeline, layout))) =
            source.zip(self.gpu.as_ref()).filter(|_| !points.is_empty())
        else {
            // The level and the waves alone (calm simulation, or none).
            slot.simulated = false;
            return Ok(request);
        };
        slot.simulated = true;
        queue.write_buffer(&slot.points, 0, bytemuck::cast_slice(points));
        queue.write_buffer(
            &slot.count_uniform,
            0,
            bytemuck::bytes_of(&[points.len() as u32, 0, 0, 0]),
        );
        let cached = slot.groups.iter().position(|(v, u, _)| v == state && u == sim_uniform);
        let group = match cached {
            Some(g) => g,
            None => {
                // The grid changed (or it is the other of its two states):
                // at most both states of one grid are kept.
                if slot.groups.len() >= 2 {
                    slot.groups.remove(0);
                }
                let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("water::surface query"),
                    layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: sim_uniform.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(state),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: slot.points.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 3,
                            resource: slot.answers.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 4,
                            resource: slot.count_uniform.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 5,
                            resource: wgpu::BindingResource::TextureView(speeds),
                        },
                    ],
                });
                slot.groups.push((state.clone(), sim_uniform.clone(), bind_group));
                slot.groups.len() - 1
            }
        };
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("water::surface query"),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &slot.groups[group].2, &[]);
            pass.dispatch_workgroups(points.len().div_ceil(64) as u32, 1, 1);
        }
        let bytes = points.len() as u64 * 32;
        encoder.copy_buffer_to_buffer(&slot.answers, 0, &slot.readback, 0, bytes);
        // Mapped once this encoder is submitted (never before).
        slot.mapped.store(WAITING, Ordering::Release);
        let flag = slot.mapped.clone();
        encoder.map_buffer_on_submit(&slot.readback, wgpu::MapMode::Read, ..bytes, move |r| {
            flag.store(if r.is_ok() { MAPPED } else { FAILED }, Ordering::Release);
        });
        Ok(request)
    }

    /// Takes the answers that have come back (oldest first). Never waits.
    pub fn poll(&mut self, device: &wgpu::Device) -> Vec<SurfaceAnswer> {
        let _ = device.poll(wgpu::PollType::Poll);
        self.collect();
        std::mem::take(&mut self.done)
    }

    /// The newest answer that has come back (older ones are dropped), as
    /// [`SurfaceQuery::poll`].
    pub fn poll_latest(&mut self, device: &wgpu::Device) -> Option<SurfaceAnswer> {
        self.poll(device).pop()
    }

    fn collect(&mut self) {
        let mut finished: Vec<usize> = Vec::new();
        for (i, slot) in self.slots.iter_mut().enumerate() {
            if slot.state != SlotState::Pending {
                continue;
            }
            match (slot.simulated, slot.mapped.load(Ordering::Acquire)) {
                (false, _) | (true, MAPPED) => finished.push(i),
                (true, FAILED) => {
                    // No answer can be given: the request is dropped.
                    log::warn!("surface query {}: its readback failed", slot.request);
                    slot.state = SlotState::Free;
                }
                _ => {}
            }
        }
        // Oldest request first.
        finished.sort_by_key(|&i| self.slots[i].request);
        for i in finished {
            let slot = &mut self.slots[i];
            // Beyond the water's extent: no water.
            let [x0, z0, x1, z1] = slot.extent;
            let mut samples: Vec<Option<SurfaceSample>> = slot
                .xz
                .iter()
                .map(|&xz| {
                    (xz.x >= x0 && xz.x <= x1 && xz.y >= z0 && xz.y <= z1)
                        .then(|| wave_surface(&slot.params, xz, slot.time_seconds))
                })
                .collect();
            if slot.simulated {
                let bytes = slot.xz.len() as u64 * 32;
                if let Ok(data) = slot.readback.slice(..bytes).get_mapped_range() {
                    let sim: &[[[f32; 4]; 2]] = bytemuck::cast_slice(&data);
                    for (sample, &[[h, dx, dz, v], [wet, ..]]) in samples.iter_mut().zip(sim) {
                        if wet < 0.5 {
                            *sample = None;
                        }
                        if let Some(s) = sample {
                            add_simulation(s, h, Vec2::new(dx, dz), v);
                        }
                    }
                }
                slot.readback.unmap();
                slot.mapped.store(WAITING, Ordering::Release);
            }
            slot.state = SlotState::Free;
            self.done.push(SurfaceAnswer {
                request: slot.request,
                time_seconds: slot.time_seconds,
                samples,
            });
        }
    }

    /// Asks and waits for the answer (for tests and headless tools; not on
    /// the web, where a wait never ends). `renderer` has been prepared for
    /// `frame`.
    pub fn query_blocking(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        renderer: &WaterRenderer,
        frame: &Frame,
        points: &[Vec2],
    ) -> Result<Vec<Option<SurfaceSample>>, QueryError> {
        // Answers already waiting stay for `poll`.
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("water::surface query"),
        });
        let request = self.request(device, queue, &mut encoder, renderer, frame, points)?;
        queue.submit([encoder.finish()]);
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| QueryError::Readback(e.to_string()))?;
        self.collect();
        let at = self
            .done
            .iter()
            .position(|a| a.request == request)
            .ok_or_else(|| QueryError::Readback("no answer after the wait".into()))?;
        Ok(self.done.remove(at).samples)
    }
}

/// The simulation's height `h`, slope and vertical velocity `v` added to
/// the waves' sample, the normal tilted as the water shader tilts it.
fn add_simulation(s: &mut SurfaceSample, h: f32, slope: Vec2, v: f32) {
    s.height += h;
    s.normal = (s.normal + Vec3::new(-slope.x, 0.0, -slope.y)).normalize_or(Vec3::Y);
    s.vertical_velocity += v;
}
