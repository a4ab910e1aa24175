//! Lights in scenes that change, on one renderer kept across frames: light lists follow
//! the meshes and moves that change them, a thousand lights and a per-item cap are honoured
//! as the reference honours them.

mod common;

use common::*;
use eyelet_scene::*;
use eyelet_testkit::compare::Thresholds;
use eyelet_testkit::scenes::{self as test_scenes, TestScene};
use glam::{DVec3, Vec3};

#[test]
fn replacing_a_mesh_recomputes_the_light_lists_of_its_entities() {
    let mut s = TestScene::new("mesh replaced");
    let small = s.mesh(Mesh::cube(0.2));
    let m = s.material(blinn(Vec3::splat(0.8)));
    let e = s.spawn(small, m, Transform::from_xyz(0.0, 1.6, -3.0));
    s.point_light(DVec3::new(0.0, 1.6, -1.8), Vec3::ONE, 2.0, Some(1.0));
    let mut kept = Kept::new(SIZE);
    kept.render(&mut s);
    let item = |s: &TestScene| {
        s.frame()
            .items
            .iter()
            .find(|i| i.entity == e)
            .unwrap()
            .clone()
    };
    assert!(
        item(&s).lights.is_empty(),
        "the small cube is out of the light's range"
    );
    s.world
        .resource_mut::<Assets<Mesh>>()
        .replace(small, Mesh::cube(2.0))
        .unwrap();
    let st = kept.render(&mut s);
    assert_eq!(item(&s).lights.len(), 1, "the grown cube is in range");
    assert!(st.light_list_bytes > 0, "{st:?}");
    assert_matches_reference(
        &kept,
        &s,
        "mesh grown into the light",
        &Thresholds::default(),
    );
}

#[test]
fn an_entity_moved_into_more_lights_than_the_list_stride_holds_widens_every_list() {
    // Two cubes before a wall, a sun, and three short-range lamps by the second cube's
    // destination: the
    // lists hold one light (stride 2 words) until the move, which gives the moved cube four
    // (stride 8). Only that cube is stamped, so the renderer first compares with the stride
    // it has, finds the list too long, and compares again with the wider one.
    let mut s = TestScene::new("moved into the lamps");
    let cube = s.mesh(Mesh::cube(0.8));
    let m = s.material(blinn(Vec3::splat(0.8)));
    s.spawn(cube, m, Transform::from_xyz(-0.6, 1.6, -3.0));
    let moved = s.spawn(cube, m, Transform::from_xyz(0.6, 1.6, -3.0));
    let wall = s.mesh(Mesh::quad(8.0, 8.0));
    s.spawn(wall, m, Transform::from_xyz(0.0, 1.6, -4.5));
    s.directional_light(DVec3::new(-0.3, -0.6, -1.0), Vec3::splat(0.5), 0.5);
    for x in [-0.3, 0.0, 0.3] {
        s.point_light(DVec3::new(x, 2.6, -1.9), Vec3::ONE, 1.0, Some(0.6));
    }
    let mut kept = Kept::new(SIZE);
    kept.render(&mut s);
    let lights_of = |s: &TestScene| {
        s.frame()
            .items
            .iter()
            .find(|i| i.entity == moved)
            .unwrap()
            .lights
            .len()
    };
    assert_eq!(lights_of(&s), 1, "before the move: the sun only");
    s.world.get_mut::<Transform>(moved).unwrap().translation = DVec3::new(0.0, 1.9, -2.1);
    let st = kept.render(&mut s);
    assert_eq!(
        lights_of(&s),
        4,
        "after the move: the sun and the three lamps"
    );
    let stride = 8 * 4;
    assert_eq!(
        st.light_list_bytes,
        3 * stride,
        "the wider stride rewrites every slot's list: {st:?}"
    );
    // The moved cube's placement, at its draw position, or (the move brought it nearer
    // than the other cube) at the two positions whose slot the re-sort swapped.
    let placement = eyelet_render::PLACEMENT_SIZE;
    let placed = st.instance_bytes + st.order_bytes;
    assert!(
        placed == placement || (st.instance_bytes == 0 && placed == 2 * placement),
        "only the moved cube's placement is written (with the cube it swapped places with): \
         {st:?}"
    );
    assert_matches_reference(&kept, &s, "moved into the lamps", &Thresholds::default());
    let mut fresh = Kept::new(SIZE);
    fresh
        .renderer
        .render(s.frame(), &s.assets(), fresh.eyes.targets())
        .unwrap();
    assert!(
        kept.images() == fresh.images(),
        "the kept renderer's eyes differ from a fresh renderer's on the same frame"
    );
}

#[test]
fn a_thousand_lights_are_honoured_as_the_reference_honours_them() {
    for n in [129, 1_000] {
        let mut s = test_scenes::many_lights(n);
        let mut kept = Kept::new(SIZE);
        let st = kept.render(&mut s);
        eprintln!("{n} lights: {st:?}");
        assert_eq!(st.lights as usize, n + 1, "every light is in the array");
        let t = Thresholds {
            min_psnr_db: 50.0,
            ..Thresholds::default()
        };
        assert_matches_reference(&kept, &s, &format!("{n} lights"), &t);
    }
}

#[test]
fn lights_beyond_the_per_item_cap_are_cut_alike_in_both_renderers() {
    let mut s = test_scenes::many_lights(40);
    s.world.insert_resource(MaxLightsPerItem(4));
    let mut kept = Kept::new(SIZE);
    let st = kept.render(&mut s);
    assert!(
        st.lights_cut > 0,
        "the wall is reached by more than 4 lights: {st:?}"
    );
    assert!(s.frame().items.iter().all(|i| i.lights.len() <= 4));
    assert_matches_reference(&kept, &s, "4 lights per item", &Thresholds::default());
}
