//! Spawning: a [`GltfScene`]'s assets into the World's stores and its nodes into entities,
//! all or nothing.
//!
//! Every asset was validated when the file was loaded, so after the checks here (the scene
//! exists, the World has the stores) nothing can fail half-way; should a store still refuse
//! an asset, what was inserted is removed again and no entity is spawned.

use bevy_ecs::entity::Entity;
use bevy_ecs::hierarchy::ChildOf;
use bevy_ecs::name::Name;
use bevy_ecs::world::World;
use eyelet_scene::{Asset, Assets, Handle, Material, Material3d, Mesh, Mesh3d, Texture, Transform};
use glam::DAffine3;

use crate::error::{At, ErrorKind, fail};
use crate::{GltfError, GltfScene, Light, default_material};

/// What [`GltfScene::spawn`] put into the World.
#[derive(Clone, Debug)]
pub struct SpawnedScene {
    /// The scene's root entity (identity transform, named after the file): move it to
    /// move the whole model.
    pub root: Entity,
    /// The entity of each glTF node, by node index (`None`: not in this scene).
    pub nodes: Vec<Option<Entity>>,
    /// The entities drawing a primitive (children of their node's entity).
    pub primitives: Vec<Entity>,
    /// The entities carrying a light (node entities).
    pub lights: Vec<Entity>,
    /// The stored meshes, by glTF mesh index, then primitive.
    pub meshes: Vec<Vec<Handle<Mesh>>>,
    /// The stored materials, by glTF material index.
    pub materials: Vec<Handle<Material>>,
    /// The stored textures, by [`GltfScene::textures`] index.
    pub textures: Vec<Handle<Texture>>,
}

struct Stored {
    textures: Vec<Handle<Texture>>,
    materials: Vec<Handle<Material>>,
    default: Option<Handle<Material>>,
    meshes: Vec<Vec<Handle<Mesh>>>,
}

impl GltfScene {
    /// Spawns the default scene (see [`spawn_scene`](Self::spawn_scene)).
    pub fn spawn(&self, world: &mut World) -> Result<SpawnedScene, GltfError> {
        self.spawn_scene(world, self.default_scene)
    }

    /// Spawns scene `scene`: inserts the textures, materials and meshes into the World's
    /// stores (`eyelet_scene::init_scene` must have put them there) and spawns a root
    /// entity, one entity per node (`Name`, `Transform`, `ChildOf`, and its light), and one
    /// child entity per primitive (`Mesh3d`, `Material3d`). On error the World and the
    /// stores are as they were.
    pub fn spawn_scene(&self, world: &mut World, scene: usize) -> Result<SpawnedScene, GltfError> {
        self.check(world, scene)
            .map_err(|e| e.in_file(&self.file))?;
        let stored = self.store(world).map_err(|e| e.in_file(&self.file))?;
        Ok(self.spawn_entities(world, scene, stored))
    }

    fn check(&self, world: &World, scene: usize) -> Result<(), At> {
        if scene >= self.scenes.len() {
            return fail(
                ErrorKind::Scene,
                format!("/scenes/{scene}"),
                format!("no scene {scene}: the file has {}", self.scenes.len()),
            );
        }
        let stores = world.contains_resource::<Assets<Mesh>>()
            && world.contains_resource::<Assets<Material>>()
            && world.contains_resource::<Assets<Texture>>();
        if !stores {
            return fail(
                ErrorKind::World,
                "",
                "the world has no asset stores: call eyelet_scene::init_scene on it first",
            );
        }
        // Loading validated these; check again so the inserts below cannot be refused.
        let asset = |e: eyelet_scene::AssetError| At::new(ErrorKind::World, "", e.to_string());
        self.textures
            .iter()
            .try_for_each(|t| t.validate().map_err(asset))?;
        self.materials
            .iter()
            .try_for_each(|m| m.material.validate().map_err(asset))?;
        for m in &self.meshes {
            m.primitives
                .iter()
                .try_for_each(|p| p.mesh.validate().map_err(asset))?;
        }
        Ok(())
    }

    fn store(&self, world: &mut World) -> Result<Stored, At> {
        let mut stored = Stored {
            textures: Vec::new(),
            materials: Vec::new(),
            default: None,
            meshes: Vec::new(),
        };
        let result = self.insert_all(world, &mut stored);
        if let Err(e) = result {
            remove_all(world, &stored);
            return Err(At::new(ErrorKind::World, "", e.to_string()));
        }
        Ok(stored)
    }

    fn insert_all(
        &self,
        world: &mut World,
        s: &mut Stored,
    ) -> Result<(), eyelet_scene::AssetError> {
        let mut textures = world.resource_mut::<Assets<Texture>>();
        for t in &self.textures {
            s.textures.push(textures.insert(t.clone())?);
        }
        let mut materials = world.resource_mut::<Assets<Material>>();
        for m in &self.materials {
            let mut material = m.material.clone();
            material.base_color_texture = m.base_color_texture.map(|t| s.textures[t]);
            material.normal_texture = m.normal_texture.map(|t| s.textures[t]);
            material.occlusion_texture = m.occlusion_texture.map(|t| s.textures[t]);
            material.emissive_texture = m.emissive_texture.map(|t| s.textures[t]);
            s.materials.push(materials.insert(material)?);
        }
        let needs_default = self
            .meshes
            .iter()
            .flat_map(|m| &m.primitives)
            .any(|p| p.material.is_none());
        if needs_default {
            s.default = Some(materials.insert(default_material())?);
        }
        let mut meshes = world.resource_mut::<Assets<Mesh>>();
        for m in &self.meshes {
            let mut handles = Vec::new();
            for p in &m.primitives {
                handles.push(meshes.insert(p.mesh.clone())?);
            }
            s.meshes.push(handles);
        }
        Ok(())
    }

    fn spawn_entities(&self, world: &mut World, scene: usize, s: Stored) -> SpawnedScene {
        let stem = self
            .file
            .file_stem()
            .map_or("glTF scene".into(), |f| f.to_string_lossy().into_owned());
        let root = world.spawn((Name::new(stem), Transform::IDENTITY)).id();
        let mut out = SpawnedScene {
            root,
            nodes: vec![None; self.nodes.len()],
            primitives: Vec::new(),
            lights: Vec::new(),
            meshes: Vec::new(),
            materials: Vec::new(),
            textures: Vec::new(),
        };
        let mut order = Vec::new();
        self.walk(scene, &mut |i, _: DAffine3| order.push(i));
        let mut parent_of = vec![root; self.nodes.len()];
        for i in order {
            let node = &self.nodes[i];
            let name = node.name.clone().unwrap_or_else(|| format!("node {i}"));
            let mut e = world.spawn((
                Name::new(name.clone()),
                node.transform,
                ChildOf(parent_of[i]),
            ));
            if let Some(l) = node.light.and_then(|l| self.lights.get(l)) {
                match l.light {
                    Light::Directional(d) => e.insert(d),
                    Light::Point(p) => e.insert(p),
                    Light::Spot(sp) => e.insert(sp),
                };
                out.lights.push(e.id());
            }
            let id = e.id();
            out.nodes[i] = Some(id);
            for &c in &node.children {
                parent_of[c] = id;
            }
            let Some(m) = node.mesh else { continue };
            for (k, p) in self.meshes[m].primitives.iter().enumerate() {
                // `store` put the default material in when any primitive lacks one.
                let Some(material) = p.material.map(|i| s.materials[i]).or(s.default) else {
                    continue;
                };
                let prim = world.spawn((
                    Name::new(format!("{name} primitive {k}")),
                    Mesh3d(s.meshes[m][k]),
                    Material3d(material),
                    Transform::IDENTITY,
                    ChildOf(id),
                ));
                out.primitives.push(prim.id());
            }
        }
        out.meshes = s.meshes;
        out.materials = s.materials;
        out.textures = s.textures;
        out
    }
}

fn remove_all(world: &mut World, s: &Stored) {
    let mut meshes = world.resource_mut::<Assets<Mesh>>();
    for h in s.meshes.iter().flatten() {
        meshes.remove(*h);
    }
    let mut materials = world.resource_mut::<Assets<Material>>();
    for h in s.materials.iter().chain(s.default.iter()) {
        materials.remove(*h);
    }
    let mut textures = world.resource_mut::<Assets<Texture>>();
    for h in &s.textures {
        textures.remove(*h);
    }
}
