//! The water viewer: an egui window for tuning `water-core` live, and the
//! headless `render` command.

pub mod app;
pub mod cli;
pub mod orbit;
pub mod presets;
pub mod render_cmd;
pub mod setup;
pub mod view3d;
pub mod window;

/// Exit code the window sets when something fails inside the event loop.
pub static EXIT_CODE: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);
