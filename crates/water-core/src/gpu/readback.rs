//! Copying textures back to the CPU (blocking: for headless frames, tests
//! and tools, never inside a frame), and textures to copy from. Not on the
//! web (wasm32), where waiting for a map hangs the page for good: there the
//! reads return an error at once; map a buffer asynchronously instead (as
//! `gpu_timer.rs` does).

use crate::error::HeadlessError;

/// A texture frames can be rendered into and read back from.
pub fn create_target(device: &wgpu::Device, format: wgpu::TextureFormat, (width, height): (u32, u32)) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("water::headless target"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// Copies an 8-bit colour texture (with `COPY_SRC` usage) back to the CPU
/// as RGBA, waiting for the GPU: `Rgba8Unorm(Srgb)` as it is, `Bgra8Unorm(Srgb)`
/// with its blue and red swapped back; any other format is refused (read
/// float targets with [`read_texture_floats`]). The bytes are the texture's
/// own: an sRGB texture's are sRGB-encoded, a Unorm one's as written.
/// Handles the 256-byte row alignment of any width.
pub fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<image::RgbaImage, HeadlessError> {
    use wgpu::TextureFormat as F;
    let bgra = match texture.format() {
        F::Rgba8Unorm | F::Rgba8UnormSrgb => false,
        F::Bgra8Unorm | F::Bgra8UnormSrgb => true,
        other => {
            return Err(HeadlessError::Readback(format!(
                "{other:?} is not Rgba8Unorm(Srgb) or Bgra8Unorm(Srgb); read float targets with read_texture_floats"
            )));
        }
    };
    let mut pixels = read_texture_bytes(device, queue, texture, 4)?;
    if bgra {
        pixels.chunks_exact_mut(4).for_each(|p| p.swap(0, 2));
    }
    image::RgbaImage::from_raw(texture.width(), texture.height(), pixels)
        .ok_or_else(|| HeadlessError::Readback("short buffer".into()))
}

/// Copies an `Rgba32Float` or `Rgba16Float` texture (with `COPY_SRC` usage)
/// back to the CPU as `f32`s, waiting for the GPU.
pub fn read_texture_floats(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<Vec<[f32; 4]>, HeadlessError> {
    match texture.format() {
        wgpu::TextureFormat::Rgba32Float => {
            let bytes = read_texture_bytes(device, queue, texture, 16)?;
            Ok(bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&bytes))
        }
        wgpu::TextureFormat::Rgba16Float => {
            let bytes = read_texture_bytes(device, queue, texture, 8)?;
            let halves = bytemuck::pod_collect_to_vec::<u8, [u16; 4]>(&bytes);
            Ok(halves.into_iter().map(|h| h.map(f16_to_f32)).collect())
        }
        other => Err(HeadlessError::Readback(format!(
            "{other:?} is not Rgba32Float or Rgba16Float"
        ))),
    }
}

/// An IEEE 754 half-precision float's value.
fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = i32::from((h >> 10) & 0x1f);
    let mantissa = f32::from(h & 0x3ff);
    sign * match exponent {
        0 => mantissa * 2f32.powi(-24),
        31 if mantissa == 0.0 => f32::INFINITY,
        31 => f32::NAN,
        e => (1.0 + mantissa / 1024.0) * 2f32.powi(e - 15),
    }
}

/// The rows of a texture of `bytes_per_pixel`, without row padding.
pub(crate) fn read_texture_bytes(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    bytes_per_pixel: u32,
) -> Result<Vec<u8>, HeadlessError> {
    if cfg!(target_arch = "wasm32") {
        return Err(HeadlessError::Readback(
            "a blocking readback is not available on the web (map a buffer asynchronously)".into(),
        ));
    }
    let (width, height) = (texture.width(), texture.height());
    let row = width * bytes_per_pixel;
    let padded_row = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("water::readback"),
        size: padded_row as u64 * height as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row),
                rows_per_image: Some(height),
            },
        },
        texture.size(),
    );
    queue.submit([encoder.finish()]);
    let slice = readback.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| HeadlessError::Gpu(e.to_string()))?;
    rx.recv()
        .map_err(|e| HeadlessError::Readback(e.to_string()))?
        .map_err(|e| HeadlessError::Readback(e.to_string()))?;
    let mut pixels = Vec::with_capacity((row * height) as usize);
    {
        let data = slice
            .get_mapped_range()
            .map_err(|e| HeadlessError::Readback(e.to_string()))?;
        for padded in data.chunks_exact(padded_row as usize) {
            pixels.extend_from_slice(&padded[..row as usize]);
        }
    }
    readback.unmap();
    Ok(pixels)
}

#[cfg(test)]
mod tests {
    #[test]
    fn half_floats_decode() {
        use super::f16_to_f32;
        assert_eq!(f16_to_f32(0x3c00), 1.0);
        assert_eq!(f16_to_f32(0xc000), -2.0);
        assert_eq!(f16_to_f32(0x4400), 4.0);
        assert_eq!(f16_to_f32(0x3555), 0.33325195);
        assert_eq!(f16_to_f32(0x0001), 2f32.powi(-24));
        assert!(f16_to_f32(0x7c00).is_infinite() && f16_to_f32(0x7e00).is_nan());
    }
}
