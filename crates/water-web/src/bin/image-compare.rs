//! `image-compare A.png B.png [--diff OUT.png]`: how far two frames of the
//! same size are apart, as one JSON line (for web/test_browser.py, which
//! compares the browser's frame with `water-viewer render`'s):
//!
//! - `mad_rgb`: mean absolute difference per channel (0..255), `mad` their mean;
//! - `over_16`, `over_48`: share of pixels whose largest channel difference exceeds 16 or 48;
//! - `flip_mean`: NVIDIA FLIP's mean error (0..1; what the reference images are held to);
//! - for each image, `distinct` colours and the `dominant` colour's share (a blank canvas has few).
//!
//! `image-compare --stats A.png` prints only A's `distinct`, `dominant` and
//! `red` (the share of strongly red pixels).
//! `--diff` writes FLIP's error map (magma colours).

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    if let Err(e) = compare::run(std::env::args().skip(1).collect()) {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
mod compare {
    use std::collections::HashMap;

    fn load(path: &str) -> Result<image::RgbImage, String> {
        Ok(image::open(path).map_err(|e| format!("{path}: {e}"))?.to_rgb8())
    }

    fn colours(img: &image::RgbImage) -> serde_json::Value {
        let mut counts: HashMap<[u8; 3], u32> = HashMap::new();
        for p in img.pixels() {
            *counts.entry(p.0).or_default() += 1;
        }
        let top = counts.values().copied().max().unwrap_or(0);
        let total = (img.width() * img.height()).max(1);
        serde_json::json!({ "distinct": counts.len(), "dominant": f64::from(top) / f64::from(total) })
    }

    pub fn run(args: Vec<String>) -> Result<(), String> {
        let usage = "usage: image-compare A.png B.png [--diff OUT.png] | image-compare --stats A.png";
        if args.first().map(String::as_str) == Some("--stats") {
            let a = load(args.get(1).ok_or(usage)?)?;
            let mut line = colours(&a);
            let red = a.pixels().filter(|p| p[0] > 150 && p[1] < 80 && p[2] < 80).count();
            line["red"] = serde_json::json!(red as f64 / f64::from((a.width() * a.height()).max(1)));
            println!("{line}");
            return Ok(());
        }
        let (Some(pa), Some(pb)) = (args.first(), args.get(1)) else {
            return Err(usage.into());
        };
        let diff_out = match args.get(2).map(String::as_str) {
            Some("--diff") => Some(args.get(3).ok_or(usage)?.clone()),
            None => None,
            Some(other) => return Err(format!("unknown argument `{other}`; {usage}")),
        };
        let (a, b) = (load(pa)?, load(pb)?);
        if a.dimensions() != b.dimensions() {
            return Err(format!(
                "{pa} is {}x{}, {pb} is {}x{}",
                a.width(),
                a.height(),
                b.width(),
                b.height()
            ));
        }
        let (w, h) = a.dimensions();
        let mut sums = [0u64; 3];
        let (mut over_16, mut over_48) = (0u64, 0u64);
        for (pa, pb) in a.pixels().zip(b.pixels()) {
            let d: Vec<u8> = (0..3).map(|c| pa[c].abs_diff(pb[c])).collect();
            for c in 0..3 {
                sums[c] += u64::from(d[c]);
            }
            let worst = d.iter().copied().max().unwrap_or(0);
            over_16 += u64::from(worst > 16);
            over_48 += u64::from(worst > 48);
        }
        let n = f64::from(w) * f64::from(h);
        let mad_rgb: Vec<f64> = sums.iter().map(|&s| s as f64 / n).collect();
        let fa = nv_flip::FlipImageRgb8::with_data(w, h, a.as_raw());
        let fb = nv_flip::FlipImageRgb8::with_data(w, h, b.as_raw());
        let error = nv_flip::flip(fa, fb, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
        let flip_mean = nv_flip::FlipPool::from_image(&error).mean();
        if let Some(out) = diff_out {
            let map = error.apply_color_lut(&nv_flip::magma_lut());
            image::RgbImage::from_raw(w, h, map.to_vec())
                .ok_or("FLIP map of the wrong size")?
                .save(&out)
                .map_err(|e| format!("{out}: {e}"))?;
        }
        let line = serde_json::json!({
            "width": w,
            "height": h,
            "mad_rgb": mad_rgb,
            "mad": mad_rgb.iter().sum::<f64>() / 3.0,
            "over_16": over_16 as f64 / n,
            "over_48": over_48 as f64 / n,
            "flip_mean": flip_mean,
            "a": colours(&a),
            "b": colours(&b),
        });
        println!("{line}");
        Ok(())
    }
}
