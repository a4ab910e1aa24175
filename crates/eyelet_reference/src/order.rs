//! Draw order: which item the merge stage sees first.
//!
//! Opaque and masked items come first, in item order; the depth test makes their order
//! invisible except between fragments at exactly equal depth, where the first drawn stays
//! (`Greater`). Blended items follow, back to front by [`DrawItem::view_depth`] (largest
//! first, ties by item index), because the over operator is not commutative. Within an item,
//! triangles go in index order.

use eyelet_scene::{DrawItem, DrawPass};

/// The indices of `items` in the order they are drawn.
///
/// Depths compare with `f64::total_cmp`, so even a NaN `view_depth` gives a total order
/// (and the same order on every run).
#[must_use]
pub fn draw_order(items: &[DrawItem]) -> Vec<usize> {
    let is_blend = |i: &usize| items[*i].features.pass == DrawPass::Blend;
    let mut order: Vec<usize> = (0..items.len()).filter(|i| !is_blend(i)).collect();
    let mut blended: Vec<usize> = (0..items.len()).filter(is_blend).collect();
    blended.sort_by(|&a, &b| {
        let (da, db) = (items[a].view_depth, items[b].view_depth);
        db.total_cmp(&da).then(a.cmp(&b))
    });
    order.extend(blended);
    order
}
