//! The size-dependent textures: reflection and refraction (colour + depth)
//! at their resolution scales, and the main pass's own depth (and, with
//! MSAA, colour) at output size for [`crate::low_level::WaterRenderer::render`].

use crate::gpu::formats::depth_only_view;

/// The default depth format of a renderer (0..1 depth).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The formats of the offscreen targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OffscreenFormats {
    pub color: wgpu::TextureFormat,
    pub depth: wgpu::TextureFormat,
}

/// A colour texture with its own depth texture, both sampleable (clones
/// share the textures).
#[derive(Clone)]
pub struct ColorDepth {
    pub color: wgpu::Texture,
    pub color_view: wgpu::TextureView,
    /// The depth texture (an engine may copy its own depth into it).
    pub depth: wgpu::Texture,
    /// The depth attachment (every aspect).
    pub depth_view: wgpu::TextureView,
    /// The depth aspect alone, for binding as a texture.
    pub depth_sample_view: wgpu::TextureView,
}

impl ColorDepth {
    pub fn new(device: &wgpu::Device, name: &str, width: u32, height: u32, formats: OffscreenFormats) -> Self {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let color = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(&format!("water::{name} color")),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: formats.color,
            // COPY_SRC: tests and tools read the passes back.
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(&format!("water::{name} depth")),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: formats.depth,
            // COPY_DST: an engine whose cameras render into their own depth
            // textures copies them here (water-bevy does).
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        Self {
            color_view: color.create_view(&Default::default()),
            depth_view: depth.create_view(&Default::default()),
            depth_sample_view: depth_only_view(&depth),
            color,
            depth,
        }
    }
}

/// Target size for an output size and a resolution scale: at least 1, at most `max`.
pub fn scaled_size(output: (u32, u32), scale: f32, max: u32) -> (u32, u32) {
    let s = |v: u32| ((v as f32 * scale).round() as u32).clamp(1, max.max(1));
    (s(output.0), s(output.1))
}

/// Everything that is rebuilt on resize or when a resolution scale changes.
pub struct Targets {
    /// Different for every set of targets made (what a renderer borrowing
    /// another's offscreen targets checks them by).
    pub generation: u64,
    pub output_size: (u32, u32),
    pub reflection_scale: f32,
    pub refraction_scale: f32,
    pub reflection: ColorDepth,
    pub refraction: ColorDepth,
    pub main_depth_view: wgpu::TextureView,
    /// With MSAA: the multisampled colour `render` draws into and resolves
    /// into the caller's target.
    pub main_color_view: Option<wgpu::TextureView>,
}

/// What the main pass of [`crate::low_level::WaterRenderer::render`] draws into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MainFormats {
    pub color: wgpu::TextureFormat,
    pub depth: wgpu::TextureFormat,
    pub sample_count: u32,
}

impl Targets {
    /// `with_main`: the main pass's own depth (and MSAA colour) at output
    /// size; without, 1x1 placeholders (a body's renderer whose main pass
    /// another records, `bodies::world`).
    pub fn new(
        device: &wgpu::Device,
        output_size: (u32, u32),
        reflection_scale: f32,
        refraction_scale: f32,
        offscreen: OffscreenFormats,
        main: MainFormats,
        with_main: bool,
    ) -> Self {
        let max = device.limits().max_texture_dimension_2d;
        let (rw, rh) = scaled_size(output_size, reflection_scale, max);
        let (fw, fh) = scaled_size(output_size, refraction_scale, max);
        let main_size = if with_main { output_size } else { (1, 1) };
        let main_texture = |label, format| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: main_size.0,
                    height: main_size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: main.sample_count,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
        };
        let main_depth = main_texture("water::main depth", main.depth);
        let main_color = (main.sample_count > 1).then(|| main_texture("water::main color (multisampled)", main.color));
        static GENERATION: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        Self {
            generation: GENERATION.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            output_size,
            reflection_scale,
            refraction_scale,
            reflection: ColorDepth::new(device, "reflection", rw, rh, offscreen),
            refraction: ColorDepth::new(device, "refraction", fw, fh, offscreen),
            main_depth_view: main_depth.create_view(&Default::default()),
            main_color_view: main_color.map(|t| t.create_view(&Default::default())),
        }
    }

    pub fn matches(&self, output_size: (u32, u32), reflection_scale: f32, refraction_scale: f32) -> bool {
        self.output_size == output_size
            && self.reflection_scale == reflection_scale
            && self.refraction_scale == refraction_scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_sizes_stay_usable() {
        assert_eq!(scaled_size((1280, 720), 0.5, 8192), (640, 360));
        assert_eq!(scaled_size((1, 1), 0.05, 8192), (1, 1));
        assert_eq!(scaled_size((8000, 10), 2.0, 8192), (8192, 20));
    }
}
