//! Gather's draw items, kept from frame to frame and updated in proportion to what changed.
//!
//! An entity's [`DrawItem`] is rebuilt only when one of its components changed (placement,
//! bounds, mesh or material choice, visibility) or it came or went; every item is rebuilt
//! when an asset store, the set of lights or the render origin changed. An entity that only moved (same mesh, same material, still visible)
//! has its item updated in place: the matrices, the mirroring, the sort depth and the
//! light list, the rest being what its unchanged assets gave it. Items live at positions in [`GatheredFrame::items`] found through their
//! stable slot; a removed item's place is taken by the last one (so the items are in no
//! particular order: the renderers follow [`DrawOrder`](crate::DrawOrder)).
//!
//! [`GatheredFrame::item_stamps`] says, position by position, when each item last changed,
//! so a renderer rewrites only those.
//!
//! **Sort depth.** [`DrawItem::view_depth`] orders opaque and masked items near to far,
//! which only helps the depth test reject hidden fragments early; it never decides what is
//! seen (except between fragments at exactly equal depth, where both renderers follow the
//! same [`DrawOrder`](crate::DrawOrder) built from these same items, so they still agree).
//! So an opaque item keeps its depth while it moves less than [`DEPTH_SLACK`] along the
//! view direction, and every depth is recomputed when the head has moved [`HEAD_SLACK`]
//! metres or turned [`TURN_SLACK`] since, a share of the items a frame ([`sweep`]): a
//! moving scene does not re-sort every frame, and a look around does not rebuild every item.
//! Blended items are exact every frame (back to front decides what is seen).

mod build;
mod moved;
mod sweep;

pub use sweep::SWEEP_FRAMES;

use std::ops::Range;

use bevy_ecs::entity::{Entity, EntityHashSet};
use glam::DVec3;

use super::{DrawItem, DrawPass, GatheredFrame};
use crate::{
    Assets, GlobalTransform, InstanceSlots, Material, Material3d, Mesh, Mesh3d, ViewVisibility,
    WorldBounds, same_draw,
};

/// How far (metres, along the head's view direction) an opaque or masked item may move
/// before its sort depth is recomputed.
pub const DEPTH_SLACK: f64 = 0.25;
/// How far (metres) the head may move before every item's sort depth is recomputed (over
/// [`SWEEP_FRAMES`] frames).
pub const HEAD_SLACK: f64 = 0.25;
/// How far (radians) the head may turn before every item's sort depth is recomputed.
pub const TURN_SLACK: f64 = 0.17;

/// What [`gather`](crate::gather) reads of one mesh entity.
pub(super) type ItemData<'a> = (
    Entity,
    &'a Mesh3d,
    &'a Material3d,
    &'a GlobalTransform,
    &'a WorldBounds,
    &'a ViewVisibility,
);

/// What an item is built from besides its entity.
pub(super) struct Ctx<'a> {
    pub meshes: &'a Assets<Mesh>,
    pub materials: &'a Assets<Material>,
    pub origin: DVec3,
    pub head: DVec3,
    pub forward: DVec3,
    pub cap: usize,
    /// Whether every light reaches every box and none is cut (directional lights and point
    /// lights without a range, no more than the cap: [`reaches_every_box`]): then every
    /// item's list is all the lights, whatever its bounds.
    ///
    /// [`reaches_every_box`]: crate::light_lists::reaches_every_box
    pub all_reach: bool,
}

/// Whether a frame's update changed any item's contents, the draw order, any item's light
/// list (an item that comes or goes counts), and any item's material or alpha cutoff (an
/// item that comes counts).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Changed {
    pub content: bool,
    pub order: bool,
    pub lists: bool,
    pub materials: bool,
}

impl Changed {
    pub fn or(&mut self, other: Changed) {
        self.content |= other.content;
        self.order |= other.order;
        self.lists |= other.lists;
        self.materials |= other.materials;
    }
}

const NONE: u32 = u32::MAX;

/// The sort depth an item keeps: its old one while it moved less than [`DEPTH_SLACK`] and
/// `may_keep` (the same run, not blended), else `depth`.
#[inline]
fn sort_depth(old: &DrawItem, depth: f64, may_keep: bool) -> f64 {
    if may_keep && (depth - old.view_depth).abs() <= DEPTH_SLACK {
        old.view_depth
    } else {
        depth
    }
}

/// The item store's memory: where each slot's item is, the blended items, what was
/// reported, scratch lists.
#[derive(Default)]
pub(super) struct ItemMemory {
    /// Position in `GatheredFrame::items` of each slot's item (`NONE`: not drawn).
    pos_of_slot: Vec<u32>,
    /// Light-list entries cut from each item (parallel to the items).
    cuts: Vec<u32>,
    /// Entries of `light_indices` no item's range covers.
    garbage: usize,
    blended: EntityHashSet,
    /// The head's position and direction when the last sweep of the depths started.
    pub sorted_head: Option<(DVec3, DVec3)>,
    /// Where the depth sweep goes on, and how many items it has left ([`sweep`]).
    sweep_at: usize,
    sweep_left: usize,
    /// The head's position and direction last frame.
    pub last_head: Option<(DVec3, DVec3)>,
    reported_cut: EntityHashSet,
    /// Entities whose mesh or material handle did not resolve, reported once each.
    reported_missing: EntityHashSet,
    /// Entities whose material has a normal map their mesh cannot use (no UVs or no
    /// tangents), reported once each.
    reported_unmapped: EntityHashSet,
    ranked: Vec<(f64, u32)>,
    list: Vec<u32>,
    compacted: Vec<u32>,
}

impl ItemMemory {
    /// Whether the head moved or turned far enough since the depths were computed that
    /// they should all be recomputed.
    pub fn head_moved_far(&self, head: DVec3, forward: DVec3) -> bool {
        self.sorted_head
            .is_none_or(|(p, f)| p.distance(head) > HEAD_SLACK || f.dot(forward) < TURN_SLACK.cos())
    }

    /// Forgets every item (before a rebuild), and the cut lights reported that are no
    /// longer among the frame's (a scene that keeps spawning lights over the cap would
    /// otherwise grow the set for ever).
    pub fn clear(&mut self, frame: &mut GatheredFrame) {
        frame.items.clear();
        frame.item_stamps.clear();
        frame.light_indices.clear();
        frame.lights_cut = 0;
        self.pos_of_slot.fill(NONE);
        self.cuts.clear();
        self.garbage = 0;
        self.blended.clear();
        if !self.reported_cut.is_empty() {
            let present: EntityHashSet = frame.lights.iter().map(|l| l.entity).collect();
            self.reported_cut.retain(|e| present.contains(e));
        }
    }

    /// Reserves room for `n` items, exactly, so a large scene's item list takes what it
    /// needs and not the next power of two.
    pub fn reserve(&mut self, frame: &mut GatheredFrame, n: usize) {
        let more = n.saturating_sub(frame.items.len());
        frame.items.reserve_exact(more);
        frame.item_stamps.reserve_exact(more);
        self.cuts.reserve_exact(more);
    }

    #[inline]
    fn pos(&self, slot: u32) -> Option<usize> {
        match self.pos_of_slot.get(slot as usize) {
            Some(&p) if p != NONE => Some(p as usize),
            _ => None,
        }
    }

    /// Forgets what was reported about `entity`, which lost its mesh or was despawned, so
    /// the sets of reported entities stay as small as the scene.
    pub fn forget_reports(&mut self, entity: Entity) {
        for reported in [&mut self.reported_missing, &mut self.reported_unmapped] {
            if !reported.is_empty() {
                reported.remove(&entity);
            }
        }
    }

    /// Removes the item of `entity` (if drawn); call before its slot is freed.
    pub fn remove(
        &mut self,
        frame: &mut GatheredFrame,
        slots: &InstanceSlots,
        entity: Entity,
        stamp: u64,
    ) {
        if let Some(p) = slots.get(entity).and_then(|s| self.pos(s)) {
            self.remove_at(frame, p, stamp);
        }
    }

    /// Removes the item at `p`; the last item takes its place and is stamped with `stamp`
    /// (what a position holds changed: a reader keeping data by position reads it again).
    fn remove_at(&mut self, frame: &mut GatheredFrame, p: usize, stamp: u64) {
        let item = frame.items.swap_remove(p);
        frame.item_stamps.swap_remove(p);
        if let Some(s) = frame.item_stamps.get_mut(p) {
            *s = stamp;
        }
        frame.lights_cut -= self.cuts.swap_remove(p);
        self.garbage += item.lights.len();
        self.pos_of_slot[item.slot as usize] = NONE;
        if item.features.pass == DrawPass::Blend {
            self.blended.remove(&item.entity);
        }
        if let Some(moved) = frame.items.get(p) {
            self.pos_of_slot[moved.slot as usize] = p as u32;
        }
    }

    /// Brings the item of one mesh entity up to date, stamping it with `stamp` if its
    /// contents changed.
    ///
    /// In line where it is called, the lookups and the moved entity's fast path; out of
    /// line, the full path (a call into one large function, with its register saves, and a
    /// call to `slot_of` cost every moved entity about 40 instructions: callgrind).
    #[inline(always)]
    pub fn visit(
        &mut self,
        frame: &mut GatheredFrame,
        slots: &mut InstanceSlots,
        ctx: &Ctx,
        data: ItemData,
        stamp: u64,
        handles_changed: bool,
    ) -> Changed {
        let slot = slots.slot_of(data.0);
        if self.pos_of_slot.len() <= slot as usize {
            self.pos_of_slot.resize(slot as usize + 1, NONE);
        }
        let pos = self.pos(slot);
        if let Some(p) = pos
            && let Some(changed) = self.moved(frame, ctx, &data, p, stamp, handles_changed)
        {
            return changed;
        }
        self.visit_full(frame, ctx, data, stamp, slot, pos)
    }

    /// [`visit`](Self::visit) past the fast path: the item built afresh and compared with
    /// the one at `pos`, if any.
    #[inline(never)]
    fn visit_full(
        &mut self,
        frame: &mut GatheredFrame,
        ctx: &Ctx,
        data: ItemData,
        stamp: u64,
        slot: u32,
        pos: Option<usize>,
    ) -> Changed {
        let built = self.build(ctx, &frame.lights, data, slot);
        let Some((mut item, cut)) = built else {
            return match pos {
                Some(p) => {
                    self.remove_at(frame, p, stamp);
                    Changed {
                        content: true,
                        order: true,
                        lists: true,
                        materials: false,
                    }
                }
                None => Changed::default(),
            };
        };
        let blended = item.features.pass == DrawPass::Blend;
        let Some(p) = pos else {
            item.lights = place(
                &mut frame.light_indices,
                None,
                &self.list,
                &mut self.garbage,
            );
            self.pos_of_slot[slot as usize] = frame.items.len() as u32;
            if blended {
                self.blended.insert(item.entity);
            }
            frame.items.push(item);
            frame.item_stamps.push(stamp);
            self.cuts.push(cut);
            frame.lights_cut += cut;
            return Changed {
                content: true,
                order: true,
                lists: true,
                materials: true,
            };
        };
        let old = &frame.items[p];
        let same_run = same_draw(old, &item);
        item.view_depth = sort_depth(old, item.view_depth, same_run && !blended);
        let order = !same_run || item.view_depth.to_bits() != old.view_depth.to_bits();
        let list_changed = frame.lights_of(old) != self.list.as_slice();
        item.lights = if list_changed {
            let old_range = old.lights.clone();
            place(
                &mut frame.light_indices,
                Some(old_range),
                &self.list,
                &mut self.garbage,
            )
        } else {
            old.lights.clone()
        };
        let content = list_changed || item != frame.items[p];
        let materials = item.material != frame.items[p].material
            || item.alpha_cutoff.to_bits() != frame.items[p].alpha_cutoff.to_bits();
        if old_is_blended(&frame.items[p]) != blended {
            if blended {
                self.blended.insert(item.entity);
            } else {
                self.blended.remove(&item.entity);
            }
        }
        frame.lights_cut = frame.lights_cut - self.cuts[p] + cut;
        self.cuts[p] = cut;
        if content {
            frame.item_stamps[p] = stamp;
        }
        frame.items[p] = item;
        Changed {
            content,
            order,
            lists: list_changed,
            materials,
        }
    }

    /// Recomputes the blended items' depths (exact every frame the head moves): `bounds`
    /// looks up an entity's bounds.
    pub fn refresh_blended(
        &mut self,
        frame: &mut GatheredFrame,
        slots: &InstanceSlots,
        head: DVec3,
        forward: DVec3,
        bounds: impl Fn(Entity) -> Option<WorldBounds>,
    ) -> Changed {
        let mut changed = Changed::default();
        for &e in &self.blended {
            let (Some(p), Some(b)) = (slots.get(e).and_then(|s| self.pos(s)), bounds(e)) else {
                continue;
            };
            let depth = (b.center - head).dot(forward);
            let item = &mut frame.items[p];
            if item.view_depth.to_bits() != depth.to_bits() {
                item.view_depth = depth;
                changed.order = true;
            }
        }
        changed
    }

    /// Packs the light lists when more than half of `light_indices` is no longer used.
    pub fn compact(&mut self, frame: &mut GatheredFrame) {
        if self.garbage < 4096 || self.garbage * 2 < frame.light_indices.len() {
            return;
        }
        let out = &mut self.compacted;
        out.clear();
        for item in &mut frame.items {
            let start = out.len() as u32;
            out.extend_from_slice(
                &frame.light_indices[item.lights.start as usize..item.lights.end as usize],
            );
            item.lights = start..out.len() as u32;
        }
        std::mem::swap(out, &mut frame.light_indices);
        self.garbage = 0;
    }
}

fn old_is_blended(item: &DrawItem) -> bool {
    item.features.pass == DrawPass::Blend
}

/// Puts `list` into `indices`: over the item's old range where it fits, else at the end.
#[inline]
fn place(
    indices: &mut Vec<u32>,
    old: Option<Range<u32>>,
    list: &[u32],
    garbage: &mut usize,
) -> Range<u32> {
    if let Some(r) = old {
        let len = r.len();
        if list.len() <= len {
            let start = r.start as usize;
            indices[start..start + list.len()].copy_from_slice(list);
            *garbage += len - list.len();
            return r.start..r.start + list.len() as u32;
        }
        *garbage += len;
    }
    let start = indices.len() as u32;
    indices.extend_from_slice(list);
    start..indices.len() as u32
}

#[cfg(test)]
mod tests {
    use super::{ItemMemory, place};
    use bevy_ecs::entity::Entity;

    #[test]
    fn a_despawned_entitys_reports_are_forgotten_and_others_kept() {
        let mut memory = ItemMemory::default();
        let (gone, kept) = (
            Entity::from_raw_u32(1).unwrap(),
            Entity::from_raw_u32(2).unwrap(),
        );
        for e in [gone, kept] {
            memory.reported_missing.insert(e);
            memory.reported_unmapped.insert(e);
        }
        memory.forget_reports(gone);
        for set in [&memory.reported_missing, &memory.reported_unmapped] {
            assert_eq!(
                set.iter().copied().collect::<Vec<_>>(),
                [kept],
                "only the live entity's report is kept"
            );
        }
    }

    #[test]
    fn a_draw_item_fits_in_three_cache_lines() {
        // Gather and upload touch each moved entity's item; after a software rasterizer's
        // frame it is read from memory, a line at a time (208 bytes before its optional
        // handles lost their tags: the frame's CPU part about 5 % longer for 10k moving
        // cubes on lavapipe, docs/benchmarks.md session 20).
        let size = std::mem::size_of::<super::DrawItem>();
        assert!(
            size <= 192,
            "a DrawItem takes {size} bytes, expected at most 192"
        );
    }

    #[test]
    fn what_a_moved_item_is_read_for_lies_in_its_first_two_cache_lines() {
        use crate::gather::{DrawFeatures, DrawItem};
        use std::mem::{align_of, offset_of, size_of};
        // Gather's and upload's fast paths for a moved entity read these fields only, so its
        // third line (the handles, the maps, the cutoff) stays in memory (docs/benchmarks.md,
        // session 26).
        assert_eq!(align_of::<DrawItem>(), 64, "items start on a cache line");
        let ends = [
            (
                "world_from_local",
                offset_of!(DrawItem, world_from_local) + 96,
            ),
            ("view_depth", offset_of!(DrawItem, view_depth) + 8),
            ("lights", offset_of!(DrawItem, lights) + 8),
            ("slot", offset_of!(DrawItem, slot) + 4),
            (
                "features",
                offset_of!(DrawItem, features) + size_of::<DrawFeatures>(),
            ),
        ];
        for (field, end) in ends {
            assert!(
                end <= 128,
                "{field} ends at byte {end}, expected at most 128"
            );
        }
    }

    #[test]
    fn a_light_list_is_rewritten_in_place_when_it_fits_and_appended_when_not() {
        let mut indices = vec![1, 2, 3];
        let mut garbage = 0;
        assert_eq!(place(&mut indices, Some(0..3), &[7], &mut garbage), 0..1);
        assert_eq!((indices.as_slice(), garbage), (&[7, 2, 3][..], 2));
        assert_eq!(place(&mut indices, Some(0..1), &[4, 5], &mut garbage), 3..5);
        assert_eq!((indices.as_slice(), garbage), (&[7, 2, 3, 4, 5][..], 3));
        assert_eq!(place(&mut indices, None, &[], &mut garbage), 5..5);
    }
}
