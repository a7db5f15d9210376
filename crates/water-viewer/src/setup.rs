//! Turning command-line options into a scene, parameters and a camera.

use crate::cli::{CliError, SceneArgs};
use water_core::{Camera, Scene, WaterParams, scene::builtin_scene, scene::load_scene as load_scene_file};

pub const DEFAULT_FOV_DEG: f32 = 55.0;

/// The scene of `--scene`, or the built-in one. Warnings go to stderr.
pub fn load_scene(args: &SceneArgs) -> Result<Scene, CliError> {
    let scene = match &args.scene {
        Some(path) => load_scene_file(path).map_err(|e| CliError::Input(e.to_string()))?,
        None => builtin_scene(),
    };
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    Ok(scene)
}

/// Parameters of `--params` (or the defaults); the water goes to the scene's
/// own height when the file does not set one.
pub fn load_params(args: &SceneArgs, scene: &Scene) -> Result<WaterParams, CliError> {
    let (mut params, sets_height) = match &args.params {
        Some(path) => WaterParams::load(path).map_err(|e| CliError::Input(e.to_string()))?,
        None => (WaterParams::default(), false),
    };
    if !sets_height {
        params.water_height = scene.default_water_height();
    }
    Ok(params)
}

/// The scene's camera with `--eye`, `--target` and `--fov-deg` applied.
pub fn camera(args: &SceneArgs, scene: &Scene) -> Result<Camera, CliError> {
    let fov = args.fov_deg.unwrap_or(DEFAULT_FOV_DEG);
    let mut camera = scene.default_camera(fov);
    camera.fov_y_degrees = fov;
    if args.eye.is_some() || args.target.is_some() {
        camera.eye = args.eye.unwrap_or(camera.eye);
        camera.target = args.target.unwrap_or(camera.target);
        camera.fit_depth_range(&scene.bounds);
    }
    camera
        .validate()
        .map_err(|e| CliError::Input(format!("--eye/--target: {e}")))?;
    Ok(camera)
}

/// The bodies of water of `--water` (their looks laid over `params`), else
/// those of the `--params` preset (its `"bodies"`, as the viewer saves them),
/// else the scene's own (its meshes named `water*`).
pub fn load_bodies(
    args: &SceneArgs,
    scene: &Scene,
    params: &WaterParams,
) -> Result<Vec<water_core::WaterBody>, CliError> {
    match &args.water {
        Some(path) => {
            let json = std::fs::read_to_string(path)
                .map_err(|e| CliError::Input(format!("--water {}: cannot read: {e}", path.display())))?;
            water_core::bodies::bodies_from_json(&json, params, &path.display().to_string())
                .map_err(|e| CliError::Input(e.to_string()))
        }
        None => {
            if let Some(path) = &args.params {
                let text = std::fs::read_to_string(path)
                    .map_err(|e| CliError::Input(format!("--params {}: cannot read: {e}", path.display())))?;
                let bodies =
                    crate::presets::bodies_of(&text, params, &path.display().to_string()).map_err(CliError::Input)?;
                if let Some(bodies) = bodies {
                    return Ok(bodies);
                }
            }
            Ok(scene.water_bodies.clone())
        }
    }
}

/// Loads `--dudv` and `--normal-map` images.
pub fn load_maps(args: &SceneArgs) -> Result<[Option<image::RgbaImage>; 2], CliError> {
    let load = |p: &Option<std::path::PathBuf>| -> Result<_, CliError> {
        p.as_ref()
            .map(|p| water_core::scene::load_image(p).map_err(|e| CliError::Input(e.to_string())))
            .transpose()
    };
    Ok([load(&args.dudv)?, load(&args.normal_map)?])
}
