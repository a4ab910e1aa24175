//! Pipelines specialised for a light set (`RendererSettings::specialise_lights`,
//! `eyelet_render::LightSet`): a draw whose instances are all lit by every light of the
//! frame adds those lights unrolled, kinds as constants, and draws what the general light
//! loop draws; so does a draw lit by the frame's first light only, where the frame's other
//! lights reach none of it; a draw whose instances have different light lists keeps the
//! general loop and matches the reference; the choice follows the items as they move, on
//! lavapipe and GL.

mod common;

use common::*;
use eyelet_render::{LightingRate, RendererSettings};
use eyelet_scene::{Material, Mesh, ShadingModel, Transform};
use eyelet_testkit::compare::{image_psnr, max_difference};
use eyelet_testkit::scenes::{self as test_scenes, TestScene};
use glam::{DVec3, Vec3};

/// The GPU's accuracy minimum against the reference (dB).
const MIN_PSNR_DB: f64 = 57.7;

fn settings(specialise_lights: bool, lighting: LightingRate) -> RendererSettings {
    RendererSettings {
        specialise_lights,
        lighting,
        ..RendererSettings::default()
    }
}

/// Renders `scene` and returns its images and whether each of the frame's draws used a
/// specialised pipeline (lit models only: unlit ones read no lights).
fn render_keys(
    scene: &TestScene,
    settings: RendererSettings,
) -> ([eyelet_render::EyeImage; 2], Vec<bool>) {
    let (r, images) = render_images(scene, settings);
    let specialised = r
        .pipeline_keys()
        .iter()
        .filter(|k| k.model != ShadingModel::Unlit)
        .map(|k| k.light_set.is_some())
        .collect();
    (images, specialised)
}

#[test]
fn specialised_pipelines_draw_what_the_general_light_loop_draws() {
    let mut scenes = vec![
        test_scenes::shading(ShadingModel::Lambert),
        test_scenes::shading(ShadingModel::Phong),
        test_scenes::shading(ShadingModel::BlinnPhong),
        test_scenes::spot_cone(),
        test_scenes::double_sided(),
        test_scenes::surface_maps(),
        test_scenes::many_lights(7),
    ];
    // Every kind in one set: the shading scene with a spot light of unlimited reach added.
    let mut kinds = test_scenes::shading(ShadingModel::BlinnPhong);
    kinds.name = "all three kinds".into();
    kinds.spot_light(
        DVec3::new(-0.5, 2.0, -1.0),
        DVec3::new(0.4, 1.4, -3.5),
        eyelet_scene::SpotLight {
            color: Vec3::new(0.6, 0.7, 1.0),
            intensity: 8.0,
            range: None,
            inner_cone_angle: 0.2,
            outer_cone_angle: 0.5,
        },
    );
    kinds.update();
    scenes.push(kinds);
    let mut failures = Vec::new();
    let mut mixed = false;
    for scene in &scenes {
        for rate in [LightingRate::PerPixel, LightingRate::PerVertex] {
            let (on, on_keys) = render_keys(scene, settings(true, rate));
            let (off, off_keys) = render_keys(scene, settings(false, rate));
            assert!(
                off_keys.iter().all(|s| !s),
                "{} ({rate:?}): a pipeline was specialised with the setting off",
                scene.name
            );
            eprintln!("{} ({rate:?}): specialised draws {on_keys:?}", scene.name);
            if !on_keys.contains(&true) {
                failures.push(format!(
                    "{} ({rate:?}): expected a draw lit by all the frame's lights to be \
                     specialised, got {on_keys:?}",
                    scene.name
                ));
            }
            mixed |= on_keys.contains(&true) && on_keys.contains(&false);
            for eye in 0..2 {
                let (a, b) = (&on[eye].rgba8, &off[eye].rgba8);
                let (db, max) = (image_psnr(a, b), max_difference(a, b));
                eprintln!(
                    "{} ({rate:?}) eye {eye}: {db:.1} dB, max {max}/255",
                    scene.name
                );
                if db < 60.0 || max > 1 {
                    failures.push(format!(
                        "{} ({rate:?}) eye {eye}: specialised against general {db:.1} dB, \
                         max {max}/255 (expected >= 60 dB, max <= 1)",
                        scene.name
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(
        mixed,
        "expected a frame with specialised and general draws (the 7 lights' short ranges)"
    );
}

/// A row of four cubes of one mesh and material (one draw) under a sun, and a point light
/// of 1.2 m range that reaches the first cube only.
fn row_with_a_near_light() -> (TestScene, bevy_ecs::entity::Entity) {
    let mut s = TestScene::new("row with a near light");
    let mesh = s.mesh(Mesh::cube(0.5));
    let m = s.material(Material::new(ShadingModel::Phong, Vec3::new(0.6, 0.6, 0.5)));
    let first = s.spawn(mesh, m, Transform::from_xyz(-1.5, 1.6, -4.0));
    for i in 1..4 {
        s.spawn(mesh, m, Transform::from_xyz(-1.5 + i as f64, 1.6, -4.0));
    }
    s.point_light(DVec3::new(-2.2, 1.9, -3.2), Vec3::ONE, 2.0, Some(1.2));
    s.directional_light(DVec3::new(-0.3, -0.5, -1.0), Vec3::ONE, 0.5);
    s.update();
    (s, first)
}

/// Each item's light list (indices into the frame's lights), in item order.
fn light_lists(scene: &TestScene) -> Vec<Vec<u32>> {
    let frame = scene.frame();
    frame
        .items
        .iter()
        .map(|i| frame.lights_of(i).to_vec())
        .collect()
}

#[test]
fn a_draw_walks_different_light_lists_and_is_specialised_for_a_first_light_alone() {
    let (mut s, first) = row_with_a_near_light();
    let lists: Vec<_> = light_lists(&s).iter().map(Vec::len).collect();
    assert!(
        lists.contains(&1) && lists.contains(&2),
        "expected cubes with one and with two lights, got list lengths {lists:?}"
    );
    let (images, keys) = render_keys(&s, settings(true, LightingRate::PerPixel));
    assert_eq!(
        keys,
        [false],
        "the one draw should walk its instances' lists"
    );
    check_against_reference(&s, &images, MIN_PSNR_DB);

    // The near cube moved out of the point light's reach: every cube is lit by the sun
    // alone, the frame's first light, so the draw is specialised for it (the point light,
    // which reaches none of the cubes, costs them nothing) and draws what the lists draw.
    s.world
        .entity_mut(first)
        .insert(Transform::from_xyz(-1.5, 1.6, -6.0));
    s.update();
    let lists = light_lists(&s);
    assert!(
        lists.iter().all(|l| l == &[0]),
        "expected only the sun (light 0) on each list: {lists:?}"
    );
    let (images, keys) = render_keys(&s, settings(true, LightingRate::PerPixel));
    assert_eq!(
        keys,
        [true],
        "lists of light 0 only are the frame's first light"
    );
    check_against_reference(&s, &images, MIN_PSNR_DB);
    let (general, _) = render_keys(&s, settings(false, LightingRate::PerPixel));
    for eye in 0..2 {
        let max = max_difference(&images[eye].rgba8, &general[eye].rgba8);
        assert!(
            max <= 1,
            "eye {eye}: specialised for the first light against the lists: max {max}/255 \
             (expected <= 1)"
        );
    }
}

#[test]
fn the_light_set_choice_follows_items_that_move_in_and_out_of_reach() {
    let (mut s, first) = row_with_a_near_light();
    // Range without limit: every cube is lit by both lights.
    let light = {
        let mut q = s
            .world
            .query::<(bevy_ecs::entity::Entity, &eyelet_scene::PointLight)>();
        q.iter(&s.world).next().expect("the point light").0
    };
    s.world.entity_mut(light).insert(eyelet_scene::PointLight {
        color: Vec3::ONE,
        intensity: 2.0,
        range: Some(30.0),
    });
    s.update();
    let ctx = ctx();
    let mut r = eyelet_render::Renderer::new(ctx, settings(true, LightingRate::PerPixel));
    let eyes =
        eyelet_render::EyeTextures::new(ctx, SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb)
            .expect("eye textures");
    let frame = |s: &TestScene, r: &mut eyelet_render::Renderer| {
        r.render(s.frame(), &s.assets(), eyes.targets())
            .expect("render");
        let images = eyelet_render::read_eyes(ctx, &eyes.texture).expect("readback");
        let keys: Vec<_> = r
            .pipeline_keys()
            .iter()
            .map(|k| k.light_set.map(|l| l.len()))
            .collect();
        (images, keys)
    };
    let (images, keys) = frame(&s, &mut r);
    assert_eq!(keys, [Some(2)], "every cube is lit by both lights");
    check_against_reference(&s, &images, MIN_PSNR_DB);
    // The first cube leaves the point light's 30 m: the same renderer, a frame later.
    s.world
        .entity_mut(first)
        .insert(Transform::from_xyz(-1.5, 1.6, -40.0));
    s.update();
    let (images, keys) = frame(&s, &mut r);
    assert_eq!(keys, [None], "one cube has lost the point light");
    check_against_reference(&s, &images, MIN_PSNR_DB);
    // ... and comes back.
    s.world
        .entity_mut(first)
        .insert(Transform::from_xyz(-1.5, 1.6, -4.0));
    s.update();
    let (images, keys) = frame(&s, &mut r);
    assert_eq!(keys, [Some(2)], "every cube is lit by both lights again");
    check_against_reference(&s, &images, MIN_PSNR_DB);
}
