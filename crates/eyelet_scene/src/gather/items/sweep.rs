//! The sort-depth sweep: when the head has moved [`HEAD_SLACK`] or turned [`TURN_SLACK`]
//! since the depths were computed, every opaque and masked item's depth is recomputed, a
//! share of the items a frame ([`SWEEP_FRAMES`]), instead of every item being rebuilt in
//! one frame. The depth only helps the depth test reject hidden fragments early, and both
//! renderers sort by the same depths, so a depth a few frames old costs at most some
//! fragment work, never a difference between them. One frame of a look around 100k still
//! cubes took 16 ms with every item rebuilt (noop backend).
//!
//! The sweep runs round the positions from where the last one stopped, so a head that
//! keeps turning keeps every item's depth within a sweep of exact. An item moved into a
//! swept position by a removal waits for the next sweep or its own move.
//!
//! [`HEAD_SLACK`]: super::HEAD_SLACK
//! [`TURN_SLACK`]: super::TURN_SLACK

use glam::DVec3;

use super::{Changed, Ctx, ItemMemory};
use crate::bounds::world_center;
use crate::gather::{DrawPass, GatheredFrame};

/// A sweep covers every item within this many frames (or fewer: it recomputes at least
/// 4096 items a frame).
pub const SWEEP_FRAMES: usize = 8;

/// The fewest items a frame of a sweep recomputes.
const SWEEP_MIN: usize = 4096;

impl ItemMemory {
    /// Starts a sweep for the head at `head`, looking along `forward`: every item's depth
    /// is to be recomputed, from where the last sweep stopped.
    pub fn start_sweep(&mut self, frame: &GatheredFrame, head: DVec3, forward: DVec3) {
        self.sorted_head = Some((head, forward));
        self.sweep_left = frame.items.len();
    }

    /// Ends any sweep: every depth was just computed exactly (a rebuild).
    pub fn end_sweep(&mut self) {
        self.sweep_left = 0;
    }

    /// Recomputes the sort depths of this frame's share of the sweep for the current head
    /// (`ctx`), stamping each item whose depth changed.
    pub fn sweep_depths(&mut self, frame: &mut GatheredFrame, ctx: &Ctx, stamp: u64) -> Changed {
        let n = frame.items.len();
        let mut changed = Changed::default();
        if self.sweep_left == 0 || n == 0 {
            self.sweep_left = 0;
            return changed;
        }
        let count = self.sweep_left.min(SWEEP_MIN.max(n.div_ceil(SWEEP_FRAMES)));
        for k in 0..count {
            let p = (self.sweep_at + k) % n;
            let item = &mut frame.items[p];
            if item.features.pass == DrawPass::Blend {
                continue;
            }
            let Some(mesh) = ctx.meshes.get(item.mesh) else {
                continue;
            };
            // The item's world bounds' centre, as propagate computes it.
            let center = world_center(mesh.aabb().center(), &item.world_from_local);
            let depth = (center - ctx.head).dot(ctx.forward);
            if depth.to_bits() != item.view_depth.to_bits() {
                item.view_depth = depth;
                frame.item_stamps[p] = stamp;
                changed.content = true;
                changed.order = true;
            }
        }
        self.sweep_at = (self.sweep_at + count) % n;
        self.sweep_left -= count;
        changed
    }
}
