//! What a loaded scene must be, whatever bytes it came from.

use water_core::Scene;

/// Drawable: indices in range, chunks tiling the index buffer exactly
/// (every index in one chunk), materials that exist, finite bounds, and
/// coarser levels in range.
pub fn assert_drawable(scene: &Scene) {
    assert!(scene.indices.iter().all(|&i| (i as usize) < scene.vertices.len()));
    assert_eq!(scene.indices.len() % 3, 0);
    let mut ranges: Vec<(u32, u32)> = scene.chunks.iter().map(|c| (c.first_index, c.index_count)).collect();
    ranges.sort();
    let mut next = 0u64;
    for &(first, count) in &ranges {
        assert_eq!(first as u64, next, "chunks leave a gap or overlap");
        assert!(count > 0 && count % 3 == 0);
        next += count as u64;
    }
    assert_eq!(next as usize, scene.indices.len());
    assert!(scene.chunks.iter().all(|c| (c.material as usize) < scene.materials.len()));
    assert!(scene.materials[0].texture.is_none());
    assert!(scene.bounds.min.is_finite() && scene.bounds.max.is_finite());
    assert!(scene.vertices.iter().all(|v| v.position.iter().all(|c| c.is_finite())));
    assert!(scene.vertices.iter().all(|v| v.uv.iter().all(|c| c.is_finite())));
    // Every chunk at every level: a range of the scene's indices followed
    // by the levels' indices, in range, with errors that never shrink.
    let all = scene.indices.len() + scene.lods.indices.len();
    assert_eq!(scene.lods.chunks.len(), scene.chunks.len());
    assert!(scene.lods.indices.iter().all(|&i| (i as usize) < scene.vertices.len()));
    for c in &scene.lods.chunks {
        assert!(c.ranges.iter().all(|&(first, count)| (first as usize + count as usize) <= all && count % 3 == 0));
        assert!(c.errors.windows(2).all(|w| w[1] >= w[0] && w[1].is_finite()));
    }
    let _ = scene.default_camera(55.0).validate();
}
