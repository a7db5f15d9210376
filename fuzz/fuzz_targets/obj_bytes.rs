//! Scene loading from arbitrary bytes: an error or a scene, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "check.rs"]
mod check;

fuzz_target!(|data: &[u8]| {
    if let Ok(scene) = water_core::scene::load_obj_bytes(data, "fuzz.obj", std::path::Path::new("/nonexistent")) {
        // Drawable: indices and chunks in range, finite bounds, every level in range.
        check::assert_drawable(&scene);
    }
});
