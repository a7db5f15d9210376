//! water-viewer in a browser: eframe's web runner with the same app (the
//! egui panel and the 3D view drawn by water-core), on WebGPU where the
//! browser has it and WebGL2 otherwise. Built for wasm32-unknown-unknown
//! by `web/build.sh`; `web/index.html` starts it. Natively only the URL
//! parameters ([`query`]) are compiled, so the workspace builds and tests.
//!
//! The page's signals on `document.body.dataset`: `ready` (`"1"` after
//! `frames` frames of the 3D view, or `"error"` with the message in `error`),
//! `report` (JSON: adapter, features, clip mode), `backend` (the backend and
//! clip line of the panel), `scene`, `sceneError`, `message`, `gpu` (GPU
//! milliseconds per pass, where the browser has timestamps), `pushes`,
//! `simSteps`, `simulation`, `fresnelPower`, and `buttons` (where some
//! buttons are, so a test can click them).

pub mod query;

#[cfg(target_arch = "wasm32")]
mod web;
#[cfg(target_arch = "wasm32")]
pub use web::WebHandle;
