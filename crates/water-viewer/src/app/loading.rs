//! Scenes and presets loaded (from paths or bytes) and presets saved.

use super::WaterApp;
use crate::files;
use crate::orbit::Orbit;
use crate::presets;
use crate::view3d::ViewResources;
use std::path::{Path, PathBuf};
use water_core::Scene;

impl WaterApp {
    /// Loads a scene file (OBJ, glTF or GLB); on failure the current scene stays and the error is shown.
    pub fn load_scene(&mut self, path: &Path, frame: &eframe::Frame) {
        let loaded = water_core::scene::load_scene(path).map_err(|e| e.to_string());
        self.use_scene(&path.display().to_string(), loaded, frame);
    }

    /// Loads a scene from files given as bytes (dropped on the web page
    /// together: the scene and the files it refers to).
    pub fn load_scene_files(&mut self, files: &[(String, Vec<u8>)], frame: &eframe::Frame) {
        match files::scene_from_files(files) {
            Ok((name, scene)) => {
                self.scene_path = name.clone();
                self.use_scene(&name, Ok(scene), frame);
            }
            Err(e) => self.scene_error = Some(e),
        }
    }

    fn use_scene(&mut self, shown: &str, loaded: Result<Scene, String>, frame: &eframe::Frame) {
        let loaded = loaded.and_then(|scene| match frame.wgpu_render_state() {
            Some(rs) => water_core::scene::check_scene(&rs.device, &scene)
                .map(|_| scene)
                .map_err(|e| format!("{shown}: {e}")),
            None => Ok(scene),
        });
        match loaded {
            Ok(scene) => {
                self.scene_error = None;
                self.scene_warnings = scene.warnings.clone();
                self.scene_label = shown.to_string();
                self.bounds = scene.bounds;
                self.auto_extent = scene.auto_water_extent;
                self.defaults.water_height = scene.default_water_height();
                self.params.water_height = self.defaults.water_height;
                self.default_orbit = Orbit::from_camera(&scene.default_camera(self.orbit.fov_y_degrees));
                self.orbit = self.default_orbit;
                // Pushes on the old scene's water mean nothing on the new one;
                // a scene with bodies of its own has no other water.
                self.reset_water();
                self.set_bodies(scene.water_bodies.clone());
                if let Some(rs) = frame.wgpu_render_state()
                    && let Some(res) = rs.renderer.write().callback_resources.get_mut::<ViewResources>()
                {
                    res.set_scene(scene);
                }
            }
            Err(e) => self.scene_error = Some(e),
        }
    }

    /// Uses a preset's parameters (a file's bytes); says what happened in the panel.
    pub fn load_preset_bytes(&mut self, name: &str, bytes: &[u8]) {
        self.message = Some(match files::preset_from_bytes(name, bytes) {
            Ok((p, bodies)) => {
                self.params = p;
                if let Some(bodies) = bodies {
                    self.set_bodies(bodies);
                }
                format!("loaded {name}")
            }
            Err(e) => format!("error: {e}"),
        });
    }

    /// Loads what arrived as bytes since the last frame: presets (`.json`),
    /// else a scene with the files it refers to.
    pub(super) fn take_incoming(&mut self, frame: &eframe::Frame) {
        let batches = match self.incoming.lock() {
            Ok(mut inbox) => std::mem::take(&mut *inbox),
            Err(_) => Vec::new(),
        };
        for batch in batches {
            let mut scene_files = Vec::new();
            for (name, bytes) in batch.files {
                match bytes {
                    Err(e) => self.message = Some(format!("error: {name}: {e}")),
                    Ok(bytes) if files::is_preset(&name) => self.load_preset_bytes(&name, &bytes),
                    Ok(bytes) => scene_files.push((name, bytes)),
                }
            }
            if !scene_files.is_empty() {
                self.load_scene_files(&scene_files, frame);
            }
        }
    }

    /// Save preset: the file at the preset path (native), or a download of that name (web).
    pub(super) fn save_preset(&mut self) {
        let path = PathBuf::from(self.preset_path.trim());
        #[cfg(not(target_arch = "wasm32"))]
        let saved = presets::save(&path, &self.params, &self.bodies);
        #[cfg(target_arch = "wasm32")]
        let saved = presets::to_text(&self.params, &self.bodies).and_then(|text| {
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
            crate::web::download(
                name.as_deref().unwrap_or("water-preset.json"),
                "application/json",
                text.as_bytes(),
            )
        });
        self.message = Some(match saved {
            Ok(()) => format!("saved {}", path.display()),
            Err(e) => format!("error: {e}"),
        });
    }

    /// Load preset: the file at the preset path (native), or one picked in the browser's file dialog (web).
    pub(super) fn load_preset(&mut self, ctx: &egui::Context) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let _ = ctx;
            let path = PathBuf::from(self.preset_path.trim());
            self.message = Some(match presets::load(&path) {
                Ok((p, bodies)) => {
                    self.params = p;
                    if let Some(bodies) = bodies {
                        self.set_bodies(bodies);
                    }
                    format!("loaded {}", path.display())
                }
                Err(e) => format!("error: {e}"),
            });
        }
        #[cfg(target_arch = "wasm32")]
        {
            self.message = Some(
                match crate::web::pick_files(".json,application/json", self.incoming.clone(), ctx.clone()) {
                    Ok(()) => "choose a preset file (.json)".into(),
                    Err(e) => format!("error: {e}"),
                },
            );
        }
    }
}
