//! The `water-viewer render` command: files, flags, exit codes.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_water-viewer"));
    c.env(
        "WGPU_ADAPTER_NAME",
        std::env::var("WGPU_ADAPTER_NAME").unwrap_or_else(|_| "llvmpipe".into()),
    );
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run water-viewer")
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("render-cli");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// True when the command could not get a GPU; a failure when `CI` is set.
fn no_gpu(out: &Output) -> bool {
    let err = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(1) && err.contains("adapter") {
        assert!(std::env::var_os("CI").is_none(), "CI is set but no GPU adapter: {err}");
        eprintln!("skipping: {err}");
        return true;
    }
    false
}

fn assert_input_error(args: &[&str], needle: &str) {
    let out = run(args);
    if no_gpu(&out) {
        return;
    }
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("warning:")).collect();
    assert_eq!(lines.len(), 1, "{args:?}: one line expected: {err}");
    assert!(
        lines[0].starts_with("error: ") && lines[0].contains(needle),
        "{args:?}: {err}"
    );
}

#[test]
fn renders_a_png_of_the_requested_size() {
    let path = tmp("small.png");
    let out = run(&[
        "render",
        "--out",
        path.to_str().unwrap(),
        "--size",
        "97x61",
        "--time",
        "2",
    ]);
    if no_gpu(&out) {
        return;
    }
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let img = image::open(&path).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (97, 61));
    // Not blank: sky at the top, water and terrain below differ.
    let top = img.get_pixel(48, 2);
    let bottom = img.get_pixel(48, 58);
    assert!(top[2] > 150, "sky is blue-white: {top:?}");
    assert_ne!(top, bottom);
}

#[test]
fn frames_prints_a_json_line() {
    let path = tmp("frames.png");
    let out = run(&[
        "render",
        "--out",
        path.to_str().unwrap(),
        "--size",
        "64x48",
        "--frames",
        "3",
        "--view",
        "fresnel",
    ]);
    if no_gpu(&out) {
        return;
    }
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(v["frames"], 3);
    assert_eq!(v["width"], 64);
    assert_eq!(v["height"], 48);
    assert_eq!(v["view"], "fresnel");
    assert!(v["median_ms"].as_f64().unwrap() > 0.0);
    assert!(v["p95_ms"].as_f64().unwrap() >= v["median_ms"].as_f64().unwrap());
    assert!(v["adapter"].as_str().unwrap().len() > 3);
}

#[test]
fn bad_input_exits_2_with_one_error_line() {
    let bad_json = tmp("bad.json");
    std::fs::write(&bad_json, "{ \"fresnel_power\": ").unwrap();
    let typo = tmp("typo.json");
    std::fs::write(&typo, "{ \"fresnel_pwr\": 2 }").unwrap();
    let range = tmp("range.json");
    std::fs::write(&range, "{ \"reflection_scale\": 0 }").unwrap();
    let garbage = tmp("garbage.obj");
    std::fs::write(&garbage, [0u8, 159, 146, 150, 1, 2, 3]).unwrap();
    let out = tmp("x.png");
    let o = out.to_str().unwrap();
    assert_input_error(&["render", "--out", o, "--size", "0x0"], "--size");
    assert_input_error(&["render", "--out", o, "--size", "wide"], "--size");
    assert_input_error(
        &["render", "--out", o, "--size", "100000x10"],
        "max_texture_dimension_2d",
    );
    assert_input_error(&["render", "--out", o, "--view", "sideways"], "--view");
    assert_input_error(&["render", "--out", o, "--eye", "1,2"], "--eye");
    assert_input_error(
        &["render", "--out", o, "--eye", "0,5,0", "--target", "0,5,0"],
        "eye and target",
    );
    assert_input_error(&["render", "--out", o, "--params", "/no/such.json"], "/no/such.json");
    assert_input_error(
        &["render", "--out", o, "--params", bad_json.to_str().unwrap()],
        "bad.json",
    );
    assert_input_error(
        &["render", "--out", o, "--params", typo.to_str().unwrap()],
        "unknown field `fresnel_pwr`",
    );
    assert_input_error(
        &["render", "--out", o, "--params", range.to_str().unwrap()],
        "reflection_scale",
    );
    assert_input_error(&["render", "--out", o, "--scene", "/no/such.obj"], "/no/such.obj");
    assert_input_error(
        &["render", "--out", o, "--scene", garbage.to_str().unwrap()],
        "garbage.obj",
    );
    assert_input_error(&["render", "--out", "/no/such/dir/x.png", "--size", "8x8"], "--out");
    assert_input_error(&["render", "--frobnicate"], "--frobnicate");
    assert_input_error(&["render", "--out", o, "--eye", "nan,1,2"], "--eye");
    assert_input_error(&["render", "--out", o, "--time", "soon"], "--time");
    assert_input_error(&["render", "--out", o, "--fov-deg", "wide"], "--fov-deg");
    assert_input_error(&["render", "--out", o, "--frames", "-3"], "--frames");
    assert_input_error(
        &["render", "--out", o, "--dudv", garbage.to_str().unwrap()],
        "garbage.obj",
    );
    assert_input_error(
        &["render", "--out", o, "--scene", tmp("").to_str().unwrap()],
        "render-cli",
    );
}

#[test]
fn a_drop_outside_the_simulated_rectangle_is_a_warning() {
    let path = tmp("drops.png");
    let out = run(&[
        "render",
        "--out",
        path.to_str().unwrap(),
        "--size",
        "32x18",
        "--time",
        "0.5",
        "--drop",
        "0,0",
        "--drop",
        "500,0,2,0.5,0",
    ]);
    if no_gpu(&out) {
        return;
    }
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning: --drop")).collect();
    // The built-in lake's rectangle is its bounds: (0, 0) is in it, x = 500 m is not.
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].contains("--drop 500,0") && warnings[0].contains("outside the simulated rectangle"),
        "{err}"
    );
}

#[test]
fn help_documents_every_flag() {
    let out = run(&["render", "--help"]);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    for flag in [
        "--out",
        "--size",
        "--scene",
        "--params",
        "--time",
        "--eye",
        "--target",
        "--fov-deg",
        "--view",
        "--frames",
        "--dudv",
        "--normal-map",
        "--water",
        "--flow-map",
    ] {
        assert!(help.contains(flag), "help lacks {flag}");
    }
}

#[test]
fn water_bodies_from_a_file_render_and_bad_ones_are_refused_by_name() {
    let bodies = tmp("bodies.json");
    std::fs::write(
        &bodies,
        r#"[{"name": "lake", "level": 0, "shape": "horizon"},
            {"name": "tarn", "level": 6, "shape": {"circle": {"center": [20, -40], "radius": 12}},
             "look": {"water_tint": [0.9, 0.1, 0.1], "tint_strength": 0.8}}]"#,
    )
    .unwrap();
    let (with, without) = (tmp("bodies.png"), tmp("no-bodies.png"));
    for (path, extra) in [(&with, vec!["--water", bodies.to_str().unwrap()]), (&without, vec![])] {
        // Looking down on the tarn from above the lake.
        let mut args = vec![
            "render",
            "--out",
            path.to_str().unwrap(),
            "--size",
            "160x90",
            "--eye",
            "-10,50,20",
            "--target",
            "20,0,-40",
        ];
        args.extend(extra);
        let out = run(&args);
        if no_gpu(&out) {
            return;
        }
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let (a, b) = (
        image::open(&with).unwrap().to_rgba8(),
        image::open(&without).unwrap().to_rgba8(),
    );
    // The tarn's red look shows somewhere, which the frame's own water never has.
    let reddish = |img: &image::RgbaImage| {
        img.pixels()
            .filter(|p| u32::from(p[0]) > u32::from(p[1]) + 40 && u32::from(p[0]) > u32::from(p[2]) + 40)
            .count()
    };
    assert!(
        reddish(&a) > 20 && reddish(&b) == 0,
        "red pixels: {} with the tarn, {} without",
        reddish(&a),
        reddish(&b)
    );

    let bad = tmp("bad-bodies.json");
    std::fs::write(
        &bad,
        r#"[{"name": "moat", "level": 0, "shape": {"polygon": [[0, 0], [4, 4], [4, 0], [0, 4]]}}]"#,
    )
    .unwrap();
    let o = tmp("x.png");
    assert_input_error(
        &["render", "--out", o.to_str().unwrap(), "--water", bad.to_str().unwrap()],
        "water body `moat`: `shape.polygon` intersects itself",
    );
    assert_input_error(
        &[
            "render",
            "--out",
            o.to_str().unwrap(),
            "--water",
            "/nonexistent/bodies.json",
        ],
        "--water /nonexistent/bodies.json: cannot read",
    );
    // A flow map over the tarn flows; one with nothing bounded to lie on is refused.
    let flow = tmp("flow.png");
    image::RgbaImage::from_pixel(4, 4, image::Rgba([255, 128, 0, 255]))
        .save(&flow)
        .unwrap();
    let flow_arg = format!("{},2.5", flow.display());
    let out = run(&[
        "render",
        "--out",
        o.to_str().unwrap(),
        "--size",
        "64x36",
        "--water",
        bodies.to_str().unwrap(),
        "--flow-map",
        &flow_arg,
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_input_error(
        &[
            "render",
            "--out",
            o.to_str().unwrap(),
            "--flow-map",
            flow.to_str().unwrap(),
        ],
        "--flow-map: needs a bounded body of water",
    );
}
