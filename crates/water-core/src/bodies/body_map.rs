//! A body's outline and flow as a texture over its rectangle, made once per
//! body: RG the water's velocity (m/s, x and z), A the coverage (0.5 on the
//! outline, from the signed distance, so a bilinear lookup puts the edge
//! where it is between texels). The water shader cuts the surface to it and
//! moves the ripples along the flow.

use crate::bodies::shape::{OutlineSampler, WaterBody, WaterShape};
use glam::Vec2;

/// Most texels along a body map's longer side.
const MAX_TEXELS: u32 = 1024;

/// A body's map on the CPU.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyMap {
    /// `[min x, min z, max x, max z]`: the rectangle the map covers (the
    /// body's bounds and two texels more), which is also the water's extent.
    pub extent: [f32; 4],
    /// Texels across (x) and down (z).
    pub size: (u32, u32),
    /// Row by row from min z, each texel `[flow x, flow z, 0, coverage]`.
    pub texels: Vec<[f32; 4]>,
}

impl BodyMap {
    /// Rasterises `body`'s outline and flow (`None` for a rectangle or open
    /// water, which need none).
    pub fn new(body: &WaterBody) -> Option<Self> {
        if !body.is_masked() {
            return None;
        }
        let (extent, w, h) = layout(body)?;
        let sampler = OutlineSampler::new(body);
        let step = Vec2::new((extent[2] - extent[0]) / w as f32, (extent[3] - extent[1]) / h as f32);
        let mut texels = Vec::with_capacity((w * h) as usize);
        for j in 0..h {
            for i in 0..w {
                let p = Vec2::new(extent[0], extent[1]) + (Vec2::new(i as f32, j as f32) + 0.5) * step;
                let d = sampler.signed_distance(p);
                let coverage = (0.5 + d / step.max_element()).clamp(0.0, 1.0);
                let flow = if coverage > 0.0 { sampler.flow(p) } else { Vec2::ZERO };
                texels.push([flow.x, flow.y, 0.0, coverage]);
            }
        }
        Some(Self {
            extent,
            size: (w, h),
            texels,
        })
    }

    /// The same with the flow of a flow-map image instead of the river's (as
    /// three.js `Water2`'s `flowMap`): laid over the body's bounds seen from
    /// above (image right = +x, image down = +z), each texel's R and G the
    /// flow along +x and -z (up the image), 0.5 still, 0 and 1 `speed` m/s
    /// backwards and forwards. Open water has no bounds to lay it over.
    pub fn with_flow_image(body: &WaterBody, image: &image::RgbaImage, speed: f32) -> Result<Self, String> {
        let bounds = body
            .bounds()
            .ok_or_else(|| "open water (`horizon`) has no rectangle to lay a flow map over".to_string())?;
        if !(speed.is_finite() && (0.0..=100.0).contains(&speed)) {
            return Err(format!("flow speed {speed} is out of range 0..=100 m/s"));
        }
        if image.width() == 0 || image.height() == 0 {
            return Err("the flow map is empty".into());
        }
        let mut map = match (&body.shape, Self::new(body)) {
            (_, Some(map)) => map,
            // A rectangle: its own extent, all of it water.
            (WaterShape::Rect(r), None) => {
                let (w, h) = (image.width().clamp(2, MAX_TEXELS), image.height().clamp(2, MAX_TEXELS));
                Self {
                    extent: *r,
                    size: (w, h),
                    texels: vec![[0.0, 0.0, 0.0, 1.0]; (w * h) as usize],
                }
            }
            _ => return Err("has no outline to cut".into()),
        };
        let (w, h) = map.size;
        let e = map.extent;
        let lo = Vec2::new(bounds[0], bounds[1]);
        let size = Vec2::new(bounds[2] - bounds[0], bounds[3] - bounds[1]);
        for j in 0..h {
            for i in 0..w {
                let p = Vec2::new(
                    e[0] + (i as f32 + 0.5) / w as f32 * (e[2] - e[0]),
                    e[1] + (j as f32 + 0.5) / h as f32 * (e[3] - e[1]),
                );
                let uv = ((p - lo) / size).clamp(Vec2::ZERO, Vec2::ONE);
                let [r, g] = bilinear_rg(image, uv);
                let t = &mut map.texels[(j * w + i) as usize];
                let flow = Vec2::new(r * 2.0 - 1.0, -(g * 2.0 - 1.0)) * speed;
                if t[3] > 0.0 {
                    t[0] = flow.x;
                    t[1] = flow.y;
                }
            }
        }
        Ok(map)
    }

    /// The rectangle the water of `body` is drawn over: its map's (its
    /// bounds and two texels), a rectangle's own, `None` for open water.
    pub fn extent_of(body: &WaterBody) -> Option<[f32; 4]> {
        match body.shape {
            WaterShape::Rect(r) => Some(r),
            _ => layout(body).map(|l| l.0),
        }
    }

    /// The texture (`gpu::maps::BODY_MAP_FORMAT`) and its view.
    pub(crate) fn upload(&self, device: &wgpu::Device, queue: &wgpu::Queue, label: &str) -> wgpu::TextureView {
        crate::gpu::maps::upload_body_map(device, queue, label, self.size, &self.texels)
    }
}

/// An image's red and green (0..1) at `uv` (0..1 across and down), bilinear.
fn bilinear_rg(image: &image::RgbaImage, uv: Vec2) -> [f32; 2] {
    let (w, h) = (image.width() as f32, image.height() as f32);
    let x = (uv.x * w - 0.5).clamp(0.0, w - 1.0);
    let y = (uv.y * h - 0.5).clamp(0.0, h - 1.0);
    let (x0, y0) = (x.floor() as u32, y.floor() as u32);
    let (x1, y1) = ((x0 + 1).min(image.width() - 1), (y0 + 1).min(image.height() - 1));
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let at = |x, y, c: usize| f32::from(image.get_pixel(x, y)[c]) / 255.0;
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    [0, 1].map(|c| {
        lerp(
            lerp(at(x0, y0, c), at(x1, y0, c), fx),
            lerp(at(x0, y1, c), at(x1, y1, c), fx),
            fy,
        )
    })
}

/// The map's extent and texels across and down.
fn layout(body: &WaterBody) -> Option<([f32; 4], u32, u32)> {
    let b = body.bounds()?;
    let long = (b[2] - b[0]).max(b[3] - b[1]);
    // Fine enough that the narrowest reach of a river is 8 texels wide.
    let narrowest = match &body.shape {
        WaterShape::River(p) => p.iter().map(|p| p.width).fold(f32::MAX, f32::min),
        _ => long,
    };
    let texel = (long / MAX_TEXELS as f32).max((narrowest / 8.0).min(long / 256.0));
    let margin = 2.0 * texel;
    let extent = [b[0] - margin, b[1] - margin, b[2] + margin, b[3] + margin];
    let w = (((extent[2] - extent[0]) / texel).ceil() as u32).clamp(2, MAX_TEXELS + 4);
    let h = (((extent[3] - extent[1]) / texel).ceil() as u32).clamp(2, MAX_TEXELS + 4);
    Some((extent, w, h))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{WaterShape, bodies::RiverPoint};

    #[test]
    fn a_circles_map_covers_its_disc() {
        let body = WaterBody::new(
            "pond",
            0.0,
            WaterShape::Circle {
                center: [0.0, 0.0],
                radius: 10.0,
            },
        );
        let map = BodyMap::new(&body).unwrap();
        let (w, h) = map.size;
        assert!(map.extent[0] < -10.0 && map.extent[2] > 10.0);
        let at = |i: u32, j: u32| map.texels[(j * w + i) as usize];
        assert_eq!(at(w / 2, h / 2)[3], 1.0);
        assert_eq!(at(0, 0)[3], 0.0);
        let inside = map.texels.iter().map(|t| t[3]).sum::<f32>();
        let texel_area = (map.extent[2] - map.extent[0]) * (map.extent[3] - map.extent[1]) / (w * h) as f32;
        let area = inside * texel_area;
        assert!((area / (std::f32::consts::PI * 100.0) - 1.0).abs() < 0.01, "{area}");
        assert!(BodyMap::new(&WaterBody::new("r", 0.0, WaterShape::Rect([0.0, 0.0, 1.0, 1.0]))).is_none());
    }

    #[test]
    fn a_rivers_map_holds_its_flow_and_is_fine_enough_for_its_width() {
        let p = |x: f32, z: f32| RiverPoint {
            position: [x, z],
            width: 2.0,
            speed: 1.5,
        };
        let body = WaterBody::new("creek", 0.0, WaterShape::River(vec![p(0.0, 0.0), p(200.0, 0.0)]));
        let map = BodyMap::new(&body).unwrap();
        let texel = (map.extent[2] - map.extent[0]) / map.size.0 as f32;
        assert!(texel <= 0.25 + 1e-4, "{texel}");
        let (w, h) = map.size;
        let mid = map.texels[((h / 2) * w + w / 2) as usize];
        assert!(
            (mid[0] - 1.5).abs() < 0.01 && mid[1].abs() < 1e-3 && mid[3] == 1.0,
            "{mid:?}"
        );
    }
}
