//! Materials: base colour factors, textures with their samplers, `KHR_texture_transform`.

use super::Loader;
use crate::gpu::maps::decode_image;
use crate::mesh::scene::{Material, WrapMode};
use glam::Vec3;
use gltf::json;
use json::validation::Checked;
use std::borrow::Cow;

/// A material's inputs that go into vertices.
#[derive(Clone, Copy, Debug)]
pub(super) struct MaterialInputs {
    /// Linear RGB base colour factor.
    pub(super) factor: Vec3,
    /// Which `TEXCOORD_n` the base colour texture reads.
    pub(super) tex_coord: u32,
    /// The base colour texture's `KHR_texture_transform` as a 2x3 matrix,
    /// rows `[a, b, c]` with `u' = a u + b v + c` (offset, rotation, scale).
    pub(super) uv_transform: Option<[[f32; 3]; 2]>,
}

/// `KHR_texture_transform`'s `T * R * S` on UV coordinates as a 2x3 matrix;
/// `None` where a value is not finite.
fn uv_transform(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> Option<[[f32; 3]; 2]> {
    if !(offset.iter().chain(&scale).all(|v| v.is_finite()) && rotation.is_finite()) {
        return None;
    }
    let (sin, cos) = rotation.sin_cos();
    Some([
        [cos * scale[0], sin * scale[1], offset[0]],
        [-sin * scale[0], cos * scale[1], offset[1]],
    ])
}

impl Loader<'_> {
    /// The base colour texture of a material as an image and wrap modes;
    /// the error is a message for a warning.
    fn texture(&mut self, texture: usize) -> Result<(image::RgbaImage, [WrapMode; 2]), String> {
        let root = self.root;
        let Some(tex) = root.textures.get(texture) else {
            return Err(format!("texture {texture} does not exist"));
        };
        let mut wrap = [WrapMode::Repeat; 2];
        if let Some(s) = tex.sampler {
            let Some(sampler) = root.samplers.get(s.value()) else {
                return Err(format!("sampler {} does not exist", s.value()));
            };
            for (w, mode) in wrap.iter_mut().zip([sampler.wrap_s, sampler.wrap_t]) {
                *w = match mode {
                    Checked::Valid(json::texture::WrappingMode::ClampToEdge) => WrapMode::ClampToEdge,
                    Checked::Valid(json::texture::WrappingMode::MirroredRepeat) => WrapMode::MirrorRepeat,
                    _ => WrapMode::Repeat,
                };
            }
        }
        let source = tex.source.value();
        if !self.images.contains_key(&source) {
            let decoded = self.decode(source);
            self.images.insert(source, decoded);
        }
        match &self.images[&source] {
            Ok(img) => Ok((img.clone(), wrap)),
            Err(e) => Err(e.clone()),
        }
    }

    fn decode(&mut self, index: usize) -> Result<image::RgbaImage, String> {
        let Some(image) = self.root.images.get(index) else {
            return Err(format!("image {index} does not exist"));
        };
        let what = format!("image {index}");
        let (bytes, shown): (Cow<[u8]>, String) = match (&image.uri, image.buffer_view) {
            (Some(uri), _) => {
                let (bytes, shown) = self.resolve_uri(uri, &what).map_err(|e| {
                    let e = e.to_string();
                    e.strip_prefix(&format!("{}: ", self.shown)).unwrap_or(&e).to_string()
                })?;
                (Cow::Owned(bytes), shown)
            }
            (None, Some(view)) => {
                let r = self.view_range(view.value(), &what).map_err(|e| {
                    let e = e.to_string();
                    e.strip_prefix(&format!("{}: ", self.shown)).unwrap_or(&e).to_string()
                })?;
                (Cow::Borrowed(self.view_bytes(&r)), format!("{} {what}", self.shown))
            }
            (None, None) => return Err(format!("{what} has neither uri nor bufferView")),
        };
        decode_image(&bytes, &shown).map_err(|e| e.to_string())
    }

    /// Our materials (0 the untextured default, glTF's `i` as `i + 1`) and
    /// what each puts into vertices.
    pub(super) fn materials(&mut self) -> (Vec<Material>, Vec<MaterialInputs>) {
        let white = MaterialInputs {
            factor: Vec3::ONE,
            tex_coord: 0,
            uv_transform: None,
        };
        let mut materials = vec![Material::default()];
        let mut inputs = vec![white];
        for (i, m) in self.root.materials.iter().enumerate() {
            let pbr = &m.pbr_metallic_roughness;
            let f = pbr.base_color_factor.0;
            let factor = Vec3::new(f[0], f[1], f[2]);
            let factor = if factor.is_finite() {
                factor.clamp(Vec3::ZERO, Vec3::ONE)
            } else {
                Vec3::ONE
            };
            let label = match &m.name {
                Some(name) => format!("material {i} (`{name}`)"),
                None => format!("material {i}"),
            };
            let mut material = Material {
                name: m.name.clone().unwrap_or_else(|| format!("material {i}")),
                ..Material::default()
            };
            let mut tex_coord = 0;
            let mut transform = None;
            if let Some(info) = &pbr.base_color_texture {
                match self.texture(info.index.value()) {
                    Ok((img, wrap)) => {
                        material.texture = Some(img);
                        material.wrap = wrap;
                        tex_coord = info.tex_coord;
                        if let Some(t) = info.extensions.as_ref().and_then(|e| e.texture_transform.as_ref()) {
                            transform = uv_transform(t.offset.0, t.rotation.0, t.scale.0);
                            if transform.is_none() {
                                self.warn(format!(
                                    "{label}: KHR_texture_transform has a value that is not finite; the texture is not transformed"
                                ));
                            }
                            tex_coord = t.tex_coord.unwrap_or(tex_coord);
                        }
                    }
                    Err(e) => self.warn(format!(
                        "{label}: base colour texture skipped, its factor alone is used: {e}"
                    )),
                }
            }
            materials.push(material);
            inputs.push(MaterialInputs {
                factor,
                tex_coord,
                uv_transform: transform,
            });
        }
        (materials, inputs)
    }
}
