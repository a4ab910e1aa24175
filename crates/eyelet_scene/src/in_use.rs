//! Removing assets safely: a mesh, material or texture still in use is not removed (the
//! error says by how many), so nothing in the scene silently vanishes. (A handle that stops
//! resolving anyway, through `Assets::remove` directly, is reported by gather once per
//! entity.)
//!
//! ```
//! use bevy_ecs::world::World;
//! use eyelet_scene::*;
//! let mut world = World::new();
//! init_scene(&mut world);
//! let mesh = world.resource_mut::<Assets<Mesh>>().insert(Mesh::cube(1.0))?;
//! let material = world.resource_mut::<Assets<Material>>().insert(Material::default())?;
//! let cube = world.spawn((Mesh3d(mesh), Material3d(material))).id();
//! assert!(matches!(remove_mesh(&mut world, mesh), Err(AssetError::InUse { users: 1, .. })));
//! world.despawn(cube);
//! assert!(remove_mesh(&mut world, mesh).is_ok());
//! # Ok::<(), eyelet_scene::AssetError>(())
//! ```

use bevy_ecs::world::World;

use crate::assets::Asset;
use crate::{AssetError, Assets, Handle, Material, Material3d, Mesh, Mesh3d, Texture};

fn take<T: Asset>(
    world: &mut World,
    handle: Handle<T>,
    kind: &'static str,
    (users, by): (usize, &'static str),
) -> Result<T, AssetError> {
    let mut store = world
        .get_resource_mut::<Assets<T>>()
        .ok_or(AssetError::UnknownHandle { kind })?;
    if !store.contains(handle) {
        return Err(AssetError::UnknownHandle { kind });
    }
    if users > 0 {
        return Err(AssetError::InUse { kind, users, by });
    }
    store
        .remove(handle)
        .ok_or(AssetError::UnknownHandle { kind })
}

/// Removes `handle`'s mesh unless an entity's [`Mesh3d`] holds it.
pub fn remove_mesh(world: &mut World, handle: Handle<Mesh>) -> Result<Mesh, AssetError> {
    let users = world
        .query::<&Mesh3d>()
        .iter(world)
        .filter(|m| m.0 == handle)
        .count();
    take(world, handle, "mesh", (users, "entities"))
}

/// Removes `handle`'s material unless an entity's [`Material3d`] holds it.
pub fn remove_material(
    world: &mut World,
    handle: Handle<Material>,
) -> Result<Material, AssetError> {
    let users = world
        .query::<&Material3d>()
        .iter(world)
        .filter(|m| m.0 == handle)
        .count();
    take(world, handle, "material", (users, "entities"))
}

/// Removes `handle`'s texture unless a stored material samples it.
pub fn remove_texture(world: &mut World, handle: Handle<Texture>) -> Result<Texture, AssetError> {
    let users = world.get_resource::<Assets<Material>>().map_or(0, |m| {
        m.iter()
            .filter(|(_, m)| m.textures().any(|t| t == handle))
            .count()
    });
    take(world, handle, "texture", (users, "materials"))
}
