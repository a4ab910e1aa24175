//! Stereo culling and the gathered frame.

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::{DQuat, DVec3, Vec3};

struct Scene {
    world: World,
    schedule: Schedule,
    mesh: Handle<Mesh>,
    material: Handle<Material>,
}

impl Scene {
    fn new() -> Self {
        let mut world = World::new();
        init_scene(&mut world);
        let mut schedule = Schedule::default();
        add_scene_systems(&mut schedule);
        let mesh = world
            .resource_mut::<Assets<Mesh>>()
            .insert(Mesh::cube(0.2))
            .unwrap();
        let material = world
            .resource_mut::<Assets<Material>>()
            .insert(Material::default())
            .unwrap();
        // Head at 1.6 m looking down -Z, 90° per eye, eyes 6.3 cm apart.
        world.insert_resource(StereoView::from_head(
            DVec3::new(0.0, 1.6, 0.0),
            DQuat::IDENTITY,
            0.063,
            Fov::symmetric(90f64.to_radians(), 90f64.to_radians()),
        ));
        Self {
            world,
            schedule,
            mesh,
            material,
        }
    }

    fn cube(&mut self, at: DVec3) -> Entity {
        self.world
            .spawn((
                Mesh3d(self.mesh),
                Material3d(self.material),
                Transform::from_translation(at),
            ))
            .id()
    }

    fn gathered(&mut self) -> Vec<Entity> {
        self.schedule.run(&mut self.world);
        self.world
            .resource::<GatheredFrame>()
            .items
            .iter()
            .map(|i| i.entity)
            .collect()
    }
}

#[test]
fn entity_behind_the_head_is_not_gathered() {
    let mut s = Scene::new();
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
    let mut s = Scene::new();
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
    let mut s = Scene::new();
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
    let mut s = Scene::new();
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
    let mut s = Scene::new();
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
    let mut s = Scene::new();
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
    let mut s = Scene::new();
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
    let mut s = Scene::new();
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
    let mut other = Scene::new();
    other.cube(DVec3::new(0.0, 1.6, -2.0));
    other.gathered();
    let theirs = other.world.resource::<GatheredFrame>().stamps;
    assert!(theirs.items != first.items && theirs.items != frame.stamps.items);
}

fn point_light(range: f64) -> eyelet_shading::lighting::f64::Light {
    eyelet_shading::lighting::f64::Light {
        kind: LightKind::Point,
        radiance: DVec3::ONE,
        position: DVec3::ZERO,
        direction: DVec3::NEG_Z,
        range,
        cos_inner: 1.0,
        cos_outer: 1.0,
    }
}

fn unit_box_at(center: DVec3) -> WorldBounds {
    WorldBounds {
        center,
        half_extents: DVec3::splat(0.5),
    }
}

#[test]
fn light_lists_follow_range_and_cone_and_treat_a_non_positive_range_as_unlimited() {
    let near = unit_box_at(DVec3::new(0.0, 0.0, -2.0));
    let far = unit_box_at(DVec3::new(0.0, 0.0, -20.0));
    assert!(reaches(&point_light(5.0), &near));
    assert!(!reaches(&point_light(5.0), &far), "19.5 m away, range 5 m");
    for unlimited in [0.0, -1.0, f64::INFINITY] {
        assert!(
            reaches(&point_light(unlimited), &far),
            "range {unlimited} has no window"
        );
    }
    // A spot along -Z with a 20° outer cone.
    let spot = eyelet_shading::lighting::f64::Light {
        kind: LightKind::Spot,
        cos_inner: 10f64.to_radians().cos(),
        cos_outer: 20f64.to_radians().cos(),
        ..point_light(f64::INFINITY)
    };
    assert!(reaches(&spot, &far), "on the axis");
    let beside = unit_box_at(DVec3::new(10.0, 0.0, -10.0)); // 45° off the axis
    assert!(!reaches(&spot, &beside), "45° off a 20° cone");
    let behind = unit_box_at(DVec3::new(0.0, 0.0, 5.0));
    assert!(!reaches(&spot, &behind), "behind the spot");
    let edge = unit_box_at(DVec3::new(10.0 * 21f64.to_radians().tan(), 0.0, -10.0));
    assert!(
        reaches(&spot, &edge),
        "21° off the axis, but the box reaches into the cone"
    );
    let around = unit_box_at(DVec3::new(0.2, 0.0, 0.1));
    assert!(reaches(&spot, &around), "a box around the light");
}

/// The gathered lights (entity, radiance, position) and whether the frame says they changed.
fn lights(s: &mut Scene) -> (bool, Vec<(Entity, DVec3, DVec3)>) {
    s.schedule.run(&mut s.world);
    let f = s.world.resource::<GatheredFrame>();
    let lights = f.lights.iter();
    let lights = lights.map(|l| (l.entity, l.world.radiance, l.world.position));
    (f.changes.lights, lights.collect())
}

/// A still scene keeps its lights (gather does not build them again), and each kind of
/// change shows in the very next frame: an edit, a move, a despawn, a spawn, a light made
/// invalid (left out) and valid again, the render origin moving.
#[test]
fn still_lights_are_kept_and_every_light_change_shows_on_the_next_frame() {
    let mut s = Scene::new();
    s.cube(DVec3::new(0.0, 1.6, -3.0));
    let lamp = |i: usize| {
        (
            PointLight {
                color: Vec3::ONE,
                intensity: 1.0,
                range: Some(2.0),
            },
            Transform::from_xyz(i as f64, 1.6, -2.0),
        )
    };
    let lamps: Vec<Entity> = (0..8).map(|i| s.world.spawn(lamp(i)).id()).collect();
    let (_, first) = lights(&mut s);
    assert_eq!(first.len(), 8, "eight lamps gathered");
    let stamp = s.world.resource::<GatheredFrame>().stamps.lights;
    let (changed, still) = lights(&mut s);
    assert!(!changed, "a still frame changes no light");
    assert_eq!(still, first, "a still frame keeps the lights");
    assert_eq!(s.world.resource::<GatheredFrame>().stamps.lights, stamp);

    let edit = |s: &mut Scene, e: Entity, intensity: f32| {
        s.world.get_mut::<PointLight>(e).expect("a lamp").intensity = intensity;
    };
    let of = |lights: &[(Entity, DVec3, DVec3)], e: Entity| {
        lights.iter().find(|l| l.0 == e).map(|l| (l.1, l.2))
    };
    edit(&mut s, lamps[3], 2.0);
    let (changed, now) = lights(&mut s);
    assert!(changed, "an edited intensity is a change");
    assert_eq!(of(&now, lamps[3]).map(|l| l.0), Some(DVec3::splat(2.0)));

    s.world
        .entity_mut(lamps[5])
        .insert(Transform::from_xyz(5.0, 2.0, -2.0));
    let (changed, now) = lights(&mut s);
    assert!(changed, "a moved lamp is a change");
    assert_eq!(
        of(&now, lamps[5]).map(|l| l.1),
        Some(DVec3::new(5.0, 2.0, -2.0))
    );

    s.world.despawn(lamps[0]);
    let (changed, now) = lights(&mut s);
    assert!(
        changed && now.len() == 7 && of(&now, lamps[0]).is_none(),
        "despawned"
    );
    let late = s.world.spawn(lamp(9)).id();
    let (changed, now) = lights(&mut s);
    assert!(
        changed && now.len() == 8 && of(&now, late).is_some(),
        "spawned"
    );

    edit(&mut s, lamps[2], f32::NAN);
    let (changed, now) = lights(&mut s);
    assert!(
        changed && of(&now, lamps[2]).is_none(),
        "a NaN intensity is left out"
    );
    let (changed, still) = lights(&mut s);
    assert!(
        !changed && still == now,
        "and stays out while nothing changes"
    );
    edit(&mut s, lamps[2], 1.0);
    let (changed, now) = lights(&mut s);
    assert!(
        changed && of(&now, lamps[2]).is_some(),
        "made valid, it is back"
    );

    s.world.resource_mut::<RenderOrigin>().origin = DVec3::new(100.0, 0.0, 0.0);
    let (changed, _) = lights(&mut s);
    let f = s.world.resource::<GatheredFrame>();
    assert_eq!(
        f.render_origin,
        DVec3::new(100.0, 0.0, 0.0),
        "the origin set"
    );
    assert!(
        changed,
        "a moved render origin changes every light's f32 position"
    );
    let p = f
        .lights
        .iter()
        .find(|l| l.entity == lamps[5])
        .expect("lamp 5");
    assert_eq!(p.origin.position, glam::Vec3::new(-95.0, 2.0, -2.0));
}
