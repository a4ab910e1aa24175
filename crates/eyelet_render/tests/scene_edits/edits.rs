//! The edits a scene sees, drawn at random, and how each is applied to the model and the
//! kept world.

use std::collections::BTreeMap;

use bevy_ecs::prelude::*;
use eyelet_scene::*;
use glam::{DQuat, DVec3, Vec4};
use proptest::prelude::*;

use crate::model::{Body, Built, Lamp, Marker, MeshOp, Model, SUN, shape, sun_transform, texture};

/// One edit; `u8` picks are taken modulo the number of bodies, lamps, meshes or materials.
#[derive(Clone, Debug)]
pub enum Edit {
    Move(u8, [i8; 3]),
    /// Every body without a parent moved by one step (a scene where all moves).
    MoveAll([i8; 3]),
    /// A body sent far to the side, right before the eyes (an occluder, if big) or back.
    Place(u8, u8),
    Turn(u8, i8),
    Scale(u8, u8),
    Parent(u8, Option<u8>),
    Hide(u8),
    SwapMesh(u8, u8),
    SwapMaterial(u8, u8),
    Mark(u8),
    /// A body's `Mesh3d` removed (it stays in the hierarchy, drawing nothing) or put back.
    Strip(u8),
    Spawn(u8, u8, [i8; 3]),
    Despawn(u8),
    MeshAsset(u8, u8),
    /// A mesh removed from its store (the bodies holding it draw nothing), or a new one
    /// stored at that position (a new handle).
    Unload(u8, u8),
    MaterialAsset(u8, u8),
    LampMove(u8, [i8; 3]),
    /// A lamp's intensity and range changed, or a point light made a spot light or back.
    LampPower(u8, u8),
    LampSpawn([i8; 3]),
    LampDespawn(u8),
    Head([i8; 2], i8),
    Cap(u8),
    /// Occlusion culling switched on or off.
    Occlusion,
    /// The head and everything with it carried 600 m along x per step (the render origin
    /// follows).
    Teleport(i8),
    /// The sun turned and dimmed or brightened.
    Sun(u8, u8),
    /// The ambient light's intensity.
    Ambient(u8),
    /// The texture asset edited.
    TextureAsset(u8),
    /// The headset's hidden area changed.
    Mask(u8),
    /// Nothing: a still frame, whose image a kept renderer leaves in its targets.
    Still,
}

pub fn edit() -> impl Strategy<Value = Edit> {
    let step = || prop::array::uniform3(-4i8..=4);
    prop_oneof![
        4 => (any::<u8>(), step()).prop_map(|(p, d)| Edit::Move(p, d)),
        2 => step().prop_map(Edit::MoveAll),
        1 => (any::<u8>(), any::<u8>()).prop_map(|(p, k)| Edit::Place(p, k)),
        1 => (any::<u8>(), -4i8..=4).prop_map(|(p, a)| Edit::Turn(p, a)),
        1 => (any::<u8>(), any::<u8>()).prop_map(|(p, k)| Edit::Scale(p, k)),
        1 => (any::<u8>(), prop::option::of(any::<u8>())).prop_map(|(p, q)| Edit::Parent(p, q)),
        1 => any::<u8>().prop_map(Edit::Hide),
        1 => (any::<u8>(), any::<u8>()).prop_map(|(p, m)| Edit::SwapMesh(p, m)),
        1 => (any::<u8>(), any::<u8>()).prop_map(|(p, m)| Edit::SwapMaterial(p, m)),
        1 => any::<u8>().prop_map(Edit::Mark),
        1 => any::<u8>().prop_map(Edit::Strip),
        1 => (any::<u8>(), any::<u8>(), step()).prop_map(|(m, k, d)| Edit::Spawn(m, k, d)),
        1 => any::<u8>().prop_map(Edit::Despawn),
        1 => (any::<u8>(), any::<u8>()).prop_map(|(m, k)| Edit::MeshAsset(m, k)),
        1 => (any::<u8>(), any::<u8>()).prop_map(|(m, k)| Edit::Unload(m, k)),
        1 => (any::<u8>(), any::<u8>()).prop_map(|(m, k)| Edit::MaterialAsset(m, k)),
        1 => (any::<u8>(), step()).prop_map(|(p, d)| Edit::LampMove(p, d)),
        1 => (any::<u8>(), any::<u8>()).prop_map(|(p, k)| Edit::LampPower(p, k)),
        1 => step().prop_map(Edit::LampSpawn),
        1 => any::<u8>().prop_map(Edit::LampDespawn),
        1 => (prop::array::uniform2(-2i8..=2), -2i8..=2).prop_map(|(d, a)| Edit::Head(d, a)),
        1 => any::<u8>().prop_map(Edit::Cap),
        1 => Just(Edit::Occlusion),
        1 => (-1i8..=1).prop_map(Edit::Teleport),
        1 => (any::<u8>(), any::<u8>()).prop_map(|(d, k)| Edit::Sun(d, k)),
        1 => any::<u8>().prop_map(Edit::Ambient),
        1 => any::<u8>().prop_map(Edit::TextureAsset),
        1 => any::<u8>().prop_map(Edit::Mask),
        2 => Just(Edit::Still),
    ]
}

/// The `pick`-th key of `map`, if it has any.
pub fn pick<V>(map: &BTreeMap<u32, V>, pick: u8) -> Option<u32> {
    let n = map.len();
    (n > 0).then(|| *map.keys().nth(pick as usize % n).unwrap())
}

/// Whether `id` is `ancestor` or lies below it.
pub fn descends(model: &Model, mut id: u32, ancestor: u32) -> bool {
    loop {
        if id == ancestor {
            return true;
        }
        match model.bodies[&id].parent {
            Some(p) => id = p,
            None => return false,
        }
    }
}

/// A step of `d` tenths of a metre (a quarter metre along z).
pub fn offset(d: [i8; 3]) -> DVec3 {
    DVec3::new(d[0] as f64 * 0.1, d[1] as f64 * 0.1, d[2] as f64 * 0.25)
}

/// Applies `edit` to the model and to the kept world, as a user's system would.
pub fn apply(edit: &Edit, model: &mut Model, kept: &mut Built) {
    let body_of = |model: &Model, p: u8| pick(&model.bodies, p);
    match *edit {
        Edit::Still => {}
        Edit::Move(p, d) => {
            let Some(id) = body_of(model, p) else { return };
            set_transform(model, kept, id, |t| t.translation += offset(d));
        }
        Edit::MoveAll(d) => move_roots(model, kept, offset(d) * 0.5),
        Edit::Place(p, k) => {
            let Some(id) = body_of(model, p) else { return };
            let at = match k % 3 {
                0 => DVec3::new(80.0, 1.5, -3.0),
                1 => {
                    model.head.0 + DQuat::from_rotation_y(model.head.1) * DVec3::new(0.0, 0.0, -1.3)
                }
                _ => DVec3::new(0.2, 1.4, -3.0),
            };
            set_transform(model, kept, id, |t| t.translation = at);
        }
        Edit::Turn(p, a) => {
            let Some(id) = body_of(model, p) else { return };
            set_transform(model, kept, id, |t| {
                t.rotate(DQuat::from_rotation_y(a as f64 * 0.4));
            });
        }
        Edit::Scale(p, k) => {
            let Some(id) = body_of(model, p) else { return };
            let scale = match k % 4 {
                0 => DVec3::ONE,
                1 => DVec3::splat(1.5),
                2 => DVec3::new(-1.0, 1.0, 1.0),
                _ => DVec3::new(1.6, 0.5, 1.0),
            };
            set_transform(model, kept, id, |t| t.scale = scale);
        }
        Edit::Parent(p, q) => {
            let Some(id) = body_of(model, p) else { return };
            let parent = q.and_then(|q| body_of(model, q));
            if parent.is_some_and(|to| descends(model, to, id)) {
                return; // a cycle
            }
            model.bodies.get_mut(&id).unwrap().parent = parent;
            let e = kept.entities[&id];
            match parent {
                Some(to) => {
                    let to = kept.entities[&to];
                    kept.world().entity_mut(e).insert(ChildOf(to));
                }
                None => {
                    kept.world().entity_mut(e).remove::<ChildOf>();
                }
            }
        }
        Edit::Hide(p) => {
            let Some(id) = body_of(model, p) else { return };
            let body = model.bodies.get_mut(&id).unwrap();
            body.hidden = !body.hidden;
            let v = if body.hidden {
                Visibility::Hidden
            } else {
                Visibility::Visible
            };
            let e = kept.entities[&id];
            kept.world().entity_mut(e).insert(v);
        }
        Edit::SwapMesh(p, m) => {
            let Some(id) = body_of(model, p) else { return };
            let Some(handle) = model.mesh_handles[m as usize % model.meshes.len()] else {
                return; // unloaded
            };
            let body = model.bodies.get_mut(&id).unwrap();
            body.mesh = handle;
            let e = kept.entities[&id];
            if !body.stripped {
                kept.world().entity_mut(e).insert(Mesh3d(handle));
            }
        }
        Edit::SwapMaterial(p, m) => {
            let Some(id) = body_of(model, p) else { return };
            let m = m as usize % model.materials.len();
            model.bodies.get_mut(&id).unwrap().material = m;
            let (e, handle) = (kept.entities[&id], kept.materials[m]);
            kept.world().entity_mut(e).insert(Material3d(handle));
        }
        Edit::Mark(p) => {
            let Some(id) = body_of(model, p) else { return };
            let body = model.bodies.get_mut(&id).unwrap();
            body.marked = !body.marked;
            let mut e = kept.scene.world.entity_mut(kept.entities[&id]);
            if body.marked {
                e.insert(Marker);
            } else {
                e.remove::<Marker>();
            }
        }
        Edit::Strip(p) => {
            let Some(id) = body_of(model, p) else { return };
            let body = model.bodies.get_mut(&id).unwrap();
            body.stripped = !body.stripped;
            let (stripped, handle) = (body.stripped, body.mesh);
            let mut e = kept.scene.world.entity_mut(kept.entities[&id]);
            if stripped {
                e.remove::<Mesh3d>();
            } else {
                e.insert(Mesh3d(handle));
            }
        }
        Edit::Spawn(m, k, d) => {
            let Some(mesh) = model.mesh_handles[m as usize % model.meshes.len()] else {
                return; // unloaded
            };
            let body = Body {
                transform: Transform::from_translation(DVec3::new(0.0, 1.4, -3.0) + offset(d)),
                parent: None,
                hidden: false,
                mesh,
                material: k as usize % model.materials.len(),
                marked: false,
                stripped: false,
            };
            let id = model.next;
            model.next += 1;
            kept.spawn_body(id, &body);
            model.bodies.insert(id, body);
        }
        Edit::Despawn(p) => {
            let Some(id) = body_of(model, p) else { return };
            let e = kept.entities[&id];
            // Bevy despawns the children with their parent.
            let gone: Vec<u32> = model
                .bodies
                .keys()
                .copied()
                .filter(|&b| descends(model, b, id))
                .collect();
            for b in gone {
                model.bodies.remove(&b);
                kept.entities.remove(&b);
            }
            kept.world().despawn(e);
        }
        Edit::MeshAsset(m, k) => {
            let m = m as usize % model.meshes.len();
            let Some(handle) = model.mesh_handles[m] else {
                return; // unloaded
            };
            model.meshes[m] = shape(k);
            let mesh = model.meshes[m].clone();
            let mut store = kept.world().resource_mut::<Assets<Mesh>>();
            store.modify(handle, |old| *old = mesh).unwrap();
        }
        Edit::Unload(m, k) => {
            let m = m as usize % model.meshes.len();
            let mut store = kept.scene.world.resource_mut::<Assets<Mesh>>();
            match model.mesh_handles[m].take() {
                // Bodies that hold it keep a handle that no longer resolves.
                Some(handle) => {
                    store.remove(handle);
                    model.mesh_log.push(MeshOp::Remove(m));
                }
                None => {
                    model.meshes[m] = shape(k);
                    let handle = store.insert(model.meshes[m].clone()).unwrap();
                    model.mesh_handles[m] = Some(handle);
                    model.mesh_log.push(MeshOp::Insert(m));
                }
            }
        }
        Edit::MaterialAsset(m, k) => {
            let m = m as usize % model.materials.len();
            let edit = |mat: &mut Material| match k % 5 {
                0 => mat.base_color = Vec4::new(0.9, 0.5, 0.1, mat.base_color.w),
                1 => {
                    mat.alpha_mode = match mat.alpha_mode {
                        AlphaMode::Blend => AlphaMode::Opaque,
                        _ => AlphaMode::Blend,
                    };
                    mat.base_color.w = 0.6;
                }
                2 => {
                    mat.model = match mat.model {
                        ShadingModel::Lambert => ShadingModel::Phong,
                        ShadingModel::Phong => ShadingModel::Unlit,
                        _ => ShadingModel::Lambert,
                    }
                }
                3 => mat.ns = if mat.ns > 20.0 { 4.0 } else { 64.0 },
                _ => mat.double_sided = !mat.double_sided,
            };
            edit(&mut model.materials[m]);
            let handle = kept.materials[m];
            let mut store = kept.world().resource_mut::<Assets<Material>>();
            store.modify(handle, edit).unwrap();
        }
        Edit::LampMove(p, d) => {
            let Some(id) = pick(&model.lamps, p) else {
                return;
            };
            let lamp = model.lamps.get_mut(&id).unwrap();
            lamp.at += offset(d);
            let at = lamp.at;
            let e = kept.entities[&id];
            kept.world().get_mut::<Transform>(e).unwrap().translation = at;
        }
        Edit::LampPower(p, k) => {
            let Some(id) = pick(&model.lamps, p) else {
                return;
            };
            let lamp = model.lamps.get_mut(&id).unwrap();
            match k % 4 {
                0 => (lamp.intensity, lamp.range) = (8.0, Some(1.5)),
                1 => (lamp.intensity, lamp.range) = (2.0, Some(4.0)),
                2 => (lamp.intensity, lamp.range) = (1.0, None),
                // A point light made a spot light, or back.
                _ => lamp.spot = !lamp.spot,
            }
            kept.set_lamp(id, lamp);
        }
        Edit::LampSpawn(d) => {
            let lamp = Lamp {
                at: DVec3::new(0.0, 1.8, -2.5) + offset(d),
                intensity: 3.0,
                range: Some(2.5),
                spot: d[0] % 2 == 0,
            };
            let id = model.next;
            model.next += 1;
            kept.spawn_lamp(id, &lamp);
            model.lamps.insert(id, lamp);
        }
        Edit::LampDespawn(p) => {
            let Some(id) = pick(&model.lamps, p) else {
                return;
            };
            model.lamps.remove(&id);
            let e = kept.entities.remove(&id).unwrap();
            kept.world().despawn(e);
        }
        Edit::Head(d, a) => {
            model.head.0 += DVec3::new(d[0] as f64 * 0.15, 0.0, d[1] as f64 * 0.15);
            model.head.1 += a as f64 * 0.15;
            kept.set_resources(model);
        }
        Edit::Cap(k) => {
            model.cap = [1, 2, 64][k as usize % 3];
            kept.set_resources(model);
        }
        Edit::Occlusion => {
            model.occlusion = !model.occlusion;
            kept.set_resources(model);
        }
        Edit::Teleport(k) => {
            let by = DVec3::new(600.0 * k as f64, 0.0, 0.0);
            model.head.0 += by;
            kept.set_resources(model);
            move_roots(model, kept, by);
            let lamps: Vec<u32> = model.lamps.keys().copied().collect();
            for id in lamps {
                let at = &mut model.lamps.get_mut(&id).unwrap().at;
                *at += by;
                let (e, at) = (kept.entities[&id], *at);
                kept.world().get_mut::<Transform>(e).unwrap().translation = at;
            }
        }
        Edit::Sun(d, k) => {
            model.sun = (d as usize % SUN.len(), [0.5, 1.5, 3.0][k as usize % 3]);
            let e = kept.sun;
            *kept.world().get_mut::<Transform>(e).unwrap() = sun_transform(model.sun.0);
            kept.world()
                .get_mut::<DirectionalLight>(e)
                .unwrap()
                .illuminance = model.sun.1;
        }
        Edit::Ambient(k) => {
            model.ambient = [0.0, 0.05, 0.3][k as usize % 3];
            kept.set_resources(model);
        }
        Edit::Mask(k) => {
            model.mask = k;
            kept.set_resources(model);
        }
        Edit::TextureAsset(k) => {
            model.pattern = k;
            let (handle, texture) = (kept.texture, texture(k));
            let mut store = kept.world().resource_mut::<Assets<Texture>>();
            store.modify(handle, |old| *old = texture).unwrap();
        }
    }
}

/// Moves every body without a parent by `by` (their children with them).
fn move_roots(model: &mut Model, kept: &mut Built, by: DVec3) {
    let roots: Vec<u32> = model
        .bodies
        .iter()
        .filter(|(_, b)| b.parent.is_none())
        .map(|(&id, _)| id)
        .collect();
    for id in roots {
        set_transform(model, kept, id, |t| t.translation += by);
    }
}

/// Edits body `id`'s transform in the model and the kept world.
pub fn set_transform(model: &mut Model, kept: &mut Built, id: u32, edit: impl Fn(&mut Transform)) {
    edit(&mut model.bodies.get_mut(&id).unwrap().transform);
    let e = kept.entities[&id];
    edit(&mut kept.world().get_mut::<Transform>(e).unwrap());
}
