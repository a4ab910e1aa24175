//! Placement: hierarchy propagation, precision far from the origin, rotation drift, normals.

mod common;

use bevy_ecs::prelude::*;
use common::world_and_schedule;
use eyelet_scene::*;
use glam::{DAffine3, DMat3, DMat4, DQuat, DVec3, Mat3, Vec3};
use proptest::prelude::*;

/// One level's local-to-parent matrix, written out as translate · rotate · scale in `DMat4`
/// (independent of `Transform::to_affine` and `DAffine3`).
fn level_matrix(translation: DVec3, axis: DVec3, angle: f64, scale: DVec3) -> DMat4 {
    DMat4::from_translation(translation)
        * DMat4::from_axis_angle(axis.normalize(), angle)
        * DMat4::from_scale(scale)
}

/// The same level as a `Transform`.
fn level_transform(translation: DVec3, axis: DVec3, angle: f64, scale: DVec3) -> Transform {
    Transform::from_translation(translation)
        .with_rotation(DQuat::from_axis_angle(axis.normalize(), angle))
        .with_scale(scale)
}

/// The largest absolute difference between two matrices' entries.
fn max_abs_diff(a: DMat4, b: DMat4) -> f64 {
    (a - b)
        .to_cols_array()
        .iter()
        .fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn four_level_hierarchy_is_the_parent_first_product_of_translate_rotate_scale() {
    // Every level differs in rotation axis and angle, non-uniform scale and translation, so
    // the levels do not commute and every wrong order gives another matrix.
    let levels = [
        (
            DVec3::new(1.5, -0.25, 2.0),
            DVec3::Y,
            0.7,
            DVec3::new(2.0, 0.5, 1.0),
        ),
        (
            DVec3::new(0.3, 1.2, -0.8),
            DVec3::new(1.0, 0.2, -0.3),
            1.1,
            DVec3::new(0.6, 1.7, 1.3),
        ),
        (
            DVec3::new(-0.9, 0.4, 0.5),
            DVec3::new(0.2, -0.5, 1.0),
            -0.9,
            DVec3::new(1.4, 0.8, 0.45),
        ),
        (
            DVec3::new(0.25, -0.6, 1.1),
            DVec3::new(-0.7, 0.3, 0.4),
            2.3,
            DVec3::new(0.9, 1.25, 2.2),
        ),
    ];
    let (mut world, mut schedule) = world_and_schedule();
    let mut entities = Vec::new();
    for &(t, axis, angle, s) in &levels {
        let transform = level_transform(t, axis, angle, s);
        let e = match entities.last() {
            None => world.spawn(transform).id(),
            Some(&parent) => world.spawn((transform, ChildOf(parent))).id(),
        };
        entities.push(e);
    }
    schedule.run(&mut world);
    let [m0, m1, m2, m3] = levels.map(|(t, axis, angle, s)| level_matrix(t, axis, angle, s));
    let expected = [m0, m0 * m1, m0 * m1 * m2, m0 * m1 * m2 * m3];
    for (depth, (&e, &want)) in entities.iter().zip(&expected).enumerate() {
        let got = DMat4::from(world.get::<GlobalTransform>(e).unwrap().affine());
        let err = max_abs_diff(got, want);
        assert!(
            err < 1e-12,
            "depth {depth}: expected the product of levels 0..={depth}\n{want}\ngot (off by {err:e})\n{got}"
        );
    }
    // The check can fail: each wrong order lands far from the right product.
    let scale_first = |(t, axis, angle, s): (DVec3, DVec3, f64, DVec3)| {
        DMat4::from_scale(s)
            * DMat4::from_axis_angle(axis.normalize(), angle)
            * DMat4::from_translation(t)
    };
    let [w0, w1, w2, w3] = levels.map(scale_first);
    let wrong = [
        ("child first", m3 * m2 * m1 * m0),
        (
            "scale · rotate · translate in each level",
            w0 * w1 * w2 * w3,
        ),
        ("two middle levels swapped", m0 * m2 * m1 * m3),
    ];
    for (what, w) in wrong {
        let d = max_abs_diff(w, expected[3]);
        assert!(
            d > 0.1,
            "{what}: expected a wrong order to move the leaf by more than 0.1, it moves it by {d:e}"
        );
    }
}

#[test]
fn thousand_deep_chain_of_distinct_levels_matches_the_f64_product_within_1e_minus_5_relative() {
    let (mut world, mut schedule) = world_and_schedule();
    // Level i: its own small translation, rotation about its own axis, non-uniform scale.
    let level = |i: usize| {
        let f = i as f64;
        (
            DVec3::new(
                0.01 + 0.002 * (0.9 * f).sin(),
                0.002 * (0.7 * f).cos(),
                -0.003 + 0.001 * (1.3 * f).sin(),
            ),
            DVec3::new((0.37 * f).cos(), 1.0, (0.11 * f).sin()),
            0.003 * (0.53 * f).cos() + 0.001,
            DVec3::new(
                1.0 + 0.0005 * (0.29 * f).sin(),
                1.0 - 0.0004 * (0.41 * f).cos(),
                1.0 + 0.0002 * (0.23 * f).sin(),
            ),
        )
    };
    let mut parent = None;
    let mut expected = DMat4::IDENTITY;
    let mut child_first = DMat4::IDENTITY;
    for i in 0..1000 {
        let (t, axis, angle, s) = level(i);
        let transform = level_transform(t, axis, angle, s);
        let e = match parent {
            None => world.spawn(transform).id(),
            Some(p) => world.spawn((transform, ChildOf(p))).id(),
        };
        parent = Some(e);
        let m = level_matrix(t, axis, angle, s);
        expected *= m;
        child_first = m * child_first;
    }
    schedule.run(&mut world);
    let got = DMat4::from(
        world
            .get::<GlobalTransform>(parent.unwrap())
            .unwrap()
            .affine(),
    );
    let scale = expected.w_axis.truncate().length();
    let err = (got.w_axis - expected.w_axis).truncate().length() / scale;
    assert!(
        err < 1e-5,
        "leaf translation: expected {} within 1e-5 relative, got {} ({err:e})",
        expected.w_axis.truncate(),
        got.w_axis.truncate()
    );
    let linear = |m: DMat4| DMat4::from_mat3(DMat3::from_mat4(m));
    let m_err = max_abs_diff(linear(got), linear(expected));
    assert!(
        m_err < 1e-5,
        "leaf linear part: expected within 1e-5, got off by {m_err:e}"
    );
    // The check can fail: composing child first moves the leaf by far more than it allows.
    let wrong = (child_first.w_axis - expected.w_axis).truncate().length() / scale;
    assert!(
        wrong > 1e-3,
        "child-first composition: expected a leaf off by more than 1e-3 relative, got {wrong:e}"
    );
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
        .origin_from_local(frame.render_origin)
        .w_axis;
    let pb = frame
        .items
        .iter()
        .find(|i| i.entity == b)
        .unwrap()
        .origin_from_local(frame.render_origin)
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

/// The largest distance between where `got` and `expected` send the unit axes and a
/// diagonal: how far apart the two orientations are, in radians for small differences.
fn orientation_error(got: DQuat, expected: DQuat) -> f64 {
    [DVec3::X, DVec3::Y, DVec3::Z, DVec3::ONE.normalize()]
        .into_iter()
        .map(|v| (got * v - expected * v).length())
        .fold(0.0, f64::max)
}

#[test]
fn million_small_rotations_equal_one_rotation_by_their_total_angle_and_stay_unit_length() {
    const STEPS: u32 = 1_000_000;
    let axis = DVec3::new(0.3, 1.0, -0.2).normalize();
    let delta = DQuat::from_axis_angle(axis, 1e-3);
    // Start turned about another axis, so `rotate` applying delta before rather than after
    // the current rotation gives another orientation.
    let start = DQuat::from_axis_angle(DVec3::new(1.0, 0.0, 0.4).normalize(), 0.8);
    let mut t = Transform::IDENTITY.with_rotation(start);
    for _ in 0..STEPS {
        t.rotate(delta);
    }
    let drift = (t.rotation.length() - 1.0).abs();
    assert!(
        drift < 1e-12,
        "| |q| - 1 |: expected below 1e-12 after 1e6 rotations, got {drift:e}"
    );
    let exact = DQuat::from_axis_angle(axis, f64::from(STEPS) * 1e-3) * start;
    // 2.1e-12 measured: each renormalized product rounds by about 1e-16.
    let err = orientation_error(t.rotation, exact);
    assert!(
        err < 1e-10,
        "f64: expected the orientation of one 1000 rad turn within 1e-10, got {err:e} off"
    );
    let applied_first = start * DQuat::from_axis_angle(axis, f64::from(STEPS) * 1e-3);
    let wrong = orientation_error(applied_first, exact);
    assert!(
        wrong > 0.1,
        "delta applied before the start: expected another orientation, got one {wrong:e} off"
    );

    // The f32 path, renormalized each step the same way, against the exact turn by the
    // rotation its rounded delta really is (its own axis and angle, in f64).
    let d32 = delta.as_quat();
    let mut q = start.as_quat();
    for _ in 0..STEPS {
        q = (d32 * q).normalize();
    }
    let drift32 = (q.length() - 1.0).abs();
    assert!(
        drift32 < 1e-6,
        "f32 | |q| - 1 |: expected below 1e-6, got {drift32:e}"
    );
    let (axis32, angle32) = d32.as_dquat().normalize().to_axis_angle();
    let exact32 =
        DQuat::from_axis_angle(axis32, f64::from(STEPS) * angle32) * start.as_quat().as_dquat();
    // 4.9e-3 measured: f32 products round by about 6e-8 each, a million times over.
    let err32 = orientation_error(q.as_dquat(), exact32);
    assert!(
        err32 < 1e-2,
        "f32: expected the orientation of its delta's 1e6 turns within 1e-2, got {err32:e} off"
    );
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
    // A fixed seed, so CI never refuses a landing for a case no change of its own made fail;
    // PROPTEST_RNG_SEED (and PROPTEST_CASES) search further.
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x7A45_F02E),
        ..ProptestConfig::default()
    })]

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
