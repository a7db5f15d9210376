//! The offscreen level of detail on scenes it was not designed around: a
//! large floor with small props above and below the water, a thin pole, a
//! low-poly model, an open mesh, loaded from OBJ files as a user's would be.
//! At every `offscreen_detail` (and the same `main_detail` in the main
//! pass), every object visible at full detail stays
//! visible in the reflection and the refraction, and no pixel differs from
//! full detail by more than a stated bound once edges may move by the
//! budget (a level's error is at most that many texels, so an edge may
//! move by that much; nothing else may change).

mod common;

use common::*;
use glam::Vec3;
use image::RgbaImage;
use std::fmt::Write as _;
use water_core::scene::load_obj_bytes;
use water_core::{
    Camera, DebugView, Scene, WaterParams, headless::HeadlessRenderer, params::OffscreenDetail, scene::builtin_scene,
};

/// The objects of the scenes, told apart by colour (linear RGB in the OBJ).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Object {
    /// The 2 m box under the surface.
    RedBox,
    /// The 2 m box above it.
    GreenBox,
    /// A 20 cm pole through the water.
    YellowPole,
    /// A 32-triangle low-poly ball above the water.
    MagentaBall,
    /// A half-cylinder shell (open: no caps, one layer) lying across the waterline.
    CyanShell,
}

const OBJECTS: [Object; 5] = [
    Object::RedBox,
    Object::GreenBox,
    Object::YellowPole,
    Object::MagentaBall,
    Object::CyanShell,
];

impl Object {
    fn color(self) -> [f32; 3] {
        match self {
            Object::RedBox => [0.9, 0.02, 0.02],
            Object::GreenBox => [0.02, 0.8, 0.02],
            Object::YellowPole => [0.9, 0.8, 0.02],
            Object::MagentaBall => [0.8, 0.02, 0.8],
            Object::CyanShell => [0.02, 0.7, 0.8],
        }
    }

    /// Whether an sRGB pixel is this object's (lit, perhaps hazed).
    fn matches(self, p: [u8; 3]) -> bool {
        let [r, g, b] = p.map(i32::from);
        let high = |c: i32| c > 70;
        let low = |c: i32, of: i32| c * 2 < of;
        match self {
            Object::RedBox => high(r) && low(g, r) && low(b, r),
            Object::GreenBox => high(g) && low(r, g) && low(b, g),
            Object::YellowPole => high(r) && high(g) && low(b, r.min(g)) && (r - g).abs() * 3 < r,
            Object::MagentaBall => high(r) && high(b) && low(g, r.min(b)),
            Object::CyanShell => high(g) && high(b) && low(r, g.min(b)),
        }
    }
}

/// OBJ text with per-vertex colours (`v x y z r g b`), written as a user would.
#[derive(Default)]
struct ObjWriter {
    text: String,
    vertices: usize,
}

impl ObjWriter {
    fn vertex(&mut self, p: Vec3, c: [f32; 3]) -> usize {
        writeln!(self.text, "v {} {} {} {} {} {}", p.x, p.y, p.z, c[0], c[1], c[2]).unwrap();
        self.vertices += 1;
        self.vertices
    }

    fn face(&mut self, v: &[usize]) {
        let refs: Vec<String> = v.iter().map(|i| i.to_string()).collect();
        writeln!(self.text, "f {}", refs.join(" ")).unwrap();
    }

    fn quad(&mut self, corners: [Vec3; 4], c: [f32; 3]) {
        let v: Vec<usize> = corners.iter().map(|&p| self.vertex(p, c)).collect();
        self.face(&v);
    }

    fn cuboid(&mut self, lo: Vec3, hi: Vec3, c: [f32; 3]) {
        writeln!(self.text, "o cuboid").unwrap();
        let v: Vec<usize> = (0..8)
            .map(|k| {
                let pick = |bit: u32, l: f32, h: f32| if k >> bit & 1 == 1 { h } else { l };
                self.vertex(
                    Vec3::new(pick(0, lo.x, hi.x), pick(1, lo.y, hi.y), pick(2, lo.z, hi.z)),
                    c,
                )
            })
            .collect();
        for f in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            self.face(&f.map(|i| v[i]));
        }
    }

    /// An octahedron subdivided once and pushed onto a sphere: 32 triangles.
    fn ball(&mut self, centre: Vec3, radius: f32, c: [f32; 3]) {
        writeln!(self.text, "o ball").unwrap();
        let axes = [Vec3::X, Vec3::Y, Vec3::Z, Vec3::NEG_X, Vec3::NEG_Y, Vec3::NEG_Z];
        let faces = [
            [0, 1, 2],
            [2, 1, 3],
            [3, 1, 5],
            [5, 1, 0],
            [2, 4, 0],
            [3, 4, 2],
            [5, 4, 3],
            [0, 4, 5],
        ];
        for f in faces {
            let [a, b, d] = f.map(|i| axes[i]);
            let (ab, bd, da) = ((a + b).normalize(), (b + d).normalize(), (d + a).normalize());
            for t in [[a, ab, da], [ab, b, bd], [da, bd, d], [ab, bd, da]] {
                let v: Vec<usize> = t.iter().map(|&p| self.vertex(centre + p * radius, c)).collect();
                self.face(&v);
            }
        }
    }

    /// Half a cylinder along x (the upper half, open: no caps, no inside).
    fn shell(&mut self, centre: Vec3, radius: f32, length: f32, c: [f32; 3]) {
        writeln!(self.text, "o shell").unwrap();
        let n = 12;
        let ring = |x: f32, k: usize, w: &mut ObjWriter| {
            let a = std::f32::consts::PI * k as f32 / n as f32;
            w.vertex(centre + Vec3::new(x, a.sin() * radius, a.cos() * radius), c)
        };
        let (x0, x1) = (-length / 2.0, length / 2.0);
        for k in 0..n {
            let v = [
                ring(x0, k, self),
                ring(x1, k, self),
                ring(x1, k + 1, self),
                ring(x0, k + 1, self),
            ];
            self.face(&v);
        }
    }

    /// A `cells` x `cells` ground of `size` metres, gently rolling around `y`.
    fn ground(&mut self, size: f32, cells: usize, y: f32, relief: f32, c: [f32; 3]) {
        writeln!(self.text, "o ground").unwrap();
        let first = self.vertices + 1;
        let h = |x: f32, z: f32| y + relief * ((x * 0.11).sin() * (z * 0.07).cos() + 0.3 * (x * 0.31 + z * 0.23).sin());
        for j in 0..=cells {
            for i in 0..=cells {
                let (x, z) = (
                    -size / 2.0 + size * i as f32 / cells as f32,
                    -size / 2.0 + size * j as f32 / cells as f32,
                );
                self.vertex(Vec3::new(x, h(x, z), z), c);
            }
        }
        let at = |i: usize, j: usize| first + j * (cells + 1) + i;
        for j in 0..cells {
            for i in 0..cells {
                self.face(&[at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)]);
            }
        }
    }

    fn load(&self, name: &str) -> Scene {
        let mut s = load_obj_bytes(self.text.as_bytes(), name, std::path::Path::new(".")).expect(name);
        s.water_height = Some(0.0);
        s
    }
}

const GREY: [f32; 3] = [0.45, 0.45, 0.45];

/// The props of the scene, around `at` (water at y = 0).
fn props(w: &mut ObjWriter, at: Vec3) {
    let o = |x, y, z| at + Vec3::new(x, y, z);
    w.cuboid(o(-6.0, -3.0, -2.0), o(-4.0, -1.0, 0.0), Object::RedBox.color());
    w.cuboid(o(2.0, 0.5, -4.0), o(4.0, 2.5, -2.0), Object::GreenBox.color());
    w.cuboid(o(-0.1, -3.0, -6.1), o(0.1, 4.0, -5.9), Object::YellowPole.color());
    w.ball(o(7.0, 1.4, -6.0), 1.0, Object::MagentaBall.color());
    w.shell(o(-9.0, -0.4, -7.0), 1.5, 3.0, Object::CyanShell.color());
}

/// The scene: a 40 m floor of two triangles 3 m under the water, the props on it.
fn floor_and_props() -> Scene {
    let mut w = ObjWriter::default();
    writeln!(w.text, "o floor").unwrap();
    w.quad(
        [
            Vec3::new(-20.0, -3.0, -20.0),
            Vec3::new(-20.0, -3.0, 20.0),
            Vec3::new(20.0, -3.0, 20.0),
            Vec3::new(20.0, -3.0, -20.0),
        ],
        GREY,
    );
    props(&mut w, Vec3::ZERO);
    w.load("floor-and-props.obj")
}

/// A 240 m tessellated ground (28,800 triangles, split into chunks on load)
/// rolling through the water, with the props near, midway and far.
fn big_ground_and_props() -> Scene {
    let mut w = ObjWriter::default();
    w.ground(240.0, 120, -2.5, 2.0, GREY);
    for at in [Vec3::ZERO, Vec3::new(-10.0, 0.0, -40.0), Vec3::new(15.0, 0.0, -90.0)] {
        props(&mut w, at);
    }
    w.load("big-ground.obj")
}

fn camera(eye: Vec3, target: Vec3, scene: &Scene) -> Camera {
    let mut c = Camera {
        eye,
        target,
        fov_y_degrees: 55.0,
        near: 0.1,
        far: 500.0,
    };
    c.fit_depth_range(&scene.bounds);
    c
}

/// Offscreen targets at output size, so an offscreen texel is a pixel.
fn params(detail: OffscreenDetail) -> WaterParams {
    WaterParams {
        offscreen_detail: detail,
        reflection_scale: 1.0,
        refraction_scale: 1.0,
        water_height: 0.0,
        ..WaterParams::default()
    }
}

/// The largest difference (max over channels, 0..255) between a pixel of
/// one image and the best match within `radius` pixels in the other, both
/// ways: how much the images differ beyond edges moving by `radius`.
fn tolerant_max_diff(a: &RgbaImage, b: &RgbaImage, radius: i32) -> u8 {
    let (w, h) = a.dimensions();
    let one_way = |a: &RgbaImage, b: &RgbaImage| {
        let mut worst = 0u8;
        for y in 0..h as i32 {
            for x in 0..w as i32 {
                let p = a.get_pixel(x as u32, y as u32);
                let mut best = 255u8;
                for dy in -radius..=radius {
                    for dx in -radius..=radius {
                        let (qx, qy) = (x + dx, y + dy);
                        if qx < 0 || qy < 0 || qx >= w as i32 || qy >= h as i32 {
                            continue;
                        }
                        let q = b.get_pixel(qx as u32, qy as u32);
                        let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
                        best = best.min(d);
                    }
                }
                worst = worst.max(best);
            }
        }
        worst
    };
    one_way(a, b).max(one_way(b, a))
}

/// Every detail setting against full detail, in the reflection and the
/// refraction: every object seen at full detail is seen, and the tolerant
/// per-pixel difference stays within `bound`.
fn keeps_every_object(name: &str, scene: &Scene, camera: Camera, bound: u8) {
    let Some(ctx) = gpu() else { return };
    let (w, h) = (320, 180);
    let d = out_dir().join("lod").join(name);
    std::fs::create_dir_all(&d).unwrap();
    let mut r = HeadlessRenderer::new(&ctx, scene, w, h).unwrap();
    // The offscreen views at each offscreen detail; the main pass (the scene
    // view) at the same budget in pixels.
    let mut image = |detail: OffscreenDetail, view: DebugView| {
        let p = if view == DebugView::Scene {
            WaterParams {
                main_detail: detail.error_texels,
                ..params(OffscreenDetail::FULL)
            }
        } else {
            WaterParams {
                main_detail: 0.0,
                ..params(detail)
            }
        };
        r.render(&ctx, &frame(camera, p, view)).unwrap();
        r.read_image(&ctx).unwrap()
    };
    let mut seen_somewhere = vec![false; OBJECTS.len()];
    for view in [DebugView::Reflection, DebugView::Refraction, DebugView::Scene] {
        let full = image(OffscreenDetail::FULL, view);
        full.save(d.join(format!("{}-full.png", view.name()))).unwrap();
        let counts = |img: &RgbaImage| OBJECTS.map(|o| count(img, |p| o.matches(p)));
        let full_counts = counts(&full);
        for (i, &n) in full_counts.iter().enumerate() {
            seen_somewhere[i] |= n > 0;
        }
        for detail in [
            OffscreenDetail::HALF,
            OffscreenDetail::QUARTER,
            OffscreenDetail::texels(4.0),
            OffscreenDetail::texels(8.0),
        ] {
            let img = image(detail, view);
            img.save(d.join(format!("{}-{}.png", view.name(), detail.error_texels)))
                .unwrap();
            let n = counts(&img);
            for (k, o) in OBJECTS.iter().enumerate() {
                assert!(
                    full_counts[k] == 0 || n[k] * 2 >= full_counts[k],
                    "{name} {} at {}: {o:?} has {} pixels, {} at full detail",
                    view.name(),
                    detail.label(),
                    n[k],
                    full_counts[k]
                );
            }
            let radius = detail.error_texels.ceil() as i32 + 1;
            let diff = tolerant_max_diff(&full, &img, radius);
            let mean = mean_diff(&full, &img, 0, 0, w, h);
            println!(
                "{name} {} {}: objects {n:?} (full {full_counts:?}); worst pixel beyond {radius} px: {diff}, mean {mean:.3}",
                view.name(),
                detail.label()
            );
            assert!(
                diff <= bound,
                "{name} {} at {}: a pixel differs by {diff} > {bound} even allowing edges to move {radius} px",
                view.name(),
                detail.label()
            );
        }
    }
    // The test scenes really show their objects.
    for (k, o) in OBJECTS.iter().enumerate() {
        assert!(
            seen_somewhere[k],
            "{name}: {o:?} is seen in neither view at full detail"
        );
    }
}

#[test]
fn a_floor_with_small_props_keeps_every_object() {
    let s = floor_and_props();
    let cam = camera(Vec3::new(0.0, 5.0, 16.0), Vec3::new(0.0, -0.5, -4.0), &s);
    keeps_every_object("floor-and-props", &s, cam, 48);
}

#[test]
fn a_big_ground_with_props_near_and_far_keeps_every_object() {
    let s = big_ground_and_props();
    assert!(s.chunks.len() > 1, "the ground is split into chunks");
    let cam = camera(Vec3::new(2.0, 7.0, 22.0), Vec3::new(0.0, -1.0, -30.0), &s);
    keeps_every_object("big-ground", &s, cam, 64);
}

#[test]
fn the_built_in_terrain_stays_close_and_draws_fewer_triangles() {
    let Some(ctx) = gpu() else { return };
    let scene = builtin_scene();
    let cam = scene.default_camera(55.0);
    let (w, h) = (320, 180);
    let mut r = HeadlessRenderer::new(&ctx, &scene, w, h).unwrap();
    for view in [DebugView::Reflection, DebugView::Refraction, DebugView::Final] {
        let mut run = |detail| {
            let mut f = frame(cam, params(detail), view);
            f.time_seconds = 1.25;
            r.render(&ctx, &f).unwrap();
            (r.read_image(&ctx).unwrap(), r.frame_stats())
        };
        let (full, full_stats) = run(OffscreenDetail::FULL);
        let (half, half_stats) = run(OffscreenDetail::HALF);
        let d = out_dir().join("lod").join("built-in");
        std::fs::create_dir_all(&d).unwrap();
        full.save(d.join(format!("{}-full.png", view.name()))).unwrap();
        half.save(d.join(format!("{}-half.png", view.name()))).unwrap();
        let diff = tolerant_max_diff(&full, &half, 2);
        let mean = mean_diff(&full, &half, 0, 0, w, h);
        let offscreen = |s: water_core::stats::FrameStats| s.reflection.triangles + s.refraction.triangles;
        println!(
            "built-in {}: worst pixel beyond 2 px {diff}, mean {mean:.3}; offscreen triangles {} at full, {} at half",
            view.name(),
            offscreen(full_stats),
            offscreen(half_stats)
        );
        assert!(mean > 0.0, "{}: the coarser mesh is drawn", view.name());
        assert!(mean <= 1.0, "{}: mean difference {mean}", view.name());
        assert!(diff <= 64, "{}: worst pixel {diff}", view.name());
        assert!(
            offscreen(half_stats) * 10 < offscreen(full_stats) * 8,
            "the default detail draws at least a fifth fewer offscreen triangles"
        );
    }
    // The main pass at a budget of one pixel against the full mesh.
    let mut run = |main_detail| {
        let p = WaterParams {
            main_detail,
            ..params(OffscreenDetail::FULL)
        };
        r.render(&ctx, &frame(cam, p, DebugView::Scene)).unwrap();
        (r.read_image(&ctx).unwrap(), r.frame_stats().main.triangles)
    };
    let (full, full_triangles) = run(0.0);
    let (coarse, coarse_triangles) = run(1.0);
    let diff = tolerant_max_diff(&full, &coarse, 2);
    let mean = mean_diff(&full, &coarse, 0, 0, w, h);
    println!(
        "built-in main pass: worst pixel beyond 2 px {diff}, mean {mean:.3}; {coarse_triangles} triangles against {full_triangles}"
    );
    assert!(mean > 0.0 && mean <= 1.0, "main pass: mean difference {mean}");
    assert!(diff <= 64, "main pass: worst pixel {diff}");
    assert!(
        coarse_triangles * 10 < full_triangles * 8,
        "one pixel of main detail draws at least a fifth fewer triangles: {coarse_triangles} of {full_triangles}"
    );
}
