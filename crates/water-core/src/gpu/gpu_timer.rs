//! GPU time of each pass through timestamp queries, where the device has
//! `Features::TIMESTAMP_QUERY`. Results arrive a frame or two late, without
//! ever stalling: each frame writes into a free readback slot, the slot is
//! mapped during the next `prepare`, and read once the map has completed.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The passes that are timed, in query order: the scene passes by their
/// [`ScenePass`](crate::ScenePass) names, then the water pass and the
/// simulation's steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimedPass {
    Reflection = 0,
    Refraction = 1,
    Main = 2,
    Water = 3,
    Simulation = 4,
}

pub const PASSES: usize = 5;
const QUERIES: u32 = 2 * PASSES as u32;
const SLOTS: usize = 3;

/// GPU milliseconds of each pass of a recent frame; `None` for a pass that did not run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassTimings {
    /// The reflection pass (the scene through the mirror).
    pub reflection_ms: Option<f32>,
    /// The refraction pass (the scene below the water).
    pub refraction_ms: Option<f32>,
    /// The main pass: the scene and the sky into the app's target.
    pub main_ms: Option<f32>,
    /// The water pass: the surface composited into the app's target.
    pub water_ms: Option<f32>,
    /// The wave simulation's steps of the frame (`None` when none ran).
    pub simulation_ms: Option<f32>,
}

impl PassTimings {
    /// Sum of the passes that ran, milliseconds (0 when none was timed).
    pub fn total_ms(&self) -> f32 {
        [
            self.reflection_ms,
            self.refraction_ms,
            self.main_ms,
            self.water_ms,
            self.simulation_ms,
        ]
        .iter()
        .flatten()
        .sum()
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum SlotState {
    Free,
    /// Written by the frame being recorded or just submitted.
    Written,
    /// `map_async` called; waiting for the callback.
    Mapping,
}

struct Slot {
    buffer: wgpu::Buffer,
    state: SlotState,
    mapped: Arc<AtomicBool>,
    ran: [bool; PASSES],
}

pub struct GpuTimer {
    query_set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    slots: Vec<Slot>,
    /// The slot this frame writes, if one was free.
    current: Option<usize>,
    period_ns: f32,
    latest: Option<PassTimings>,
}

impl GpuTimer {
    /// `None` when the device lacks `TIMESTAMP_QUERY`.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Self> {
        if !device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let size = (QUERIES * wgpu::QUERY_SIZE) as u64;
        let query_set = device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("water::pass timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: QUERIES,
        });
        let resolve = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("water::timestamp resolve"),
            size,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let slots = (0..SLOTS)
            .map(|_| Slot {
                buffer: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("water::timestamp readback"),
                    size,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                state: SlotState::Free,
                mapped: Arc::new(AtomicBool::new(false)),
                ran: [false; PASSES],
            })
            .collect();
        Some(Self {
            query_set,
            resolve,
            slots,
            current: None,
            period_ns: queue.get_timestamp_period(),
            latest: None,
        })
    }

    /// Called once per frame from `prepare`: collects finished readbacks,
    /// maps last frame's slot, and picks a free slot for this frame, whose
    /// passes `ran` will be timed.
    pub fn begin_frame(&mut self, device: &wgpu::Device, ran: [bool; PASSES]) {
        let _ = device.poll(wgpu::PollType::Poll);
        for slot in &mut self.slots {
            if slot.state == SlotState::Mapping && slot.mapped.load(Ordering::Acquire) {
                // Copied out without allocating: nothing per frame on the heap.
                let ticks = slot.buffer.slice(..).get_mapped_range().ok().map(|data| {
                    let mut t = [0u64; QUERIES as usize];
                    bytemuck::cast_slice_mut::<u64, u8>(&mut t).copy_from_slice(&data[..QUERIES as usize * 8]);
                    t
                });
                slot.buffer.unmap();
                slot.mapped.store(false, Ordering::Release);
                slot.state = SlotState::Free;
                if let Some(t) = ticks {
                    let ms = |p: usize| {
                        (slot.ran[p] && t[2 * p + 1] >= t[2 * p])
                            .then(|| (t[2 * p + 1] - t[2 * p]) as f32 * self.period_ns / 1e6)
                    };
                    self.latest = Some(PassTimings {
                        reflection_ms: ms(0),
                        refraction_ms: ms(1),
                        main_ms: ms(2),
                        water_ms: ms(3),
                        simulation_ms: ms(4),
                    });
                }
            }
        }
        // The slot written last frame has been submitted since: map it.
        if let Some(i) = self.current.take() {
            let slot = &mut self.slots[i];
            if slot.state == SlotState::Written {
                slot.state = SlotState::Mapping;
                let flag = slot.mapped.clone();
                slot.buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                    flag.store(r.is_ok(), Ordering::Release);
                });
            }
        }
        self.current = self.slots.iter().position(|s| s.state == SlotState::Free);
        if let Some(i) = self.current {
            self.slots[i].ran = ran;
            self.slots[i].state = SlotState::Written;
        }
    }

    /// This frame records no timestamps, and no timings are reported until
    /// timing resumes. A slot written by the last frame is given up (its
    /// copy is ordered before any later write into it).
    pub fn pause(&mut self) {
        if let Some(i) = self.current.take() {
            self.slots[i].state = SlotState::Free;
        }
        self.latest = None;
    }

    /// Timestamp writes for a pass, or `None` when no slot is free this frame.
    pub fn pass_writes(&self, pass: TimedPass) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        self.current?;
        let i = pass as u32;
        Some(wgpu::RenderPassTimestampWrites {
            query_set: &self.query_set,
            beginning_of_pass_write_index: Some(2 * i),
            end_of_pass_write_index: Some(2 * i + 1),
        })
    }

    /// The query set and the indices of a pass's begin and end timestamps,
    /// for passes recorded elsewhere (the simulation's compute passes).
    pub fn query_indices(&self, pass: TimedPass) -> Option<(&wgpu::QuerySet, u32, u32)> {
        self.current?;
        let i = pass as u32;
        Some((&self.query_set, 2 * i, 2 * i + 1))
    }

    /// Marks whether a pass ran this frame (for passes known only after `begin_frame`).
    pub fn set_ran(&mut self, pass: TimedPass, ran: bool) {
        if let Some(i) = self.current {
            self.slots[i].ran[pass as usize] = ran;
        }
    }

    /// Copies this frame's timestamps into its readback slot (after the passes).
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        let Some(i) = self.current else { return };
        encoder.resolve_query_set(&self.query_set, 0..QUERIES, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(
            &self.resolve,
            0,
            &self.slots[i].buffer,
            0,
            (QUERIES * wgpu::QUERY_SIZE) as u64,
        );
    }

    /// The most recent complete timings.
    pub fn latest(&self) -> Option<PassTimings> {
        self.latest
    }
}
