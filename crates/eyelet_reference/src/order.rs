//! Draw order: which item the merge stage sees first — the frame's
//! [`DrawOrder`](eyelet_scene::DrawOrder), the same sequence the GPU renderer submits.
//!
//! The depth test makes the order of opaque items invisible except between fragments at
//! exactly equal depth, where the first drawn stays (`Greater`): following the GPU's order
//! there is what keeps coplanar surfaces (a decal on a wall) alike in both renderers.
//! Blended items come last, back to front, because the over operator is not commutative.
//! Within an item, triangles go in index order.

use eyelet_scene::{DrawItem, DrawOrder};

/// The indices of `items` in the order they are drawn.
///
/// Depths compare with `f64::total_cmp`, so even a NaN `view_depth` gives a total order
/// (and the same order on every run).
#[must_use]
pub fn draw_order(items: &[DrawItem]) -> Vec<usize> {
    let mut order = DrawOrder::default();
    order.build(items);
    order.items.iter().map(|&i| i as usize).collect()
}
