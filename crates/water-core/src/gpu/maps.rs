//! The DU/DV and normal maps: generated procedurally (tileable) or loaded
//! from PNG/JPEG files; and image loading for material textures.

use crate::error::TextureError;
use crate::gpu::noise::fbm;
use image::RgbaImage;
use std::path::Path;

/// Largest image dimension and decoded size accepted from a file: guards
/// against decompression bombs.
pub const MAX_IMAGE_DIMENSION: u32 = 16384;
pub const MAX_IMAGE_BYTES: u64 = 512 * 1024 * 1024;

/// Decodes PNG/JPEG bytes (any bit depth and channel count) to RGBA8.
pub fn decode_image(bytes: &[u8], shown_path: &str) -> Result<RgbaImage, TextureError> {
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| TextureError::Decode {
            path: shown_path.to_string(),
            message: e.to_string(),
        })?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_DIMENSION);
    limits.max_image_height = Some(MAX_IMAGE_DIMENSION);
    limits.max_alloc = Some(MAX_IMAGE_BYTES);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| TextureError::Decode {
        path: shown_path.to_string(),
        message: e.to_string(),
    })?;
    let rgba = img.to_rgba8();
    if rgba.width() == 0 || rgba.height() == 0 {
        return Err(TextureError::Empty {
            path: shown_path.to_string(),
        });
    }
    Ok(rgba)
}

/// Reads and decodes an image file.
pub fn load_image(path: &Path) -> Result<RgbaImage, TextureError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| TextureError::Io {
        path: shown.clone(),
        source,
    })?;
    decode_image(&bytes, &shown)
}

/// A tileable ripple height field in 0..1 (periodic over the image).
fn ripple_height(u: f32, v: f32, seed: u32) -> f32 {
    // Periodic value noise: 8 lattice cells across the tile, 4 octaves.
    let n = fbm(u * 8.0, v * 8.0, seed, 4, 8);
    // Plus a few integer-frequency waves so the pattern has direction.
    let tau = std::f32::consts::TAU;
    let w = 0.35 * (tau * (3.0 * u + 2.0 * v)).sin() + 0.25 * (tau * (-2.0 * u + 5.0 * v)).sin();
    0.5 + 0.35 * n + 0.15 * w
}

/// The slope of the ripple height field at texel (x, y), by wrapped central differences.
fn ripple_slope(size: u32, x: u32, y: u32, seed: u32) -> (f32, f32) {
    let s = size as f32;
    let h = |xi: i64, yi: i64| {
        let xi = xi.rem_euclid(size as i64) as f32;
        let yi = yi.rem_euclid(size as i64) as f32;
        ripple_height(xi / s, yi / s, seed)
    };
    let (xi, yi) = (x as i64, y as i64);
    let dx = (h(xi + 1, yi) - h(xi - 1, yi)) * 0.5 * s / 8.0;
    let dy = (h(xi, yi + 1) - h(xi, yi - 1)) * 0.5 * s / 8.0;
    (dx, dy)
}

/// A tileable DU/DV map: RG hold the ripple slope around 0.5.
pub fn procedural_dudv(size: u32, seed: u32) -> RgbaImage {
    RgbaImage::from_fn(size, size, |x, y| {
        let (dx, dy) = ripple_slope(size, x, y, seed);
        let q = |c: f32| ((c * 0.5 + 0.5).clamp(0.0, 1.0) * 255.0).round() as u8;
        image::Rgba([q(dx), q(dy), 0, 255])
    })
}

/// A tileable normal map of the same ripples: RG the tangent-plane slope, B up.
pub fn procedural_normal(size: u32, seed: u32) -> RgbaImage {
    RgbaImage::from_fn(size, size, |x, y| {
        let (dx, dy) = ripple_slope(size, x, y, seed);
        let n = glam::Vec3::new(-dx, -dy, 1.0).normalize();
        let q = |c: f32| ((c * 0.5 + 0.5).clamp(0.0, 1.0) * 255.0).round() as u8;
        image::Rgba([q(n.x), q(n.y), q(n.z), 255])
    })
}

/// The water's two maps in one texture, so that each lookup of the ripples
/// reads both: RG the DU/DV map's RG, BA the normal map's x and z (RG);
/// the shader rebuilds the normal's up component from them. The smaller map
/// (by area) is resized to the larger's size.
pub fn pack_ripple_map(dudv: &RgbaImage, normal: &RgbaImage) -> RgbaImage {
    let area = |i: &RgbaImage| u64::from(i.width()) * u64::from(i.height());
    let (w, h) = if area(normal) > area(dudv) {
        normal.dimensions()
    } else {
        dudv.dimensions()
    };
    fn fit(i: &RgbaImage, (w, h): (u32, u32)) -> std::borrow::Cow<'_, RgbaImage> {
        if i.dimensions() == (w, h) {
            std::borrow::Cow::Borrowed(i)
        } else {
            std::borrow::Cow::Owned(image::imageops::resize(i, w, h, image::imageops::FilterType::Triangle))
        }
    }
    let (d, n) = (fit(dudv, (w, h)), fit(normal, (w, h)));
    RgbaImage::from_fn(w, h, |x, y| {
        let (a, b) = (d.get_pixel(x, y), n.get_pixel(x, y));
        image::Rgba([a[0], a[1], b[0], b[1]])
    })
}

/// Box-filtered mip chain (level 0 first), for maps sampled with mipmaps.
pub fn mip_chain(base: &RgbaImage) -> Vec<RgbaImage> {
    let mut levels = vec![base.clone()];
    while let Some(last) = levels.last() {
        let (w, h) = last.dimensions();
        if w == 1 && h == 1 {
            break;
        }
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let next = RgbaImage::from_fn(nw, nh, |x, y| {
            let mut sum = [0u32; 4];
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let p = last.get_pixel((x * 2 + dx).min(w - 1), (y * 2 + dy).min(h - 1));
                for c in 0..4 {
                    sum[c] += p[c] as u32;
                }
            }
            image::Rgba(sum.map(|s| ((s + 2) / 4) as u8))
        });
        levels.push(next);
    }
    levels
}

// ---- Body maps: a body's outline and flow (`bodies::body_map` makes them
// on the CPU), as the water pass and the simulation sample them.

/// The format of a body map: filterable everywhere.
pub(crate) const BODY_MAP_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// A body map's texture (`size` texels across and down, row by row, each
/// `[flow x, flow z, 0, coverage]`) and its view.
pub(crate) fn upload_body_map(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    size: (u32, u32),
    texels: &[[f32; 4]],
) -> wgpu::TextureView {
    let halves: Vec<half::f16> = texels.iter().flat_map(|t| t.map(half::f16::from_f32)).collect();
    upload_texels(device, queue, label, size, bytemuck::cast_slice(&halves))
}

/// A 1x1 map of full coverage and no flow: what a body without one binds
/// (its shader never reads it).
pub(crate) fn blank_body_map(device: &wgpu::Device, queue: &wgpu::Queue) -> wgpu::TextureView {
    let one = [0.0f32, 0.0, 0.0, 1.0].map(half::f16::from_f32);
    upload_texels(
        device,
        queue,
        "water::body map (none)",
        (1, 1),
        bytemuck::cast_slice(&one),
    )
}

fn upload_texels(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    (w, h): (u32, u32),
    bytes: &[u8],
) -> wgpu::TextureView {
    let size = wgpu::Extent3d {
        width: w,
        height: h,
        depth_or_array_layers: 1,
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: BODY_MAP_FORMAT,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    queue.write_texture(
        texture.as_image_copy(),
        bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(w * 8),
            rows_per_image: Some(h),
        },
        size,
    );
    texture.create_view(&Default::default())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn procedural_maps_tile_seamlessly() {
        // The height field repeats exactly over one tile.
        for (u, v) in [(0.1, 0.2), (0.77, 0.5), (0.0, 0.93)] {
            assert!((ripple_height(u, v, 5) - ripple_height(u + 1.0, v + 1.0, 5)).abs() < 1e-4);
        }
        // And the maps step across the wrap like between any two neighbours.
        let size = 64;
        for map in [procedural_dudv(size, 1), procedural_normal(size, 1)] {
            let step = |x0: u32, x1: u32| -> f32 {
                (0..size)
                    .map(|y| (map.get_pixel(x0, y)[0] as f32 - map.get_pixel(x1, y)[0] as f32).abs())
                    .sum::<f32>()
                    / size as f32
            };
            let across = step(size - 1, 0);
            let inside = (0..size - 1).map(|x| step(x, x + 1)).sum::<f32>() / (size - 1) as f32;
            assert!(across < inside * 2.0 + 2.0, "across {across} inside {inside}");
        }
    }

    #[test]
    fn dudv_is_centred_and_has_ripples() {
        let m = procedural_dudv(128, 3);
        let mean: f32 = m.pixels().map(|p| p[0] as f32).sum::<f32>() / (128.0 * 128.0);
        assert!((mean - 127.5).abs() < 10.0, "{mean}");
        let spread = m.pixels().map(|p| p[0]).max().unwrap() - m.pixels().map(|p| p[0]).min().unwrap();
        assert!(spread > 60, "{spread}");
    }

    #[test]
    fn mip_chain_ends_at_one_pixel() {
        let levels = mip_chain(&RgbaImage::new(8, 2));
        let dims: Vec<_> = levels.iter().map(|l| l.dimensions()).collect();
        assert_eq!(dims, vec![(8, 2), (4, 1), (2, 1), (1, 1)]);
    }

    #[test]
    fn bad_images_are_errors_naming_the_file() {
        let e = decode_image(b"not an image", "x.png").unwrap_err().to_string();
        assert!(e.starts_with("x.png: "), "{e}");
        let e = load_image(Path::new("/no/such/file.png")).unwrap_err().to_string();
        assert!(e.contains("/no/such/file.png"), "{e}");
    }

    #[test]
    fn the_packed_map_holds_both_maps_and_rebuilds_the_normal() {
        let (dudv, normal) = (procedural_dudv(32, 3), procedural_normal(32, 3));
        let packed = pack_ripple_map(&dudv, &normal);
        assert_eq!(packed.dimensions(), (32, 32));
        for (x, y, p) in packed.enumerate_pixels() {
            let (d, n) = (dudv.get_pixel(x, y), normal.get_pixel(x, y));
            assert_eq!([p[0], p[1], p[2], p[3]], [d[0], d[1], n[0], n[1]]);
            // The up component as the shader rebuilds it, within 8-bit rounding.
            let c = |v: u8| f32::from(v) / 255.0 * 2.0 - 1.0;
            let up = (1.0 - c(p[2]).powi(2) - c(p[3]).powi(2)).max(0.0).sqrt();
            assert!((up - c(n[2])).abs() < 0.02, "{up} vs {}", c(n[2]));
        }
        // Maps of different sizes: the smaller follows the larger.
        let wide = image::RgbaImage::from_pixel(64, 2, image::Rgba([128, 128, 255, 255]));
        assert_eq!(pack_ripple_map(&dudv, &wide).dimensions(), (32, 32));
        assert_eq!(pack_ripple_map(&wide, &procedural_normal(8, 1)).dimensions(), (64, 2));
    }
}
