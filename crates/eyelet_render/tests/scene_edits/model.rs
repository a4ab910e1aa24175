//! The model both worlds are built from, and a world built from it.

use std::collections::BTreeMap;

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use eyelet_testkit::scenes::{TestScene, pattern_texture};
use glam::{DQuat, DVec3, Vec3, Vec4};

use crate::common::corners;

/// Names an entity across the two worlds.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Id(pub u32);

/// A component of no meaning: inserting or removing it moves the entity to another table.
#[derive(Component)]
pub struct Marker;

/// One mesh entity as the model holds it.
#[derive(Clone, Debug)]
pub struct Body {
    pub transform: Transform,
    pub parent: Option<u32>,
    pub hidden: bool,
    /// The mesh it holds: a handle that stops resolving when its mesh is unloaded.
    pub mesh: Handle<Mesh>,
    pub material: usize,
    pub marked: bool,
    /// Without its `Mesh3d`: a node of the hierarchy that draws nothing.
    pub stripped: bool,
}

/// One point or spot light.
#[derive(Clone, Debug)]
pub struct Lamp {
    pub at: DVec3,
    pub intensity: f32,
    pub range: Option<f32>,
    /// A spot light shining along −Z (cones of 0.3 and 0.6 rad), else a point light.
    pub spot: bool,
}

/// A step in the mesh store's history, by position in [`Model::meshes`]: replayed in order,
/// it gives a fresh store the kept one's handles.
#[derive(Clone, Copy, Debug)]
pub enum MeshOp {
    Insert(usize),
    Remove(usize),
}

/// What both worlds are built from: the assets (inserted in this order, so handles match),
/// the bodies and lamps by id, the head and the light cap.
#[derive(Clone, Debug)]
pub struct Model {
    /// Each position's mesh as it is now (or was, where unloaded).
    pub meshes: Vec<Mesh>,
    /// Each position's handle while its mesh is loaded.
    pub mesh_handles: Vec<Option<Handle<Mesh>>>,
    pub mesh_log: Vec<MeshOp>,
    pub materials: Vec<Material>,
    pub bodies: BTreeMap<u32, Body>,
    pub lamps: BTreeMap<u32, Lamp>,
    pub head: (DVec3, f64),
    pub cap: u32,
    pub occlusion: bool,
    /// The sun's direction (one of [`SUN`]) and illuminance.
    pub sun: (usize, f32),
    /// The ambient light's intensity.
    pub ambient: f32,
    /// Which alpha pattern the texture holds (see [`texture`]).
    pub pattern: u8,
    /// Which hidden area the headset has (see [`hidden_area`]).
    pub mask: u8,
    pub next: u32,
}

/// The meshes an edit may replace a mesh asset with. The quad and the big cube occlude what
/// is behind them; the small cube only from close by. The last two have other vertex
/// attributes (colours; tangents), so they go into other shared buffers.
pub fn shape(k: u8) -> Mesh {
    match k % 7 {
        0 => Mesh::uv_sphere(0.3, 10, 5),
        1 => Mesh::cube(0.12),
        2 => Mesh::quad(1.2, 0.8),
        3 => Mesh::cube(1.4),
        4 => Mesh::uv_sphere(0.6, 6, 4),
        5 => {
            let sphere = Mesh::uv_sphere(0.35, 8, 4);
            let colors = sphere
                .positions()
                .iter()
                .map(|p| (*p / 0.7 + Vec3::splat(0.5)).extend(1.0))
                .collect();
            sphere.with_colors(colors).unwrap()
        }
        _ => Mesh::cube(0.4).with_generated_tangents().unwrap(),
    }
}

/// The headset's hidden area: none, or the four corners of each eye's view cut off.
pub fn hidden_area(mask: u8) -> HiddenArea {
    match mask % 3 {
        0 => HiddenArea::default(),
        1 => HiddenArea {
            eyes: [corners(0.85, 0.3), corners(0.85, 0.3)],
        },
        _ => HiddenArea {
            eyes: [corners(0.85, 0.6), corners(0.85, 0.45)],
        },
    }
}

/// The directions the sun may shine in.
pub const SUN: [DVec3; 3] = [
    DVec3::new(-0.3, -1.0, -0.5),
    DVec3::new(0.5, -0.7, -0.2),
    DVec3::new(0.0, -1.0, 0.3),
];

/// The masked material's base-colour texture: alpha falling from 1 to 0 across it, or in
/// rings.
pub fn texture(pattern: u8) -> Texture {
    match pattern % 2 {
        0 => pattern_texture(8, |x, y| 1.0 - 0.5 * (x + y)),
        _ => pattern_texture(8, |x, y| ((x - 0.5).hypot(y - 0.5) * 9.0).sin().abs()),
    }
}

/// The sun's placement: looking along `SUN[direction]`.
pub fn sun_transform(direction: usize) -> Transform {
    Transform::IDENTITY.looking_at(SUN[direction], DVec3::Y)
}

/// The starting scene: a few bodies ahead of the head, one parented, a sun and two short
/// point lights.
pub fn start() -> Model {
    // The texture is the first each world stores: its handle is this one in both.
    let texture = Assets::<Texture>::default().insert(texture(0)).unwrap();
    let mut masked = Material::new(ShadingModel::Lambert, Vec3::new(0.9, 0.9, 0.3));
    masked.base_color_texture = Some(texture);
    masked.alpha_mode = AlphaMode::Mask(0.5);
    let mut glass = Material::new(ShadingModel::BlinnPhong, Vec3::new(0.3, 0.6, 0.9));
    glass.base_color = Vec4::new(0.3, 0.6, 0.9, 0.5);
    glass.alpha_mode = AlphaMode::Blend;
    let mut model = Model {
        meshes: (0..7).map(shape).collect(),
        mesh_handles: Vec::new(),
        mesh_log: (0..7).map(MeshOp::Insert).collect(),
        materials: vec![
            Material::new(ShadingModel::Lambert, Vec3::new(0.8, 0.2, 0.2)),
            Material::new(ShadingModel::BlinnPhong, Vec3::new(0.2, 0.3, 0.9)),
            Material::new(ShadingModel::Unlit, Vec3::new(0.2, 0.8, 0.3)),
            masked,
            glass,
        ],
        bodies: BTreeMap::new(),
        lamps: BTreeMap::new(),
        head: (DVec3::new(0.0, 1.6, 0.0), 0.0),
        cap: 64,
        occlusion: true,
        sun: (0, 1.5),
        ambient: 0.05,
        pattern: 0,
        mask: 0,
        next: 1,
    };
    // The handles the log gives any store (so both worlds' bodies hold the same ones).
    model.mesh_handles = replay(&model, &mut Assets::default());
    let handles = model.mesh_handles.clone();
    for i in 0..10u32 {
        let x = -1.6 + 0.35 * i as f64;
        let z = -2.5 - 0.4 * (i % 4) as f64;
        let body = Body {
            transform: Transform::from_xyz(x, 1.2 + 0.2 * (i % 3) as f64, z),
            parent: (i == 7).then_some(3),
            hidden: false,
            // Spheres and small cubes: nothing occludes until an edit makes an occluder.
            mesh: handles[i as usize % 2].unwrap(),
            material: (i % 5) as usize,
            marked: false,
            stripped: false,
        };
        model.bodies.insert(model.next, body);
        model.next += 1;
    }
    for (at, range) in [
        (DVec3::new(-1.0, 2.0, -2.0), 3.0),
        (DVec3::new(1.0, 1.0, -3.0), 2.0),
    ] {
        let lamp = Lamp {
            at,
            intensity: 4.0,
            range: Some(range),
            spot: false,
        };
        model.lamps.insert(model.next, lamp);
        model.next += 1;
    }
    model
}

/// The head: standing at `position`, turned by `yaw` about the vertical.
pub fn stereo_view((position, yaw): (DVec3, f64)) -> StereoView {
    StereoView::from_head(
        position,
        DQuat::from_rotation_y(yaw),
        0.064,
        Fov::symmetric(1.4, 1.4),
    )
}

/// Replays the model's mesh history into `store`; returns each position's handle while
/// loaded.
pub fn replay(model: &Model, store: &mut Assets<Mesh>) -> Vec<Option<Handle<Mesh>>> {
    let mut handles = vec![None; model.meshes.len()];
    for op in &model.mesh_log {
        match *op {
            MeshOp::Insert(p) => handles[p] = Some(store.insert(model.meshes[p].clone()).unwrap()),
            MeshOp::Remove(p) => {
                store.remove(handles[p].take().unwrap());
            }
        }
    }
    handles
}

/// A scene built from a model: the world, and each body's and lamp's entity by id.
pub struct Built {
    pub scene: TestScene,
    pub entities: BTreeMap<u32, Entity>,
    pub sun: Entity,
    pub texture: Handle<Texture>,
    /// Each mesh position's handle while loaded, replayed from the model's log.
    pub meshes: Vec<Option<Handle<Mesh>>>,
    pub materials: Vec<Handle<Material>>,
}

impl Built {
    /// A new world holding `model`, run once.
    pub fn new(model: &Model) -> Self {
        let mut scene = TestScene::new("scene edits");
        let texture = scene.texture(texture(model.pattern));
        let meshes = replay(model, &mut scene.world.resource_mut::<Assets<Mesh>>());
        let materials = model
            .materials
            .iter()
            .map(|m| scene.material(m.clone()))
            .collect();
        let light = DirectionalLight {
            color: Vec3::ONE,
            illuminance: model.sun.1,
        };
        let sun = scene.world.spawn((light, sun_transform(model.sun.0))).id();
        let mut built = Self {
            scene,
            entities: BTreeMap::new(),
            sun,
            texture,
            meshes,
            materials,
        };
        // Parents before their children.
        let mut left: Vec<u32> = model.bodies.keys().copied().collect();
        while !left.is_empty() {
            left.retain(|id| {
                let body = &model.bodies[id];
                if body
                    .parent
                    .is_some_and(|p| !built.entities.contains_key(&p))
                {
                    return true;
                }
                built.spawn_body(*id, body);
                false
            });
        }
        for (&id, lamp) in &model.lamps {
            built.spawn_lamp(id, lamp);
        }
        built.set_resources(model);
        built.scene.update();
        built
    }

    pub fn world(&mut self) -> &mut World {
        &mut self.scene.world
    }

    pub fn spawn_body(&mut self, id: u32, body: &Body) {
        let parent = body.parent.map(|p| self.entities[&p]);
        let (mesh, material) = (body.mesh, self.materials[body.material]);
        let mut e = self
            .scene
            .world
            .spawn((Id(id), Material3d(material), body.transform));
        if !body.stripped {
            e.insert(Mesh3d(mesh));
        }
        if body.hidden {
            e.insert(Visibility::Hidden);
        }
        if body.marked {
            e.insert(Marker);
        }
        if let Some(p) = parent {
            e.insert(ChildOf(p));
        }
        self.entities.insert(id, e.id());
    }

    pub fn spawn_lamp(&mut self, id: u32, lamp: &Lamp) {
        let placed = (Id(id), Transform::from_translation(lamp.at));
        let e = self.scene.world.spawn(placed).id();
        self.entities.insert(id, e);
        self.set_lamp(id, lamp);
    }

    /// Gives lamp `id`'s entity the light `lamp` describes (replacing a light of the other
    /// kind).
    pub fn set_lamp(&mut self, id: u32, lamp: &Lamp) {
        let mut e = self.scene.world.entity_mut(self.entities[&id]);
        let (color, intensity, range) = (Vec3::ONE, lamp.intensity, lamp.range);
        if lamp.spot {
            e.remove::<PointLight>().insert(SpotLight {
                color,
                intensity,
                range,
                inner_cone_angle: 0.3,
                outer_cone_angle: 0.6,
            });
        } else {
            e.remove::<SpotLight>().insert(PointLight {
                color,
                intensity,
                range,
            });
        }
    }

    /// The head, the light cap, occlusion culling, the hidden area and the ambient light as
    /// the model has them.
    pub fn set_resources(&mut self, model: &Model) {
        *self.world().resource_mut::<StereoView>() = stereo_view(model.head);
        self.world().resource_mut::<MaxLightsPerItem>().0 = model.cap;
        let mut occlusion = self.world().resource_mut::<OcclusionCulling>();
        occlusion.set_if_neq(OcclusionCulling {
            enabled: model.occlusion,
            ..*occlusion
        });
        let mask = hidden_area(model.mask);
        let mut hidden = self.world().resource_mut::<HiddenArea>();
        if *hidden != mask {
            *hidden = mask;
        }
        let mut ambient = self.world().resource_mut::<AmbientLight>();
        ambient.set_if_neq(AmbientLight {
            color: Vec3::ONE,
            intensity: model.ambient,
        });
    }
}
