//! Scenes that change, on one renderer kept across frames (as an app keeps it), sharing one
//! device: component moves never mix up instances, uploads follow what changed, coplanar
//! surfaces resolve alike (the lights of changing scenes: `dynamic_lights.rs`).

mod common;

use bevy_ecs::prelude::*;
use common::*;
use eyelet_render::RendererSettings;
use eyelet_scene::*;
use eyelet_testkit::compare::{Thresholds, max_difference};
use eyelet_testkit::scenes::{self as test_scenes, TestScene};
use glam::{DQuat, DVec3, Vec3};

#[derive(Component)]
struct Marker;

fn unlit(kd: Vec3) -> Material {
    Material::new(ShadingModel::Unlit, kd)
}

#[test]
fn component_moves_never_mix_up_instances() {
    // Three cubes and a sphere, two meshes and two pipelines; inserting a marker moves the
    // sphere to another table, which reorders every query over it.
    let mut s = TestScene::new("table moves");
    let cube = s.mesh(Mesh::cube(0.8));
    let sphere = s.mesh(Mesh::uv_sphere(0.45, 24, 12));
    let colours = [Vec3::X, Vec3::Y, Vec3::Z];
    let mut cubes = Vec::new();
    for (i, c) in colours.into_iter().enumerate() {
        let m = s.material(unlit(c));
        cubes.push(s.spawn(
            cube,
            m,
            Transform::from_xyz(-1.1 + 1.1 * i as f64, 2.0, -3.0),
        ));
    }
    let lit = s.material(Material::new(
        ShadingModel::Lambert,
        Vec3::new(0.9, 0.8, 0.2),
    ));
    let ball = s.spawn(sphere, lit, Transform::from_xyz(0.6, 1.2, -2.5));
    s.directional_light(DVec3::new(0.2, -0.5, -1.0), Vec3::ONE, 2.0);

    let mut kept = Kept::new(SIZE);
    // Small objects: a third of their pixels are near an edge and left out of the comparison.
    let t = Thresholds {
        min_share: 0.25,
        ..Thresholds::default()
    };
    kept.render(&mut s);
    assert_matches_reference(&kept, &s, "first frame", &t);
    let before = kept.images();

    s.world.entity_mut(ball).insert(Marker);
    let st = kept.render(&mut s);
    assert_matches_reference(&kept, &s, "marker inserted", &t);
    for (eye, (a, b)) in before.iter().zip(&kept.images()).enumerate() {
        let d = max_difference(&a.rgba8, &b.rgba8);
        assert_eq!(d, 0, "eye {eye}: a marker changed the picture by {d}/255");
    }
    assert_eq!(st.instance_bytes, 0, "a marker moves no instance: {st:?}");

    s.world.entity_mut(cubes[0]).insert(Marker);
    s.world.entity_mut(ball).remove::<Marker>();
    kept.render(&mut s);
    assert_matches_reference(&kept, &s, "marker moved to a cube", &t);

    // A light component on a drawn cube: another table move, and a new light.
    s.world.entity_mut(cubes[2]).insert(PointLight {
        color: Vec3::ONE,
        intensity: 0.5,
        range: Some(3.0),
    });
    kept.render(&mut s);
    assert_matches_reference(&kept, &s, "light inserted on a cube", &t);

    let middle = s.world.resource::<InstanceSlots>().get(cubes[1]).unwrap();
    s.world.despawn(cubes[1]);
    kept.render(&mut s);
    assert_matches_reference(&kept, &s, "middle cube despawned", &t);

    let m = s.material(unlit(Vec3::new(1.0, 0.0, 1.0)));
    let new = s.spawn(sphere, m, Transform::from_xyz(-0.4, 1.3, -2.2));
    kept.render(&mut s);
    let slot = s.world.resource::<InstanceSlots>().get(new);
    assert_eq!(slot, Some(middle), "the new entity reuses the freed slot");
    assert_matches_reference(&kept, &s, "respawned into the freed slot", &t);
}

#[test]
fn turning_the_head_over_ten_thousand_cubes_uploads_only_the_draw_order() {
    let mut s = test_scenes::cubes(10_000, &[blinn(Vec3::ONE), blinn(Vec3::X)]);
    let mut kept = Kept::new(32);
    let all = kept.render(&mut s);
    assert_eq!(all.visible, 10_000);
    let fov = Fov::symmetric(1.6, 1.6);
    let mut visible = Vec::new();
    for yaw in [0.75, 0.0, -0.75, 0.0] {
        *s.world.resource_mut::<StereoView>() = StereoView::from_head(
            DVec3::new(0.0, 1.6, 0.0),
            DQuat::from_rotation_y(yaw),
            0.063,
            fov,
        );
        let st = kept.render(&mut s);
        visible.push(st.visible);
        assert_eq!(
            (
                st.instance_bytes,
                st.light_list_bytes,
                st.light_bytes,
                st.asset_bytes
            ),
            (0, 0, 0, 0),
            "yaw {yaw}: only the draw order may be uploaded: {st:?}"
        );
        assert!(
            st.order_bytes > 0,
            "yaw {yaw}: the draw order changed: {st:?}"
        );
    }
    eprintln!("visible while turning: {visible:?}");
    assert!(
        visible[0] < 7_000 && visible[0] > 1_000,
        "about half leave the view: {visible:?}"
    );
    assert_eq!(visible[1], 10_000, "and come back: {visible:?}");
}

#[test]
fn uploads_are_in_proportion_to_what_changed() {
    let mut s = test_scenes::cubes(1_000, &[blinn(Vec3::ONE), blinn(Vec3::X)]);
    let mut kept = Kept::new(32);
    kept.render(&mut s);
    let slot = eyelet_render::INSTANCE_SIZE;
    let placement = eyelet_render::PLACEMENT_SIZE;

    // Move one cube.
    let (one, _) = s
        .world
        .query::<(Entity, &Mesh3d)>()
        .iter(&s.world)
        .next()
        .unwrap();
    s.world.get_mut::<Transform>(one).unwrap().translation.x += 0.05;
    let st = kept.render(&mut s);
    assert_eq!(
        (st.instance_bytes, st.order_bytes),
        (placement, 0),
        "moving one entity writes its placement at its draw position: {st:?}"
    );
    assert_eq!(st.light_list_bytes + st.light_bytes, 0, "{st:?}");

    // Change the sun's colour.
    let sun = s
        .world
        .query_filtered::<Entity, With<DirectionalLight>>()
        .single(&s.world)
        .unwrap();
    s.world.get_mut::<DirectionalLight>(sun).unwrap().color = Vec3::new(1.0, 0.9, 0.7);
    let st = kept.render(&mut s);
    assert!(st.light_bytes > 0, "{st:?}");
    assert_eq!(
        (st.instance_bytes, st.light_list_bytes, st.order_bytes),
        (0, 0, 0),
        "a light colour uploads only the light array: {st:?}"
    );

    // Edit one of the two materials: the 500 slots that use it.
    let (handle, _) = s
        .world
        .resource::<Assets<Material>>()
        .iter()
        .nth(1)
        .map(|(h, m)| (h, m.clone()))
        .unwrap();
    s.world
        .resource_mut::<Assets<Material>>()
        .modify(handle, |m| m.ns = 80.0)
        .unwrap();
    let st = kept.render(&mut s);
    assert_eq!(st.instance_bytes, 500 * slot, "{st:?}");

    // A point light near one corner: its cubes' lists grow from 1 to 2 lights, which
    // widens every slot's list (a one-off relayout); moving it then rewrites only the lists
    // of the cubes it leaves or reaches.
    let lamp = s.point_light(DVec3::new(-3.0, -1.4, -8.0), Vec3::ONE, 1.0, Some(1.0));
    let st = kept.render(&mut s);
    assert_eq!(st.instance_bytes, 0, "{st:?}");
    let reached = |s: &TestScene| {
        s.frame()
            .items
            .iter()
            .filter(|i| i.lights.len() == 2)
            .count()
    };
    let before = reached(&s);
    assert!(before > 0 && before < 50, "{before} cubes reached");
    s.world.get_mut::<Transform>(lamp).unwrap().translation.x += 0.6;
    let st = kept.render(&mut s);
    let stride = 4 * 4; // a count and up to 2 lights, rounded to a power of two, in bytes
    let most = (before + reached(&s)) as u64 * stride;
    assert!(
        st.light_list_bytes > 0 && st.light_list_bytes <= most,
        "moving a light rewrites at most the {most} bytes of the lists it touches: {st:?}"
    );
    assert_eq!(st.instance_bytes, 0, "{st:?}");
    eprintln!(
        "moving a short-range light: {} list bytes",
        st.light_list_bytes
    );
}

#[test]
fn coplanar_surfaces_resolve_alike_in_both_renderers() {
    // A decal exactly on a wall: the same quad, the same placement, another pipeline. The
    // first drawn stays (`Greater`), so both renderers must draw in the same order.
    let mut s = TestScene::new("decal");
    let quad = s.mesh(Mesh::quad(2.0, 2.0));
    let wall = s.material(Material::new(ShadingModel::Lambert, Vec3::splat(0.5)));
    let decal = s.material(unlit(Vec3::new(0.9, 0.1, 0.1)));
    let place = Transform::from_xyz(0.0, 1.6, -3.0);
    s.spawn(quad, wall, place);
    s.spawn(quad, decal, place);
    s.directional_light(DVec3::new(0.0, 0.0, -1.0), Vec3::ONE, 1.0);
    let mut kept = Kept::new(SIZE);
    kept.render(&mut s);
    // The quads' shared diagonal and outline are left out of the comparison (12%).
    let t = Thresholds {
        min_share: 0.8,
        ..Thresholds::default()
    };
    assert_matches_reference(&kept, &s, "decal on a wall", &t);
}

/// Asserts the kept renderer's eyes are those of a fresh renderer (same settings) drawing the
/// scene's current frame: what the kept one wrote in proportion to what changed left it
/// holding the same data as a full upload.
fn assert_same_as_fresh(kept: &Kept, s: &TestScene, settings: RendererSettings, step: &str) {
    let mut fresh = Kept::with(SIZE, settings);
    fresh
        .renderer
        .render(s.frame(), &s.assets(), fresh.eyes.targets())
        .unwrap();
    for (eye, (a, b)) in kept.images().iter().zip(&fresh.images()).enumerate() {
        let d = max_difference(&a.rgba8, &b.rgba8);
        assert_eq!(
            d, 0,
            "{step}, eye {eye}: the kept renderer differs from a fresh one by {d}/255"
        );
    }
}

#[test]
fn moves_reorders_churn_and_despawns_draw_as_a_fresh_renderer_draws_them() {
    for settings in [two_pass(), force_multiview()] {
        let mut s = test_scenes::cubes(216, &[blinn(Vec3::ONE), blinn(Vec3::X)]);
        let mut kept = Kept::with(SIZE, settings);
        let first = kept.render(&mut s);
        let mode = if first.multiview {
            "multiview"
        } else {
            "two passes"
        };
        eprintln!("{mode}: {} cubes drawn", first.instances);
        assert_same_as_fresh(&kept, &s, settings, "first frame");
        let cubes: Vec<Entity> = s
            .world
            .query_filtered::<Entity, With<Mesh3d>>()
            .iter(&s.world)
            .collect();

        // Small moves that keep the order: each writes its placement at its position.
        let nudged: Vec<Entity> = cubes.iter().copied().step_by(11).collect();
        for &e in &nudged {
            s.world.get_mut::<Transform>(e).unwrap().translation.y += 0.02;
        }
        let st = kept.render(&mut s);
        assert_eq!(
            (st.instance_bytes, st.order_bytes),
            (nudged.len() as u64 * eyelet_render::PLACEMENT_SIZE, 0),
            "{mode}: each nudged cube writes its placement, in place: {st:?}"
        );
        assert_same_as_fresh(&kept, &s, settings, &format!("{mode}, nudged"));

        // Placements of every normal path: conformal, mirrored, non-uniform (these move
        // the bounds, so the order may change too).
        for (i, &e) in cubes.iter().enumerate().step_by(7) {
            let mut t = s.world.get_mut::<Transform>(e).unwrap();
            t.rotation = DQuat::from_rotation_y(0.3 * i as f64);
            t.scale = match i % 4 {
                0 => DVec3::splat(1.2),
                1 => DVec3::new(-1.0, 1.0, 1.0),
                2 => DVec3::new(1.5, 0.5, 1.0),
                _ => DVec3::new(0.7, -0.7, 0.7),
            };
        }
        let st = kept.render(&mut s);
        assert!(
            st.instance_bytes + st.order_bytes > 0,
            "{mode}: the moves wrote placements: {st:?}"
        );
        assert_same_as_fresh(&kept, &s, settings, &format!("{mode}, turned and scaled"));

        // A reorder alone: the head turns, no entity moves.
        *s.world.resource_mut::<StereoView>() = StereoView::from_head(
            DVec3::new(0.4, 1.6, -1.0),
            DQuat::from_rotation_y(0.2),
            0.063,
            Fov::symmetric(1.2, 1.2),
        );
        let st = kept.render(&mut s);
        assert_eq!(st.instance_bytes, 0, "{mode}: a turn moves nothing: {st:?}");
        assert!(st.order_bytes > 0, "{mode}: the turn reordered: {st:?}");
        assert_same_as_fresh(&kept, &s, settings, &format!("{mode}, reordered"));

        // Churn: a few despawned, as many spawned (into the freed slots), some moved.
        let mesh = s.mesh(Mesh::cube(0.25));
        let m = s.material(blinn(Vec3::new(0.2, 0.9, 0.3)));
        for (i, &e) in cubes.iter().enumerate().skip(3).step_by(19) {
            s.world.despawn(e);
            let x = (i % 6) as f64 * 0.5 - 1.5;
            s.spawn(mesh, m, Transform::from_xyz(x, 1.6, -6.0 - (i % 5) as f64));
        }
        for &e in cubes.iter().skip(5).step_by(23) {
            if let Some(mut t) = s.world.get_mut::<Transform>(e) {
                t.translation.z += 0.7;
            }
        }
        kept.render(&mut s);
        assert_same_as_fresh(&kept, &s, settings, &format!("{mode}, churn"));

        // Despawns: the order shrinks.
        for &e in cubes.iter().skip(1).step_by(2) {
            if s.world.get_entity(e).is_ok() {
                s.world.despawn(e);
            }
        }
        let st = kept.render(&mut s);
        assert!(
            st.instances < first.instances,
            "{mode}: fewer drawn: {st:?}"
        );
        assert_same_as_fresh(&kept, &s, settings, &format!("{mode}, despawned"));

        // Growth past the buffers' size: many spawned at once.
        for i in 0..400 {
            let t = Transform::from_xyz(
                (i % 20) as f64 * 0.3 - 3.0,
                0.4 + (i / 20) as f64 * 0.15,
                -9.0,
            );
            s.spawn(mesh, m, t);
        }
        let st = kept.render(&mut s);
        assert!(st.instances > first.instances, "{mode}: more drawn: {st:?}");
        assert_same_as_fresh(&kept, &s, settings, &format!("{mode}, grown"));

        // Nothing changed: nothing uploaded.
        let st = kept.render(&mut s);
        assert_eq!(
            (st.bytes_uploaded, st.order_bytes),
            (0, 0),
            "{mode}: an unchanged frame uploads nothing: {st:?}"
        );

        // Forgotten: everything written again, as a fresh renderer writes it.
        kept.renderer.invalidate();
        let st = kept.render(&mut s);
        assert_eq!(
            st.order_bytes,
            st.instances as u64 * eyelet_render::PLACEMENT_SIZE,
            "{mode}: every position is written again: {st:?}"
        );
        assert_same_as_fresh(&kept, &s, settings, &format!("{mode}, invalidated"));
    }
}

/// The corners of the box around the frame's items' placements.
fn placed_between(s: &TestScene) -> (DVec3, DVec3) {
    s.frame().items.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), i| {
            let t = i.world_from_local.translation;
            (lo.min(t), hi.max(t))
        },
    )
}

/// Moves every mesh entity by `dx` along x.
fn move_all(s: &mut TestScene, dx: f64) {
    let mut q = s.world.query_filtered::<&mut Transform, With<Mesh3d>>();
    for mut t in q.iter_mut(&mut s.world) {
        t.translation.x += dx;
    }
}

/// A frame where every entity only moved skips the material numbers and light lists; a
/// material swap or a light list that changed among such frames, even in a frame gathered
/// but never rendered, still reaches the GPU.
#[test]
fn material_and_light_list_changes_reach_the_gpu_among_frames_that_only_move() {
    let settings = RendererSettings::default();
    let mut s = test_scenes::cubes(216, &[blinn(Vec3::ONE), blinn(Vec3::X)]);
    // A short-range lamp before the block's nearest face, at its right edge, so cubes
    // moving right come into its reach and change their lists.
    let (min, max) = placed_between(&s);
    let lamp_at = DVec3::new(max.x + 0.3, (min.y + max.y) / 2.0, max.z + 0.5);
    s.point_light(lamp_at, Vec3::new(1.0, 0.8, 0.5), 4.0, Some(1.2));
    let mut kept = Kept::with(SIZE, settings);
    kept.render(&mut s);
    let cubes: Vec<Entity> = s
        .world
        .query_filtered::<Entity, With<Mesh3d>>()
        .iter(&s.world)
        .collect();
    // Lit like the others: the swap keeps the pipeline and the draw order.
    let red = s.material(blinn(Vec3::new(0.9, 0.1, 0.1)));

    move_all(&mut s, 0.01);
    let st = kept.render(&mut s);
    assert_eq!(
        st.instance_bytes,
        216 * eyelet_render::PLACEMENT_SIZE,
        "{st:?}"
    );
    assert_same_as_fresh(&kept, &s, settings, "all moved");

    // A swap in a frame that also moves everything.
    s.world.get_mut::<Material3d>(cubes[10]).unwrap().0 = red;
    move_all(&mut s, -0.01);
    let st = kept.render(&mut s);
    assert_eq!(
        (st.instance_bytes, st.order_bytes),
        (
            216 * eyelet_render::PLACEMENT_SIZE + eyelet_render::INSTANCE_SIZE,
            0
        ),
        "every placement and the swapped cube's material numbers are written: {st:?}"
    );
    assert_same_as_fresh(&kept, &s, settings, "a material swapped among moves");

    // A swap in a frame gathered but not rendered, then a frame that only moves.
    s.world.get_mut::<Material3d>(cubes[20]).unwrap().0 = red;
    s.update();
    move_all(&mut s, 0.01);
    kept.render(&mut s);
    assert_same_as_fresh(&kept, &s, settings, "a swap in a skipped frame");

    // Cubes moved into the lamp's reach in a skipped frame, then moved a little.
    let before: usize = s.frame().items.iter().map(|i| i.lights.len()).sum();
    move_all(&mut s, 0.35);
    s.update();
    let after: usize = s.frame().items.iter().map(|i| i.lights.len()).sum();
    assert_ne!(before, after, "the move changes some light lists");
    move_all(&mut s, 0.01);
    kept.render(&mut s);
    assert_same_as_fresh(&kept, &s, settings, "lists changed in a skipped frame");
}

/// A lantern carried over still cubes changes only the lists it reaches (no rebuild of
/// every item): each frame uploads the lights and those lists, and draws as a fresh
/// renderer draws the same frame, also after a move in a frame gathered but not rendered.
#[test]
fn a_lantern_carried_over_still_cubes_draws_as_a_fresh_renderer_draws_it() {
    let settings = RendererSettings::default();
    let mut s = test_scenes::cubes(216, &[blinn(Vec3::ONE), blinn(Vec3::X)]);
    let (min, max) = placed_between(&s);
    let start = DVec3::new(min.x - 0.3, (min.y + max.y) / 2.0, max.z + 0.3);
    let lantern = s.point_light(start, Vec3::new(1.0, 0.8, 0.5), 4.0, Some(1.0));
    let mut kept = Kept::with(SIZE, settings);
    kept.render(&mut s);
    assert_same_as_fresh(&kept, &s, settings, "the lantern at the left edge");
    let step = (max.x - min.x + 0.6) / 4.0;
    let mut lists_written = 0;
    for k in 0..4 {
        let base = s.frame().stamps.base;
        s.world.get_mut::<Transform>(lantern).unwrap().translation.x += step;
        if k == 2 {
            // Gathered but not rendered: the next frame still shows both moves.
            s.update();
            s.world.get_mut::<Transform>(lantern).unwrap().translation.x += 0.05;
        }
        let st = kept.render(&mut s);
        assert_eq!(
            s.frame().stamps.base,
            base,
            "step {k}: no item rebuilt afresh"
        );
        assert!(
            st.light_bytes > 0 && st.instance_bytes == 0,
            "step {k}: the lights are written, no placement: {st:?}"
        );
        lists_written += st.light_list_bytes;
        assert_same_as_fresh(&kept, &s, settings, &format!("the lantern, step {k}"));
    }
    assert!(
        lists_written > 0,
        "the lantern's reach moved over the cubes' lists"
    );
}
