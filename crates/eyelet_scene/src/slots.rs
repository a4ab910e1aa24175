//! Instance slots: a stable number for every drawn entity, so renderers can keep per-entity
//! data in a buffer indexed by it.
//!
//! Query order is not stable: inserting or removing any component moves an entity to another
//! table and reorders every query over it. A slot is allocated the first time [`gather`]
//! sees an entity with a mesh, kept while the entity keeps its [`Mesh3d`](crate::Mesh3d)
//! (visible or not), and freed for reuse when the mesh component goes (despawn included).
//!
//! [`gather`]: crate::gather

use std::collections::BTreeSet;

use bevy_ecs::entity::{Entity, EntityHashMap};
use bevy_ecs::resource::Resource;

/// The slot of every entity with a mesh. A bevy resource, written by [`gather`](crate::gather).
///
/// ```
/// use bevy_ecs::entity::Entity;
/// use eyelet_scene::InstanceSlots;
/// let mut slots = InstanceSlots::default();
/// let (a, b) = (Entity::from_raw_u32(1).unwrap(), Entity::from_raw_u32(2).unwrap());
/// assert_eq!((slots.slot_of(a), slots.slot_of(b)), (0, 1));
/// slots.free(a);
/// let c = Entity::from_raw_u32(3).unwrap();
/// assert_eq!(slots.slot_of(c), 0); // reused
/// assert_eq!(slots.slot_of(b), 1); // unchanged
/// ```
#[derive(Resource, Clone, Debug, Default)]
pub struct InstanceSlots {
    of: EntityHashMap<u32>,
    /// Freed slots below `len`, handed out lowest first so buffers stay dense.
    free: BTreeSet<u32>,
    len: u32,
}

impl InstanceSlots {
    /// `entity`'s slot, allocated (the lowest freed one first) if it has none.
    pub fn slot_of(&mut self, entity: Entity) -> u32 {
        if let Some(&s) = self.of.get(&entity) {
            return s;
        }
        let s = match self.free.pop_first() {
            Some(s) => s,
            None => {
                self.len += 1;
                self.len - 1
            }
        };
        self.of.insert(entity, s);
        s
    }

    /// `entity`'s slot, if it has one.
    #[must_use]
    pub fn get(&self, entity: Entity) -> Option<u32> {
        self.of.get(&entity).copied()
    }

    /// Frees `entity`'s slot for reuse (nothing if it has none).
    pub fn free(&mut self, entity: Entity) {
        let Some(s) = self.of.remove(&entity) else {
            return;
        };
        self.free.insert(s);
        while self.len > 0 && self.free.last() == Some(&(self.len - 1)) {
            self.free.pop_last();
            self.len -= 1;
        }
    }

    /// One past the highest slot in use: the length a per-slot buffer needs.
    #[must_use]
    pub fn len(&self) -> u32 {
        self.len
    }

    /// Whether no slot is in use.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.of.is_empty()
    }

    /// The number of entities holding a slot.
    #[must_use]
    pub fn live(&self) -> usize {
        self.of.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(i: u32) -> Entity {
        Entity::from_raw_u32(i).unwrap()
    }

    #[test]
    fn a_slot_is_kept_until_freed_and_the_lowest_freed_is_reused_first() {
        let mut s = InstanceSlots::default();
        let got: Vec<u32> = (1..=4).map(|i| s.slot_of(e(i))).collect();
        assert_eq!(got, [0, 1, 2, 3]);
        assert_eq!(s.slot_of(e(3)), 2, "asking again gives the same slot");
        s.free(e(3));
        s.free(e(2));
        assert_eq!(s.slot_of(e(9)), 1, "lowest freed slot first");
        assert_eq!(s.slot_of(e(10)), 2);
        assert_eq!(s.slot_of(e(4)), 3, "untouched entities keep their slots");
        assert_eq!(s.len(), 4);
    }

    #[test]
    fn freeing_the_highest_slots_shrinks_the_length() {
        let mut s = InstanceSlots::default();
        for i in 1..=5 {
            s.slot_of(e(i));
        }
        s.free(e(4));
        assert_eq!(s.len(), 5, "a hole below the top keeps the length");
        s.free(e(5));
        assert_eq!(
            s.len(),
            3,
            "freeing the top also drops the free hole below it"
        );
        s.free(e(1));
        s.free(e(2));
        s.free(e(3));
        assert_eq!((s.len(), s.live()), (0, 0));
        s.free(e(3));
        assert_eq!(s.len(), 0, "freeing twice is harmless");
    }
}
