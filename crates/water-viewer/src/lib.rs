//! The water viewer: an egui window for tuning `water-core` live, and the
//! headless `render` command. The same app runs in a browser (wasm32,
//! `crates/water-web`): there files are downloads, file dialogs and drops
//! read as bytes (`web`, `files`), and nothing waits for the GPU.

pub mod app;
pub mod cli;
pub mod files;
pub mod orbit;
pub mod presets;
// Native only: a blocking device and readback, and a file written.
#[cfg(not(target_arch = "wasm32"))]
pub mod render_cmd;
pub mod setup;
pub mod view3d;
#[cfg(target_arch = "wasm32")]
pub mod web;
pub mod window;

/// Exit code the window sets when something fails inside the event loop.
pub static EXIT_CODE: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);
