//! The egui window driven by egui_kittest on a real wgpu device (lavapipe).

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use water_core::{DebugView, WaterParams};
use water_viewer::app::{ViewerOptions, WaterApp};

const SIZE: [f32; 2] = [720.0, 400.0];

/// A harness on the software adapter, or `None` (with a reason) where there
/// is no adapter at all; a failure when `CI` is set.
fn harness() -> Option<Harness<'static, WaterApp>> {
    if let Err(e) = water_core::headless::GpuContext::new(&water_core::headless::HeadlessOptions::default()) {
        assert!(std::env::var_os("CI").is_none(), "CI is set but no GPU adapter: {e}");
        eprintln!("skipping window test: {e}");
        return None;
    }
    let mut h = Harness::builder()
        .with_size(SIZE)
        .with_pixels_per_point(1.0)
        .wgpu_setup(water_viewer::window::wgpu_setup(true))
        .build_eframe(|cc| WaterApp::new(cc, ViewerOptions::default()));
    h.state_mut().playing = false;
    h.run_steps(3);
    Some(h)
}

/// The right part of the 3D view (the side panel, at most 480 px wide, stays left of it).
fn view_pixels(h: &mut Harness<'static, WaterApp>) -> image::RgbaImage {
    h.run_steps(2);
    let img = h.render().expect("render");
    let x0 = img.width() - 240;
    image::imageops::crop_imm(&img, x0, 0, img.width() - x0, img.height()).to_image()
}

/// Scrolls the side panel to a control and clicks it, like a person would.
fn press(h: &mut Harness<'static, WaterApp>, role: Option<Role>, label: &str) {
    match role {
        Some(r) => h.get_by_role_and_label(r, label).scroll_to_me(),
        None => h.get_by_label(label).scroll_to_me(),
    }
    h.run();
    match role {
        Some(r) => h.get_by_role_and_label(r, label).click(),
        None => h.get_by_label(label).click(),
    }
    h.run();
}

fn mean_diff(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let total: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(&x, &y)| x.abs_diff(y) as u64)
        .sum();
    total as f64 / a.as_raw().len() as f64
}

#[test]
fn starts_on_the_builtin_scene_and_draws_it() {
    let Some(mut h) = harness() else { return };
    h.get_by_label("Scene: built-in terrain");
    let view = view_pixels(&mut h);
    assert!(h.state().status().frames > 0, "the 3D view rendered");
    assert!(h.state().status().error.is_none(), "{:?}", h.state().status().error);
    // Sky at the top, water below: a real picture, not a clear colour.
    let top = view.get_pixel(view.width() / 2, 5);
    let bottom = view.get_pixel(view.width() / 2, view.height() - 5);
    assert!(top[2] > 150 && top[2] > top[0], "sky: {top:?}");
    assert_ne!(top, bottom);
}

#[test]
fn every_parameter_has_a_control_found_by_its_label() {
    let Some(h) = harness() else { return };
    for label in [
        "Water height",
        "Tint strength",
        "Haze density",
        "Distortion strength",
        "Wave speed",
        "DU/DV tiling",
        "Normal flatness",
        "Fresnel power",
        "Specular strength",
        "Specular shininess",
        "Sun azimuth",
        "Sun elevation",
        "Reflection scale",
        "Refraction scale",
        "Clip offset",
        "Speed",
        "Shore softness",
        "Absorption red",
        "Absorption green",
        "Absorption blue",
        "Caustic strength",
        "Underwater fog",
        "Wave amplitude",
        "Wave length",
        "Wave steepness",
        "Normal map strength",
        "Edge fade",
    ] {
        h.get_by_role_and_label(Role::Slider, label);
    }
    for label in [
        "Clip mode",
        "Offscreen detail",
        "View",
        "Fresnel model",
        "Specular model",
    ] {
        h.get_by_role_and_label(Role::ComboBox, label);
    }
    for label in [
        "Water tint",
        "Sun colour",
        "Deep colour",
        "Foreground rejection",
        "Paper's look",
        "Reset to defaults",
        "Load scene",
        "Save preset",
        "Load preset",
        "Screenshot",
        "Reset camera",
    ] {
        h.get_by_label(label);
    }
    // The clip-mode choice says what auto picked on this adapter.
    let shown = h
        .get_by_role_and_label(Role::ComboBox, "Clip mode")
        .value()
        .unwrap_or_default();
    assert!(shown == "auto (hardware)" || shown == "auto (discard)", "{shown}");
}

fn nudge(h: &mut Harness<'static, WaterApp>, label: &str, presses: usize) {
    h.get_by_role_and_label(Role::Slider, label).scroll_to_me();
    h.run();
    h.get_by_role_and_label(Role::Slider, label).focus();
    h.run();
    for _ in 0..presses {
        h.key_press(egui::Key::ArrowRight);
        h.run();
    }
}

#[test]
fn moving_a_slider_changes_the_rendered_view() {
    let Some(mut h) = harness() else { return };
    let before = view_pixels(&mut h);
    let r0 = h.state().params.fresnel_power;
    nudge(&mut h, "Fresnel power", 30);
    assert!(h.state().params.fresnel_power > r0, "the slider moved");
    let after = view_pixels(&mut h);
    assert!(mean_diff(&before, &after) > 0.5, "Fresnel power changes the picture");

    let h0 = h.state().params.water_height;
    nudge(&mut h, "Water height", 20);
    assert!(h.state().params.water_height > h0);
    let higher = view_pixels(&mut h);
    assert!(mean_diff(&after, &higher) > 0.5, "water height changes the picture");
}

#[test]
fn switching_the_debug_view_changes_the_picture() {
    let Some(mut h) = harness() else { return };
    let final_view = view_pixels(&mut h);
    press(&mut h, Some(Role::ComboBox), "View");
    h.get_by_label("reflection").click();
    h.run();
    assert_eq!(h.state().view, DebugView::Reflection);
    let reflection = view_pixels(&mut h);
    assert!(mean_diff(&final_view, &reflection) > 5.0);
}

#[test]
fn a_bad_obj_shows_an_error_and_keeps_the_scene() {
    let Some(mut h) = harness() else { return };
    let before = view_pixels(&mut h);
    let bad = std::env::temp_dir().join(format!("water-bad-{}.obj", std::process::id()));
    std::fs::write(&bad, "v 1 2\nf 1 2 3\n").unwrap();
    h.get_by_label("Scene path").scroll_to_me();
    h.run();
    h.get_by_label("Scene path").focus();
    h.run();
    h.get_by_label("Scene path").type_text(&bad.display().to_string());
    h.run();
    assert_eq!(h.state().scene_path, bad.display().to_string());
    press(&mut h, None, "Load scene");
    let err = h.state().scene_error.clone().expect("an error is shown");
    assert!(err.contains(&bad.display().to_string()), "{err}");
    h.get_by_label_contains("error: ");
    h.get_by_label("Scene: built-in terrain");
    let after = view_pixels(&mut h);
    assert!(mean_diff(&before, &after) < 0.01, "the current scene stays");
    std::fs::remove_file(&bad).ok();
}

#[test]
fn saving_then_loading_a_preset_gives_the_same_parameters() {
    let Some(mut h) = harness() else { return };
    let path = std::env::temp_dir().join(format!("water-preset-{}.json", std::process::id()));
    let tuned = WaterParams {
        fresnel_power: 3.25,
        distortion_strength: 0.05,
        sun_color: [0.9, 0.5, 0.2],
        ..h.state().params
    };
    h.state_mut().params = tuned;
    h.state_mut().preset_path = path.display().to_string();
    h.run();
    press(&mut h, None, "Save preset");
    press(&mut h, None, "Reset to defaults");
    assert_ne!(h.state().params, tuned);
    press(&mut h, None, "Load preset");
    assert_eq!(h.state().params, tuned);
    // The preset is the format `render --params` reads.
    let (from_file, _) = WaterParams::load(&path).unwrap();
    assert_eq!(from_file, tuned);
    std::fs::remove_file(&path).ok();
}

#[test]
fn default_window_matches_its_snapshot() {
    let Some(mut h) = harness() else { return };
    h.run_steps(2);
    h.snapshot_options(
        "default_window",
        &egui_kittest::SnapshotOptions::new()
            .threshold(2.0)
            .max_failed_pixels(2000),
    );
}

/// A click on the lake pushes the water: half a second later the view
/// around the click differs from the same moment without the click, and
/// far from it (the sky) it does not.
#[test]
fn clicking_the_water_makes_ripples_around_the_click() {
    let (Some(mut clicked), Some(mut calm)) = (harness(), harness()) else {
        return;
    };
    // Low in the 3D view: the lake in front of the camera.
    let at = egui::pos2(SIZE[0] - 120.0, SIZE[1] * 0.82);
    clicked.hover_at(at);
    clicked.drag_at(at);
    clicked.run_steps(2);
    clicked.drop_at(at);
    clicked.run_steps(2);
    view_pixels(&mut clicked);
    assert_eq!(clicked.state().status().pushes, 1, "the click pushed the water once");
    for h in [&mut clicked, &mut calm] {
        h.state_mut().time += 0.5;
        h.run_steps(3);
    }
    assert!(clicked.state().status().sim_steps > 0 || clicked.state().status().pushes == 1);
    let (a, b) = (view_pixels(&mut clicked), view_pixels(&mut calm));
    let region =
        |img: &image::RgbaImage, y0: u32, y1: u32| image::imageops::crop_imm(img, 40, y0, 160, y1 - y0).to_image();
    let (y, h) = ((SIZE[1] * 0.82) as u32, img_height(&a));
    let near = mean_diff(
        &region(&a, y - 40, (y + 40).min(h)),
        &region(&b, y - 40, (y + 40).min(h)),
    );
    let sky = mean_diff(&region(&a, 0, 30), &region(&b, 0, 30));
    println!("around the click: {near:.3}, in the sky: {sky:.3}");
    assert!(near > 1.0 && sky < near / 10.0, "near {near}, sky {sky}");
}

fn img_height(img: &image::RgbaImage) -> u32 {
    img.height()
}

/// The bodies panel: "Add pond" adds a body at the orbit's target and the
/// view shows it; its own look changes the picture; "Remove body" goes back
/// to the frame's own water.
#[test]
fn bodies_are_added_drawn_and_removed_from_the_panel() {
    let Some(mut h) = harness() else { return };
    let before = view_pixels(&mut h);
    press(&mut h, None, "Bodies of water");
    press(&mut h, Some(Role::Button), "Add pond");
    let added = view_pixels(&mut h);
    // The lake there was is kept as a body, and the pond added at its level.
    assert_eq!(h.state().bodies.len(), 2, "Add pond added no body");
    let status = h.state().status();
    let stats = status
        .bodies
        .unwrap_or_else(|| panic!("the renderer drew no bodies: {:?}", status.error));
    assert_eq!(stats.bodies, vec![water_core::stats::BodyDraw::Passes; 2], "{stats:?}");
    assert_eq!(
        stats.offscreen_pairs, 1,
        "a pond at the lake's level has passes of its own"
    );
    assert!(
        mean_diff(&added, &before) < 0.5,
        "the lake as a body is not the lake it was"
    );
    // The pond raised above the lake, in a strong red of its own.
    {
        let app = h.state_mut();
        let level = app.params.water_height + 2.0;
        let mut bodies = app.bodies.clone();
        bodies[1].level = level;
        bodies[1].look = Some(WaterParams {
            water_tint: [1.0, 0.0, 0.0],
            tint_strength: 0.9,
            ..app.params
        });
        app.set_bodies(bodies);
    }
    let red = view_pixels(&mut h);
    red.save(std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("window-red-pond.png"))
        .unwrap();
    let reddish = |img: &image::RgbaImage| {
        img.pixels()
            .filter(|p| u32::from(p[0]) > u32::from(p[1]) + 40 && u32::from(p[0]) > u32::from(p[2]) + 40)
            .count()
    };
    assert!(
        reddish(&red) > 50 && reddish(&before) == 0,
        "red: {} / {}",
        reddish(&red),
        reddish(&before)
    );
    // Occlusion culling on: both bodies are in sight, so both keep their
    // passes once the queries answer, and the picture stays.
    press(&mut h, None, "Skip bodies hidden behind the scene");
    assert!(h.state().occlusion_culling);
    for _ in 0..3 {
        view_pixels(&mut h);
    }
    let culled = view_pixels(&mut h);
    let stats = h.state().status().bodies.expect("bodies drawn");
    assert_eq!(stats.bodies, vec![water_core::stats::BodyDraw::Passes; 2], "{stats:?}");
    assert!(mean_diff(&culled, &red) < 0.5, "culling changed a frame in full view");
    // Remove the pond (selected), then the lake: the frame's own water again.
    press(&mut h, Some(Role::Button), "Remove body");
    press(&mut h, Some(Role::Button), "Remove body");
    let after = view_pixels(&mut h);
    assert!(h.state().bodies.is_empty());
    assert!(h.state().status().bodies.is_none());
    assert!(mean_diff(&after, &before) < 0.5, "not back to the frame's own water");
}

/// With "Drag the points in the 3D view" on, dragging a pond's centre in the
/// 3D view moves the pond there (and neither orbits the camera nor pushes).
#[test]
fn a_ponds_centre_is_dragged_in_the_3d_view() {
    let Some(mut h) = harness() else { return };
    press(&mut h, None, "Bodies of water");
    press(&mut h, Some(Role::Button), "Add pond");
    press(&mut h, None, "Drag the points in the 3D view");
    view_pixels(&mut h);
    let before = h.state().bodies[1].clone();
    let orbit = h.state().orbit;
    let handles = h.state().handle_positions();
    assert_eq!(handles.len(), 1, "a circle has one point: its centre");
    let from = handles[0];
    let to = from + egui::vec2(-30.0, 20.0);
    h.hover_at(from);
    h.drag_at(from);
    h.run_steps(2);
    for k in 1..=5 {
        h.hover_at(from + (to - from) * (k as f32 / 5.0));
        h.run_steps(1);
    }
    h.drop_at(to);
    h.run_steps(2);
    view_pixels(&mut h);
    let after = &h.state().bodies[1];
    let (water_core::WaterShape::Circle { center: c0, .. }, water_core::WaterShape::Circle { center: c1, .. }) =
        (&before.shape, &after.shape)
    else {
        panic!("the pond is not a circle: {:?}", after.shape)
    };
    assert_ne!(c0, c1, "the drag did not move the pond");
    // The handle is now where the drag ended.
    let now = h.state().handle_positions()[0];
    assert!(
        now.distance(to) < 2.0,
        "the pond's centre is at {now:?}, the drag ended at {to:?}"
    );
    assert_eq!(h.state().orbit, orbit, "the drag orbited the camera");
    assert_eq!(h.state().status().pushes, 0, "the drag pushed the water");
}

/// With "Clicks drop crates" on, a click on the lake drops a crate there
/// (not a push): it floats, is drawn, and its wake rings the water;
/// "Remove crates" takes it away.
#[test]
fn a_click_drops_a_crate_that_floats_and_rings_the_water() {
    let Some(mut h) = harness() else { return };
    let before = view_pixels(&mut h);
    press(&mut h, None, "Floating crates");
    press(&mut h, None, "Clicks drop crates");
    assert!(h.state().drop_crates);
    h.state_mut().crate_size = 3.0;
    let at = egui::pos2(SIZE[0] - 120.0, SIZE[1] * 0.82);
    h.hover_at(at);
    h.drag_at(at);
    h.run_steps(2);
    h.drop_at(at);
    h.run_steps(2);
    assert_eq!(h.state().crates.len(), 1, "the click dropped no crate");
    assert_eq!(h.state().status().pushes, 0, "the click pushed the water too");
    h.state_mut().time += 1.0;
    let after = view_pixels(&mut h);
    let status = h.state().status();
    assert_eq!(status.crates, 1);
    assert!(status.pushes > 0, "the crate's wake pushed nothing");
    after
        .save(std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("window-crate.png"))
        .unwrap();
    // The crate's brown where it floats.
    let brown = |img: &image::RgbaImage| {
        img.pixels()
            .filter(|p| {
                let [r, g, b] = [p[0], p[1], p[2]].map(i32::from);
                r > b + 30 && g > b + 10 && r > 60
            })
            .count()
    };
    assert!(
        brown(&after) > 30 && brown(&before) < 5,
        "{} / {}",
        brown(&after),
        brown(&before)
    );
    press(&mut h, Some(Role::Button), "Remove crates");
    view_pixels(&mut h);
    assert_eq!(h.state().status().crates, 0);
}

/// "The model floats": the scene as a whole rides the water (here the
/// built-in terrain on waves), drawn where its floater is; off again, it
/// stands where it stood.
#[test]
fn the_model_floats_when_asked_and_stands_again() {
    let Some(mut h) = harness() else { return };
    h.state_mut().params.wave_amplitude = 0.6;
    h.state_mut().time += 3.0;
    press(&mut h, None, "Floating crates");
    // The same moment standing, floating, and standing again.
    let standing = view_pixels(&mut h);
    press(&mut h, None, "The model floats");
    assert!(h.state().float_model);
    let floating = view_pixels(&mut h);
    assert!(h.state().status().error.is_none(), "{:?}", h.state().status().error);
    press(&mut h, None, "The model floats");
    let again = view_pixels(&mut h);
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    floating.save(dir.join("window-model-floats.png")).unwrap();
    standing.save(dir.join("window-model-stands.png")).unwrap();
    again.save(dir.join("window-model-stands-again.png")).unwrap();
    let (moved, back) = (mean_diff(&floating, &standing), mean_diff(&again, &standing));
    println!("floating differs by {moved:.2}, standing again by {back:.2}");
    // (The terrain is a large, slow floater: it heaves and tilts a little.)
    assert!(moved > 0.3, "the model did not move: {moved}");
    assert!(back < 0.05, "it does not stand where it stood: {back}");
}
