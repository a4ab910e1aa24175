//! What the scene tests share; each test binary uses some of it.
#![allow(dead_code)]

pub mod warnings;

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::Vec3;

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

/// A scene world with the scene systems: a cube ahead of the default head, lit by
/// [`white_point`].
pub struct Scene {
    pub world: World,
    pub schedule: Schedule,
}

impl Scene {
    /// A cube in front of the default head, lit by a white point light.
    pub fn new() -> Self {
        let mut world = World::new();
        init_scene(&mut world);
        let mut schedule = Schedule::default();
        add_scene_systems(&mut schedule);
        let mesh = world
            .resource_mut::<Assets<Mesh>>()
            .insert(Mesh::cube(0.5))
            .unwrap();
        let material = world
            .resource_mut::<Assets<Material>>()
            .insert(Material::default())
            .unwrap();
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
