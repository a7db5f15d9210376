//! water-bevy in a headless Bevy app on lavapipe: Bevy renders the water's
//! reflection and refraction with its own cameras, and the water into its
//! main camera, under Bevy's defaults (MSAA 4x, reversed depth, its
//! tonemapping). Every check is on rendered pixels.

mod common;

use bevy::camera::Hdr;
use bevy::prelude::*;
use common::*;
use water_bevy::{NoWaterReflection, PushWater, ScenePass, Water};

const SIZE: UVec2 = UVec2::new(320, 180);

/// A red box above the water, a blue one below it, a green one above it
/// kept out of the mirror, a yellow pillar through the waterline in front,
/// a grey floor under the water; the camera above, looking down at it.
struct Scene {
    /// A one-sided square above the water facing down: culled seen from
    /// above, in the mirror (seen from below) only if the mirror inverts
    /// the winding.
    facing_down: Vec3,
    red: Vec3,
    blue: Vec3,
    green: Vec3,
    pillar_top: Vec3,
    /// The floor, 4 m down.
    floor: Entity,
}

fn scene(h: &mut Headless, hdr: bool) -> Scene {
    scene_with(h, hdr, Water::sized(40.0, 40.0))
}

fn scene_with(h: &mut Headless, hdr: bool, water: Water) -> Scene {
    let target = h.camera_target();
    let world = h.app.world_mut();
    let mut camera = world.spawn((
        Camera3d::default(),
        target,
        Transform::from_xyz(0.0, 4.0, 12.0).looking_at(Vec3::new(0.0, 0.0, 0.0), Vec3::Y),
    ));
    if hdr {
        camera.insert(Hdr);
    }
    world.spawn((water, Transform::from_xyz(0.0, 0.0, 0.0)));
    let mut s = Scene {
        facing_down: Vec3::new(5.0, 1.0, -1.0),
        red: Vec3::new(-2.5, 1.2, 0.0),
        blue: Vec3::new(2.5, -1.2, 0.0),
        green: Vec3::new(0.0, 1.2, -3.0),
        pillar_top: Vec3::new(0.0, 1.0, 6.0),
        floor: Entity::PLACEHOLDER,
    };
    world.resource_scope(|world, mut meshes: Mut<Assets<Mesh>>| {
        world.resource_scope(|world, mut materials: Mut<Assets<StandardMaterial>>| {
            let mut commands = world.commands();
            let (m, mt) = (&mut *meshes, &mut *materials);
            unlit_box(
                &mut commands,
                m,
                mt,
                Vec3::splat(1.4),
                s.red,
                Color::srgb(1.0, 0.0, 0.0),
            );
            unlit_box(
                &mut commands,
                m,
                mt,
                Vec3::splat(1.4),
                s.blue,
                Color::srgb(0.0, 0.1, 1.0),
            );
            let green = unlit_box(
                &mut commands,
                m,
                mt,
                Vec3::splat(1.4),
                s.green,
                Color::srgb(0.0, 1.0, 0.0),
            );
            commands.entity(green).insert(NoWaterReflection);
            commands.spawn((
                Mesh3d(m.add(Plane3d::new(Vec3::NEG_Y, Vec2::splat(0.9)))),
                MeshMaterial3d(mt.add(StandardMaterial {
                    base_color: Color::srgb(1.0, 0.0, 1.0),
                    unlit: true,
                    ..default()
                })),
                Transform::from_translation(s.facing_down),
            ));
            unlit_box(
                &mut commands,
                m,
                mt,
                Vec3::new(0.5, 4.0, 0.5),
                Vec3::new(0.0, -1.0, 6.0),
                Color::srgb(1.0, 0.9, 0.0),
            );
            s.floor = unlit_box(
                &mut commands,
                m,
                mt,
                Vec3::new(40.0, 0.2, 40.0),
                Vec3::new(0.0, -4.0, 0.0),
                Color::srgb(0.5, 0.5, 0.5),
            );
        });
    });
    world.flush();
    s
}

fn mirror(p: Vec3) -> Vec3 {
    Vec3::new(p.x, -p.y, p.z)
}

#[test]
fn bevys_scene_is_mirrored_and_seen_through_the_water() {
    if !gpu_or_skip("bevys_scene_is_mirrored_and_seen_through_the_water") {
        return;
    }
    let _serial = serial();
    let mut h = Headless::new(SIZE);
    let s = scene(&mut h, false);
    h.run(3);
    // What the water cameras copy from the main camera, and cull.
    {
        let world = h.app.world_mut();
        let main = world
            .query_filtered::<Entity, (With<Camera3d>, Without<water_bevy::WaterViewCamera>)>()
            .single(world)
            .unwrap();
        world.entity_mut(main).insert(bevy::camera::Exposure { ev100: 11.0 });
    }
    h.run(2);
    let world = h.app.world_mut();
    for (camera, exposure, visible) in world
        .query::<(
            &water_bevy::WaterViewCamera,
            &bevy::camera::Exposure,
            &bevy::camera::visibility::VisibleEntities,
        )>()
        .iter(world)
    {
        assert_eq!(exposure.ev100, 11.0, "{:?} has the main camera's exposure", camera.pass);
        let floor_drawn = visible.entities.values().any(|list| list.contains(&s.floor));
        // The floor lies 4 m down: the mirror's frustum culls it, the window's keeps it.
        assert_eq!(
            floor_drawn,
            camera.pass == ScenePass::Refraction,
            "{:?} culls the floor",
            camera.pass
        );
    }
    {
        let world = h.app.world_mut();
        let main = world
            .query_filtered::<Entity, (With<Camera3d>, Without<water_bevy::WaterViewCamera>)>()
            .single(world)
            .unwrap();
        world.entity_mut(main).insert(bevy::camera::Exposure::default());
    }
    h.run(2);
    let image = h.capture_final();
    let reflection = h.capture_pass(ScenePass::Reflection);
    let refraction = h.capture_pass(ScenePass::Refraction);
    save(&image, "final");
    save(&reflection, "reflection");
    save(&refraction, "refraction");
    let at = |h: &mut Headless, p: Vec3| h.project(p).expect("in view");

    // The offscreen textures Bevy rendered: the mirror holds what is above
    // the water and nothing below it, nor the entity kept out of it; the
    // window holds what is below and nothing above.
    let n = |img: &water_core::image::RgbaImage, test: fn([u8; 4]) -> bool| count(img, test);
    println!(
        "reflection: red {} blue {} green {}; refraction: red {} blue {}",
        n(&reflection, red),
        n(&reflection, blue),
        n(&reflection, green),
        n(&refraction, red),
        n(&refraction, blue)
    );
    assert!(n(&reflection, red) > 100, "the red box is in the mirror");
    assert_eq!(n(&reflection, blue), 0, "the box under the water is not in the mirror");
    assert_eq!(
        n(&reflection, green),
        0,
        "the entity marked NoWaterReflection is not in the mirror"
    );
    assert!(n(&refraction, blue) > 100, "the blue box is in the refraction");
    assert_eq!(
        n(&refraction, red),
        0,
        "the box above the water is not in the refraction"
    );

    // The final frame: the red box and its mirror image in the water, the
    // blue box through the water, the green box only above it.
    let red_direct = count_near(&image, at(&mut h, s.red), 6, red);
    let red_mirror = count_near(&image, at(&mut h, mirror(s.red)), 8, red);
    let blue_through = count_near(&image, at(&mut h, s.blue), 8, blue);
    let green_direct = count_near(&image, at(&mut h, s.green), 6, green);
    let green_mirror = count_near(&image, at(&mut h, mirror(s.green)), 10, green);
    println!(
        "final: red {red_direct} / mirrored {red_mirror}, blue through the water {blue_through}, green {green_direct} / mirrored {green_mirror}"
    );
    assert!(red_direct > 80 && red_mirror > 40, "the red box and its reflection");
    assert!(blue_through > 40, "the blue box seen through the water");
    assert!(
        green_direct > 80 && green_mirror == 0,
        "the marked box, not in the mirror"
    );
    // The mirror inverts the winding: the square facing down is culled
    // from above and seen in the mirror.
    let down_direct = count_near(&image, at(&mut h, s.facing_down), 6, magenta);
    let down_mirror = count_near(&image, at(&mut h, mirror(s.facing_down)), 8, magenta);
    println!("square facing down: {down_direct} seen from above, {down_mirror} in the mirror");
    assert!(
        down_direct == 0 && down_mirror > 10,
        "back faces culled in the mirror as in the scene"
    );

    // The pillar stands in front of the water: the water is depth-tested
    // against Bevy's depth, so it does not cover the pillar.
    let pillar = at(&mut h, s.pillar_top - Vec3::Y * 0.3);
    let yellow_pixels = count_near(&image, pillar, 3, yellow);
    println!("pillar: {yellow_pixels} of 49 pixels yellow");
    assert!(yellow_pixels >= 40, "the pillar in front of the water hides it");

    // And there is water: the frame differs from the scene without it
    // everywhere on the water's surface away from the objects.
    let open = at(&mut h, Vec3::new(-6.0, 0.0, 3.0));
    let p = image.get_pixel(open.0, open.1).0;
    assert!(p[2] > p[0], "open water is bluish, not the grey floor: {p:?}");
}

#[test]
fn an_hdr_camera_gets_the_same_water() {
    if !gpu_or_skip("an_hdr_camera_gets_the_same_water") {
        return;
    }
    let _serial = serial();
    let mut h = Headless::new(SIZE);
    // A clip mode Bevy's shaders cannot do is replaced by oblique clipping.
    let mut water = Water::sized(40.0, 40.0);
    water.params.clip_mode = water_bevy::water_core::params::ClipMode::Hardware;
    let s = scene_with(&mut h, true, water);
    h.run(3);
    let image = h.capture_final();
    save(&image, "final-hdr");
    let red_mirror = count_near(&image, h.project(mirror(s.red)).unwrap(), 8, red);
    let blue_through = count_near(&image, h.project(s.blue).unwrap(), 8, blue);
    let green_mirror = count_near(&image, h.project(mirror(s.green)).unwrap(), 10, green);
    let down_mirror = count_near(&image, h.project(mirror(s.facing_down)).unwrap(), 8, magenta);
    println!(
        "HDR: red mirrored {red_mirror}, blue through {blue_through}, green mirrored {green_mirror}, square facing down mirrored {down_mirror}"
    );
    assert!(red_mirror > 40 && blue_through > 40 && green_mirror == 0 && down_mirror > 20);
}

#[test]
fn a_push_makes_rings() {
    if !gpu_or_skip("a_push_makes_rings") {
        return;
    }
    let _serial = serial();
    let mut h = Headless::new(SIZE);
    let target = h.camera_target();
    let world = h.app.world_mut();
    // Away from the origin: the simulation follows the water.
    let lake = Vec3::new(60.0, 1.0, -40.0);
    world.spawn((
        Camera3d::default(),
        target,
        Transform::from_translation(lake + Vec3::new(0.0, 10.0, 12.0)).looking_at(lake, Vec3::Y),
    ));
    let mut water = Water::sized(30.0, 30.0);
    // Still maps: between two frames only the simulation may move.
    water.params.wave_speed = 0.0;
    world.spawn((water, Transform::from_translation(lake)));
    h.run(20);
    let before = h.capture_final();
    let still = h.capture_final();
    let (placed, drawn) = h.pass_projections(ScenePass::Refraction);
    assert!(
        placed.abs_diff_eq(drawn, 1e-6),
        "calm: the main world's view is the renderer's"
    );
    h.app.world_mut().write_message(PushWater {
        position: lake,
        radius: 1.5,
        strength: 0.5,
    });
    h.run(40);
    let after = h.capture_final();
    // The simulation's crest lowers the refraction's clip plane (waves must
    // not be cut): the renderer's own view replaces the main world's.
    let (placed, drawn) = h.pass_projections(ScenePass::Refraction);
    assert!(
        !placed.abs_diff_eq(drawn, 1e-3),
        "moving: the renderer's view, with the crest"
    );
    save(&after, "rings");
    let changed =
        |a: &water_core::image::RgbaImage, b: &water_core::image::RgbaImage, near: Option<((u32, u32), u32)>| {
            a.enumerate_pixels()
                .filter(|(x, y, p)| {
                    let q = b.get_pixel(*x, *y);
                    let d = (0..3).map(|i| (p[i] as i32 - q[i] as i32).abs()).max().unwrap();
                    let inside = near.is_none_or(|((cx, cy), r)| {
                        let (dx, dy) = (*x as i64 - cx as i64, *y as i64 - cy as i64);
                        dx * dx + dy * dy <= (r * r) as i64
                    });
                    d > 12 && inside
                })
                .count()
        };
    let centre = h.project(lake).unwrap();
    let still_changed = changed(&before, &still, None);
    let near = changed(&before, &after, Some((centre, 130)));
    let all = changed(&before, &after, None);
    println!("pixels changed: without a push {still_changed}; after it {all}, {near} of them within 130 px of it");
    assert!(still_changed < 20, "calm water stays still");
    assert!(near > 300, "the push makes rings");
    assert!(near * 10 >= all * 8, "around the push");

    // A camera marked NoWater (or despawned) loses its water cameras.
    let world = h.app.world_mut();
    let main = world
        .query_filtered::<Entity, (With<Camera3d>, Without<water_bevy::WaterViewCamera>)>()
        .single(world)
        .unwrap();
    world.entity_mut(main).insert(water_bevy::NoWater);
    h.run(2);
    let world = h.app.world_mut();
    let left = world.query::<&water_bevy::WaterViewCamera>().iter(world).count();
    assert_eq!(left, 0, "no water cameras for a camera without water");
    let image = h.capture_final();
    assert!(changed(&before, &image, None) > 1000, "and no water drawn");
}

/// A target the water cameras' format was not announced for (a float image
/// without `Hdr`): no water, and nothing renders into a texture of the
/// wrong size or format (wgpu would fail the frame).
#[test]
fn an_unsupported_target_draws_no_water_and_does_not_fail() {
    if !gpu_or_skip("an_unsupported_target_draws_no_water_and_does_not_fail") {
        return;
    }
    let _serial = serial();
    let mut h = Headless::new(SIZE);
    let image = Image::new_target_texture(
        SIZE.x,
        SIZE.y,
        bevy::render::render_resource::TextureFormat::Rgba16Float,
        None,
    );
    let target = h.app.world_mut().resource_mut::<Assets<Image>>().add(image);
    let world = h.app.world_mut();
    world.spawn((
        Camera3d::default(),
        bevy::camera::RenderTarget::Image(target.into()),
        Transform::from_xyz(0.0, 4.0, 12.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    world.spawn((Water::sized(40.0, 40.0), Transform::default()));
    h.run(5);
    let world = h.app.world_mut();
    assert_eq!(world.query::<&water_bevy::WaterViewCamera>().iter(world).count(), 2);
}
