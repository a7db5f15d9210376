//! A headless Bevy app on lavapipe for the tests: no window, the main
//! camera rendering into an `Image`, time advancing 1/60 s an update,
//! pipelines compiled before the frame that needs them.

#![allow(dead_code)]

use bevy::app::PluginsState;
use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::render_resource::TextureFormat;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::time::TimeUpdateStrategy;
use bevy::window::ExitCondition;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use water_bevy::{ScenePass, WaterPlugin, WaterViewCamera};
use water_core::image::RgbaImage;

/// Whether a Vulkan adapter is there (on CI it must be: the test fails).
pub fn gpu_or_skip(test: &str) -> bool {
    match water_core::headless::GpuContext::new(&Default::default()) {
        Ok(ctx) => {
            eprintln!("{test}: on {}", ctx.adapter_description());
            true
        }
        Err(e) if std::env::var_os("CI").is_some() => panic!("{test}: no GPU adapter on CI: {e}"),
        Err(e) => {
            eprintln!("skipping {test}: no GPU adapter: {e}");
            false
        }
    }
}

/// One test's app at a time: each makes its own device and pipelines.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Held by a test while its app runs.
pub fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

pub struct Headless {
    pub app: App,
    pub target: Handle<Image>,
}

impl Headless {
    pub fn new(size: UVec2) -> Self {
        let mut app = App::new();
        app.add_plugins(
            DefaultPlugins
                .build()
                .disable::<bevy::log::LogPlugin>()
                .disable::<bevy::winit::WinitPlugin>()
                .disable::<bevy::render::pipelined_rendering::PipelinedRenderingPlugin>()
                .set(WindowPlugin {
                    primary_window: None,
                    exit_condition: ExitCondition::DontExit,
                    close_when_requested: false,
                    ..default()
                })
                .set(RenderPlugin {
                    synchronous_pipeline_compilation: true,
                    ..default()
                }),
        )
        .add_plugins(WaterPlugin)
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(1.0 / 60.0)));
        while app.plugins_state() == PluginsState::Adding {
            bevy::tasks::tick_global_task_pools_on_main_thread();
        }
        app.finish();
        app.cleanup();
        // Any wgpu validation error fails the test (Bevy's default quits the
        // app quietly).
        app.insert_resource(bevy::render::error_handler::RenderErrorHandler(|error, _, _| {
            panic!("wgpu reported a {:?} error: {}", error.ty, error.description)
        }));
        let image = Image::new_target_texture(size.x, size.y, TextureFormat::Rgba8UnormSrgb, None);
        let target = app.world_mut().resource_mut::<Assets<Image>>().add(image);
        Headless { app, target }
    }

    /// The render target a main camera should have.
    pub fn camera_target(&self) -> RenderTarget {
        RenderTarget::Image(self.target.clone().into())
    }

    pub fn run(&mut self, updates: usize) {
        for _ in 0..updates {
            self.app.update();
        }
    }

    /// Milliseconds of each of `frames` updates, each waited on until the
    /// GPU finished it.
    pub fn frame_ms(&mut self, frames: usize) -> Vec<f64> {
        (0..frames)
            .map(|_| {
                let started = std::time::Instant::now();
                self.app.update();
                let device = self.app.world().resource::<bevy::render::renderer::RenderDevice>();
                let _ = device
                    .wgpu_device()
                    .poll(water_core::wgpu::PollType::wait_indefinitely());
                started.elapsed().as_secs_f64() * 1e3
            })
            .collect()
    }

    /// A screenshot of `target` (a few updates later).
    pub fn capture(&mut self, target: RenderTarget) -> RgbaImage {
        let slot: Arc<Mutex<Option<Image>>> = Arc::default();
        let into = slot.clone();
        self.app
            .world_mut()
            .spawn(Screenshot(target))
            .observe(move |captured: On<ScreenshotCaptured>| {
                *into.lock().unwrap() = Some(captured.image.clone());
            });
        for _ in 0..20 {
            self.app.update();
            if let Some(image) = slot.lock().unwrap().take() {
                return image.try_into_dynamic().expect("an 8-bit screenshot").to_rgba8();
            }
        }
        panic!("no screenshot after 20 updates");
    }

    /// The final frame.
    pub fn capture_final(&mut self) -> RgbaImage {
        let target = self.camera_target();
        self.capture(target)
    }

    /// What one of the water's cameras rendered (its offscreen texture).
    pub fn capture_pass(&mut self, pass: ScenePass) -> RgbaImage {
        let world = self.app.world_mut();
        let target = world
            .query::<(&WaterViewCamera, &RenderTarget)>()
            .iter(world)
            .find(|(c, _)| c.pass == pass)
            .map(|(_, t)| t.clone())
            .expect("the plugin made its water cameras");
        self.capture(target)
    }

    /// The clip_from_view of a water camera: as the main world placed it
    /// (without the simulation's crest), and as the render world draws it.
    pub fn pass_projections(&mut self, pass: ScenePass) -> (Mat4, Mat4) {
        let world = self.app.world_mut();
        let (entity, main) = world
            .query::<(Entity, &WaterViewCamera, &Camera)>()
            .iter(world)
            .find(|(_, c, _)| c.pass == pass)
            .map(|(e, _, camera)| (e, camera.clip_from_view()))
            .expect("the plugin made its water cameras");
        let render = self.app.sub_app_mut(bevy::render::RenderApp).world_mut();
        let drawn = render
            .query::<(
                &bevy::render::sync_world::MainEntity,
                &bevy::render::view::ExtractedView,
            )>()
            .iter(render)
            .find(|(m, _)| m.id() == entity)
            .map(|(_, v)| v.clip_from_view)
            .expect("the water camera is extracted");
        (main, drawn)
    }

    /// Pixel of a world point seen by the (first) main camera.
    pub fn project(&mut self, point: Vec3) -> Option<(u32, u32)> {
        let world = self.app.world_mut();
        let (camera, transform) = world
            .query_filtered::<(&Camera, &GlobalTransform), Without<WaterViewCamera>>()
            .iter(world)
            .next()?;
        let p = camera.world_to_viewport(transform, point).ok()?;
        let size = camera.physical_viewport_size()?;
        (p.x >= 0.0 && p.y >= 0.0 && p.x < size.x as f32 && p.y < size.y as f32).then_some((p.x as u32, p.y as u32))
    }
}

/// An unlit box of one colour.
pub fn unlit_box(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    size: Vec3,
    at: Vec3,
    color: Color,
) -> Entity {
    commands
        .spawn((
            Mesh3d(meshes.add(Cuboid::from_size(size))),
            MeshMaterial3d(materials.add(StandardMaterial {
                base_color: color,
                unlit: true,
                ..default()
            })),
            Transform::from_translation(at),
        ))
        .id()
}

/// Pixels within `radius` of `center` that pass `test`.
pub fn count_near(image: &RgbaImage, center: (u32, u32), radius: u32, test: impl Fn([u8; 4]) -> bool) -> usize {
    let (cx, cy) = (center.0 as i64, center.1 as i64);
    let r = radius as i64;
    let mut n = 0;
    for y in (cy - r).max(0)..(cy + r + 1).min(image.height() as i64) {
        for x in (cx - r).max(0)..(cx + r + 1).min(image.width() as i64) {
            if test(image.get_pixel(x as u32, y as u32).0) {
                n += 1;
            }
        }
    }
    n
}

/// Pixels of the whole image that pass `test`.
pub fn count(image: &RgbaImage, test: impl Fn([u8; 4]) -> bool) -> usize {
    image.pixels().filter(|p| test(p.0)).count()
}

pub fn red(p: [u8; 4]) -> bool {
    p[0] as i32 > p[1] as i32 + 60 && p[0] as i32 > p[2] as i32 + 60
}
pub fn green(p: [u8; 4]) -> bool {
    p[1] as i32 > p[0] as i32 + 60 && p[1] as i32 > p[2] as i32 + 40
}
pub fn blue(p: [u8; 4]) -> bool {
    p[2] as i32 > p[0] as i32 + 50 && p[2] as i32 > p[1] as i32 + 20
}
pub fn magenta(p: [u8; 4]) -> bool {
    p[0] as i32 > p[1] as i32 + 60 && p[2] as i32 > p[1] as i32 + 60
}
pub fn yellow(p: [u8; 4]) -> bool {
    p[0] > 150 && p[1] > 150 && (p[2] as i32) < p[1] as i32 - 80
}

/// Saves an image under `target/bevy-tests/` for a look (not compared).
pub fn save(image: &RgbaImage, name: &str) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/bevy-tests");
    let _ = std::fs::create_dir_all(&dir);
    let _ = image.save(dir.join(format!("{name}.png")));
}
