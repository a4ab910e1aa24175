//! Incremental frames: among 100,000 still entities, one change (a transform, a material or
//! mesh handle, a light, a despawn, a spawn, a reparent, hiding) shows in the very next
//! gathered frame, exactly as a full rebuild of every item would give it; and a frame in
//! which nothing changed changes no stamp.
//!
//! The oracle: the incremental frame's items (keyed by entity, with their light lists) are
//! compared with those of a rebuild forced by touching the material store, which makes
//! gather rebuild every item from the components.

mod common;
#[path = "incremental/scene.rs"]
mod scene;

use std::collections::BTreeMap;

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::{DMat3, DVec3, Vec3};
use scene::{N, Scene, assert_same_as_rebuilt, restamped, scene};

#[test]
fn a_still_frame_among_100k_entities_changes_no_stamp_and_no_item() {
    let mut s = scene();
    let before = s.frame().clone();
    assert_eq!(before.items.len(), N, "every cube is in view");
    s.update();
    let after = s.frame();
    assert_eq!(
        after.stamps, before.stamps,
        "nothing changed, so no stamp moves"
    );
    assert!(
        !after.changes.items && !after.changes.lights,
        "{:?}",
        after.changes
    );
    assert_eq!(restamped(&before, after), 0);
}

#[test]
fn moving_one_of_100k_entities_restamps_only_its_item_on_the_next_frame() {
    let mut s = scene();
    let before = s.frame().clone();
    let e = s.entities[12_345];
    s.world.get_mut::<Transform>(e).unwrap().translation.y += 0.03;
    s.update();
    let item = s.item(e).expect("still in view");
    let want = s.world.get::<GlobalTransform>(e).unwrap().affine();
    assert_eq!(
        item.world_from_local, want,
        "the item follows the transform"
    );
    assert!(s.frame().changes.items);
    assert_ne!(s.frame().stamps.items, before.stamps.items);
    assert_eq!(
        restamped(&before, s.frame()),
        1,
        "only the moved item is restamped"
    );
    assert_eq!(
        s.frame().stamps.order,
        before.stamps.order,
        "3 cm is within the depth slack"
    );
    assert_eq!(
        s.frame().stamps.light_lists,
        before.stamps.light_lists,
        "its light list (the sun alone) is unchanged, so the light-list stamp is kept"
    );
    assert_same_as_rebuilt(&mut s, "one moved");
}

#[test]
fn moving_all_100k_entities_updates_their_items_in_place_exactly_as_a_rebuild() {
    // The placement-only path of gather: every entity moves, one starts mirroring, one
    // collapses to a zero scale, one moves into a short-range lamp's reach.
    let mut s = scene();
    s.world.spawn((
        PointLight {
            range: Some(0.1),
            ..PointLight::default()
        },
        Transform::from_xyz(0.0, 0.0, -2.8),
    ));
    s.update();
    let before = s.frame().clone();
    for mut t in s
        .world
        .query_filtered::<&mut Transform, With<Mesh3d>>()
        .iter_mut(&mut s.world)
    {
        t.translation.x += 0.01;
    }
    let (mirrored, flat, lit) = (s.entities[10], s.entities[20], s.entities[30]);
    s.world.get_mut::<Transform>(mirrored).unwrap().scale = DVec3::new(-1.0, 1.0, 1.0);
    s.world.get_mut::<Transform>(flat).unwrap().scale = DVec3::ZERO;
    s.world.get_mut::<Transform>(lit).unwrap().translation = DVec3::new(0.0, 0.0, -2.8);
    s.update();
    assert_eq!(
        restamped(&before, s.frame()),
        N,
        "every moved item is restamped"
    );
    let item = s.item(mirrored).unwrap();
    assert!(item.features.mirrored, "the mirrored cube's item mirrors");
    assert_eq!(s.item(flat).unwrap().normal_from_local(), DMat3::ZERO);
    assert_eq!(
        s.frame().lights_of(s.item(lit).unwrap()).len(),
        2,
        "the cube moved to the lamp has the sun and the lamp"
    );
    assert_ne!(
        s.frame().stamps.order,
        before.stamps.order,
        "mirroring re-sorts"
    );
    assert_same_as_rebuilt(&mut s, "all moved");
}

#[test]
fn changing_one_material_handle_among_100k_shows_on_the_next_frame() {
    let mut s = scene();
    let e = s.entities[777];
    s.world.get_mut::<Material3d>(e).unwrap().0 = s.blue;
    let before = s.frame().clone();
    s.update();
    let item = s.item(e).unwrap();
    assert_eq!(item.material, s.blue);
    assert_eq!(item.features.model, ShadingModel::BlinnPhong);
    assert_eq!(restamped(&before, s.frame()), 1);
    assert_ne!(
        s.frame().stamps.order,
        before.stamps.order,
        "a new run: a new order"
    );
    assert_same_as_rebuilt(&mut s, "one material handle");
}

#[test]
fn changing_one_mesh_handle_among_100k_updates_its_bounds_and_item() {
    let mut s = scene();
    let e = s.entities[50_000];
    s.world.get_mut::<Mesh3d>(e).unwrap().0 = s.big;
    s.update();
    let item = s.item(e).unwrap();
    assert_eq!(item.mesh, s.big);
    let b = s.world.get::<WorldBounds>(e).unwrap();
    assert!(
        (b.half_extents - DVec3::splat(0.3)).abs().max_element() < 1e-6,
        "bounds follow the new mesh: {b:?}"
    );
    assert_same_as_rebuilt(&mut s, "one mesh handle");
    let _ = s.cube;
}

#[test]
fn a_light_moved_among_100k_entities_rewrites_the_lists_it_reaches() {
    let mut s = scene();
    let lamp = s.lamp(1.0, 0.3, DVec3::new(-2.5, -0.9, -3.0));
    s.update();
    let reached = |s: &Scene| {
        s.frame()
            .items
            .iter()
            .filter(|i| s.frame().lights_of(i).len() == 2)
            .count()
    };
    let near_corner = reached(&s);
    assert!(
        near_corner > 0 && near_corner < 200,
        "{near_corner} reached"
    );
    // The corner cube steps out of the lamp's reach (and back): only its list changes,
    // which renews the light-list stamp.
    let corner = s.entities[0];
    for (dx, lights) in [(1.0, 1), (-1.0, 2)] {
        let before = s.frame().stamps;
        s.world.get_mut::<Transform>(corner).unwrap().translation.x += dx;
        s.update();
        let item = s.item(corner).unwrap();
        assert_eq!(s.frame().lights_of(item).len(), lights, "moved by {dx} m");
        assert!(!s.frame().changes.lights, "no light changed");
        assert_ne!(
            s.frame().stamps.light_lists,
            before.light_lists,
            "the corner cube's list changed (moved by {dx} m): a new light-list stamp"
        );
    }
    s.world.get_mut::<Transform>(lamp).unwrap().translation = DVec3::new(2.5, 4.0, -3.0);
    s.update();
    assert!(s.frame().changes.lights);
    let item = s.item(s.entities[0]).unwrap();
    assert_eq!(
        s.frame().lights_of(item).len(),
        1,
        "the corner cube lost the lamp"
    );
    assert_same_as_rebuilt(&mut s, "a moved light");
}

#[test]
fn a_lantern_carried_through_100k_still_entities_restamps_only_the_items_it_reaches() {
    let mut s = scene();
    let lantern = s.lamp(1.0, 0.3, DVec3::new(-2.5, -0.9, -3.0));
    s.update();
    // Carried along the block's front face, 10 cm a frame, then made brighter and redder
    // where it stands: the same light with other values, every frame. (Each step ends with
    // a forced rebuild, the oracle: a new base.)
    for step in 0..8 {
        let before = s.frame().clone();
        let base = before.stamps.base;
        if step < 6 {
            s.world.get_mut::<Transform>(lantern).unwrap().translation.x += 0.1;
        } else {
            let mut l = s.world.get_mut::<PointLight>(lantern).unwrap();
            l.intensity *= 2.0;
            l.color = Vec3::new(1.0, 0.5, 0.5);
        }
        s.update();
        let after = s.frame();
        assert!(after.changes.lights, "step {step}: the light changed");
        assert_eq!(
            after.stamps.base, base,
            "step {step}: no rebuild of every item"
        );
        let lists = |f: &GatheredFrame| -> BTreeMap<Entity, Vec<u32>> {
            f.items
                .iter()
                .map(|i| (i.entity, f.lights_of(i).to_vec()))
                .collect()
        };
        let (was, is) = (lists(&before), lists(after));
        let relisted = is.iter().filter(|(e, l)| was.get(e) != Some(l)).count();
        let restamps = restamped(&before, after);
        assert!(
            restamps < 500 && restamps >= relisted,
            "step {step}: {restamps} items restamped for {relisted} lists changed (of {N})"
        );
        if step < 6 {
            assert!(
                relisted > 0,
                "step {step}: the lantern's reach moved over new cubes"
            );
        }
        assert_same_as_rebuilt(&mut s, &format!("the lantern, step {step}"));
    }
    // The ambient light alone changes no item.
    let before = s.frame().clone();
    s.world.resource_mut::<AmbientLight>().intensity += 0.5;
    s.update();
    assert!(s.frame().changes.lights, "the ambient light changed");
    assert_eq!(
        restamped(&before, s.frame()),
        0,
        "no item for the ambient light"
    );
    assert_same_as_rebuilt(&mut s, "a brighter ambient light");
}

#[test]
fn a_lantern_carried_among_moving_entities_gives_the_rebuilt_lists() {
    let mut s = scene();
    let lantern = s.lamp(1.0, 0.3, DVec3::new(-2.5, -0.9, -3.0));
    s.update();
    // The lantern and the front row's first 40 cubes move in the same frame, the cubes
    // against the lantern: a cube both moved and reached by the changed light is visited
    // once, as moved, with this frame's lights.
    for step in 0..6 {
        let dx = if step % 2 == 0 { 0.07 } else { -0.03 };
        s.world.get_mut::<Transform>(lantern).unwrap().translation.x += 0.1;
        for &e in &s.entities[..40] {
            s.world.get_mut::<Transform>(e).unwrap().translation.x -= dx;
        }
        s.update();
        assert!(s.frame().changes.lights, "step {step}: the light changed");
        let reached = s.entities[..40]
            .iter()
            .filter(|&&e| s.item(e).is_some_and(|i| s.frame().lights_of(i).len() == 2))
            .count();
        assert!(
            reached > 0,
            "step {step}: some moved cube is in the lantern's reach"
        );
        assert_same_as_rebuilt(&mut s, &format!("lantern and cubes, step {step}"));
    }
}

#[test]
fn a_light_moved_where_some_list_is_cut_still_gives_the_rebuilt_lists() {
    let mut s = scene();
    s.world.insert_resource(MaxLightsPerItem(1));
    let lamps: Vec<Entity> = (0..3)
        .map(|k| {
            s.lamp(
                1.0 + k as f32,
                0.4,
                DVec3::new(-2.5 + 0.1 * k as f64, -0.9, -3.0),
            )
        })
        .collect();
    s.update();
    assert!(
        s.frame().lights_cut > 0,
        "the sun and the lamps crowd the corner"
    );
    for step in 0..3 {
        s.world
            .get_mut::<Transform>(lamps[1])
            .unwrap()
            .translation
            .y += 0.1;
        s.update();
        assert_same_as_rebuilt(&mut s, &format!("a crowded corner, step {step}"));
    }
}

#[test]
fn a_step_back_among_100k_entities_recomputes_the_sort_depths_over_a_few_frames() {
    let mut s = scene();
    let base = s.frame().stamps.base;
    // A step back past the head's slack, then still: the depths are swept, a share of the
    // items a frame, and no item is rebuilt.
    for eye in &mut s.world.resource_mut::<StereoView>().eyes {
        eye.position.z += 2.0 * HEAD_SLACK;
    }
    let share = N.div_ceil(SWEEP_FRAMES);
    for frame in 0..SWEEP_FRAMES {
        let before = s.frame().clone();
        s.update();
        let restamps = restamped(&before, s.frame());
        assert!(
            restamps > 0 && restamps <= share.max(4096),
            "frame {frame}: {restamps} items restamped, a sweep's share is {share}"
        );
        assert_eq!(s.frame().stamps.base, base, "frame {frame}: no rebuild");
    }
    let view = s.world.resource::<StereoView>();
    let (head, forward) = (view.head_position(), view.head_forward());
    for item in &s.frame().items {
        let b = s.world.get::<WorldBounds>(item.entity).unwrap();
        let exact = (b.center - head).dot(forward);
        assert_eq!(
            item.view_depth.to_bits(),
            exact.to_bits(),
            "after {SWEEP_FRAMES} frames every sort depth is exact: {} against {exact}",
            item.view_depth
        );
    }
    let before = s.frame().clone();
    s.update();
    assert_eq!(restamped(&before, s.frame()), 0, "the sweep is over");
    assert_same_as_rebuilt(&mut s, "a step back");
}

#[test]
fn despawning_and_spawning_among_100k_entities_show_on_the_next_frame() {
    let mut s = scene();
    let gone = s.entities[3];
    s.world.despawn(gone);
    let new = s
        .world
        .spawn((
            Mesh3d(s.cube),
            Material3d(s.blue),
            Transform::from_xyz(0.0, 1.6, -2.0),
        ))
        .id();
    s.update();
    assert!(s.item(gone).is_none(), "the despawned entity is not drawn");
    let item = s.item(new).expect("the spawned entity is drawn");
    assert_eq!(
        s.world.resource::<InstanceSlots>().get(new),
        Some(item.slot),
        "the new entity's item carries its slot"
    );
    assert_eq!(s.frame().items.len(), N);
    assert_same_as_rebuilt(&mut s, "despawn and spawn");
}

#[test]
fn reparenting_and_hiding_among_100k_entities_show_on_the_next_frame() {
    let mut s = scene();
    let parent = s.world.spawn(Transform::from_xyz(0.0, 0.5, 0.0)).id();
    let child = s.entities[10];
    let before = s.world.get::<GlobalTransform>(child).unwrap().translation();
    s.world.entity_mut(child).insert(ChildOf(parent));
    let hidden = s.entities[20];
    s.world.entity_mut(hidden).insert(Visibility::Hidden);
    s.update();
    let item = s.item(child).unwrap();
    assert_eq!(
        item.world_from_local.translation,
        before + DVec3::new(0.0, 0.5, 0.0),
        "the child follows its new parent"
    );
    assert!(s.item(hidden).is_none(), "a hidden entity is not drawn");
    assert_eq!(s.frame().culled, 1);
    // Moving the parent moves the child.
    s.world.get_mut::<Transform>(parent).unwrap().translation.x += 0.2;
    s.update();
    let item = s.item(child).unwrap();
    assert!(
        (item.world_from_local.translation - before - DVec3::new(0.2, 0.5, 0.0)).length() < 1e-12
    );
    // And back to a root.
    s.world.entity_mut(child).remove::<ChildOf>();
    s.update();
    assert_eq!(s.item(child).unwrap().world_from_local.translation, before);
    assert_same_as_rebuilt(&mut s, "reparented and hidden");
}

#[test]
fn turning_the_head_keeps_blended_items_exactly_back_to_front() {
    let mut s = scene();
    let glass = {
        let mut m = s.world.resource_mut::<Assets<Material>>();
        m.insert(Material {
            alpha_mode: AlphaMode::Blend,
            ..Material::new(ShadingModel::Lambert, Vec3::ONE)
        })
        .unwrap()
    };
    let pane = s
        .world
        .spawn((
            Mesh3d(s.cube),
            Material3d(glass),
            Transform::from_xyz(0.0, 1.6, -2.0),
        ))
        .id();
    s.update();
    let head = s.world.resource::<StereoView>().head_position();
    // A few centimetres: within the head slack, so opaque depths stay; the blended one is
    // exact.
    let moved = head + DVec3::new(0.0, 0.0, 0.05);
    *s.world.resource_mut::<StereoView>() = StereoView::from_head(
        moved,
        glam::DQuat::IDENTITY,
        0.063,
        Fov::symmetric(1.6, 1.6),
    );
    s.update();
    let item = s.item(pane).unwrap();
    let want = (DVec3::new(0.0, 1.6, -2.0) - s.world.resource::<StereoView>().head_position())
        .dot(s.world.resource::<StereoView>().head_forward());
    assert!(
        (item.view_depth - want).abs() < 1e-12,
        "blended depth {} is exact ({want})",
        item.view_depth
    );
}
