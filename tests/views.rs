//! Several views of one world a frame (split screen, a second window, both
//! eyes of a headset): each view renders its own offscreen passes from its
//! own camera, and the world (the bodies' simulations, the floaters and
//! their wakes) steps once, with the main view.

mod common;

use common::*;
use glam::Vec3;
use image::RgbaImage;
use water_core::headless::{GpuContext, HEADLESS_FORMAT, create_target, read_texture};
use water_core::interact::{FloaterDesc, Pose};
use water_core::{
    Camera, DebugView, Disturbance, Frame, MeshScene, Water, WaterBody, WaterParams, WaterRendererDescriptor,
    WaterShape, error::RenderError,
};

const A: (u32, u32) = (160, 120);
const B: (u32, u32) = (120, 120);

fn bodies() -> Vec<WaterBody> {
    vec![
        WaterBody::new("bay", 0.0, WaterShape::Rect([-20.0, -20.0, 4.0, 20.0])),
        WaterBody::new(
            "pool",
            0.5,
            WaterShape::Circle {
                center: [10.0, 0.0],
                radius: 6.0,
            },
        ),
    ]
}

fn params() -> WaterParams {
    WaterParams {
        sim_damping: 0.2,
        sim_resolution: 256,
        ..calm_params()
    }
}

fn camera(eye: Vec3) -> Camera {
    Camera {
        eye,
        target: Vec3::new(2.0, 0.0, 0.0),
        fov_y_degrees: 55.0,
        near: 0.1,
        far: 200.0,
    }
}

/// A world with pushes on both bodies and two crates dropped.
fn world(ctx: &GpuContext, size: (u32, u32)) -> Water {
    let descriptor = WaterRendererDescriptor::new(HEADLESS_FORMAT, size);
    let mut water = Water::new(&ctx.device, &ctx.queue, &descriptor).unwrap();
    water.set_bodies(&ctx.device, &ctx.queue, bodies()).unwrap();
    for d in [Disturbance::at(-6.0, 3.0, 0.1), Disturbance::at(10.0, 1.0, 0.4)] {
        assert!(water.push_disturbance(d).unwrap().is_some());
    }
    for (x, z, at) in [(-3.0, -4.0, 0.2), (9.0, -1.0, 0.5)] {
        water
            .floaters_mut()
            .add_released(
                FloaterDesc::cube(Vec3::splat(1.2), 0.5),
                Pose::at(Vec3::new(x, 1.5, z)),
                at,
            )
            .unwrap();
    }
    water
}

fn submit_and_read(ctx: &GpuContext, encoder: wgpu::CommandEncoder, target: &wgpu::Texture) -> RgbaImage {
    ctx.queue.submit([encoder.finish()]);
    ctx.wait().unwrap();
    read_texture(&ctx.device, &ctx.queue, target).unwrap()
}

#[test]
fn two_views_of_one_world_step_it_once_and_each_draws_its_own_frame() {
    let Some(ctx) = gpu() else { return };
    let scene = box_scene(&[(Vec3::new(-2.0, -1.0, 6.0), Vec3::new(0.0, 3.0, 8.0), RED)], true);
    let (eye_a, eye_b) = (Vec3::new(-4.0, 14.0, 24.0), Vec3::new(22.0, 9.0, -14.0));
    let frame = |eye: Vec3, t: f32| Frame {
        time_seconds: t,
        ..frame(camera(eye), params(), DebugView::Final)
    };
    // One world, two views of other sizes and cameras.
    let mut two = world(&ctx, A);
    let b_descriptor = WaterRendererDescriptor::new(HEADLESS_FORMAT, B);
    assert_eq!(two.add_view(&ctx.device, &ctx.queue, &b_descriptor).unwrap(), 1);
    assert_eq!(two.view_count(), 2);
    let mut mesh_a = MeshScene::new(&ctx.device, &ctx.queue, two.main_renderer(), &scene).unwrap();
    let mut mesh_b = MeshScene::new(&ctx.device, &ctx.queue, two.view_renderer(1).unwrap(), &scene).unwrap();
    // The same world seen from B alone: what view 1 must show.
    let mut alone = world(&ctx, B);
    let mut mesh_alone = MeshScene::new(&ctx.device, &ctx.queue, alone.main_renderer(), &scene).unwrap();
    let (ta, tb, tc) = (
        create_target(&ctx.device, HEADLESS_FORMAT, A),
        create_target(&ctx.device, HEADLESS_FORMAT, B),
        create_target(&ctx.device, HEADLESS_FORMAT, B),
    );
    let (va, vb, vc) = [&ta, &tb, &tc].map(|t| t.create_view(&Default::default())).into();
    for t in [0.3, 0.8, 1.4, 2.1] {
        two.prepare(&ctx.device, &ctx.queue, &frame(eye_a, t), &mut mesh_a)
            .unwrap();
        let mut e = ctx.device.create_command_encoder(&Default::default());
        two.render(&mut e, &mesh_a, &va).unwrap();
        let image_a = submit_and_read(&ctx, e, &ta);
        let steps = |w: &Water| -> u64 {
            (0..w.bodies().len())
                .map(|i| w.renderer(i).unwrap().simulation_steps_last_frame())
                .sum()
        };
        let steps_main = steps(&two);
        two.prepare_view(&ctx.device, &ctx.queue, 1, &frame(eye_b, t), &mut mesh_b)
            .unwrap();
        let mut e = ctx.device.create_command_encoder(&Default::default());
        two.render_view(1, &mut e, &mesh_b, &vb).unwrap();
        let image_b = submit_and_read(&ctx, e, &tb);
        let steps_view = two.view_renderer(1).unwrap().simulation_steps_last_frame();

        alone
            .prepare(&ctx.device, &ctx.queue, &frame(eye_b, t), &mut mesh_alone)
            .unwrap();
        let mut e = ctx.device.create_command_encoder(&Default::default());
        alone.render(&mut e, &mesh_alone, &vc).unwrap();
        let image_alone = submit_and_read(&ctx, e, &tc);
        let steps_alone = steps(&alone);

        let differ = image_b
            .as_raw()
            .iter()
            .zip(image_alone.as_raw())
            .filter(|(x, y)| x != y)
            .count();
        let (mean, _) = difference(&image_b, &image_alone);
        println!(
            "t {t}: simulation steps (all bodies) main view {steps_main}, view 1's main body {steps_view}, alone {steps_alone}; \
             view 1 against the world seen alone: {differ} bytes differ (mean {mean:.4})"
        );
        assert_eq!(steps_view, 0, "view 1 stepped the simulation again");
        assert_eq!(
            steps_main, steps_alone,
            "the main view stepped the world as one view does"
        );
        assert!(mean < 0.02, "view 1 is not the world seen from B: mean {mean}");
        if t == 2.1 {
            image_a.save(out_dir().join("views-a.png")).unwrap();
            image_b.save(out_dir().join("views-b.png")).unwrap();
            let (between, _) = difference(
                &image::imageops::resize(&image_a, B.0, B.1, image::imageops::FilterType::Triangle),
                &image_b,
            );
            assert!(between > 5.0, "the two views show the same picture: {between}");
        }
    }
    // The floaters stepped once: the same wakes, the same poses.
    assert_eq!(two.disturbance_count(), alone.disturbance_count());
    let poses = |w: &Water| {
        w.floaters()
            .list()
            .iter()
            .map(|f| f.pose().position)
            .collect::<Vec<_>>()
    };
    assert_eq!(poses(&two), poses(&alone));
    assert_eq!(two.view_stats(1).unwrap().levels.len(), 2, "both levels in view 1");

    // Out of order and out of range, refused by name.
    let e = two
        .prepare_view(&ctx.device, &ctx.queue, 1, &frame(eye_b, 3.0), &mut mesh_b)
        .unwrap_err();
    assert!(matches!(e, RenderError::ViewBeforeMain { view: 1, .. }), "{e}");
    assert!(e.to_string().contains("call Water::prepare (view 0) first"), "{e}");
    let e = two
        .prepare_view(&ctx.device, &ctx.queue, 5, &frame(eye_b, 2.1), &mut mesh_b)
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "view 5 of the water does not exist (2 views: 0 to 1; Water::add_view adds one)"
    );
}
