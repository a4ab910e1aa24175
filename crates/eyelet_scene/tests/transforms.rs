//! Placement: hierarchy propagation, precision far from the origin, rotation drift, normals.

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::{DAffine3, DMat3, DQuat, DVec3, Mat3, Vec3};
use proptest::prelude::*;

fn world_and_schedule() -> (World, Schedule) {
    let mut world = World::new();
    init_scene(&mut world);
    let mut schedule = Schedule::default();
    add_scene_systems(&mut schedule);
    (world, schedule)
}

#[test]
fn thousand_deep_chain_matches_f64_composition_within_1e_minus_5_relative() {
    let (mut world, mut schedule) = world_and_schedule();
    let step = Transform::from_xyz(0.01, 0.002, -0.003)
        .with_rotation(DQuat::from_euler(glam::EulerRot::YXZ, 0.003, -0.002, 0.001))
        .with_scale(DVec3::new(1.0005, 0.9996, 1.0002));
    let mut parent = world.spawn(step).id();
    let mut expected = step.to_affine();
    for _ in 1..1000 {
        parent = world.spawn((step, ChildOf(parent))).id();
        expected *= step.to_affine();
    }
    schedule.run(&mut world);
    let got = world.get::<GlobalTransform>(parent).unwrap().affine();
    let scale = expected.translation.length();
    let err = (got.translation - expected.translation).length() / scale;
    assert!(
        err < 1e-5,
        "leaf translation relative error {err:e}, expected < 1e-5"
    );
    let m_err = (got.matrix3 - expected.matrix3)
        .abs()
        .to_cols_array()
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    assert!(m_err < 1e-5, "leaf linear part differs by {m_err:e}");
}

#[test]
fn scene_10000_km_from_origin_keeps_sub_millimetre_relative_placement() {
    let (mut world, mut schedule) = world_and_schedule();
    let far = DVec3::new(1.0e7, -3.0e6, 7.0e6); // about 10,000 km
    let mesh = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::cube(0.1))
        .unwrap();
    let material = world
        .resource_mut::<Assets<Material>>()
        .insert(Material::default())
        .unwrap();
    let root = world.spawn(Transform::from_translation(far)).id();
    let a = world
        .spawn((
            Mesh3d(mesh),
            Material3d(material),
            Transform::from_xyz(0.0, 0.0, -1.0),
            ChildOf(root),
        ))
        .id();
    let b = world
        .spawn((
            Mesh3d(mesh),
            Material3d(material),
            Transform::from_xyz(0.0001, 0.0, -1.0),
            ChildOf(root),
        ))
        .id();
    world.insert_resource(StereoView::from_head(
        far,
        DQuat::IDENTITY,
        0.063,
        Fov::symmetric(1.6, 1.6),
    ));
    schedule.run(&mut world);
    let ga = world.get::<GlobalTransform>(a).unwrap().translation();
    let gb = world.get::<GlobalTransform>(b).unwrap().translation();
    let d = (gb - ga).x;
    assert!(
        (d - 0.0001).abs() < 1e-6,
        "world separation {d} m, expected 0.0001 m"
    );
    let frame = world.resource::<GatheredFrame>();
    assert_eq!(frame.items.len(), 2, "both cubes in view");
    assert!(
        frame.render_origin.distance(far) < 1.0,
        "render origin {} did not follow the head",
        frame.render_origin
    );
    let pa = frame
        .items
        .iter()
        .find(|i| i.entity == a)
        .unwrap()
        .origin_from_local
        .w_axis;
    let pb = frame
        .items
        .iter()
        .find(|i| i.entity == b)
        .unwrap()
        .origin_from_local
        .w_axis;
    let rel = (pb - pa).x;
    assert!(
        (rel - 0.0001).abs() < 1e-6,
        "f32 origin-relative separation {rel} m, expected 0.0001 m"
    );
    // The f32 view matrix relative to the origin places the cube where f64 does.
    let view = &frame.views[0];
    let c64 = view.clip_from_world * ga.extend(1.0);
    let c32 = view.clip_from_origin * pa;
    let ndc_err = (c64.truncate() / c64.w - (c32.truncate() / c32.w).as_dvec3()).length();
    assert!(
        ndc_err < 1e-5,
        "f32 and f64 clip positions differ by {ndc_err:e} in NDC"
    );
}

#[test]
fn million_composed_small_rotations_stay_unit_length() {
    let mut t = Transform::IDENTITY;
    let delta = DQuat::from_axis_angle(DVec3::new(0.3, 1.0, -0.2).normalize(), 1e-3);
    for _ in 0..1_000_000 {
        t.rotate(delta);
    }
    let drift = (t.rotation.length() - 1.0).abs();
    assert!(drift < 1e-6, "| |q| - 1 | = {drift:e} after 1e6 rotations");
    // The f32 path, renormalized each step the same way, also holds.
    let mut q = glam::Quat::IDENTITY;
    let d32 = delta.as_quat();
    for _ in 0..1_000_000 {
        q = (d32 * q).normalize();
    }
    let drift32 = (q.length() - 1.0).abs();
    assert!(drift32 < 1e-6, "f32 | |q| - 1 | = {drift32:e}");
}

#[test]
fn propagation_leaves_untouched_subtree_unwritten() {
    let (mut world, mut schedule) = world_and_schedule();
    let moved_root = world.spawn(Transform::from_xyz(1.0, 0.0, 0.0)).id();
    let moved_child = world
        .spawn((Transform::from_xyz(0.0, 1.0, 0.0), ChildOf(moved_root)))
        .id();
    let still_root = world.spawn(Transform::from_xyz(-1.0, 0.0, 0.0)).id();
    let still_child = world
        .spawn((Transform::from_xyz(0.0, 1.0, 0.0), ChildOf(still_root)))
        .id();
    let still_grandchild = world
        .spawn((Transform::IDENTITY, ChildOf(still_child)))
        .id();
    schedule.run(&mut world);
    let tick = world.change_tick();
    world.increment_change_tick();

    world
        .get_mut::<Transform>(moved_root)
        .unwrap()
        .translation
        .x = 2.0;
    schedule.run(&mut world);

    let changed = |world: &World, e: Entity| {
        world
            .entity(e)
            .get_change_ticks::<GlobalTransform>()
            .unwrap()
            .is_changed(tick, world.read_change_tick())
    };
    assert!(
        changed(&world, moved_root),
        "moved root's GlobalTransform should be rewritten"
    );
    assert!(
        changed(&world, moved_child),
        "moved root's child should be rewritten"
    );
    for e in [still_root, still_child, still_grandchild] {
        assert!(
            !changed(&world, e),
            "entity {e} in an untouched subtree was rewritten"
        );
    }
    let g = world
        .get::<GlobalTransform>(moved_child)
        .unwrap()
        .translation();
    assert_eq!(g, DVec3::new(2.0, 1.0, 0.0));
}

#[test]
fn reparenting_and_orphaning_recompute_the_subtree() {
    let (mut world, mut schedule) = world_and_schedule();
    let a = world.spawn(Transform::from_xyz(10.0, 0.0, 0.0)).id();
    let b = world.spawn(Transform::from_xyz(0.0, 10.0, 0.0)).id();
    let child = world
        .spawn((Transform::from_xyz(1.0, 0.0, 0.0), ChildOf(a)))
        .id();
    schedule.run(&mut world);
    assert_eq!(
        world.get::<GlobalTransform>(child).unwrap().translation(),
        DVec3::new(11.0, 0.0, 0.0)
    );
    world.entity_mut(child).insert(ChildOf(b));
    schedule.run(&mut world);
    assert_eq!(
        world.get::<GlobalTransform>(child).unwrap().translation(),
        DVec3::new(1.0, 10.0, 0.0)
    );
    world.entity_mut(child).remove::<ChildOf>();
    schedule.run(&mut world);
    assert_eq!(
        world.get::<GlobalTransform>(child).unwrap().translation(),
        DVec3::new(1.0, 0.0, 0.0)
    );
}

#[test]
fn normal_matrix_of_zero_scale_is_zero_not_nan() {
    let g = GlobalTransform(DAffine3::from_scale(DVec3::new(1.0, 0.0, 1.0)));
    assert_eq!(g.normal_matrix(), DMat3::ZERO);
    assert!(GlobalTransform(DAffine3::from_scale(DVec3::new(-1.0, 1.0, 1.0))).is_mirrored());
}

fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    eyelet_shading::vector::f64::angle_between(a, b).to_degrees()
}

proptest! {
    /// The f32 normal matrix the GPU gets, applied to f32 normals, stays within 0.05° of
    /// the f64 inverse-transpose, for non-uniform and negative scales.
    #[test]
    fn f32_normals_under_nonuniform_and_negative_scale_match_f64_within_0_05_degrees(
        sx in prop_oneof![-10.0..-0.1f64, 0.1..10.0f64],
        sy in prop_oneof![-10.0..-0.1f64, 0.1..10.0f64],
        sz in prop_oneof![-10.0..-0.1f64, 0.1..10.0f64],
        yaw in -3.2..3.2f64, pitch in -1.5..1.5f64, roll in -3.2..3.2f64,
        nx in -1.0..1.0f64, ny in -1.0..1.0f64, nz in -1.0..1.0f64,
    ) {
        let n = DVec3::new(nx, ny, nz);
        prop_assume!(n.length() > 0.1);
        let n = n.normalize();
        let rot = DQuat::from_euler(glam::EulerRot::YXZ, yaw, pitch, roll);
        let g = GlobalTransform(DAffine3::from_scale_rotation_translation(DVec3::new(sx, sy, sz), rot, DVec3::ZERO));
        let exact = (g.0.matrix3.inverse().transpose() * n).normalize();
        let m32: Mat3 = g.normal_matrix().as_mat3();
        let got = (m32 * n.as_vec3()).normalize().as_dvec3();
        let err = angle_deg(exact, got);
        prop_assert!(err < 0.05, "normal off by {}° (exact {}, f32 {})", err, exact, got);
        // And the normal stays perpendicular to a transformed tangent.
        let t = n.any_orthonormal_vector();
        let tw = g.0.matrix3 * t;
        prop_assert!(exact.dot(tw.normalize()).abs() < 1e-9);
        let _ = Vec3::ZERO;
    }
}
