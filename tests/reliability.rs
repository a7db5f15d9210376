//! Bad input gives clean errors, extremes keep the picture finite, odd
//! cameras and sizes work, and long runs stay flat.

mod common;

use common::*;
use glam::Vec3;
use std::path::Path;
use water_core::params::RANGES;
use water_core::{Camera, DebugView, WaterParams, headless::HeadlessRenderer, scene::builtin_scene, scene::load_obj};

fn dir(name: &str) -> std::path::PathBuf {
    let d = out_dir().join("reliability").join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

enum Expect {
    /// Loads (with a warning containing this, if not empty).
    Loads(&'static str),
    /// Fails with a message containing this.
    Fails(&'static str),
}

#[test]
fn obj_files_from_the_wild_load_or_fail_cleanly() {
    use Expect::*;
    let d = dir("obj");
    let cases: Vec<(&str, Vec<u8>, Expect)> = vec![
        ("empty.obj", b"".to_vec(), Fails("no triangles")),
        (
            "garbage.obj",
            vec![0x00, 0xff, 0x13, 0x37, 0xfe, 0x80, 0x81],
            Fails("not UTF-8"),
        ),
        (
            "utf16.obj",
            "v 0 0 0\n"
                .encode_utf16()
                .flat_map(|u| u.to_le_bytes())
                .fold(vec![0xff, 0xfe], |mut v, b| {
                    v.push(b);
                    v
                }),
            Fails("UTF-16"),
        ),
        (
            "truncated.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1".to_vec(),
            Fails("line 3: vertex needs 3 coordinates"),
        ),
        (
            "short-vertex.obj",
            b"v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(),
            Fails("line 1"),
        ),
        (
            "out-of-range.obj",
            format!("{TRIANGLE}f 1 2 3\nf 1 2 99\n").into_bytes(),
            Loads("line 5: face index out of range"),
        ),
        (
            "negative.obj",
            format!("{TRIANGLE}f -3 -2 -1\nf -1 -2 -9\n").into_bytes(),
            Loads("line 5: face index out of range"),
        ),
        (
            "two-vertex-face.obj",
            format!("{TRIANGLE}f 1 2 3\nf 1 2\n").into_bytes(),
            Loads("fewer than 3 vertices"),
        ),
        (
            "only-bad-faces.obj",
            format!("{TRIANGLE}f 1 2 7\n").into_bytes(),
            Fails("no triangles"),
        ),
        (
            "non-finite.obj",
            format!("{TRIANGLE}v inf 0 0\nv 1e30 5 5\nf 1 2 3\nf 1 2 4\nf 1 5 2\n").into_bytes(),
            Loads("skipped 2 degenerate or invalid triangles"),
        ),
        (
            "degenerate.obj",
            b"v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n".to_vec(),
            Fails("no triangles"),
        ),
        (
            "lines-and-points.obj",
            format!("{TRIANGLE}l 1 2\np 3\n").into_bytes(),
            Fails("no triangles"),
        ),
        (
            "missing-mtl.obj",
            format!("mtllib nowhere.mtl\nusemtl stone\n{TRIANGLE}f 1 2 3\n").into_bytes(),
            Loads("material library not loaded"),
        ),
        (
            "missing-texture.obj",
            format!("mtllib tex.mtl\nusemtl painted\n{TRIANGLE}f 1 2 3\n").into_bytes(),
            Loads("texture skipped"),
        ),
    ];
    std::fs::write(d.join("tex.mtl"), "newmtl painted\nKd 1 1 1\nmap_Kd no-such.png\n").unwrap();
    for (name, bytes, expect) in cases {
        let path = d.join(name);
        std::fs::write(&path, &bytes).unwrap();
        let result = load_obj(&path);
        match (expect, result) {
            (Loads(warning), Ok(scene)) => {
                assert!(scene.triangle_count() > 0, "{name}");
                if !warning.is_empty() {
                    assert!(
                        scene.warnings.iter().any(|w| w.contains(warning)),
                        "{name}: {:?}",
                        scene.warnings
                    );
                }
            }
            (Fails(msg), Err(e)) => {
                let e = e.to_string();
                assert!(e.contains(msg) && e.contains(name), "{name}: {e}");
                assert_eq!(e.lines().count(), 1, "{name}: one line: {e}");
            }
            (Loads(_), Err(e)) => panic!("{name} should load: {e}"),
            (Fails(_), Ok(_)) => panic!("{name} should fail"),
        }
    }
    // Not files at all.
    let e = load_obj(&d).unwrap_err().to_string();
    assert!(e.contains(&d.display().to_string()), "{e}");
    let e = load_obj(Path::new("/no/such/scene.obj")).unwrap_err().to_string();
    assert!(e.contains("/no/such/scene.obj"), "{e}");
    // A broken MTL is a warning, the mesh still loads.
    std::fs::write(d.join("broken.mtl"), "newmtl x\nKd one two three\n").unwrap();
    std::fs::write(
        d.join("broken-mtl.obj"),
        format!("mtllib broken.mtl\nusemtl x\n{TRIANGLE}f 1 2 3\n"),
    )
    .unwrap();
    let s = load_obj(&d.join("broken-mtl.obj")).unwrap();
    assert!(
        s.warnings.iter().any(|w| w.contains("material library")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn textures_of_every_kind_decode_or_fail_cleanly() {
    use water_core::scene::decode_image;
    let png = |img: image::DynamicImage| {
        let mut bytes = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
            .unwrap();
        bytes
    };
    let grey16 = png(image::DynamicImage::ImageLuma16(image::ImageBuffer::from_pixel(
        5,
        3,
        image::Luma([40000u16]),
    )));
    let img = decode_image(&grey16, "grey16.png").unwrap();
    assert_eq!(img.dimensions(), (5, 3));
    assert!(img.get_pixel(0, 0)[0].abs_diff((40000.0f32 * 255.0 / 65535.0).round() as u8) <= 1);
    let rgba = png(image::DynamicImage::ImageRgba8(image::RgbaImage::from_pixel(
        7,
        13,
        image::Rgba([1, 2, 3, 4]),
    )));
    assert_eq!(decode_image(&rgba, "npot.png").unwrap().dimensions(), (7, 13));
    let mut corrupt = rgba.clone();
    corrupt.truncate(corrupt.len() / 2);
    let e = decode_image(&corrupt, "corrupt.png").unwrap_err().to_string();
    assert!(e.starts_with("corrupt.png: "), "{e}");
    let mut jpeg = Vec::new();
    image::DynamicImage::ImageRgb8(image::RgbImage::from_pixel(9, 9, image::Rgb([200, 10, 10])))
        .write_to(&mut std::io::Cursor::new(&mut jpeg), image::ImageFormat::Jpeg)
        .unwrap();
    assert!(decode_image(&jpeg, "red.jpg").unwrap().get_pixel(4, 4)[0] > 150);
    // A decompression bomb: tiny file, huge picture.
    let bomb = png(image::DynamicImage::ImageLuma8(image::GrayImage::new(20000, 1)));
    assert!(bomb.len() < 2000);
    let e = decode_image(&bomb, "bomb.png").unwrap_err().to_string();
    assert!(e.contains("bomb.png") && e.to_lowercase().contains("limit"), "{e}");
}

#[test]
fn a_texture_larger_than_the_device_allows_is_downscaled() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let mut r = HeadlessRenderer::new(&ctx, &scene, 32, 32).unwrap();
    let max = ctx.device.limits().max_texture_dimension_2d;
    let wide = image::RgbaImage::from_pixel(max + 1, 2, image::Rgba([128, 128, 255, 255]));
    ctx.checked(|| {
        r.water.set_normal_map(&ctx.device, &ctx.queue, &wide);
        Ok(())
    })
    .unwrap();
    r.render(
        &ctx,
        &frame(scene.default_camera(55.0), WaterParams::default(), DebugView::Final),
    )
    .unwrap();
}

#[test]
fn parameter_files_fail_with_the_field_named() {
    for (json, needle) in [
        ("{", "EOF"),
        (r#"{"fresnel_power": "high"}"#, "invalid type"),
        (r#"{"specular_shinyness": 10}"#, "did you mean `specular_shininess`?"),
        (r#"{"fresnel_power": NaN}"#, "expected value"),
        (r#"{"fresnel_power": 1e9}"#, "fresnel_power"),
        (r#"{"sun_direction": [0, 0, 0]}"#, "sun_direction"),
        (r#"{"reflection_scale": 0}"#, "reflection_scale"),
        (r#"{"refraction_scale": 1e12}"#, "refraction_scale"),
        (
            r#"{"sun_direction": [1, 2]}"#,
            "expected an array of length 3 at line 1",
        ),
        // Not an object: serde would read it into the fields in order.
        (r#"[1, 2, 3]"#, "must be a JSON object"),
    ] {
        let e = WaterParams::from_json(json).unwrap_err().to_string();
        assert!(e.contains(needle), "{json}: {e}");
    }
}

#[test]
fn gpu_errors_are_values_not_panics() {
    let Some(ctx) = gpu() else { return };
    let e = ctx
        .checked(|| {
            let _ = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("too big"),
                size: ctx.device.limits().max_buffer_size + 4,
                usage: wgpu::BufferUsages::VERTEX,
                mapped_at_creation: false,
            });
            Ok(())
        })
        .unwrap_err();
    assert!(matches!(e, water_core::error::HeadlessError::Gpu(_)), "{e}");
}

/// Renders into Rgba32Float, where colour is not clamped, and checks every value.
fn assert_finite(ctx: &water_core::headless::GpuContext, r: &mut HeadlessRenderer, f: &water_core::Frame, what: &str) {
    r.render(ctx, f).unwrap_or_else(|e| panic!("{what}: {e}"));
    let px = r.read_floats(ctx).unwrap();
    let bad = px.iter().filter(|p| p.iter().any(|c| !c.is_finite())).count();
    assert_eq!(bad, 0, "{what}: {bad} pixels are NaN or infinite");
}

fn field_at(field: &str, value: f32) -> WaterParams {
    let mut json = serde_json::to_value(WaterParams::default()).unwrap();
    json[field] = match json[field] {
        serde_json::Value::Array(_) => serde_json::json!([value, value, value]),
        serde_json::Value::Number(ref n) if n.is_u64() => serde_json::json!(value as u64),
        _ => serde_json::json!(value),
    };
    serde_json::from_value(json).unwrap()
}

#[test]
fn every_parameter_at_its_limits_keeps_the_frame_finite() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    let mut r = HeadlessRenderer::with_format(&ctx, &scene, 48, 32, wgpu::TextureFormat::Rgba32Float).unwrap();
    for &(field, min, max) in RANGES {
        for value in [min, max] {
            // A zero sun direction is invalid by design; use the smallest valid one.
            let value = if field == "sun_direction" && value == 0.0 {
                0.01
            } else {
                value
            };
            let p = field_at(field, value);
            assert_finite(
                &ctx,
                &mut r,
                &frame(camera, p, DebugView::Final),
                &format!("{field} = {value}"),
            );
        }
    }
    for pick in [0usize, 1] {
        let mut json = serde_json::to_value(WaterParams::default()).unwrap();
        for &(field, min, max) in RANGES {
            let v = if pick == 0 { min } else { max };
            json[field] = match json[field] {
                serde_json::Value::Array(_) => serde_json::json!([v, v.max(0.01), v]),
                serde_json::Value::Number(ref n) if n.is_u64() => serde_json::json!(v as u64),
                _ => serde_json::json!(v),
            };
        }
        let p: WaterParams = serde_json::from_value(json).unwrap();
        p.validate().unwrap();
        for view in DebugView::ALL {
            assert_finite(
                &ctx,
                &mut r,
                &frame(camera, p, view),
                &format!("all at {}", ["min", "max"][pick]),
            );
        }
    }
}

/// Pushes at the limits `Disturbance::validate` allows keep the frame
/// finite: 100 m deep and high, a millimetre and a kilometre wide, far off
/// the grid, 4,000 in one cell in one step (2,000 m of depression summed);
/// and a kilometre-wide push on millimetre cells, a million cells past the
/// grid each way, which the push kernel once walked in full from its corner
/// (4e12 cells: on lavapipe the push never landed) and now cuts to the
/// grid's 64 x 64.
#[test]
fn pushes_at_their_limits_keep_the_frame_finite() {
    use water_core::Disturbance;
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    let mut r = HeadlessRenderer::with_format(&ctx, &scene, 48, 32, wgpu::TextureFormat::Rgba32Float).unwrap();
    let push = |x, radius, strength, t| Disturbance {
        x,
        z: -10.0,
        radius,
        strength,
        time_seconds: t,
    };
    let mut pushes = vec![
        push(0.0, 0.001, 100.0, 0.1),
        push(10.0, 1000.0, -100.0, 0.2),
        push(1.0e30, 1000.0, 100.0, 0.3),
        push(-5.0, 3.0, 100.0, 0.4),
    ];
    pushes.extend((0..4000).map(|_| push(-20.0, 2.0, 0.5, 0.5)));
    for p in &pushes {
        p.validate().unwrap();
    }
    r.water.set_disturbances(&pushes).unwrap();
    let p = WaterParams {
        sim_resolution: 512,
        ..WaterParams::default()
    };
    for t in [0.15, 0.6, 2.0] {
        for view in [DebugView::Final, DebugView::Height, DebugView::Normals] {
            let f = water_core::Frame {
                time_seconds: t,
                ..frame(camera, p, view)
            };
            assert_finite(&ctx, &mut r, &f, &format!("pushes at their limits, {t} s, {view:?}"));
        }
    }
    let state = r
        .water
        .main_renderer()
        .simulation()
        .read_state(&ctx.device, &ctx.queue)
        .unwrap();
    assert!(state.iter().all(|s| s[0].is_finite() && s[1].is_finite()));
    let deepest = state.iter().map(|s| s[0]).fold(0.0, f32::min);
    assert!(deepest < -1.0, "the pushes moved the water: {deepest}");

    let tiny = WaterParams {
        sim_resolution: 64,
        sim_area: water_core::params::SimArea::Rect([-0.032, -0.032, 0.032, 0.032]),
        ..WaterParams::default()
    };
    r.water.set_disturbances(&[push(0.0, 1000.0, 0.5, 0.0)]).unwrap();
    let f = water_core::Frame {
        time_seconds: 0.01,
        ..frame(camera, tiny, DebugView::Height)
    };
    assert_finite(&ctx, &mut r, &f, "a kilometre-wide push on millimetre cells");
    let state = r
        .water
        .main_renderer()
        .simulation()
        .read_state(&ctx.device, &ctx.queue)
        .unwrap();
    assert_eq!(state.len(), 64 * 64);
    assert!(state.iter().any(|s| s[0] != 0.0), "the push reached the grid");
}

#[test]
fn odd_cameras_render_finite_frames() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let mut r = HeadlessRenderer::with_format(&ctx, &scene, 48, 32, wgpu::TextureFormat::Rgba32Float).unwrap();
    let base = scene.default_camera(55.0);
    let waves = WaterParams {
        wave_amplitude: 0.5,
        ..WaterParams::default()
    };
    let cases = [
        (
            "below the water",
            Vec3::new(0.0, -3.0, 10.0),
            Vec3::new(0.0, 2.0, -20.0),
        ),
        ("at the water", Vec3::new(0.0, 0.0, 10.0), Vec3::new(0.0, 0.0, -20.0)),
        ("straight down", Vec3::new(0.0, 20.0, 0.0), Vec3::new(0.0, 0.0, 0.0)),
        ("straight up", Vec3::new(0.0, -2.0, 0.0), Vec3::new(0.0, 10.0, 0.0)),
        ("very near", Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 1.0, -0.001)),
        ("very far", Vec3::new(0.0, 5000.0, 90000.0), Vec3::new(0.0, 0.0, 0.0)),
    ];
    for (what, eye, target) in cases {
        let mut camera = Camera { eye, target, ..base };
        camera.fit_depth_range(&scene.bounds);
        camera.validate().unwrap();
        for p in [WaterParams::default(), waves] {
            assert_finite(&ctx, &mut r, &frame(camera, p, DebugView::Final), what);
        }
    }
}

#[test]
fn odd_output_sizes_render_and_read_back_unsheared() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let camera = scene.default_camera(55.0);
    let f = frame(camera, WaterParams::paper(), DebugView::Final);
    for (w, h) in [(1, 1), (37, 23), (2048, 8), (8, 2048)] {
        let mut r = HeadlessRenderer::new(&ctx, &scene, w, h).unwrap();
        r.render(&ctx, &f).unwrap();
        let img = r.read_image(&ctx).unwrap();
        assert_eq!(img.dimensions(), (w, h));
        // The same frame through a format with another row padding agrees.
        let mut rf = HeadlessRenderer::with_format(&ctx, &scene, w, h, wgpu::TextureFormat::Rgba32Float).unwrap();
        rf.render(&ctx, &f).unwrap();
        let floats = rf.read_floats(&ctx).unwrap();
        let encoded = encode_srgb8(&floats, w, h);
        // (A float output has float offscreen targets: where the mirror holds
        // more than 1, such as the sun's glint, the frames rightly differ.)
        let off = img
            .pixels()
            .zip(encoded.pixels())
            .filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 2))
            .count();
        let allowed = ((w * h) as usize / 50).max(1);
        assert!(
            off <= allowed,
            "{w}x{h}: RGBA8 and float readbacks differ by more than 2 at {off} pixels"
        );
    }
}
