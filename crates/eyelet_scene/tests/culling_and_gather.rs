//! Stereo culling and the gathered frame (its lights: `gathered_lights.rs`).

mod common;

use common::CubeScene;
use eyelet_scene::*;
use glam::{DVec3, Vec3};

#[test]
fn entity_behind_the_head_is_not_gathered() {
    let mut s = CubeScene::new();
    let front = s.cube(DVec3::new(0.0, 1.6, -2.0));
    let behind = s.cube(DVec3::new(0.0, 1.6, 2.0));
    let got = s.gathered();
    assert!(got.contains(&front), "the cube in front was culled");
    assert!(
        !got.contains(&behind),
        "the cube behind the head was gathered"
    );
    assert_eq!(s.world.resource::<GatheredFrame>().culled, 1);
}

#[test]
fn entity_far_outside_both_frusta_is_not_gathered() {
    let mut s = CubeScene::new();
    let far_left = s.cube(DVec3::new(-500.0, 1.6, -1.0));
    let far_up = s.cube(DVec3::new(0.0, 400.0, -1.0));
    let far_away_in_view = s.cube(DVec3::new(0.0, 1.6, -1.0e6));
    let got = s.gathered();
    assert!(
        !got.contains(&far_left) && !got.contains(&far_up),
        "lateral outliers gathered: {got:?}"
    );
    assert!(
        got.contains(&far_away_in_view),
        "the far plane is at infinity: a distant cube in view must be kept"
    );
}

#[test]
fn entity_seen_by_only_one_eye_is_gathered() {
    let mut s = CubeScene::new();
    // Narrow asymmetric FOVs: the left eye sees further left than the right eye.
    let fov_left = Fov {
        angle_left: -0.6,
        angle_right: 0.1,
        angle_up: 0.3,
        angle_down: -0.3,
    };
    let fov_right = Fov {
        angle_left: -0.1,
        angle_right: 0.6,
        angle_up: 0.3,
        angle_down: -0.3,
    };
    let mut view = *s.world.resource::<StereoView>();
    view.eyes[0].fov = fov_left;
    view.eyes[1].fov = fov_right;
    s.world.insert_resource(view);
    // At 2 m, x = -0.9 m is at about -24° from the left eye (inside -34°) and outside the
    // right eye's -5.7°; mirrored for the right.
    let left_only = s.cube(DVec3::new(-0.9, 1.6, -2.0));
    let right_only = s.cube(DVec3::new(0.9, 1.6, -2.0));
    let neither = s.cube(DVec3::new(3.0, 1.6, -2.0));
    let left_frustum = Frustum::from_eye(&view.eyes[0], view.near);
    let right_frustum = Frustum::from_eye(&view.eyes[1], view.near);
    let got = s.gathered();
    let bounds = |e| *s.world.get::<WorldBounds>(e).unwrap();
    assert!(
        left_frustum.intersects(&bounds(left_only))
            && !right_frustum.intersects(&bounds(left_only))
    );
    assert!(
        right_frustum.intersects(&bounds(right_only))
            && !left_frustum.intersects(&bounds(right_only))
    );
    assert!(
        got.contains(&left_only),
        "seen by the left eye only, but culled"
    );
    assert!(
        got.contains(&right_only),
        "seen by the right eye only, but culled"
    );
    assert!(!got.contains(&neither), "seen by neither eye, but gathered");
}

#[test]
fn hidden_entity_and_entity_with_removed_mesh_are_not_gathered() {
    let mut s = CubeScene::new();
    let hidden = s.cube(DVec3::new(0.0, 1.6, -2.0));
    s.world.entity_mut(hidden).insert(Visibility::Hidden);
    let other_mesh = s
        .world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::cube(0.3))
        .unwrap();
    let orphan = s
        .world
        .spawn((
            Mesh3d(other_mesh),
            Material3d(s.material),
            Transform::from_xyz(0.5, 1.6, -2.0),
        ))
        .id();
    s.schedule.run(&mut s.world);
    s.world.resource_mut::<Assets<Mesh>>().remove(other_mesh);
    let got = s.gathered();
    assert!(
        !got.contains(&hidden) && !got.contains(&orphan),
        "gathered {got:?}"
    );
}

#[test]
fn gathered_items_carry_depth_features_and_light_lists() {
    let mut s = CubeScene::new();
    let near = s.cube(DVec3::new(0.0, 1.6, -1.0));
    // Beside the near cube's line of sight, which would hide it from occlusion culling.
    let far = s.cube(DVec3::new(0.8, 1.6, -5.0));
    let sun = s
        .world
        .spawn(DirectionalLight {
            color: Vec3::ONE,
            illuminance: 1.0,
        })
        .id();
    let short = s
        .world
        .spawn((
            PointLight {
                color: Vec3::X,
                intensity: 5.0,
                range: Some(1.0),
            },
            Transform::from_xyz(0.0, 1.6, -1.5),
        ))
        .id();
    s.gathered();
    let frame = s.world.resource::<GatheredFrame>();
    assert_eq!(frame.lights.len(), 2);
    let item = |e| frame.items.iter().find(|i| i.entity == e).unwrap();
    assert!(
        item(near).view_depth < item(far).view_depth,
        "near {} far {}",
        item(near).view_depth,
        item(far).view_depth
    );
    assert!((item(far).view_depth - 5.0).abs() < 1e-9);
    let names = |e| {
        frame
            .lights_of(item(e))
            .iter()
            .map(|&i| frame.lights[i as usize].entity)
            .collect::<Vec<_>>()
    };
    assert_eq!(
        names(near),
        vec![sun, short],
        "the near cube is within the point light's range"
    );
    assert_eq!(
        names(far),
        vec![sun],
        "the far cube is beyond the point light's 1 m range"
    );
    let f = item(near).features;
    assert_eq!(
        (
            f.pass,
            f.model,
            f.textured,
            f.vertex_colors,
            f.double_sided,
            f.mirrored
        ),
        (
            DrawPass::Opaque,
            ShadingModel::BlinnPhong,
            false,
            false,
            false,
            false
        )
    );
}

#[test]
fn static_scene_reports_no_changes_on_its_second_frame() {
    let mut s = CubeScene::new();
    s.cube(DVec3::new(0.0, 1.6, -2.0));
    s.world.spawn((
        PointLight {
            color: Vec3::ONE,
            intensity: 1.0,
            range: None,
        },
        Transform::from_xyz(0.0, 3.0, 0.0),
    ));
    s.gathered();
    let first = s.world.resource::<GatheredFrame>().changes;
    assert!(
        first.items && first.lights,
        "first frame must report everything as changed: {first:?}"
    );
    s.gathered();
    let second = s.world.resource::<GatheredFrame>().changes;
    assert_eq!(
        second,
        FrameChanges::default(),
        "a static scene changed on frame 2"
    );
    // Moving the head alone changes nothing either (views are not scene data).
    s.world.resource_mut::<StereoView>().eyes[0].position.x += 0.01;
    s.gathered();
    assert_eq!(
        s.world.resource::<GatheredFrame>().changes,
        FrameChanges::default()
    );
    // A material edit does.
    let m = s.material;
    s.world
        .resource_mut::<Assets<Material>>()
        .modify(m, |m| m.ns = 8.0)
        .unwrap();
    s.gathered();
    assert!(s.world.resource::<GatheredFrame>().changes.items);
}

#[test]
fn render_origin_recentres_only_after_the_head_moves_far() {
    let mut s = CubeScene::new();
    s.cube(DVec3::new(0.0, 1.6, -2.0));
    s.gathered();
    assert_eq!(s.world.resource::<RenderOrigin>().origin, DVec3::ZERO);
    let mut view = *s.world.resource::<StereoView>();
    for eye in &mut view.eyes {
        eye.position.x += 100.0;
    }
    s.world.insert_resource(view);
    s.gathered();
    assert_eq!(
        s.world.resource::<RenderOrigin>().origin,
        DVec3::ZERO,
        "moved for a 100 m walk"
    );
    for eye in &mut view.eyes {
        eye.position.x += 1000.0;
    }
    s.world.insert_resource(view);
    s.gathered();
    let o = s.world.resource::<RenderOrigin>().origin;
    assert!(
        (o - view.head_position()).length() < 1e-9,
        "origin {o} did not jump to the head"
    );
    assert!(
        s.world.resource::<GatheredFrame>().changes.items,
        "recentring must re-upload placements"
    );
}

#[test]
fn stamps_count_changed_frames_so_a_skipped_render_cannot_lose_a_change() {
    let mut s = CubeScene::new();
    let cube = s.cube(DVec3::new(0.0, 1.6, -2.0));
    s.gathered();
    let first = s.world.resource::<GatheredFrame>().stamps;
    assert!(
        first.items != 0 && first.lights != 0,
        "the first frame changes everything"
    );
    s.gathered();
    assert_eq!(
        s.world.resource::<GatheredFrame>().stamps,
        first,
        "nothing changed"
    );
    s.world.get_mut::<Transform>(cube).unwrap().translation.x += 0.1;
    s.gathered(); // a renderer skips this frame
    s.gathered(); // and sees this one, whose flags are clear
    let frame = s.world.resource::<GatheredFrame>();
    assert_eq!(frame.changes, FrameChanges::default());
    assert_ne!(
        frame.stamps.items, first.items,
        "the move is in the items stamp"
    );
    assert_eq!(frame.stamps.lights, first.lights, "no light changed");
    // Another world's first frame never reuses a stamp.
    let mut other = CubeScene::new();
    other.cube(DVec3::new(0.0, 1.6, -2.0));
    other.gathered();
    let theirs = other.world.resource::<GatheredFrame>().stamps;
    assert!(theirs.items != first.items && theirs.items != frame.stamps.items);
}

#[test]
fn a_gathered_frames_clip_z_is_constant_and_a_hand_built_projections_is_not() {
    let mut s = CubeScene::new();
    s.cube(DVec3::new(0.0, 1.6, -2.0));
    s.gathered();
    let mut frame = s.world.resource::<GatheredFrame>().clone();
    assert_eq!(frame.views.len(), 2);
    assert!(
        frame.constant_clip_z(),
        "gather's infinite reversed-Z projection: third rows {:?}, {:?}",
        frame.views[0].clip_from_origin.row(2),
        frame.views[1].clip_from_origin.row(2)
    );
    frame.views[1].clip_from_origin.z_axis.z = 1e-3;
    assert!(
        !frame.constant_clip_z(),
        "one view's clip z varies with the point's z"
    );
}
