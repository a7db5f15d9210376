//! Heap allocations of a steady-state frame's `prepare` + recording, against
//! the floor that wgpu itself needs to record the same passes: the same
//! render passes, attachments, timestamp writes, bind-group sets and draw
//! calls, the same uniform writes, poll and readback map, issued straight to
//! wgpu. Ours must add nothing on top, and not grow from frame to frame.
//!
//! Its own test binary: the counting allocator is global.

mod common;

use common::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use water_core::internals::DEPTH_FORMAT;
use water_core::internals::VIEW_BUFFER_SIZE;
use water_core::internals::{GpuMeshShading, GpuWater};
use water_core::scene::GpuVertex;
use water_core::{
    DebugView, Frame, RenderTuning, WaterParams, headless::GpuContext, headless::HEADLESS_FORMAT,
    headless::HeadlessRenderer, stats::PassStats,
};

struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ON.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ON.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations made on this thread by `f`.
fn count<T>(f: impl FnOnce() -> T) -> (T, u64) {
    COUNT.with(|c| c.set(0));
    ON.with(|o| o.set(true));
    let out = f();
    ON.with(|o| o.set(false));
    (out, COUNT.with(Cell::get))
}

/// What the floor records for the same frame: resources of the same kinds,
/// a trivial pipeline, and the renderer's own per-pass counts.
struct Floor {
    pipeline: wgpu::RenderPipeline,
    /// Without vertex buffers, for passes that bind none.
    bare_pipeline: wgpu::RenderPipeline,
    frame_group: wgpu::BindGroup,
    material_group: wgpu::BindGroup,
    sim_group: wgpu::BindGroup,
    uniforms: wgpu::Buffer,
    water: wgpu::Buffer,
    shading: wgpu::Buffer,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    color: wgpu::TextureView,
    depth: wgpu::TextureView,
    queries: Option<wgpu::QuerySet>,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    mapped: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl Floor {
    fn new(ctx: &GpuContext) -> Self {
        let device = &ctx.device;
        let frame_layout = water_core::internals::view_layout(device);
        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[
                water_core::internals::uniform_entry(0, std::mem::size_of::<GpuMeshShading>()),
                water_core::internals::texture_entry(1),
                water_core::internals::sampler_entry(2, true),
            ],
        });
        // Like the simulation's: a filterable float texture, a uniform and a sampler.
        let sim_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                water_core::internals::uniform_entry(1, std::mem::size_of::<water_core::internals::GpuSim>()),
                wgpu::BindGroupLayoutEntry {
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ..water_core::internals::sampler_entry(2, true)
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: None,
            bind_group_layouts: &[Some(&frame_layout), Some(&material_layout), Some(&sim_layout)],
            immediate_size: 0,
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: None,
            source: wgpu::ShaderSource::Wgsl(water_core::shaders::SCENE.into()),
        });
        let sky = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: None,
            source: wgpu::ShaderSource::Wgsl(water_core::shaders::SKY.into()),
        });
        let constants =
            water_core::internals::pipeline_constants(HEADLESS_FORMAT, water_core::DepthConvention::Forward);
        let vertex_buffers = [Some(GpuVertex::layout())];
        let pipeline_for = |module: &wgpu::ShaderModule, vs: &str, fs: &str, buffers| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: None,
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: Default::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(fs),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        ..Default::default()
                    },
                    targets: &[Some(HEADLESS_FORMAT.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let pipeline = pipeline_for(&module, "vs_scene", "fs_scene", &vertex_buffers);
        let bare_pipeline = pipeline_for(&sky, "vs_sky", "fs_sky", &[]);
        let buffer = |size: usize, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: size as u64,
                usage,
                mapped_at_creation: false,
            })
        };
        let uniform_usage = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
        let uniforms = buffer(VIEW_BUFFER_SIZE as usize, uniform_usage);
        let water = buffer(std::mem::size_of::<GpuWater>(), uniform_usage);
        let shading = buffer(std::mem::size_of::<GpuMeshShading>(), uniform_usage);
        let texture = |format, usage| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: None,
                    size: wgpu::Extent3d {
                        width: 64,
                        height: 64,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        let albedo = texture(
            wgpu::TextureFormat::Rgba8UnormSrgb,
            wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let sampler = device.create_sampler(&Default::default());
        let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: water_core::internals::buffer_binding(
                    &uniforms,
                    0,
                    std::mem::size_of::<water_core::low_level::GpuWaterView>(),
                ),
            }],
        });
        let material_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &material_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: water_core::internals::buffer_binding(&shading, 0, std::mem::size_of::<GpuMeshShading>()),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&albedo),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
            ],
        });
        let sim_texture = device
            .create_texture(&wgpu::TextureDescriptor {
                label: None,
                size: wgpu::Extent3d {
                    width: 256,
                    height: 256,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba16Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::STORAGE_BINDING,
                view_formats: &[],
            })
            .create_view(&Default::default());
        let sim_uniform = buffer(
            std::mem::size_of::<water_core::internals::GpuSim>(),
            wgpu::BufferUsages::UNIFORM,
        );
        let sim_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &sim_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&sim_texture),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: sim_uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&device.create_sampler(&Default::default())),
                },
            ],
        });
        let timestamps = device.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        Floor {
            sim_group,
            pipeline,
            bare_pipeline,
            frame_group,
            material_group,
            uniforms,
            water,
            shading,
            vertices: buffer(3 * std::mem::size_of::<GpuVertex>(), wgpu::BufferUsages::VERTEX),
            indices: buffer(3 * 4, wgpu::BufferUsages::INDEX),
            color: texture(HEADLESS_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT),
            depth: texture(DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT),
            queries: timestamps.then(|| {
                device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: None,
                    ty: wgpu::QueryType::Timestamp,
                    count: 10,
                })
            }),
            resolve: buffer(80, wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
            readback: buffer(80, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST),
            mapped: Default::default(),
        }
    }

    /// What `prepare` asks of wgpu: the uniform writes (the views, the
    /// water's, the mesh scene's) and, when timing, a poll, the last
    /// readback and a new map.
    fn prepare(&self, ctx: &GpuContext, timed: bool) {
        use std::sync::atomic::Ordering;
        ctx.queue
            .write_buffer(&self.uniforms, 0, &[0u8; VIEW_BUFFER_SIZE as usize]);
        ctx.queue
            .write_buffer(&self.water, 0, &[0u8; std::mem::size_of::<GpuWater>()]);
        ctx.queue
            .write_buffer(&self.shading, 0, &[0u8; std::mem::size_of::<GpuMeshShading>()]);
        if self.queries.is_some() && timed {
            let _ = ctx.device.poll(wgpu::PollType::Poll);
            if self.mapped.load(Ordering::Acquire) {
                let t = self.readback.slice(..).get_mapped_range().map(|d| d[0]).unwrap_or(0);
                std::hint::black_box(t);
                self.readback.unmap();
                self.mapped.store(false, Ordering::Release);
            }
            let flag = self.mapped.clone();
            self.readback
                .slice(..)
                .map_async(wgpu::MapMode::Read, move |r| flag.store(r.is_ok(), Ordering::Release));
        }
    }

    /// What the frame records of `passes` (as many commands of each kind),
    /// the timestamps copied for reading back with `resolve`, and `finish`.
    fn encode(&self, ctx: &GpuContext, passes: [PassStats; 4], timed: bool, resolve: bool) -> wgpu::CommandBuffer {
        let queries = self.queries.as_ref().filter(|_| timed);
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        for (i, stats) in passes.iter().enumerate().filter(|(_, s)| s.recorded) {
            let i = i as u32;
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("floor"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.color,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: queries.map(|q| wgpu::RenderPassTimestampWrites {
                    query_set: q,
                    beginning_of_pass_write_index: Some(2 * i),
                    end_of_pass_write_index: Some(2 * i + 1),
                }),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let pipeline = if stats.scene_buffers {
                &self.pipeline
            } else {
                &self.bare_pipeline
            };
            for _ in 0..stats.pipelines {
                pass.set_pipeline(pipeline);
            }
            pass.set_bind_group(0, &self.frame_group, &[]);
            let mut others = stats.bind_groups - 1;
            if stats.simulation {
                pass.set_bind_group(2, &self.sim_group, &[]);
                others -= 1;
            }
            for _ in 0..others {
                pass.set_bind_group(1, &self.material_group, &[]);
            }
            if stats.scene_buffers {
                pass.set_vertex_buffer(0, self.vertices.slice(..));
                pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
            }
            for _ in 0..stats.draws {
                if stats.scene_buffers {
                    pass.draw_indexed(0..3, 0, 0..1);
                } else {
                    pass.draw(0..3, 0..1);
                }
            }
        }
        if let Some(q) = queries.filter(|_| resolve) {
            encoder.resolve_query_set(q, 0..10, &self.resolve, 0);
            encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, 80);
        }
        encoder.finish()
    }
}

#[test]
fn steady_frames_allocate_no_more_than_wgpu_needs_and_do_not_grow() {
    let Some(ctx) = gpu() else { return };
    let scene = water_core::scene::builtin_scene();
    let camera = scene.default_camera(55.0);
    let mut r = HeadlessRenderer::new(&ctx, &scene, 320, 180).unwrap();
    // (Checked: a floor whose pipelines failed validation would record
    // almost nothing and pass for a low floor.)
    let floor = ctx
        .checked(|| Ok(Floor::new(&ctx)))
        .expect("the floor's pipelines and bind groups are valid");
    for timed in [false, true] {
        r.water.set_tuning(RenderTuning {
            gpu_timestamps: timed,
            ..Default::default()
        });
        // Per frame: (prepare, recording + finish), ours and the floor's.
        let (mut ours, mut wgpu_floor) = (Vec::new(), Vec::new());
        for i in 0..40u32 {
            let frame = Frame {
                time_seconds: i as f32 / 60.0,
                ..frame(camera, WaterParams::default(), DebugView::Final)
            };
            let (prepared, p) = count(|| r.water.prepare(&ctx.device, &ctx.queue, &frame, &mut r.scene));
            prepared.unwrap();
            let (commands, e) = count(|| {
                let mut encoder = ctx.device.create_command_encoder(&Default::default());
                r.water.render(&mut encoder, &r.scene, r.target_view()).unwrap();
                encoder.finish()
            });
            ctx.queue.submit([commands]);
            ctx.wait().unwrap();
            let (s, stats_allocs) = count(|| r.frame_stats());
            assert_eq!(stats_allocs, 0, "frame_stats allocates");
            // `prepare` records and submits the offscreen passes (as for
            // every level of bodies); `render` the water and the main pass.
            let none = water_core::stats::PassStats::default();
            let ((), fp) = count(|| {
                floor.prepare(&ctx, timed);
                let offscreen = floor.encode(&ctx, [s.reflection, s.refraction, none, none], timed, false);
                ctx.queue.submit([offscreen]);
            });
            let passes = [none, none, s.water, s.main];
            let (commands, fe) = count(|| floor.encode(&ctx, passes, timed, true));
            ctx.queue.submit([commands]);
            ctx.wait().unwrap();
            if i >= 10 {
                ours.push((p, e));
                wgpu_floor.push((fp, fe));
            }
        }
        println!(
            "timestamps {timed}: (prepare, recording) ours {:?}, wgpu's floor {:?}",
            ours[0], wgpu_floor[0]
        );
        // Not growing: the typical frame is the same at the start and the end
        // (wgpu itself now and then grows an internal list by one).
        let median = |v: &[u64]| {
            let mut v = v.to_vec();
            v.sort_unstable();
            v[v.len() / 2]
        };
        let total: Vec<u64> = ours.iter().map(|(p, e)| p + e).collect();
        let half = total.len() / 2;
        assert_eq!(
            median(&total[..half]),
            median(&total[half..]),
            "allocations grow: {total:?}"
        );
        assert!(
            total.iter().max() <= total.iter().min().map(|m| m + 1).as_ref(),
            "{total:?}"
        );
        // Nothing on top of what wgpu needs for the same calls. `prepare`'s
        // own work (validation, matrices, culling into kept lists) allocates
        // nothing, so without timing it is the floor (its offscreen passes'
        // recording and submit included).
        let ours_prepare: Vec<u64> = ours.iter().map(|o| o.0).collect();
        let floor_prepare: Vec<u64> = wgpu_floor.iter().map(|f| f.0).collect();
        if timed {
            assert!(median(&ours_prepare) <= median(&floor_prepare));
        } else {
            // (Within one of it: the floor models the same calls, so a floor
            // far above ours would hide allocations of our own.)
            let (o, f) = (median(&ours_prepare), median(&floor_prepare));
            assert!(
                o <= f && o + 1 >= f,
                "prepare allocates on its own: {o} against wgpu's floor {f}"
            );
        }
        let ours_encode: Vec<u64> = ours.iter().map(|o| o.1).collect();
        let floor_encode: Vec<u64> = wgpu_floor.iter().map(|f| f.1).collect();
        assert!(
            median(&ours_encode) <= median(&floor_encode),
            "recording: ours {} per frame, wgpu's floor {}",
            median(&ours_encode),
            median(&floor_encode)
        );
    }
}
