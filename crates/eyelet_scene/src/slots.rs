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

/// No slot at this entity index.
const NONE: u32 = u32::MAX;

/// Entity indices from here on (a world with more than 16 million entities alive at once,
/// or a hand-made `Entity`) are hashed: the table by index would take 8 bytes per index
/// below them.
const DENSE: u32 = 1 << 24;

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
    /// By entity index: the generation that holds the slot, and the slot (`NONE`: none).
    /// Looked up by index, not hashed: gather asks for every changed entity's slot in table
    /// order, where the indices of entities spawned together run in order, so these reads
    /// stream through memory instead of landing at random in a hash table. Bevy reuses
    /// freed indices, so this is as long as the most entities alive at once.
    of: Vec<[u32; 2]>,
    /// The slots of entities at indices from [`DENSE`] on.
    far: EntityHashMap<u32>,
    /// Freed slots below `len`, handed out lowest first so buffers stay dense.
    free: BTreeSet<u32>,
    len: u32,
    live: usize,
}

impl InstanceSlots {
    /// `entity`'s slot, allocated (the lowest freed one first) if it has none.
    #[inline]
    pub fn slot_of(&mut self, entity: Entity) -> u32 {
        // In line, the lookup every changed entity makes; out of line, the allocation.
        match self.get(entity) {
            Some(s) => s,
            None => self.allocate(entity),
        }
    }

    /// A new slot for `entity`, which has none.
    #[inline(never)]
    fn allocate(&mut self, entity: Entity) -> u32 {
        let s = match self.free.pop_first() {
            Some(s) => s,
            None => {
                self.len += 1;
                self.len - 1
            }
        };
        let i = entity.index_u32();
        if i >= DENSE {
            self.far.insert(entity, s);
        } else {
            let i = i as usize;
            if self.of.len() <= i {
                self.of.resize(i + 1, [0, NONE]);
            }
            // An older generation's slot at this index was freed when its mesh went (gather
            // frees slots before it hands out new ones), so the entry is free to take.
            self.of[i] = [entity.generation().to_bits(), s];
        }
        self.live += 1;
        s
    }

    /// `entity`'s slot, if it has one.
    #[must_use]
    #[inline]
    pub fn get(&self, entity: Entity) -> Option<u32> {
        if entity.index_u32() >= DENSE {
            return self.far.get(&entity).copied();
        }
        match self.of.get(entity.index_u32() as usize) {
            Some(&[generation, s]) if s != NONE && generation == entity.generation().to_bits() => {
                Some(s)
            }
            _ => None,
        }
    }

    /// Frees `entity`'s slot for reuse (nothing if it has none).
    pub fn free(&mut self, entity: Entity) {
        let Some(s) = self.get(entity) else {
            return;
        };
        if entity.index_u32() >= DENSE {
            self.far.remove(&entity);
        } else {
            self.of[entity.index_u32() as usize][1] = NONE;
        }
        self.live -= 1;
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
        self.live == 0
    }

    /// The number of entities holding a slot.
    #[must_use]
    pub fn live(&self) -> usize {
        self.live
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
    fn a_reused_index_of_another_generation_has_no_slot_until_asked() {
        let mut s = InstanceSlots::default();
        let old = e(7);
        assert_eq!(s.slot_of(old), 0);
        s.free(old);
        let new =
            Entity::from_index_and_generation(old.index(), old.generation().after_versions(1));
        assert_eq!(s.get(old), None, "freed");
        assert_eq!(s.get(new), None, "another generation holds no slot");
        assert_eq!(s.slot_of(new), 0, "the freed slot again");
        assert_eq!(s.get(old), None, "the old generation still has none");
        s.free(old);
        assert_eq!(
            s.get(new),
            Some(0),
            "freeing the old one leaves the new one's slot"
        );
        assert_eq!(s.live(), 1);
    }

    #[test]
    fn entities_at_the_highest_indices_get_slots_without_a_table_that_long() {
        let mut s = InstanceSlots::default();
        let far = Entity::PLACEHOLDER;
        let near = e(2);
        assert_eq!((s.slot_of(far), s.slot_of(near)), (0, 1));
        assert_eq!((s.get(far), s.get(near)), (Some(0), Some(1)));
        assert!(
            s.of.len() <= 3,
            "the table stops below the far index: {}",
            s.of.len()
        );
        s.free(far);
        assert_eq!((s.get(far), s.live(), s.len()), (None, 1, 2));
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
