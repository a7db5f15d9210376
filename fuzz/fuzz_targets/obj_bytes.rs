//! Scene loading from arbitrary bytes: an error or a scene, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(scene) = water_core::obj::load_obj_bytes(data, "fuzz.obj", std::path::Path::new("/nonexistent")) {
        // A loaded scene is drawable: indices in range, bounds finite.
        assert!(scene.indices.iter().all(|&i| (i as usize) < scene.vertices.len()));
        assert!(scene.bounds.min.is_finite() && scene.bounds.max.is_finite());
        let _ = scene.default_camera(55.0).validate();
    }
});
