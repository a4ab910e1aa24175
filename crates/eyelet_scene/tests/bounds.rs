//! World bounds: written beside the placement on every path that writes one, for each
//! row's own mesh.

mod common;

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::{DQuat, DVec3};

/// The world box `update_bounds` would give a cube of half side `half` placed at `g`.
fn cube_box(g: &GlobalTransform, half: f64) -> WorldBounds {
    let m = g.0.matrix3;
    WorldBounds {
        center: g.translation(),
        half_extents: (m.x_axis.abs() + m.y_axis.abs() + m.z_axis.abs()) * half,
    }
}

#[test]
fn every_placement_path_writes_the_bounds_beside_the_placement_in_the_same_frame() {
    // Propagation writes a mesh entity's bounds where it writes its placement (a leaf
    // root walked as rows, a root with children, a child, an orphan, a reparented
    // child), so each must come out as the box of the new placement in the frame it moved.
    let (mut world, mut schedule, mesh, material) = common::scene_world(1.0);
    let big = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::cube(3.0))
        .unwrap();
    let drawn = |t: Transform| (Mesh3d(mesh), Material3d(material), t);
    let leaf = world.spawn(drawn(Transform::from_xyz(1.0, 0.0, 0.0))).id();
    // Beside the leaf in its table, another mesh: each row's own box.
    let big_leaf = world
        .spawn((
            Mesh3d(big),
            Material3d(material),
            Transform::from_xyz(0.0, 0.0, 7.0),
        ))
        .id();
    let leaf_after = world.spawn(drawn(Transform::from_xyz(-1.0, 0.0, 0.0))).id();
    let parent = world.spawn(drawn(Transform::from_xyz(0.0, 5.0, 0.0))).id();
    let other = world.spawn(Transform::from_xyz(0.0, 0.0, -9.0)).id();
    let child = world
        .spawn((drawn(Transform::from_xyz(2.0, 0.0, 0.0)), ChildOf(parent)))
        .id();
    let orphan = world
        .spawn((drawn(Transform::from_xyz(0.0, 0.0, 3.0)), ChildOf(parent)))
        .id();
    schedule.run(&mut world);
    let check = |world: &World, step: &str| {
        for (name, e, half) in [
            ("leaf", leaf, 0.5),
            ("big leaf", big_leaf, 1.5),
            ("leaf after it", leaf_after, 0.5),
            ("parent", parent, 0.5),
            ("child", child, 0.5),
            ("orphan", orphan, 0.5),
        ] {
            let g = world.get::<GlobalTransform>(e).unwrap();
            let got = *world.get::<WorldBounds>(e).unwrap();
            assert_eq!(got, cube_box(g, half), "{step}: the {name}'s bounds");
        }
    };
    check(&world, "spawned");
    let turned = DQuat::from_rotation_y(0.6) * DQuat::from_rotation_x(-0.3);
    world.get_mut::<Transform>(leaf).unwrap().rotation = turned;
    for e in [big_leaf, leaf_after] {
        world.get_mut::<Transform>(e).unwrap().translation.y += 1.0;
    }
    world.get_mut::<Transform>(parent).unwrap().scale = DVec3::new(2.0, 1.0, 0.5);
    schedule.run(&mut world);
    check(&world, "the leaf turned and the parent scaled");
    world.get_mut::<Transform>(child).unwrap().translation.y = -4.0;
    world.entity_mut(orphan).remove::<ChildOf>();
    schedule.run(&mut world);
    check(&world, "the child moved and the orphan left");
    world.entity_mut(child).insert(ChildOf(other));
    schedule.run(&mut world);
    check(&world, "the child reparented");
    assert_eq!(
        world.get::<WorldBounds>(child).unwrap().center,
        DVec3::new(2.0, -4.0, -9.0)
    );
}

#[test]
fn propagation_alone_places_entities_in_a_world_without_a_mesh_store() {
    // `propagate_transforms` on its own (no `init_scene`): placements are written, and a
    // mesh entity's bounds are left as they were, with nothing to look its mesh up in.
    let mut world = World::new();
    let mut schedule = Schedule::default();
    schedule.add_systems(propagate_transforms);
    let handle = Assets::<Mesh>::default().insert(Mesh::cube(1.0)).unwrap();
    let plain = world.spawn(Transform::from_xyz(1.0, 2.0, 3.0)).id();
    let drawn = world
        .spawn((Mesh3d(handle), Transform::from_xyz(-1.0, 0.0, 0.0)))
        .id();
    schedule.run(&mut world);
    for (e, at) in [(plain, DVec3::new(1.0, 2.0, 3.0)), (drawn, DVec3::NEG_X)] {
        assert_eq!(world.get::<GlobalTransform>(e).unwrap().translation(), at);
    }
    assert_eq!(
        *world.get::<WorldBounds>(drawn).unwrap(),
        WorldBounds::default(),
        "no store: the bounds stay as spawned"
    );
}
