//! Starting the window: options, the wgpu device eframe creates, the run.

use crate::app::ViewerOptions;
#[cfg(not(target_arch = "wasm32"))]
use crate::app::WaterApp;
use crate::cli::{CliError, SceneArgs, parse_scene_flag, parse_size};
use crate::setup;
use std::path::PathBuf;
use std::sync::Arc;

pub const WINDOW_HELP: &str = "\
water-viewer: the water renderer in a window, every parameter on a slider

USAGE:
    water-viewer [OPTIONS]
    water-viewer render [OPTIONS]     (headless; see `water-viewer render --help`)

OPTIONS:
    --scene PATH          scene file (.obj, .gltf or .glb; default: the built-in terrain)
    --params PATH.json    starting parameters (the format presets are saved in)
    --eye X,Y,Z           starting camera position
    --target X,Y,Z        starting camera target
    --fov-deg DEGREES     vertical field of view
    --water PATH.json     bodies of water (docs/bodies.md; default: the scene's own
                          meshes named water*, else one plane at the water height)
    --size WxH            window size in logical pixels (default 1280x800)
    --screenshot PATH     save the 3D view to PATH after --frames frames, then exit
    --frames N            frames to render before --screenshot (default 10)
    -h, --help            this help

CONTROLS:
    drag: orbit    right-drag or shift-drag: pan    scroll: zoom
";

#[derive(Clone, Debug)]
pub struct WindowArgs {
    pub common: SceneArgs,
    pub size: (u32, u32),
    pub screenshot: Option<PathBuf>,
    pub frames: u64,
}

pub fn parse_window(args: &[String]) -> Result<Option<WindowArgs>, CliError> {
    let mut w = WindowArgs {
        common: SceneArgs::default(),
        size: (1280, 800),
        screenshot: None,
        frames: 10,
    };
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        if parse_scene_flag(&mut w.common, flag, &mut it)? {
            continue;
        }
        let mut value = || {
            it.next()
                .ok_or_else(|| CliError::Input(format!("{flag} needs a value")))
        };
        match flag.as_str() {
            "-h" | "--help" => return Ok(None),
            "--size" => w.size = parse_size(value()?)?,
            "--screenshot" => w.screenshot = Some(value()?.into()),
            "--frames" => {
                let v = value()?;
                w.frames = v
                    .parse()
                    .ok()
                    .filter(|&n| n > 0)
                    .ok_or_else(|| CliError::Input(format!("--frames: `{v}` is not a whole number above 0")))?;
            }
            other => return Err(CliError::Input(format!("unknown option `{other}` (see --help)"))),
        }
    }
    Ok(Some(w))
}

/// The device eframe creates: the adapter's limits, and CLIP_DISTANCES and
/// TIMESTAMP_QUERY where it has them. `prefer_cpu` picks a software adapter
/// first (tests); otherwise wgpu's usual choice.
pub fn wgpu_setup(prefer_cpu: bool) -> egui_wgpu::WgpuSetup {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = Arc::new(|adapter: &wgpu::Adapter| {
        let wanted = wgpu::Features::CLIP_DISTANCES | wgpu::Features::TIMESTAMP_QUERY;
        wgpu::DeviceDescriptor {
            label: Some("water-viewer device"),
            required_features: adapter.features() & wanted,
            required_limits: adapter.limits(),
            ..Default::default()
        }
    });
    if prefer_cpu {
        setup.native_adapter_selector = Some(Arc::new(|adapters, _surface| {
            let mut sorted: Vec<_> = adapters.iter().collect();
            sorted.sort_by_key(|a| match a.get_info().device_type {
                wgpu::DeviceType::Cpu => 0,
                _ => 1,
            });
            sorted
                .first()
                .map(|a| (*a).clone())
                .ok_or_else(|| "no adapter found".to_owned())
        }));
    }
    egui_wgpu::WgpuSetup::CreateNew(setup)
}

pub fn viewer_options(args: &WindowArgs) -> Result<ViewerOptions, CliError> {
    let scene = setup::load_scene(&args.common)?;
    let params = setup::load_params(&args.common, &scene)?;
    let camera = setup::camera(&args.common, &scene)?;
    let bodies = setup::load_bodies(&args.common, &scene, &params)?;
    Ok(ViewerOptions {
        bodies: Some(bodies),
        scene_label: args
            .common
            .scene
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_default(),
        scene: Some(scene),
        params: Some(params),
        camera: Some(camera),
        screenshot: args.screenshot.clone().map(|p| (p, args.frames)),
    })
}

/// Opens the window (native only: in a browser `crates/water-web` starts the app).
#[cfg(not(target_arch = "wasm32"))]
pub fn run(args: &WindowArgs) -> Result<(), CliError> {
    let options = viewer_options(args)?;
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("water-viewer")
            .with_inner_size([args.size.0 as f32, args.size.1 as f32])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: egui_wgpu::WgpuConfiguration {
            wgpu_setup: wgpu_setup(false),
            ..Default::default()
        },
        ..Default::default()
    };
    eframe::run_native(
        "water-viewer",
        native,
        Box::new(move |cc| Ok(Box::new(WaterApp::new(cc, options)))),
    )
    .map_err(|e| CliError::Runtime(format!("cannot open the window: {e}")))
}
