//! Screenshots of the 3D view: started without waiting (the panel's button), or read back at once (`--screenshot`).

use super::WaterApp;
use crate::view3d::{PendingShot, ViewResources};
use std::path::{Path, PathBuf};

impl WaterApp {
    /// Starts a screenshot of the 3D view (its pixel size) without waiting
    /// for the GPU; it is written (native) or downloaded (web) once back.
    pub fn start_screenshot(
        &mut self,
        path: PathBuf,
        ctx: &egui::Context,
        frame: &eframe::Frame,
    ) -> Result<(), String> {
        let shot = Self::with_view_target(frame, |rs, target| {
            Ok(PendingShot::start(&rs.device, &rs.queue, target, ctx.clone()))
        })?;
        self.pending_shot = Some((shot, path));
        Ok(())
    }

    /// Calls `f` with the render state and the 3D view's texture.
    fn with_view_target<R>(
        frame: &eframe::Frame,
        f: impl FnOnce(&egui_wgpu::RenderState, &wgpu::Texture) -> Result<R, String>,
    ) -> Result<R, String> {
        let rs = frame.wgpu_render_state().ok_or("no wgpu device")?;
        let renderer = rs.renderer.read();
        let res = renderer
            .callback_resources
            .get::<ViewResources>()
            .ok_or("the 3D view is not set up")?;
        f(rs, res.target())
    }

    /// Writes (or downloads) the screenshot once its pixels are back.
    pub(super) fn finish_screenshot(&mut self, ctx: &egui::Context, frame: &eframe::Frame) {
        let (Some((shot, path)), Some(rs)) = (&self.pending_shot, frame.wgpu_render_state()) else {
            return;
        };
        let Some(image) = shot.take(&rs.device) else {
            ctx.request_repaint();
            return;
        };
        let path = path.clone();
        self.pending_shot = None;
        self.message = Some(match image.and_then(|img| Self::write_png(&img, &path)) {
            Ok(()) => format!("saved {}", path.display()),
            Err(e) => format!("error: screenshot: {e}"),
        });
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn write_png(image: &image::RgbaImage, path: &Path) -> Result<(), String> {
        image.save(path).map_err(|e| format!("{}: {e}", path.display()))
    }

    #[cfg(target_arch = "wasm32")]
    fn write_png(image: &image::RgbaImage, path: &Path) -> Result<(), String> {
        let mut png = std::io::Cursor::new(Vec::new());
        image
            .write_to(&mut png, image::ImageFormat::Png)
            .map_err(|e| e.to_string())?;
        crate::web::download(&path.display().to_string(), "image/png", png.get_ref())
    }

    /// Reads the 3D view back (its pixel size), waiting for the GPU, and writes a PNG (native only).
    pub fn save_screenshot(&self, path: &Path, frame: &eframe::Frame) -> Result<(), String> {
        let image = Self::with_view_target(frame, |rs, target| {
            water_core::headless::read_texture(&rs.device, &rs.queue, target).map_err(|e| e.to_string())
        })?;
        image.save(path).map_err(|e| format!("{}: {e}", path.display()))
    }
}
