//! Cull's loose grid (cells tested in place of their still members while the head moves)
//! gives what testing every entity gives: a world kept over frames of a walking, turning
//! head, with a few entities moved, hidden, despawned and spawned, has each entity's
//! `ViewVisibility` and the `OcclusionStats` of a fresh world built from the same entities
//! and view and run once (which tests every entity one by one).

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::{DQuat, DVec3, Vec3};

mod common;
use common::Rng;

/// The meshes: a small cube, a big one (still placed in a cell), a wall (too big for a
/// cell: always tested alone, and an occluder).
const SMALL: usize = 0;
const BIG: usize = 1;
const WALL: usize = 2;

#[derive(Clone, Copy)]
struct Desc {
    at: DVec3,
    turn: f64,
    hidden: bool,
    mesh: usize,
}

struct Scene {
    world: World,
    schedule: Schedule,
    entities: Vec<Entity>,
    meshes: [Handle<Mesh>; 3],
    material: Handle<Material>,
}

impl Scene {
    fn new(descs: &[Desc], view: StereoView, occlusion: bool) -> Self {
        let (mut world, schedule) = common::world_and_schedule();
        world.insert_resource(view);
        world.insert_resource(OcclusionCulling {
            enabled: occlusion,
            ..OcclusionCulling::default()
        });
        world.spawn((
            DirectionalLight {
                color: Vec3::ONE,
                illuminance: 1.0,
            },
            Transform::IDENTITY.looking_at(DVec3::new(-0.3, -1.0, -0.5), DVec3::Y),
        ));
        let meshes = {
            let mut m = world.resource_mut::<Assets<Mesh>>();
            [
                m.insert(Mesh::cube(0.2)).unwrap(),
                m.insert(Mesh::cube(1.5)).unwrap(),
                m.insert(Mesh::quad(3.0, 2.5)).unwrap(),
            ]
        };
        let material = world
            .resource_mut::<Assets<Material>>()
            .insert(Material::new(ShadingModel::Lambert, Vec3::splat(0.5)))
            .unwrap();
        let mut s = Self {
            world,
            schedule,
            entities: Vec::new(),
            meshes,
            material,
        };
        for d in descs {
            let e = s.spawn(d);
            s.entities.push(e);
        }
        s.update();
        s
    }

    fn spawn(&mut self, d: &Desc) -> Entity {
        let t = Transform::from_translation(d.at).with_rotation(DQuat::from_rotation_y(d.turn));
        let mut e = self
            .world
            .spawn((Mesh3d(self.meshes[d.mesh]), Material3d(self.material), t));
        if d.hidden {
            e.insert(Visibility::Hidden);
        }
        e.id()
    }

    fn update(&mut self) {
        self.schedule.run(&mut self.world);
        self.world.clear_trackers();
    }

    fn seen(&self) -> Vec<bool> {
        self.entities
            .iter()
            .map(|&e| self.world.get::<ViewVisibility>(e).unwrap().0)
            .collect()
    }
}

fn desc(rng: &mut Rng, i: usize) -> Desc {
    let mesh = match i % 40 {
        3 => WALL,
        7 | 21 => BIG,
        _ => SMALL,
    };
    Desc {
        at: DVec3::new(
            rng.range(-12.0, 12.0),
            rng.range(-1.0, 4.0),
            rng.range(-16.0, 8.0),
        ),
        turn: rng.range(-1.0, 1.0),
        hidden: rng.below(25) == 0,
        mesh,
    }
}

fn check(seed: u64, occlusion: bool) {
    let mut rng = Rng(seed);
    let n = 600;
    let mut descs: Vec<Desc> = (0..n).map(|i| desc(&mut rng, i)).collect();
    // A wall right before the eyes, so occluders hide part of the scene.
    descs[3].at = DVec3::new(0.3, 1.5, -2.0);
    descs[3].turn = 0.0;
    let fov = Fov::symmetric(90f64.to_radians(), 80f64.to_radians());
    let (mut head, mut yaw) = (DVec3::new(0.0, 1.6, 0.0), 0.0);
    let view = |head, yaw| StereoView::from_head(head, DQuat::from_rotation_y(yaw), 0.063, fov);
    let mut live = Scene::new(&descs, view(head, yaw), occlusion);
    for frame in 0..16 {
        // The head walks and turns: small steps, as a worn headset's, and now and then a
        // bigger one.
        let step = if frame % 5 == 4 { 1.0 } else { 0.02 };
        head += DVec3::new(rng.range(-step, step), 0.0, rng.range(-step, step));
        yaw += rng.range(-0.3, 0.3) * step;
        *live.world.resource_mut::<StereoView>() = view(head, yaw);
        // Some frames change a few entities too.
        match frame % 4 {
            1 => {
                for _ in 0..3 {
                    let i = rng.below(n as u64) as usize;
                    descs[i].at += DVec3::new(rng.range(-0.5, 0.5), 0.0, rng.range(-0.5, 0.5));
                    let t = Transform::from_translation(descs[i].at)
                        .with_rotation(DQuat::from_rotation_y(descs[i].turn));
                    *live.world.get_mut::<Transform>(live.entities[i]).unwrap() = t;
                }
            }
            2 => {
                let i = rng.below(n as u64) as usize;
                descs[i].hidden = !descs[i].hidden;
                let v = if descs[i].hidden {
                    Visibility::Hidden
                } else {
                    Visibility::Visible
                };
                live.world.entity_mut(live.entities[i]).insert(v);
            }
            3 => {
                // One entity replaced by a new one elsewhere (its index is reused).
                let i = rng.below(n as u64) as usize;
                live.world.despawn(live.entities[i]);
                descs[i] = desc(&mut rng, i);
                live.entities[i] = live.spawn(&descs[i]);
            }
            _ => {}
        }
        live.update();
        let fresh = Scene::new(&descs, view(head, yaw), occlusion);
        let (got, want) = (live.seen(), fresh.seen());
        let differ: Vec<usize> = (0..n).filter(|&i| got[i] != want[i]).take(5).collect();
        assert!(
            differ.is_empty(),
            "seed {seed}, occlusion {occlusion}, frame {frame}: entities {differ:?} are seen \
             {:?} by the kept world, {:?} by a fresh one (first: {:?})",
            differ.iter().map(|&i| got[i]).collect::<Vec<_>>(),
            differ.iter().map(|&i| want[i]).collect::<Vec<_>>(),
            descs[differ[0]].at
        );
        let (got, want) = (
            *live.world.resource::<OcclusionStats>(),
            *fresh.world.resource::<OcclusionStats>(),
        );
        assert_eq!(
            got, want,
            "seed {seed}, occlusion {occlusion}, frame {frame}: occlusion stats"
        );
        if occlusion && frame == 0 {
            assert!(got.occluded > 0, "the wall before the eyes hides something");
        }
    }
}

#[test]
fn a_moving_head_sees_what_a_fresh_world_sees_without_occlusion_culling() {
    for seed in 1..=4 {
        check(seed, false);
    }
}

#[test]
fn a_moving_head_sees_what_a_fresh_world_sees_with_occlusion_culling() {
    for seed in 11..=14 {
        check(seed, true);
    }
}
