//! The scene systems' paths for moved entities (roots without children walked as table
//! slices, the placement-only item update, its kept normal matrix and light list, the
//! frustum test and the occluder size pre-test) give what a fresh world gives: after random
//! moves, turns, mirrorings, hidings and reparentings, every entity's `GlobalTransform`,
//! `WorldBounds`, `ViewVisibility` and draw item equal those of a new world spawned from the
//! same placements and run once.

use std::collections::BTreeMap;

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::{DQuat, DVec3, Vec3};

mod common;
use common::Rng;

/// One mesh entity as the test holds it: what both worlds are built from.
#[derive(Clone, Copy)]
struct Desc {
    transform: Transform,
    parent: Option<usize>,
    hidden: bool,
    mesh: usize,
}

/// Which lights a scene has: each takes another path through the light lists.
#[derive(Clone, Copy, Debug)]
enum Lights {
    /// A sun only: every item's list is every light, whatever its bounds.
    Sun,
    /// A sun and a short point light: lists depend on the bounds.
    SunAndPoint,
}

struct World2 {
    world: World,
    schedule: Schedule,
    entities: Vec<Entity>,
}

/// A world with the lights, then the meshes (so handles and light order match across
/// worlds), then `descs` spawned in order.
fn build(descs: &[Desc], lights: Lights) -> World2 {
    let (mut world, schedule) = common::world_and_schedule();
    world.spawn((
        DirectionalLight {
            color: Vec3::ONE,
            illuminance: 1.0,
        },
        Transform::IDENTITY.looking_at(DVec3::new(-0.3, -1.0, -0.5), DVec3::Y),
    ));
    if let Lights::SunAndPoint = lights {
        world.spawn((
            PointLight {
                color: Vec3::ONE,
                intensity: 5.0,
                range: Some(1.5),
            },
            Transform::from_xyz(0.5, 1.6, -3.0),
        ));
    }
    let meshes = {
        let mut m = world.resource_mut::<Assets<Mesh>>();
        // A small cube and a big one: the big one near the eyes is an occluder. And a small
        // cube 2 m from its own origin, whose bounds' centre is not its placement's
        // translation (a sort depth from the translation strays by more than the slack).
        let cube = Mesh::cube(0.2);
        let shifted = cube
            .positions()
            .iter()
            .map(|p| *p + Vec3::new(0.5, 0.0, -2.0));
        let off_centre = Mesh::new(
            shifted.collect(),
            cube.normals().to_vec(),
            cube.indices().to_vec(),
        );
        [
            m.insert(cube).unwrap(),
            m.insert(Mesh::cube(1.5)).unwrap(),
            m.insert(off_centre.unwrap()).unwrap(),
        ]
    };
    let material = world
        .resource_mut::<Assets<Material>>()
        .insert(Material::new(ShadingModel::Lambert, Vec3::splat(0.5)))
        .unwrap();
    let mut entities: Vec<Entity> = Vec::new();
    for d in descs {
        let mut e = world.spawn((Mesh3d(meshes[d.mesh]), Material3d(material), d.transform));
        if d.hidden {
            e.insert(Visibility::Hidden);
        }
        if let Some(p) = d.parent {
            e.insert(ChildOf(entities[p]));
        }
        entities.push(e.id());
    }
    let mut w = World2 {
        world,
        schedule,
        entities,
    };
    w.update();
    w
}

impl World2 {
    fn update(&mut self) {
        self.schedule.run(&mut self.world);
        self.world.clear_trackers();
    }
}

/// Per entity (by spawn order): its world placement, bounds, visibility and item (without
/// the entity, slot and light range, which differ between worlds, and without an opaque
/// item's sort depth, which may lag by the slack), with its light list.
type State = Vec<(
    GlobalTransform,
    WorldBounds,
    bool,
    Option<(DrawItem, Vec<u32>)>,
)>;

fn state(w: &mut World2) -> State {
    let frame = w.world.resource::<GatheredFrame>();
    let items: BTreeMap<Entity, (DrawItem, Vec<u32>)> = frame
        .items
        .iter()
        .map(|i| {
            let mut item = i.clone();
            item.entity = Entity::PLACEHOLDER;
            item.slot = 0;
            item.lights = 0..0;
            if item.features.pass != DrawPass::Blend {
                item.view_depth = 0.0;
            }
            (i.entity, (item, frame.lights_of(i).to_vec()))
        })
        .collect();
    w.entities
        .iter()
        .map(|&e| {
            let r = w.world.entity(e);
            (
                *r.get::<GlobalTransform>().unwrap(),
                *r.get::<WorldBounds>().unwrap(),
                r.get::<ViewVisibility>().unwrap().0,
                items.get(&e).cloned(),
            )
        })
        .collect()
}

/// One random change to entity `i`, applied to its description and the live world.
fn change(rng: &mut Rng, descs: &mut [Desc], live: &mut World2, i: usize) {
    let e = live.entities[i];
    let d = &mut descs[i];
    match rng.below(10) {
        // Mostly translations, as a moving scene has them.
        0..=5 => {
            let dt = DVec3::new(
                rng.range(-0.3, 0.3),
                rng.range(-0.3, 0.3),
                rng.range(-0.6, 0.6),
            );
            d.transform.translation += dt;
        }
        6 => d
            .transform
            .rotate(DQuat::from_rotation_y(rng.range(-1.0, 1.0))),
        7 => {
            d.transform.scale = DVec3::new(
                rng.range(0.5, 1.5) * if rng.below(3) == 0 { -1.0 } else { 1.0 },
                rng.range(0.5, 1.5),
                rng.range(0.5, 1.5),
            );
        }
        8 => {
            d.hidden = !d.hidden;
            let v = if d.hidden {
                Visibility::Hidden
            } else {
                Visibility::Visible
            };
            live.world.entity_mut(e).insert(v);
            return;
        }
        // Sent far to the side, out of both eyes' views (or back).
        _ => {
            d.transform.translation.x = if d.transform.translation.x.abs() > 50.0 {
                0.5
            } else {
                80.0
            }
        }
    }
    *live.world.get_mut::<Transform>(e).unwrap() = d.transform;
}

fn check(seed: u64, lights: Lights, occlusion: bool) {
    let mut rng = Rng(seed);
    let n = 300;
    let mut descs: Vec<Desc> = (0..n)
        .map(|i| Desc {
            transform: Transform::from_xyz(
                rng.range(-3.0, 3.0),
                1.6 + rng.range(-2.0, 2.0),
                -rng.range(2.0, 12.0),
            ),
            // Every tenth entity (after the first ten) is the child of an earlier one.
            parent: (i >= 10 && i % 10 == 0).then(|| rng.below(i as u64) as usize),
            hidden: rng.below(20) == 0,
            // A few big cubes, one of them right before the eyes: occluders; every third
            // a cube off its origin.
            mesh: if i % 50 == 7 {
                1
            } else if i % 3 == 1 {
                2
            } else {
                0
            },
        })
        .collect();
    descs[7].transform = Transform::from_xyz(0.0, 1.6, -2.5);
    let settings = OcclusionCulling {
        enabled: occlusion,
        ..OcclusionCulling::default()
    };
    let mut live = build(&descs, lights);
    live.world.insert_resource(settings);
    live.update();
    for frame in 0..6 {
        // A frame moves most entities or a few.
        let k = if frame % 2 == 0 { n * 9 / 10 } else { 5 };
        for _ in 0..k {
            let i = rng.below(n as u64) as usize;
            change(&mut rng, &mut descs, &mut live, i);
        }
        live.update();
        let mut fresh = build(&descs, lights);
        fresh.world.insert_resource(settings);
        fresh.update();
        let (got, want) = (state(&mut live), state(&mut fresh));
        let differ: Vec<usize> = (0..n).filter(|&i| got[i] != want[i]).take(5).collect();
        assert!(
            differ.is_empty(),
            "seed {seed}, {lights:?}, occlusion {occlusion}, frame {frame}: entities {differ:?} \
             differ from a fresh world's; first: moved {:?}, fresh {:?}",
            got[differ[0]],
            want[differ[0]]
        );
        // The kept opaque sort depths lag the exact ones by at most the slack.
        let frame_items = &live.world.resource::<GatheredFrame>().items;
        let head = live.world.resource::<StereoView>().head_position();
        let forward = live.world.resource::<StereoView>().head_forward();
        for item in frame_items {
            let b = live.world.get::<WorldBounds>(item.entity).unwrap();
            let exact = (b.center - head).dot(forward);
            assert!(
                (item.view_depth - exact).abs() <= DEPTH_SLACK,
                "seed {seed}: a sort depth {} strays from the exact {exact} by more than the slack",
                item.view_depth
            );
        }
    }
}

#[test]
fn moved_entities_under_a_sun_match_a_fresh_world() {
    for seed in 1..=4 {
        check(seed, Lights::Sun, false);
    }
}

#[test]
fn moved_entities_under_a_sun_and_a_short_point_light_match_a_fresh_world() {
    for seed in 11..=14 {
        check(seed, Lights::SunAndPoint, false);
    }
}

#[test]
fn moved_entities_with_occlusion_culling_match_a_fresh_world() {
    for seed in 21..=24 {
        check(seed, Lights::SunAndPoint, true);
    }
}
