//! Typed asset stores: meshes, materials and textures live in an [`Assets<T>`] resource and
//! entities refer to them by [`Handle<T>`].
//!
//! Each store keeps a change stamp per asset, because `Changed<T>` sees components, not what
//! is inside a store: the GPU renderer uploads an asset only when its stamp is newer than the
//! one it uploaded, and frees its copy when the handle stops resolving ([`Assets::contains`]:
//! a removed handle never resolves again, even once its slot is reused), so the store keeps
//! no removal history that would grow or need trimming.

use std::fmt;
use std::hash::{Hash, Hasher};
use std::marker::PhantomData;
use std::num::NonZeroU32;

use bevy_ecs::resource::Resource;

use crate::AssetError;

/// An asset that can be validated before it enters a store.
pub trait Asset: Send + Sync + 'static {
    /// What the store calls this kind of asset in error messages ("mesh", "material").
    const KIND: &'static str;
    /// Checks the asset; an invalid one is refused and the store is left unchanged.
    fn validate(&self) -> Result<(), AssetError>;
}

/// A typed reference to an asset in an [`Assets<T>`] store. Cheap to copy; a handle to a
/// removed asset never resolves to a later one (its generation differs). `Option<Handle>`
/// is as small as a handle (8 bytes), so a draw item's optional textures cost no more.
///
/// ```
/// assert_eq!(std::mem::size_of::<Option<eyelet_scene::Handle<eyelet_scene::Texture>>>(), 8);
/// ```
pub struct Handle<T> {
    index: u32,
    /// The slot's generation plus one (so that `Option<Handle>` needs no extra tag).
    generation: NonZeroU32,
    marker: PhantomData<fn() -> T>,
}

impl<T> Handle<T> {
    /// The slot index, dense from 0: renderers use it to index their own GPU-side tables.
    #[must_use]
    pub fn index(self) -> u32 {
        self.index
    }

    /// The slot's generation: bumped each time the slot is reused.
    #[must_use]
    pub fn generation(self) -> u32 {
        self.generation.get() - 1
    }
}

impl<T> Clone for Handle<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Handle<T> {}
impl<T> PartialEq for Handle<T> {
    fn eq(&self, other: &Self) -> bool {
        (self.index, self.generation) == (other.index, other.generation)
    }
}
impl<T> Eq for Handle<T> {}
impl<T> PartialOrd for Handle<T> {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl<T> Ord for Handle<T> {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        (self.index, self.generation).cmp(&(other.index, other.generation))
    }
}
impl<T> Hash for Handle<T> {
    fn hash<H: Hasher>(&self, state: &mut H) {
        (self.index, self.generation).hash(state);
    }
}
impl<T> fmt::Debug for Handle<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Handle({}v{})", self.index, self.generation())
    }
}

struct Slot<T> {
    /// Bumped each time the slot is reused, from 1 (as [`Handle`] keeps it).
    generation: NonZeroU32,
    stamp: u64,
    value: Option<T>,
}

/// A store of assets of one kind, a bevy resource.
///
/// ```
/// use eyelet_scene::{Assets, Mesh};
/// let mut meshes = Assets::<Mesh>::default();
/// let cube = meshes.insert(Mesh::cube(1.0)).unwrap();
/// let before = meshes.stamp();
/// meshes.replace(cube, Mesh::cube(2.0)).unwrap();
/// assert!(meshes.changed_since(before).any(|h| h == cube));
/// ```
#[derive(Resource)]
pub struct Assets<T: Asset> {
    slots: Vec<Slot<T>>,
    free: Vec<u32>,
    stamp: u64,
}

impl<T: Asset> Default for Assets<T> {
    fn default() -> Self {
        Self {
            slots: Vec::new(),
            free: Vec::new(),
            stamp: 0,
        }
    }
}

impl<T: Asset> Assets<T> {
    /// Validates `asset` and stores it. An invalid asset is refused with the reason.
    pub fn insert(&mut self, asset: T) -> Result<Handle<T>, AssetError> {
        asset.validate()?;
        self.stamp += 1;
        let stamp = self.stamp;
        let index = match self.free.pop() {
            Some(i) => {
                let slot = &mut self.slots[i as usize];
                // After 2³² − 2 reuses of one slot the generation stays: a handle that old
                // could then resolve to the slot's newest asset.
                slot.generation = slot.generation.saturating_add(1);
                slot.stamp = stamp;
                slot.value = Some(asset);
                i
            }
            None => {
                self.slots.push(Slot {
                    generation: NonZeroU32::MIN,
                    stamp,
                    value: Some(asset),
                });
                (self.slots.len() - 1) as u32
            }
        };
        Ok(Handle {
            index,
            generation: self.slots[index as usize].generation,
            marker: PhantomData,
        })
    }

    fn slot(&self, handle: Handle<T>) -> Option<&Slot<T>> {
        self.slots
            .get(handle.index as usize)
            .filter(|s| s.generation == handle.generation && s.value.is_some())
    }

    /// The asset behind `handle`, or `None` if it was removed.
    #[must_use]
    pub fn get(&self, handle: Handle<T>) -> Option<&T> {
        self.slot(handle).and_then(|s| s.value.as_ref())
    }

    /// Whether `handle` resolves.
    #[must_use]
    pub fn contains(&self, handle: Handle<T>) -> bool {
        self.slot(handle).is_some()
    }

    /// Replaces the asset behind `handle` after validating the new one. On error the old
    /// asset stays as it was.
    pub fn replace(&mut self, handle: Handle<T>, asset: T) -> Result<T, AssetError> {
        if !self.contains(handle) {
            return Err(AssetError::UnknownHandle { kind: T::KIND });
        }
        asset.validate()?;
        self.stamp += 1;
        let slot = &mut self.slots[handle.index as usize];
        slot.stamp = self.stamp;
        Ok(slot.value.replace(asset).expect("slot checked above"))
    }

    /// Edits the asset behind `handle` through `edit`; the edited copy is validated and only
    /// then committed, so a bad edit leaves the stored asset unchanged.
    pub fn modify(&mut self, handle: Handle<T>, edit: impl FnOnce(&mut T)) -> Result<(), AssetError>
    where
        T: Clone,
    {
        let mut copy = self
            .get(handle)
            .ok_or(AssetError::UnknownHandle { kind: T::KIND })?
            .clone();
        edit(&mut copy);
        self.replace(handle, copy).map(drop)
    }

    /// Removes the asset and returns it; the handle stops resolving, which is how renderers
    /// learn to free their copies.
    pub fn remove(&mut self, handle: Handle<T>) -> Option<T> {
        self.slot(handle)?;
        self.stamp += 1;
        let slot = &mut self.slots[handle.index as usize];
        slot.stamp = self.stamp;
        let value = slot.value.take();
        self.free.push(handle.index);
        value
    }

    /// The store's current stamp: it grows by one with every insert, replace and remove.
    #[must_use]
    pub fn stamp(&self) -> u64 {
        self.stamp
    }

    /// The stamp of the last change to `handle`'s asset.
    #[must_use]
    pub fn stamp_of(&self, handle: Handle<T>) -> Option<u64> {
        self.slot(handle).map(|s| s.stamp)
    }

    /// Live assets inserted or replaced after `stamp`.
    pub fn changed_since(&self, stamp: u64) -> impl Iterator<Item = Handle<T>> + '_ {
        self.iter()
            .filter(move |(h, _)| self.slots[h.index as usize].stamp > stamp)
            .map(|(h, _)| h)
    }

    /// All live assets with their handles.
    pub fn iter(&self) -> impl Iterator<Item = (Handle<T>, &T)> + '_ {
        self.slots.iter().enumerate().filter_map(|(i, s)| {
            s.value.as_ref().map(|v| {
                (
                    Handle {
                        index: i as u32,
                        generation: s.generation,
                        marker: PhantomData,
                    },
                    v,
                )
            })
        })
    }

    /// The number of live assets.
    #[must_use]
    pub fn len(&self) -> usize {
        self.slots.len() - self.free.len()
    }

    /// The number of slots, live or free: what a table indexed by [`Handle::index`] needs.
    #[must_use]
    pub fn slot_count(&self) -> usize {
        self.slots.len()
    }

    /// Whether the store holds no live asset.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The three asset stores a renderer reads, borrowed together.
#[derive(Clone, Copy)]
pub struct SceneAssets<'a> {
    /// Meshes.
    pub meshes: &'a Assets<crate::Mesh>,
    /// Materials.
    pub materials: &'a Assets<crate::Material>,
    /// Textures.
    pub textures: &'a Assets<crate::Texture>,
}

impl<'a> SceneAssets<'a> {
    /// Borrows the stores from `world`; `None` if [`init_scene`](crate::init_scene) has not
    /// put them there.
    #[must_use]
    pub fn from_world(world: &'a bevy_ecs::world::World) -> Option<Self> {
        Some(Self {
            meshes: world.get_resource()?,
            materials: world.get_resource()?,
            textures: world.get_resource()?,
        })
    }
}
