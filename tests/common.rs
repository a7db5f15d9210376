//! Helpers for the offscreen render tests on lavapipe.

#![allow(dead_code)]

use glam::Vec3;
use image::RgbaImage;
use std::path::PathBuf;
use water_core::scene::GpuVertex;
use water_core::{
    Camera, DebugView, Frame, Scene, WaterParams, headless::GpuContext, headless::HeadlessOptions,
    headless::HeadlessRenderer,
};
use water_core::{scene::Aabb, scene::Chunk, scene::Material};

/// The test device: llvmpipe (or `WGPU_ADAPTER_NAME`), else any adapter.
/// `None` (with the reason printed) where no adapter exists; a failure when `CI` is set.
pub fn gpu() -> Option<GpuContext> {
    let named = std::env::var("WGPU_ADAPTER_NAME").unwrap_or_else(|_| "llvmpipe".into());
    let ctx = GpuContext::new(&HeadlessOptions {
        adapter_name: Some(named),
    })
    .or_else(|_| {
        GpuContext::new(&HeadlessOptions {
            adapter_name: Some(String::new()),
        })
    });
    match ctx {
        Ok(ctx) => {
            eprintln!("adapter: {}", ctx.adapter_description());
            Some(ctx)
        }
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI is set but no GPU adapter: {e}"),
        Err(e) => {
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}

pub fn is_llvmpipe(ctx: &GpuContext) -> bool {
    ctx.info.name.to_lowercase().contains("llvmpipe")
}

/// The paper's water with nothing that moves or varies unless a test asks.
pub fn calm_params() -> WaterParams {
    WaterParams {
        distortion_strength: 0.0,
        specular_strength: 0.0,
        tint_strength: 0.0,
        haze_density: 0.0,
        ..WaterParams::paper()
    }
}

pub fn frame(camera: Camera, params: WaterParams, view: DebugView) -> Frame {
    Frame {
        camera,
        params,
        time_seconds: 0.0,
        view,
    }
}

pub fn render(ctx: &GpuContext, scene: &Scene, frame: &Frame, w: u32, h: u32) -> RgbaImage {
    let mut r = HeadlessRenderer::new(ctx, scene, w, h).expect("renderer");
    r.render(ctx, frame).expect("render");
    r.read_image(ctx).expect("readback")
}

/// An axis-aligned box of one colour as its own chunk.
pub fn push_box(
    v: &mut Vec<GpuVertex>,
    idx: &mut Vec<u32>,
    chunks: &mut Vec<Chunk>,
    min: Vec3,
    max: Vec3,
    color: [f32; 3],
) {
    let first = idx.len() as u32;
    let faces: [(Vec3, [Vec3; 4]); 6] = [
        (
            Vec3::X,
            [
                Vec3::new(max.x, min.y, min.z),
                Vec3::new(max.x, max.y, min.z),
                Vec3::new(max.x, max.y, max.z),
                Vec3::new(max.x, min.y, max.z),
            ],
        ),
        (
            Vec3::NEG_X,
            [
                Vec3::new(min.x, min.y, min.z),
                Vec3::new(min.x, min.y, max.z),
                Vec3::new(min.x, max.y, max.z),
                Vec3::new(min.x, max.y, min.z),
            ],
        ),
        (
            Vec3::Y,
            [
                Vec3::new(min.x, max.y, min.z),
                Vec3::new(min.x, max.y, max.z),
                Vec3::new(max.x, max.y, max.z),
                Vec3::new(max.x, max.y, min.z),
            ],
        ),
        (
            Vec3::NEG_Y,
            [
                Vec3::new(min.x, min.y, min.z),
                Vec3::new(max.x, min.y, min.z),
                Vec3::new(max.x, min.y, max.z),
                Vec3::new(min.x, min.y, max.z),
            ],
        ),
        (
            Vec3::Z,
            [
                Vec3::new(min.x, min.y, max.z),
                Vec3::new(max.x, min.y, max.z),
                Vec3::new(max.x, max.y, max.z),
                Vec3::new(min.x, max.y, max.z),
            ],
        ),
        (
            Vec3::NEG_Z,
            [
                Vec3::new(min.x, min.y, min.z),
                Vec3::new(min.x, max.y, min.z),
                Vec3::new(max.x, max.y, min.z),
                Vec3::new(max.x, min.y, min.z),
            ],
        ),
    ];
    for (n, quad) in faces {
        push_quad_vertices(v, idx, quad, n, color);
    }
    chunks.push(Chunk {
        first_index: first,
        index_count: idx.len() as u32 - first,
        bounds: Aabb::EMPTY,
        material: 0,
    });
}

pub const RED: [f32; 3] = [1.0, 0.0, 0.0];
pub const GREEN: [f32; 3] = [0.0, 1.0, 0.0];
pub const DARK: [f32; 3] = [0.08, 0.05, 0.03];

/// Boxes above and below the water at 0 (each `(min, max, colour)`), plus
/// optionally a dark floor at y = -4.
pub fn box_scene(boxes: &[(Vec3, Vec3, [f32; 3])], floor: bool) -> Scene {
    let (mut v, mut i, mut c) = (Vec::new(), Vec::new(), Vec::new());
    if floor {
        push_box(
            &mut v,
            &mut i,
            &mut c,
            Vec3::new(-60.0, -5.0, -60.0),
            Vec3::new(60.0, -4.0, 60.0),
            DARK,
        );
    }
    for &(min, max, color) in boxes {
        push_box(&mut v, &mut i, &mut c, min, max, color);
    }
    let mut s = Scene::from_parts(v, i, c, vec![Material::default()]);
    s.water_height = Some(0.0);
    s
}

pub fn count(img: &RgbaImage, pred: impl Fn([u8; 3]) -> bool) -> usize {
    img.pixels().filter(|p| pred([p[0], p[1], p[2]])).count()
}

pub fn is_red(p: [u8; 3]) -> bool {
    p[0] > 60 && p[0] as u32 > 2 * p[1] as u32 && p[0] as u32 > 2 * p[2] as u32
}

pub fn is_green(p: [u8; 3]) -> bool {
    p[1] > 60 && p[1] as u32 > 2 * p[0] as u32 && p[1] as u32 > 2 * p[2] as u32
}

/// Mean absolute difference per channel (0..255) over a rectangle.
pub fn mean_diff(a: &RgbaImage, b: &RgbaImage, x0: u32, y0: u32, x1: u32, y1: u32) -> f64 {
    let mut sum = 0.0;
    let mut n = 0.0;
    for y in y0..y1 {
        for x in x0..x1 {
            let (p, q) = (a.get_pixel(x, y), b.get_pixel(x, y));
            for c in 0..3 {
                sum += (p[c] as f64 - q[c] as f64).abs();
            }
            n += 3.0;
        }
    }
    sum / n
}

pub fn out_dir() -> PathBuf {
    let d = PathBuf::from(option_env!("CARGO_TARGET_TMPDIR").unwrap_or("/tmp")).join("render-tests");
    std::fs::create_dir_all(&d).ok();
    d
}

/// Appends the four vertices and two triangles of a flat quad.
fn push_quad_vertices(v: &mut Vec<GpuVertex>, idx: &mut Vec<u32>, corners: [Vec3; 4], n: Vec3, color: [f32; 3]) {
    let base = v.len() as u32;
    for p in corners {
        v.push(GpuVertex {
            position: p.to_array(),
            normal: GpuVertex::pack_normal(n),
            color: GpuVertex::pack_color(color),
            uv: [0.0, 0.0],
        });
    }
    idx.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
}

/// A quad of one colour from four corners (counter-clockwise seen from above), its own chunk.
pub fn push_quad(
    v: &mut Vec<GpuVertex>,
    idx: &mut Vec<u32>,
    chunks: &mut Vec<Chunk>,
    corners: [Vec3; 4],
    color: [f32; 3],
) {
    let first = idx.len() as u32;
    let n = (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalize();
    push_quad_vertices(v, idx, corners, n, color);
    chunks.push(Chunk {
        first_index: first,
        index_count: idx.len() as u32 - first,
        bounds: Aabb::EMPTY,
        material: 0,
    });
}

pub const SAND: [f32; 3] = [0.8, 0.72, 0.5];

/// A sandy beach sloping from 1 m above the water at z = 10 to 9 m below at z = -40.
pub fn ramp_scene() -> Scene {
    let (mut v, mut i, mut c) = (Vec::new(), Vec::new(), Vec::new());
    // Split along z so the slope is sampled finely enough for per-vertex data.
    let steps = 25;
    for s in 0..steps {
        let z0 = 10.0 - 50.0 * s as f32 / steps as f32;
        let z1 = 10.0 - 50.0 * (s + 1) as f32 / steps as f32;
        let y = |z: f32| 1.0 - (10.0 - z) * 0.2;
        push_quad(
            &mut v,
            &mut i,
            &mut c,
            [
                Vec3::new(-40.0, y(z0), z0),
                Vec3::new(40.0, y(z0), z0),
                Vec3::new(40.0, y(z1), z1),
                Vec3::new(-40.0, y(z1), z1),
            ],
            SAND,
        );
    }
    let mut s = Scene::from_parts(v, i, c, vec![Material::default()]);
    s.water_height = Some(0.0);
    s
}

/// Linear-ish luma of an sRGB pixel, 0..255.
pub fn luma(p: &image::Rgba<u8>) -> f32 {
    0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32
}

/// Mean colour over a rectangle.
pub fn mean_color(img: &RgbaImage, x0: u32, y0: u32, x1: u32, y1: u32) -> [f32; 3] {
    let mut s = [0.0f32; 3];
    let mut n = 0.0;
    for y in y0..y1 {
        for x in x0..x1 {
            let p = img.get_pixel(x, y);
            for c in 0..3 {
                s[c] += p[c] as f32;
            }
            n += 1.0;
        }
    }
    s.map(|v| v / n)
}

/// A linear value as an sRGB target stores it, on the 0..255 scale
/// (clamped, not rounded).
pub fn srgb_encode_255(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    let e = if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    e * 255.0
}

/// Linear float pixels (an HDR frame) as 8-bit sRGB, clamped: what the same
/// frame on an sRGB target holds.
pub fn encode_srgb8(px: &[[f32; 4]], w: u32, h: u32) -> RgbaImage {
    let encode = |c: f32| srgb_encode_255(c).round() as u8;
    RgbaImage::from_fn(w, h, |x, y| {
        let p = px[(y * w + x) as usize];
        image::Rgba([encode(p[0]), encode(p[1]), encode(p[2]), 255])
    })
}

/// How two frames differ: mean absolute difference (of 255) and the share
/// of pixels off by more than 24 in a channel.
pub fn difference(a: &RgbaImage, b: &RgbaImage) -> (f64, f64) {
    let (mut sum, mut off) = (0u64, 0usize);
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d: Vec<u8> = (0..3).map(|i| p[i].abs_diff(q[i])).collect();
        sum += d.iter().map(|&v| u64::from(v)).sum::<u64>();
        off += usize::from(d.iter().any(|&v| v > 24));
    }
    let n = (a.width() * a.height()) as f64;
    (sum as f64 / (3.0 * n), off as f64 / n)
}
