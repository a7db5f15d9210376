//! Binary glTF from arbitrary bytes, with no external files: an error or a
//! drawable scene, never a panic.
#![no_main]

mod check;

use libfuzzer_sys::fuzz_target;
use water_core::{scene::NoResources, scene::load_scene_bytes};

fuzz_target!(|data: &[u8]| {
    if let Ok(scene) = load_scene_bytes(data, "fuzz.glb", &NoResources) {
        check::assert_drawable(&scene);
    }
});
