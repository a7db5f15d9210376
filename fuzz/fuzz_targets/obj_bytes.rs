//! Scene loading from arbitrary bytes: an error or a scene, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(scene) = water_core::obj::load_obj_bytes(data, "fuzz.obj", std::path::Path::new("/nonexistent")) {
        // A loaded scene is drawable: indices in range, bounds finite.
        assert!(scene.indices.iter().all(|&i| (i as usize) < scene.vertices.len()));
        assert!(scene.bounds.min.is_finite() && scene.bounds.max.is_finite());
        // Every chunk is in range, and so is each coarser level.
        let total: u32 = scene.chunks.iter().map(|c| c.index_count).sum();
        assert_eq!(total as usize, scene.indices.len());
        for level in &scene.lods {
            assert_eq!(level.ranges.len(), scene.chunks.len());
            assert!(level.indices.iter().all(|&i| (i as usize) < scene.vertices.len()));
            assert!(level.ranges.iter().all(|&(first, count)| (first + count) as usize <= level.indices.len()));
        }
        let _ = scene.default_camera(55.0).validate();
    }
});
