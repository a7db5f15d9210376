//! glTF JSON from arbitrary bytes (with a small valid `.bin` beside it, so
//! external buffers are reached): an error or a drawable scene, never a panic.
#![no_main]

mod check;

use libfuzzer_sys::fuzz_target;
use water_core::{scene::MemoryResources, scene::load_scene_bytes};

/// A triangle's positions (3 x VEC3 float) then its u16 indices 0, 1, 2.
fn bin() -> Vec<u8> {
    let mut b = Vec::new();
    for v in [[0.0f32, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]] {
        for c in v {
            b.extend(c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2] {
        b.extend(i.to_le_bytes());
    }
    b
}

fuzz_target!(|data: &[u8]| {
    let files = MemoryResources::new().with("scene.bin", bin());
    if let Ok(scene) = load_scene_bytes(data, "fuzz.gltf", &files) {
        check::assert_drawable(&scene);
    }
});
