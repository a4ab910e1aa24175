//! What the scene tests share; each test binary uses some of it.
#![allow(dead_code)]

pub mod warnings;

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::{DQuat, DVec3, Vec3};

/// A small deterministic generator (xorshift64*), so a failure names its seed.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// A world with the scene's resources (`init_scene`) and a schedule with the scene systems.
pub fn world_and_schedule() -> (World, Schedule) {
    let mut world = World::new();
    init_scene(&mut world);
    let mut schedule = Schedule::default();
    add_scene_systems(&mut schedule);
    (world, schedule)
}

/// A world with the scene's resources, a schedule with the scene systems, and in the stores
/// a cube mesh of side `size` metres and the default material.
pub fn scene_world(size: f32) -> (World, Schedule, Handle<Mesh>, Handle<Material>) {
    let (mut world, schedule) = world_and_schedule();
    let mesh = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::cube(size))
        .unwrap();
    let material = world
        .resource_mut::<Assets<Material>>()
        .insert(Material::default())
        .unwrap();
    (world, schedule, mesh, material)
}

/// A scene world with the scene systems and nothing in it yet: 20 cm cubes are spawned
/// where a test wants them, seen by a head at 1.6 m looking down -Z (90° per eye, eyes
/// 6.3 cm apart).
pub struct CubeScene {
    pub world: World,
    pub schedule: Schedule,
    pub mesh: Handle<Mesh>,
    pub material: Handle<Material>,
}

impl CubeScene {
    pub fn new() -> Self {
        let (mut world, schedule, mesh, material) = scene_world(0.2);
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

    /// A cube at `at`.
    pub fn cube(&mut self, at: DVec3) -> Entity {
        self.world
            .spawn((
                Mesh3d(self.mesh),
                Material3d(self.material),
                Transform::from_translation(at),
            ))
            .id()
    }

    /// Runs a frame; the gathered items' entities.
    pub fn gathered(&mut self) -> Vec<Entity> {
        self.schedule.run(&mut self.world);
        self.world
            .resource::<GatheredFrame>()
            .items
            .iter()
            .map(|i| i.entity)
            .collect()
    }
}

/// A scene world with the scene systems: a cube ahead of the default head, lit by
/// [`white_point`].
pub struct Scene {
    pub world: World,
    pub schedule: Schedule,
}

impl Scene {
    /// A cube in front of the default head, lit by a white point light.
    pub fn new() -> Self {
        let (mut world, schedule, mesh, material) = scene_world(0.5);
        world.spawn((
            Mesh3d(mesh),
            Material3d(material),
            Transform::from_xyz(0.0, 1.6, -2.0),
        ));
        world.spawn((white_point(), Transform::from_xyz(1.0, 2.0, -1.0)));
        Self { world, schedule }
    }

    pub fn frame(&mut self) -> GatheredFrame {
        self.schedule.run(&mut self.world);
        self.world.resource::<GatheredFrame>().clone()
    }
}

pub fn white_point() -> PointLight {
    PointLight {
        color: Vec3::ONE,
        intensity: 5.0,
        range: None,
    }
}
