//! The plan's kept choices (light sets, shared materials) against the frame read afresh.

use super::*;
use eyelet_scene::{LightingRate, Material3d, ShadingModel, Transform};
use eyelet_testkit::scenes::TestScene;
use glam::{DVec3, Vec3};

fn build(plan: &mut Plan, scene: &TestScene) {
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let rate = LightingRate::PerPixel;
    plan.build(
        scene.frame(),
        false,
        1,
        format,
        false,
        rate,
        true,
        true,
        false,
    );
}

/// The draws' light-set lengths, after checking the plan's kept lengths and their count
/// against the frame's items read afresh.
fn light_sets(plan: &Plan, scene: &TestScene) -> Vec<Option<usize>> {
    let frame = scene.frame();
    let lit: Vec<_> = frame
        .items
        .iter()
        .map(|item| LightSet::first_lights(frame, item))
        .collect();
    assert_eq!(plan.lit_at.at, lit, "the kept light-set lengths drifted");
    let differing = lit.iter().filter(|&&n| Some(n) != plan.lit_at.reference);
    assert_eq!(
        plan.lit_at.differing,
        differing.count(),
        "the count of light-set lengths other than the reference drifted"
    );
    plan.batches
        .iter()
        .map(|b| b.key.light_set.map(|l| l.len()))
        .collect()
}

/// Spawns, despawns and moves in and out of a point light's reach: the kept light-set
/// lengths and their count stay those of the frame, and a draw is specialised exactly
/// while its instances are lit by the same first lights of the frame.
#[test]
fn the_light_set_choice_follows_spawns_despawns_and_moves() {
    let mut s = TestScene::new("cubes");
    let cube = s.mesh(eyelet_scene::Mesh::cube(0.3));
    let m = s.material(eyelet_scene::Material::new(
        ShadingModel::Lambert,
        Vec3::ONE,
    ));
    let at = |i: usize| Transform::from_xyz(i as f64 * 0.5 - 2.0, 1.6, -4.0);
    let cubes: Vec<_> = (0..8).map(|i| s.spawn(cube, m, at(i))).collect();
    s.directional_light(DVec3::NEG_Z, Vec3::ONE, 1.0);
    // Light 1 of the frame, reaching 0.5 m around a point beside the row.
    s.point_light(DVec3::new(2.4, 1.6, -4.0), Vec3::ONE, 1.0, Some(0.5));
    s.update();
    let mut plan = Plan::default();
    build(&mut plan, &s);
    assert_eq!(
        light_sets(&plan, &s),
        [Some(1)],
        "the sun alone on every cube"
    );

    // One cube in the point light's reach: its list is 0, 1; the others' 0.
    s.world
        .entity_mut(cubes[3])
        .insert(Transform::from_xyz(2.4, 1.6, -4.0));
    s.update();
    build(&mut plan, &s);
    assert_eq!(light_sets(&plan, &s), [None], "one cube lit by both lights");

    // That cube despawned (a swap-remove moves the last item into its place).
    s.world.despawn(cubes[3]);
    s.update();
    build(&mut plan, &s);
    assert_eq!(light_sets(&plan, &s), [Some(1)], "the sun alone again");

    let late = s.spawn(cube, m, Transform::from_xyz(2.5, 1.6, -4.0));
    s.update();
    build(&mut plan, &s);
    assert_eq!(
        light_sets(&plan, &s),
        [None],
        "a cube spawned in the point light"
    );

    // Every cube in the point light's reach: every list is 0, 1.
    for &c in cubes.iter().filter(|&&c| c != cubes[3]).chain([&late]) {
        s.world
            .entity_mut(c)
            .insert(Transform::from_xyz(2.4, 1.6, -4.2));
    }
    s.update();
    build(&mut plan, &s);
    assert_eq!(
        light_sets(&plan, &s),
        [Some(2)],
        "both lights on every cube"
    );
    assert!(plan.lit_at.one_value(), "one length across the items");
}

/// The draws' shared-material flags, after checking the plan's kept materials and their
/// count against the frame's items read afresh, and that shared draws are numbered in
/// submission order.
fn shared(plan: &Plan, scene: &TestScene) -> Vec<bool> {
    let fresh: Vec<_> = scene
        .frame()
        .items
        .iter()
        .map(|item| (item.material, item.alpha_cutoff.to_bits()))
        .collect();
    assert_eq!(plan.material_at.at, fresh, "the kept materials drifted");
    let differing = fresh
        .iter()
        .filter(|&&m| Some(m) != plan.material_at.reference);
    assert_eq!(
        plan.material_at.differing,
        differing.count(),
        "the count of materials other than the reference drifted"
    );
    let entries: Vec<u32> = plan
        .batches
        .iter()
        .filter_map(|b| b.material_entry.map(|(_, e)| e))
        .collect();
    assert_eq!(
        entries,
        (0..entries.len() as u32).collect::<Vec<_>>(),
        "shared draws numbered in order"
    );
    for b in &plan.batches {
        assert_eq!(b.key.shared_material, b.material_entry.is_some());
        if let Some((m, _)) = b.material_entry {
            let first = plan.draw_order.items[b.first as usize] as usize;
            assert_eq!(
                m, fresh[first],
                "a shared draw names its instances' material"
            );
        }
    }
    plan.batches.iter().map(|b| b.key.shared_material).collect()
}

/// Spawns, despawns, material swaps and moves: the kept materials and their count stay
/// those of the frame, and each draw reads one material exactly while its instances have
/// one.
#[test]
fn the_shared_material_choice_follows_spawns_despawns_and_swaps() {
    let mut s = TestScene::new("cubes");
    let cube = s.mesh(eyelet_scene::Mesh::cube(0.3));
    let a = s.material(eyelet_scene::Material::new(
        ShadingModel::Lambert,
        Vec3::ONE,
    ));
    let b = s.material(eyelet_scene::Material::new(ShadingModel::Lambert, Vec3::X));
    let at = |i: usize| Transform::from_xyz(i as f64 * 0.5 - 2.0, 1.6, -4.0);
    let cubes: Vec<_> = (0..8).map(|i| s.spawn(cube, a, at(i))).collect();
    s.directional_light(DVec3::NEG_Z, Vec3::ONE, 1.0);
    s.update();
    let mut plan = Plan::default();
    build(&mut plan, &s);
    assert_eq!(shared(&plan, &s), [true], "eight cubes of one material");

    s.world.entity_mut(cubes[3]).insert(Material3d(b));
    s.update();
    build(&mut plan, &s);
    assert_eq!(shared(&plan, &s), [false], "one cube of another material");

    // The odd one despawned (a swap-remove moves the last item into its place).
    s.world.despawn(cubes[3]);
    s.update();
    build(&mut plan, &s);
    assert_eq!(shared(&plan, &s), [true], "the odd cube despawned");

    let late = s.spawn(cube, b, at(3));
    s.update();
    build(&mut plan, &s);
    assert_eq!(
        shared(&plan, &s),
        [false],
        "a cube of another material spawned"
    );

    s.world.entity_mut(late).insert(Material3d(a));
    for (i, &c) in cubes.iter().enumerate().filter(|&(i, _)| i != 3) {
        s.world.entity_mut(c).insert(at(i + 8));
    }
    s.update();
    build(&mut plan, &s);
    assert_eq!(
        shared(&plan, &s),
        [true],
        "swapped back while the others moved"
    );

    // Another mesh of the other material: two draws, each of one material.
    let ball = s.mesh(eyelet_scene::Mesh::uv_sphere(0.2, 8, 6));
    s.spawn(ball, b, Transform::from_xyz(0.0, 1.2, -3.0));
    s.update();
    build(&mut plan, &s);
    assert_eq!(
        shared(&plan, &s),
        [true, true],
        "two draws of one material each"
    );

    // Every item takes the other material: none is the reference any more.
    let mut q = s.world.query::<&mut Material3d>();
    q.iter_mut(&mut s.world).for_each(|mut m| m.0 = b);
    s.update();
    build(&mut plan, &s);
    assert_eq!(
        shared(&plan, &s),
        [true, true],
        "every item of the other material"
    );
    assert!(
        plan.material_at.one_value(),
        "one material across the draws"
    );

    // Without the setting no draw shares, and the keys say so.
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    plan.build(
        s.frame(),
        false,
        1,
        format,
        false,
        LightingRate::PerPixel,
        true,
        false,
        false,
    );
    assert!(
        plan.batches
            .iter()
            .all(|b| !b.key.shared_material && b.material_entry.is_none()),
        "share_materials off"
    );
}

/// Every key says whether the frame's exposure is exactly 1, and a frame whose exposure
/// crosses that line rebuilds the plan (a change that stays on one side does not).
#[test]
fn the_keys_follow_whether_the_exposure_is_exactly_one() {
    let mut s = eyelet_testkit::scenes::shading(ShadingModel::BlinnPhong);
    let mut plan = Plan::default();
    for (exposure, unit, rebuilt) in [
        (1.0, true, true),
        (1.0, true, false),
        (0.5, false, true),
        (0.7, false, false),
        (1.0, true, true),
    ] {
        s.world.insert_resource(eyelet_scene::Exposure(exposure));
        s.update();
        build(&mut plan, &s);
        assert!(!plan.batches.is_empty(), "the scene draws something");
        assert!(
            plan.batches.iter().all(|b| b.key.unit_exposure == unit),
            "exposure {exposure}: expected every key's unit_exposure {unit}"
        );
        assert_eq!(plan.rebuilt, rebuilt, "exposure {exposure}: rebuilt");
    }
}

/// The keys say the views' clip z is a constant exactly where every view's third row is
/// `(0, 0, 0, c)`, the depth written by the fragment stage or not: a view with a clip z that
/// varies builds the general pipelines.
#[test]
fn the_keys_say_the_clip_z_is_constant_only_for_views_whose_third_row_is_constant() {
    let s = eyelet_testkit::scenes::shading(ShadingModel::Lambert);
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let rate = LightingRate::PerPixel;
    let constant = |plan: &Plan| {
        assert!(!plan.batches.is_empty(), "the scene draws something");
        let keys: Vec<bool> = plan.batches.iter().map(|b| b.key.constant_clip_z).collect();
        assert!(
            keys.iter().all(|&k| k == keys[0]),
            "one answer per frame: {keys:?}"
        );
        keys[0]
    };
    let mut plan = Plan::default();
    plan.build(s.frame(), false, 1, format, true, rate, true, true, false);
    assert!(
        constant(&plan),
        "the engine's projection, the fragment depth written"
    );
    plan.build(s.frame(), false, 1, format, false, rate, true, true, false);
    assert!(
        constant(&plan),
        "the engine's projection, the depth rasterized"
    );
    let mut varying = s.frame().clone();
    varying.views[1].clip_from_origin.z_axis.z = 1e-3;
    plan.build(&varying, false, 1, format, true, rate, true, true, false);
    assert!(plan.rebuilt && !constant(&plan), "one view's clip z varies");
}
