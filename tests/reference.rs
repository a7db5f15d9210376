//! Reference images of the built-in scene (final and every debug view),
//! compared with NVIDIA FLIP. A missing reference fails unless
//! `WATER_UPDATE_GOLDENS=1`, which (re)writes them. On failure the actual
//! image and a FLIP difference map are written next to the test output.

mod common;

use common::*;
use std::path::PathBuf;
use water_core::{DebugView, WaterParams, headless::HeadlessRenderer, scene::builtin_scene};

const W: u32 = 320;
const H: u32 = 180;
/// Mean FLIP error allowed (0 = identical, 1 = opposite).
const MAX_MEAN_FLIP: f32 = 0.01;

fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/reference")
}

fn flip_mean(reference: &image::RgbaImage, actual: &image::RgbaImage) -> (f32, image::RgbImage) {
    let rgb = |img: &image::RgbaImage| image::DynamicImage::ImageRgba8(img.clone()).to_rgb8();
    let r = nv_flip::FlipImageRgb8::with_data(W, H, rgb(reference).as_raw());
    let a = nv_flip::FlipImageRgb8::with_data(W, H, rgb(actual).as_raw());
    let error = nv_flip::flip(r, a, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mean = nv_flip::FlipPool::from_image(&error).mean();
    let map = error.apply_color_lut(&nv_flip::magma_lut());
    (mean, image::RgbImage::from_raw(W, H, map.to_vec()).unwrap_or_default())
}

#[test]
fn builtin_scene_matches_its_reference_images() {
    let Some(ctx) = gpu() else { return };
    if !is_llvmpipe(&ctx) {
        eprintln!(
            "skipping reference images: they were made on llvmpipe, this is {}",
            ctx.info.name
        );
        return;
    }
    let update = std::env::var("WATER_UPDATE_GOLDENS").is_ok_and(|v| v == "1");
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    let mut r = HeadlessRenderer::new(&ctx, &scene, W, H).unwrap();
    let mut failures = Vec::new();
    for view in DebugView::ALL {
        let frame = water_core::Frame {
            camera,
            params: WaterParams::default(),
            time_seconds: 1.25,
            view,
        };
        r.render(&ctx, &frame).unwrap();
        let actual = r.read_image(&ctx).unwrap();
        let path = reference_dir().join(format!("builtin-{}.png", view.name()));
        if update {
            actual.save(&path).unwrap();
            eprintln!("wrote {}", path.display());
            continue;
        }
        let Ok(reference) = image::open(&path) else {
            failures.push(format!(
                "{}: missing reference (run with WATER_UPDATE_GOLDENS=1 to create it)",
                path.display()
            ));
            continue;
        };
        let reference = reference.to_rgba8();
        if reference.dimensions() != (W, H) {
            failures.push(format!(
                "{}: reference is {:?}, expected {W}x{H}",
                path.display(),
                reference.dimensions()
            ));
            continue;
        }
        let (mean, map) = flip_mean(&reference, &actual);
        eprintln!("{}: FLIP mean {mean:.5}", view.name());
        if mean > MAX_MEAN_FLIP {
            let out = out_dir();
            let a = out.join(format!("builtin-{}-actual.png", view.name()));
            let d = out.join(format!("builtin-{}-difference.png", view.name()));
            actual.save(&a).ok();
            map.save(&d).ok();
            failures.push(format!(
                "{}: FLIP mean {mean:.4} > {MAX_MEAN_FLIP} (see {} and {})",
                view.name(),
                a.display(),
                d.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
