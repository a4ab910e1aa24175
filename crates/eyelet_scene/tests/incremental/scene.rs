//! The incremental tests' scene (100,000 small cubes, a sun and a short lamp) and their
//! oracle: a frame compared with a full rebuild of the same world.

use std::collections::BTreeMap;

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::{DVec3, Vec3};

pub const N: usize = 100_000;

pub struct Scene {
    pub world: World,
    pub schedule: Schedule,
    pub cube: Handle<Mesh>,
    pub big: Handle<Mesh>,
    pub red: Handle<Material>,
    pub blue: Handle<Material>,
    pub entities: Vec<Entity>,
}

/// `N` 4 cm cubes in a 100 × 100 × 10 block ahead of the head, all in view, a sun and one short point
/// light near the block's front corner.
pub fn scene() -> Scene {
    let (mut world, schedule) = crate::common::world_and_schedule();
    let (cube, big) = {
        let mut meshes = world.resource_mut::<Assets<Mesh>>();
        (
            meshes.insert(Mesh::cube(0.04)).unwrap(),
            meshes.insert(Mesh::cube(0.6)).unwrap(),
        )
    };
    let (red, blue) = {
        let mut m = world.resource_mut::<Assets<Material>>();
        (
            m.insert(Material::new(ShadingModel::Lambert, Vec3::X))
                .unwrap(),
            m.insert(Material::new(ShadingModel::BlinnPhong, Vec3::Z))
                .unwrap(),
        )
    };
    let entities = world
        .spawn_batch((0..N).map(move |i| {
            let (x, y, z) = (i % 100, (i / 100) % 100, i / 10_000);
            (
                Mesh3d(cube),
                Material3d(red),
                Transform::from_xyz(
                    -2.5 + 0.05 * x as f64,
                    -0.9 + 0.05 * y as f64,
                    -3.0 - 0.1 * z as f64,
                ),
            )
        }))
        .collect();
    world.spawn((
        DirectionalLight {
            color: Vec3::ONE,
            illuminance: 1.0,
        },
        Transform::IDENTITY,
    ));
    let mut s = Scene {
        world,
        schedule,
        cube,
        big,
        red,
        blue,
        entities,
    };
    s.update();
    s
}

impl Scene {
    pub fn update(&mut self) {
        self.schedule.run(&mut self.world);
        self.world.clear_trackers();
    }

    pub fn frame(&self) -> &GatheredFrame {
        self.world.resource::<GatheredFrame>()
    }

    /// Spawns a white point light of `intensity` candela and `range` metres at `at`.
    pub fn lamp(&mut self, intensity: f32, range: f32, at: DVec3) -> Entity {
        let light = PointLight {
            color: Vec3::ONE,
            intensity,
            range: Some(range),
        };
        self.world
            .spawn((light, Transform::from_translation(at)))
            .id()
    }

    pub fn item(&self, e: Entity) -> Option<&DrawItem> {
        self.frame().items.iter().find(|i| i.entity == e)
    }
}

/// What an item draws, by entity, with its light list (ranges differ between rebuilds) and
/// without the opaque sort depth (kept within a slack between rebuilds).
pub type Snapshot = BTreeMap<Entity, (DrawItem, Vec<u32>)>;

pub fn snapshot(frame: &GatheredFrame) -> Snapshot {
    frame
        .items
        .iter()
        .map(|i| {
            let mut item = i.clone();
            item.lights = 0..0;
            if item.features.pass != DrawPass::Blend {
                item.view_depth = 0.0;
            }
            (i.entity, (item, frame.lights_of(i).to_vec()))
        })
        .collect()
}

/// Checks the incremental frame against a full rebuild of the same world.
pub fn assert_same_as_rebuilt(s: &mut Scene, what: &str) {
    let incremental = snapshot(s.frame());
    let (items, culled, cut) = (
        s.frame().items.len(),
        s.frame().culled,
        s.frame().lights_cut,
    );
    let handle = s.red;
    s.world
        .resource_mut::<Assets<Material>>()
        .modify(handle, |_| {})
        .unwrap();
    s.update();
    let rebuilt = snapshot(s.frame());
    assert_eq!(
        (items, culled, cut),
        (
            s.frame().items.len(),
            s.frame().culled,
            s.frame().lights_cut
        ),
        "{what}: (items, culled, lights cut) incrementally, then rebuilt"
    );
    let differ: Vec<_> = incremental
        .iter()
        .filter(|(e, v)| rebuilt.get(e) != Some(v))
        .map(|(e, _)| *e)
        .chain(
            rebuilt
                .keys()
                .filter(|e| !incremental.contains_key(e))
                .copied(),
        )
        .take(5)
        .collect();
    assert!(
        differ.is_empty(),
        "{what}: the incremental items differ from a full rebuild for {differ:?}"
    );
}

/// The item stamps that changed between two frames, as a count.
pub fn restamped(before: &GatheredFrame, after: &GatheredFrame) -> usize {
    let stamp_of = |f: &GatheredFrame| -> BTreeMap<Entity, u64> {
        f.items
            .iter()
            .zip(&f.item_stamps)
            .map(|(i, &s)| (i.entity, s))
            .collect()
    };
    let (a, b) = (stamp_of(before), stamp_of(after));
    b.iter().filter(|(e, s)| a.get(e) != Some(s)).count()
}
