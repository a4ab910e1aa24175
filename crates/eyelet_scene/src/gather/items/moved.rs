//! The fast path of a moved entity: its item updated in place, only what its placement
//! decides (the matrices, the mirroring, the sort depth and the light list).

use glam::DMat3;

use super::{Changed, Ctx, ItemData, ItemMemory, place, sort_depth};
use crate::gather::{DrawPass, GatheredFrame};
use crate::light_lists::build_list;
use crate::transform::placement_differs;

impl ItemMemory {
    /// The fast path of [`visit`](Self::visit) for an entity whose item exists and that
    /// still draws the same mesh with the same material, visible: only what its placement
    /// decides is brought up to date in place (the matrices, the mirroring, the sort depth
    /// and the light list). Everything else an item holds comes from the mesh and material
    /// assets, and the stores have not changed since the item was built (a change to either
    /// rebuilds every item), so it would be built again exactly as it is. `None` when the
    /// entity does not qualify (the full path then decides).
    ///
    /// `handles_changed` says whether the entity's `Mesh3d` or `Material3d` changed since
    /// gather last ran. Where neither did, the item holds their handles already (each change
    /// is visited, and a rebuild reads them all), so they are not compared: the item's third
    /// cache line and the two handle columns are not read for an entity that only moved.
    #[inline(always)]
    pub(super) fn moved(
        &mut self,
        frame: &mut GatheredFrame,
        ctx: &Ctx,
        (_, mesh3d, material3d, global, bounds, visible): &ItemData,
        p: usize,
        stamp: u64,
        handles_changed: bool,
    ) -> Option<Changed> {
        let old = &frame.items[p];
        if !visible.0 || (handles_changed && (old.mesh != mesh3d.0 || old.material != material3d.0))
        {
            return None;
        }
        // A list as long as the lights is all of them, in index order: the list every item
        // gets when all reach, so it stands (whatever the lights' values: another set of
        // lights rebuilds every item).
        let keep_list = ctx.all_reach && old.lights.len() == frame.lights.len();
        let cut = if keep_list {
            0
        } else {
            self.list.clear();
            match build_list(
                &frame.lights,
                bounds,
                ctx.cap,
                &mut self.list,
                &mut self.ranked,
            ) {
                // A cut list may name a light not yet reported: the full path reports it.
                Some((i, _)) if !self.reported_cut.contains(&frame.lights[i as usize].entity) => {
                    return None;
                }
                Some((_, n)) => n,
                None => 0,
            }
        };
        let world_from_local = global.affine();
        // A move that kept the linear part (a translation: the common case) keeps the
        // mirroring, a function of it alone.
        let linear_kept = same_bits(&old.world_from_local.matrix3, &world_from_local.matrix3);
        let mirrored = if linear_kept {
            old.features.mirrored
        } else {
            global.is_mirrored()
        };
        let blended = old.features.pass == DrawPass::Blend;
        let same_run = old.features.mirrored == mirrored;
        let view_depth = sort_depth(
            old,
            (bounds.center - ctx.head).dot(ctx.forward),
            same_run && !blended,
        );
        let order = !same_run || view_depth.to_bits() != old.view_depth.to_bits();
        let list_changed = !keep_list && !same_list(frame.lights_of(old), &self.list);
        let content = list_changed
            || placement_differs(&old.world_from_local, &world_from_local)
            || !same_run
            || old.view_depth != view_depth;
        if list_changed {
            let old_range = old.lights.clone();
            let lights = place(
                &mut frame.light_indices,
                Some(old_range),
                &self.list,
                &mut self.garbage,
            );
            frame.items[p].lights = lights;
        }
        let item = &mut frame.items[p];
        item.world_from_local = world_from_local;
        item.features.mirrored = mirrored;
        item.view_depth = view_depth;
        frame.lights_cut = frame.lights_cut - self.cuts[p] + cut;
        self.cuts[p] = cut;
        if content {
            frame.item_stamps[p] = stamp;
        }
        Some(Changed {
            content,
            order,
            lists: list_changed,
            materials: false,
        })
    }
}

/// Whether two matrices hold the same bits (so anything computed from one holds for the
/// other: unlike `==`, `-0.0` and `0.0` differ and a NaN equals itself).
#[inline]
fn same_bits(a: &DMat3, b: &DMat3) -> bool {
    let (a, b) = (a.to_cols_array(), b.to_cols_array());
    // Without short-circuits (an array comparison would call `memcmp`).
    let mut same = true;
    for (x, y) in a.iter().zip(&b) {
        same &= x.to_bits() == y.to_bits();
    }
    same
}

/// `a == b` for the short light lists, element by element (a slice comparison calls
/// `memcmp`, which costs more than the few entries it compares).
#[inline]
fn same_list(a: &[u32], b: &[u32]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x == y)
}
