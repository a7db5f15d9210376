//! Bodies of water hidden behind the scene: after the frame, the box of each
//! bounded body in view is drawn depth-only against the frame's depth, with
//! one occlusion query each. A body none of whose samples passed is hidden,
//! and the frames after the answer comes back (mapped asynchronously, one to
//! two frames later, never waited for) render no pass for it.
//! (`WaterBodies::set_occlusion_culling`; off by default, since a frame then
//! depends on the frames before it.)

use crate::gpu::formats::DepthConvention;
use crate::gpu::gpu_types::GpuOcclusionBoxes;
use crate::gpu::gpu_util::{buffer_binding, pipeline_layout, shader_module, uniform_entry};
use crate::shaders;
use bytemuck::Zeroable;
use glam::{Mat4, Vec3};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};

/// A slot's readback: not mapped yet, mapped, or failed.
const WAITING: u8 = 0;
const MAPPED: u8 = 1;
const FAILED: u8 = 2;
/// Frames a recorded slot waits for its mapping before it is taken as lost
/// (its encoder dropped unsubmitted).
const LOST_AFTER_FRAMES: u32 = 120;

use crate::gpu::limits::MAX_BODIES;

/// Readback buffers in flight: the frame recording, the one mapping, a spare.
const SLOTS: usize = 3;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum SlotState {
    Free,
    /// Picked by the frame being prepared (written if that frame records).
    Current,
    /// Recorded, mapped when its encoder is submitted (`map_buffer_on_submit`).
    Mapping,
}

struct Slot {
    buffer: wgpu::Buffer,
    state: SlotState,
    mapped: Arc<AtomicU8>,
    /// Frames it has waited in `Mapping`.
    waited: u32,
    /// The body each query of this slot tested.
    bodies: [u8; MAX_BODIES],
    count: usize,
    /// The list of bodies the queries were made for (`reset` moves on).
    generation: u64,
}

pub(crate) struct OcclusionQueries {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    query_set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    slots: Vec<Slot>,
    /// The slot of the frame being prepared, if one was free.
    current: Option<usize>,
    /// Whether the current slot's queries were recorded (by `render` or
    /// `render_to`, which take `&self`).
    recorded: AtomicBool,
    boxes: GpuOcclusionBoxes,
    generation: u64,
    /// Per body: hidden in the latest answer.
    hidden: Vec<bool>,
}

impl OcclusionQueries {
    /// Queries against a main depth of `depth_format` with `sample_count` samples.
    pub(crate) fn new(
        device: &wgpu::Device,
        depth_format: wgpu::TextureFormat,
        sample_count: u32,
        convention: DepthConvention,
    ) -> Self {
        let size = std::mem::size_of::<GpuOcclusionBoxes>();
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("water::occlusion boxes"),
            entries: &[wgpu::BindGroupLayoutEntry {
                visibility: wgpu::ShaderStages::VERTEX,
                ..uniform_entry(0, size)
            }],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::occlusion boxes"),
            size: size as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("water::occlusion boxes"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer_binding(&uniform, 0, size),
            }],
        });
        let module = shader_module(device, "water::occlusion", shaders::OCCLUSION);
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("water::occlusion boxes"),
            layout: Some(&pipeline_layout(device, "water::occlusion", &[&layout])),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_box"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            // Both faces: a box whose near side the near plane cuts still
            // shows its far side.
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: depth_format,
                depth_write_enabled: Some(false),
                depth_compare: Some(convention.compare_or_equal()),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: sample_count,
                ..Default::default()
            },
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        let query_set = device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("water::body occlusion"),
            ty: wgpu::QueryType::Occlusion,
            count: MAX_BODIES as u32,
        });
        let bytes = (MAX_BODIES as u64) * wgpu::QUERY_SIZE as u64;
        let resolve = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::occlusion resolve"),
            size: bytes,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let slots = (0..SLOTS)
            .map(|_| Slot {
                buffer: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("water::occlusion readback"),
                    size: bytes,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                state: SlotState::Free,
                mapped: Arc::new(AtomicU8::new(WAITING)),
                waited: 0,
                bodies: [0; MAX_BODIES],
                count: 0,
                generation: 0,
            })
            .collect();
        Self {
            pipeline,
            uniform,
            bind_group,
            query_set,
            resolve,
            slots,
            current: None,
            recorded: AtomicBool::new(false),
            boxes: GpuOcclusionBoxes::zeroed(),
            generation: 0,
            hidden: Vec::new(),
        }
    }

    /// A new list of `bodies`: none hidden, and answers about the old list
    /// are dropped when they come.
    pub(crate) fn reset(&mut self, bodies: usize) {
        self.generation += 1;
        self.hidden.clear();
        self.hidden.resize(bodies, false);
    }

    /// Whether body `i` was hidden in the latest answer.
    pub(crate) fn hidden(&self, i: usize) -> bool {
        self.hidden.get(i).copied().unwrap_or(false)
    }

    /// Once per frame, first: takes the answers that came back, maps the last
    /// frame's slot (submitted since, if it was recorded) and picks a slot
    /// for this frame.
    pub(crate) fn begin_frame(&mut self, device: &wgpu::Device) {
        let _ = device.poll(wgpu::PollType::Poll);
        for slot in &mut self.slots {
            if slot.state != SlotState::Mapping {
                continue;
            }
            match slot.mapped.load(Ordering::Acquire) {
                MAPPED => {
                    if slot.generation == self.generation
                        && let Ok(data) = slot.buffer.slice(..slot.count as u64 * 8).get_mapped_range()
                    {
                        let samples: &[u64] = bytemuck::cast_slice(&data);
                        for (k, &n) in samples.iter().enumerate() {
                            if let Some(h) = self.hidden.get_mut(slot.bodies[k] as usize) {
                                *h = n == 0;
                            }
                        }
                    }
                    slot.buffer.unmap();
                    slot.state = SlotState::Free;
                }
                FAILED => slot.state = SlotState::Free,
                _ => {
                    slot.waited += 1;
                    if slot.waited > LOST_AFTER_FRAMES {
                        slot.state = SlotState::Free;
                    }
                }
            }
        }
        if let Some(i) = self.current.take() {
            let slot = &mut self.slots[i];
            if self.recorded.swap(false, Ordering::AcqRel) && slot.count > 0 {
                slot.state = SlotState::Mapping;
                slot.waited = 0;
            } else {
                // The last frame asked nothing (drawn with `draw_water`, or
                // nothing in view): no body stays hidden on an old answer.
                slot.state = SlotState::Free;
                self.hidden.fill(false);
            }
        }
        self.current = self.slots.iter().position(|s| s.state == SlotState::Free);
        if let Some(i) = self.current {
            let slot = &mut self.slots[i];
            slot.state = SlotState::Current;
            slot.count = 0;
            slot.generation = self.generation;
            slot.mapped.store(WAITING, Ordering::Release);
        }
    }

    /// Forgets the answers of bodies this frame does not ask about (near
    /// the eye, or out of view): when they are asked again, they are drawn
    /// until answered.
    pub(crate) fn forget_all_but(&mut self, asked: &[usize]) {
        for (i, h) in self.hidden.iter_mut().enumerate() {
            if !asked.contains(&i) {
                *h = false;
            }
        }
    }

    /// This frame's boxes, `(body, least corner, greatest corner)`, seen
    /// through `clip_from_world` (none when no slot was free).
    pub(crate) fn set_boxes(
        &mut self,
        queue: &wgpu::Queue,
        clip_from_world: Mat4,
        boxes: impl Iterator<Item = (usize, Vec3, Vec3)>,
    ) {
        let Some(i) = self.current else { return };
        let slot = &mut self.slots[i];
        slot.count = 0;
        for (body, lo, hi) in boxes.take(MAX_BODIES) {
            self.boxes.corners[2 * slot.count] = lo.extend(0.0).to_array();
            self.boxes.corners[2 * slot.count + 1] = hi.extend(0.0).to_array();
            slot.bodies[slot.count] = body as u8;
            slot.count += 1;
        }
        if slot.count > 0 {
            self.boxes.clip_from_world = clip_from_world.to_cols_array_2d();
            queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&self.boxes));
        }
    }

    /// Records this frame's queries against `depth` (the frame's main depth,
    /// after its passes) and their copy into the frame's slot.
    pub(crate) fn record(&self, encoder: &mut wgpu::CommandEncoder, depth: &wgpu::TextureView) {
        let Some(i) = self.current else { return };
        let count = self.slots[i].count;
        // Once a frame: a second recording would copy into a buffer the
        // first one's submission maps.
        if count == 0 || self.recorded.swap(true, Ordering::AcqRel) {
            return;
        }
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("water::body occlusion"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: Some(&self.query_set),
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            for k in 0..count as u32 {
                pass.begin_occlusion_query(k);
                pass.draw(0..36, k..k + 1);
                pass.end_occlusion_query();
            }
        }
        encoder.resolve_query_set(&self.query_set, 0..count as u32, &self.resolve, 0);
        let bytes = count as u64 * wgpu::QUERY_SIZE as u64;
        let slot = &self.slots[i];
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &slot.buffer, 0, bytes);
        // Mapped once this encoder is submitted, never before.
        let flag = slot.mapped.clone();
        encoder.map_buffer_on_submit(&slot.buffer, wgpu::MapMode::Read, ..bytes, move |r| {
            flag.store(if r.is_ok() { MAPPED } else { FAILED }, Ordering::Release);
        });
    }
}
