//! The gathered frame's lights: which lights reach which boxes, and lights kept while still
//! and brought up to date on the very next frame after any change.

mod common;

use bevy_ecs::prelude::*;
use common::CubeScene;
use eyelet_scene::*;
use glam::{DVec3, Vec3};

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
fn lights(s: &mut CubeScene) -> (bool, Vec<(Entity, DVec3, DVec3)>) {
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
    let mut s = CubeScene::new();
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

    let edit = |s: &mut CubeScene, e: Entity, intensity: f32| {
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
