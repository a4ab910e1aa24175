//! Draw order: the one sequence in which both renderers draw a frame's items.
//!
//! Opaque and alpha-masked items are sorted by (pass, features, mesh, textures) and, inside,
//! near to far; each run of equal (features, mesh, textures) is one instanced draw on the GPU,
//! and the runs are ordered by their nearest item, so the depth test rejects hidden fragments
//! before they are shaded. Blended items follow, back to front; only neighbours in that order
//! share a run. Ties go by entity, which is stable across frames and table moves.
//!
//! **Rebuilt in proportion to what changed.** A frame where 1% of 100k items come and go
//! would re-sort everything (about 20 ms). Instead [`DrawOrder::build`] lays this frame's
//! keys out in the last build's order (found by slot), which is already sorted wherever
//! nothing changed; the entries out of place and the new items are sorted apart (few) and
//! merged in. The keys are total (the entity breaks every tie), so the result is exactly
//! the full sort's, whatever changed; only the time differs. [`DrawOrder::build_changed`]
//! also keeps what it read of each item by position and reads again only the items
//! stamped since (and the blended ones), so a frame reads the few items that changed, not
//! all of them; where the run keys did not change either, it takes the re-read items' old
//! keys out of the last build's sorted keys and merges their new ones in ([`keys`]: one
//! pass over the kept keys, nothing laid out or sorted but the few new keys; at 100k items
//! with 1% churning, half the time of the lay-out and sort).
//!
//! The order decides which of two fragments at exactly equal depth stays (the first drawn,
//! under the `Greater` depth test) and how blended layers stack, so the GPU renderer and
//! the reference both follow it: that is what keeps coplanar surfaces (a decal on a wall)
//! the same in both.

use std::collections::HashMap;

mod keys;

use keys::{low_bits, rank_bits};

use crate::{DrawFeatures, DrawItem, DrawMaps, DrawPass, FrameStamps, Handle, Mesh, Texture};

/// What makes a run: the items sharing it draw in one instanced draw.
type RunKey = (
    DrawFeatures,
    Handle<Mesh>,
    Option<Handle<Texture>>,
    DrawMaps,
);

/// A depth, rounded to f32 (micrometres at 100 m: ample for an early-Z order), as bits
/// that sort as `f32::total_cmp` does.
fn depth_bits(d: f64) -> u32 {
    let b = (d as f32).to_bits() as i32;
    ((b ^ (((b >> 31) as u32) >> 1) as i32) as u32) ^ (1 << 31)
}

/// A run of consecutive entries of [`DrawOrder::items`] that share (features, mesh,
/// texture): one instanced draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawRun {
    /// The run's first entry in [`DrawOrder::items`].
    pub first: u32,
    /// Its number of entries.
    pub count: u32,
}

/// A frame's draw order, reused between frames so sorting allocates nothing.
///
/// ```
/// use eyelet_scene::{DrawOrder, GatheredFrame};
/// let mut order = DrawOrder::default();
/// order.build(&GatheredFrame::default().items);
/// assert!(order.items.is_empty() && order.runs.is_empty() && order.slots.is_empty());
/// ```
#[derive(Clone, Debug, Default)]
pub struct DrawOrder {
    /// Item indices in draw order.
    pub items: Vec<u32>,
    /// The same items' instance slots ([`DrawItem::slot`]), in the same order.
    pub slots: Vec<u32>,
    /// The runs, in draw order, covering `items`.
    pub runs: Vec<DrawRun>,
    /// (nearest depth, start in `keys`, length) per run of opaque draws.
    spans: Vec<(f64, u32, u32)>,
    /// The opaque and masked items' sort keys in sorted order, kept for the next build
    /// ([`keys`]: the run key's rank, the depth's bits, the entity's index and the item's
    /// position).
    keys: Vec<u128>,
    /// The distinct run keys of the opaque items, and each one's index in `groups`.
    groups: Vec<RunKey>,
    group_of: HashMap<RunKey, u32>,
    rank: Vec<u32>,
    by_key: Vec<u32>,
    /// The blended items' positions.
    blended: Vec<u32>,
    /// Each item's slot, by position (one pass over the items reads them all), this
    /// build's and the last one's (what `keys` were built for).
    slot_at: Vec<u32>,
    last_slot_at: Vec<u32>,
    /// What the last build read of each item, by position: what [`build_changed`]
    /// reuses for the items not stamped since.
    ///
    /// [`build_changed`]: Self::build_changed
    read: Vec<ItemKey>,
    /// The frame's items stamp and base `read` holds (`None`: nothing to reuse).
    read_for: Option<(u64, u64)>,
    /// This build's positions read again (stamped, new or blended).
    reread: Vec<u32>,
    /// Scratch: each slot's position in the items (`u32::MAX`: none), the positions read
    /// again (a bit each), the keys out of place (or, before a lay-out, by position), and
    /// the merge's output.
    position: Vec<u32>,
    dirty: Vec<u64>,
    late: Vec<u128>,
    merged: Vec<u128>,
}

/// What makes two items share a draw.
#[must_use]
pub fn same_draw(a: &DrawItem, b: &DrawItem) -> bool {
    a.features == b.features && a.mesh == b.mesh && a.texture == b.texture && a.maps == b.maps
}

/// What the order needs of one item: its slot, its run key's index in `groups`
/// ([`BLENDED_GROUP`] for a blended item, which is always read again: its depth changes
/// with the head without a stamp), its depth's bits and its entity's index.
#[derive(Clone, Copy, Debug)]
struct ItemKey {
    slot: u32,
    group: u32,
    depth: u32,
    entity: u32,
}

const BLENDED_GROUP: u32 = u32::MAX;

/// More distinct run keys than this kept between builds (keys that came and went) and
/// [`DrawOrder::build_changed`] starts afresh.
const MAX_KEPT_GROUPS: usize = 4096;

impl DrawOrder {
    /// Sorts `items` into draw order.
    pub fn build(&mut self, items: &[DrawItem]) {
        self.read_for = None;
        self.sort(items, &[], None);
    }

    /// [`build`](Self::build) for a gathered frame's items, reading again only the items
    /// stamped ([`GatheredFrame::item_stamps`](crate::GatheredFrame::item_stamps)) since
    /// the last call, and the blended ones: the others' keys are as that call read them.
    /// The order is exactly `build`'s; a frame of another base (or a hand-built one, with
    /// no stamps or a zero base, which gather never hands out) reads every item.
    pub fn build_changed(&mut self, items: &[DrawItem], item_stamps: &[u64], stamps: FrameStamps) {
        let stamped = stamps.base != 0 && item_stamps.len() == items.len();
        let since = match self.read_for {
            Some((s, base))
                if stamped && base == stamps.base && self.groups.len() <= MAX_KEPT_GROUPS =>
            {
                Some(s)
            }
            _ => None,
        };
        self.read_for = stamped.then_some((stamps.items, stamps.base));
        self.sort(items, item_stamps, since);
    }

    /// The sort, reusing `read[p]` where `item_stamps[p] <= since`.
    fn sort(&mut self, items: &[DrawItem], item_stamps: &[u64], since: Option<u64>) {
        self.items.clear();
        self.slots.clear();
        self.runs.clear();
        if since.is_none() {
            // Group indices are kept only while `read` refers to them.
            self.groups.clear();
            self.group_of.clear();
        }
        let groups_before = self.groups.len();
        self.read_items(items, item_stamps, since);
        // Where most items were read again, the lay-out in the last order is the cheaper
        // way (linear while they kept their order); a merge would sort them all.
        let few = self.reread.len() * 4 <= items.len();
        if since.is_some() && self.groups.len() == groups_before && few {
            // The ranks stand (the same groups), and the items not read again are where
            // they were: only the keys of the positions read again change.
            self.merge_reread();
        } else {
            self.rank_groups();
            self.sort_all();
        }
        self.emit(items);
    }

    /// One pass over the positions: each item's key (read again only where stamped since
    /// the last build, new, or blended), its slot, and the blended items.
    fn read_items(&mut self, items: &[DrawItem], item_stamps: &[u64], since: Option<u64>) {
        // Opaque and masked: by (pass, features, mesh, textures), then near to far (in
        // f32), then by entity; the comparison runs on precomputed keys. Items are large:
        // reading all of them is most of a re-sort's time.
        self.blended.clear();
        std::mem::swap(&mut self.slot_at, &mut self.last_slot_at);
        self.slot_at.clear();
        self.reread.clear();
        self.read.truncate(items.len());
        let mut last: Option<(RunKey, u32)> = None;
        for (i, item) in items.iter().enumerate() {
            let kept = since.and_then(|s| {
                let k = *self.read.get(i)?;
                (item_stamps[i] <= s && k.group != BLENDED_GROUP).then_some(k)
            });
            let k = match kept {
                Some(k) => k,
                None => {
                    let group = if item.features.pass == DrawPass::Blend {
                        BLENDED_GROUP
                    } else {
                        let key = (item.features, item.mesh, item.texture, item.maps);
                        match last {
                            Some((k, g)) if k == key => g,
                            _ => {
                                let next = self.groups.len() as u32;
                                let g = *self.group_of.entry(key).or_insert(next);
                                if g == next {
                                    self.groups.push(key);
                                }
                                last = Some((key, g));
                                g
                            }
                        }
                    };
                    let k = ItemKey {
                        slot: item.slot,
                        group,
                        depth: depth_bits(item.view_depth),
                        entity: item.entity.index_u32(),
                    };
                    match self.read.get_mut(i) {
                        Some(r) => *r = k,
                        None => self.read.push(k),
                    }
                    self.reread.push(i as u32);
                    k
                }
            };
            self.slot_at.push(k.slot);
            if k.group == BLENDED_GROUP {
                self.blended.push(i as u32);
            }
        }
    }

    /// Ranks of the groups in (features, mesh, textures) order.
    fn rank_groups(&mut self) {
        let by_key = &mut self.by_key;
        by_key.clear();
        by_key.extend(0..self.groups.len() as u32);
        let groups = &self.groups;
        by_key.sort_unstable_by(|&a, &b| groups[a as usize].cmp(&groups[b as usize]));
        self.rank.clear();
        self.rank.resize(self.groups.len(), 0);
        for (r, &g) in by_key.iter().enumerate() {
            self.rank[g as usize] = r as u32;
        }
    }

    /// The runs, the items and their slots in draw order, from the sorted keys and the
    /// blended items.
    fn emit(&mut self, items: &[DrawItem]) {
        let at = |i: u32| &items[i as usize];
        // Runs: each stretch of one rank (one run key: what `same_draw` compares).
        self.spans.clear();
        let mut start = 0;
        while start < self.keys.len() {
            let rank = rank_bits(self.keys[start]);
            let mut end = start + 1;
            while end < self.keys.len() && rank_bits(self.keys[end]) == rank {
                end += 1;
            }
            let first = at(low_bits(self.keys[start]));
            self.spans
                .push((first.view_depth, start as u32, (end - start) as u32));
            start = end;
        }
        // Runs near to far by their nearest item; equal depths by the sort above.
        self.spans
            .sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, from, count) in &self.spans {
            self.runs.push(DrawRun {
                first: self.items.len() as u32,
                count,
            });
            for &k in &self.keys[from as usize..(from + count) as usize] {
                let p = low_bits(k);
                self.items.push(p);
                self.slots.push(self.slot_at[p as usize]);
            }
        }

        // Blended: back to front; only neighbours in that order share a run.
        self.blended.sort_unstable_by(|&a, &b| {
            let (x, y) = (at(a), at(b));
            y.view_depth
                .total_cmp(&x.view_depth)
                .then(x.entity.cmp(&y.entity))
        });
        let mut prev: Option<u32> = None;
        for &i in &self.blended {
            match (prev, self.runs.last_mut()) {
                (Some(p), Some(run)) if same_draw(at(p), at(i)) => run.count += 1,
                _ => self.runs.push(DrawRun {
                    first: self.items.len() as u32,
                    count: 1,
                }),
            }
            self.items.push(i);
            self.slots.push(self.slot_at[i as usize]);
            prev = Some(i);
        }
    }
}
