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
//! all of them.
//!
//! The order decides which of two fragments at exactly equal depth stays (the first drawn,
//! under the `Greater` depth test) and how blended layers stack, so the GPU renderer and
//! the reference both follow it: that is what keeps coplanar surfaces (a decal on a wall)
//! the same in both.

use std::collections::HashMap;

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
    /// Sort keys, 16 bytes each: (run key's rank above the depth's bits, the entity's
    /// index (unique among live entities), the item's index); [`BLENDED`] for a blended
    /// item while they are laid out by position.
    keys: Vec<(u64, u32, u32)>,
    /// The distinct run keys of the opaque items, and each one's index in `groups`.
    groups: Vec<RunKey>,
    group_of: HashMap<RunKey, u32>,
    rank: Vec<u32>,
    by_key: Vec<u32>,
    /// The blended items' positions.
    blended: Vec<u32>,
    /// Each item's slot, by position (one pass over the items reads them all).
    slot_at: Vec<u32>,
    /// What the last build read of each item, by position: what [`build_changed`]
    /// reuses for the items not stamped since.
    ///
    /// [`build_changed`]: Self::build_changed
    read: Vec<ItemKey>,
    /// The frame's items stamp and base `read` holds (`None`: nothing to reuse).
    read_for: Option<(u64, u64)>,
    /// The opaque and masked items' slots in the last build's sorted order.
    last_slots: Vec<u32>,
    /// Scratch: each slot's position in the items (`u32::MAX`: none), the keys out of
    /// place, and the layout's and the merge's output.
    position: Vec<u32>,
    late: Vec<(u64, u32, u32)>,
    merged: Vec<(u64, u32, u32)>,
}

/// The key of a blended item or of one already laid out (no opaque key is this large: a
/// rank is below 2³², and this rank's depth bits would be a NaN's).
const BLENDED: u64 = u64::MAX;

/// Sorts `keys`, which are in ascending order except for some entries (a changed item's, a
/// new one's): an ascending run kept greedily stays in place, the rest go to `late`, are
/// sorted there and merged back (through `merged`). A kept entry that the next one shows
/// to be a spike (too large for its place: a reused slot's new item) goes to `late`
/// instead of every smaller entry after it. Linear when few are out of place; a full
/// sort's cost at worst. Keys are distinct, so the result is the sort's.
fn sort_nearly_sorted<T: Ord + Copy>(keys: &mut Vec<T>, late: &mut Vec<T>, merged: &mut Vec<T>) {
    late.clear();
    let mut kept = 0;
    for i in 0..keys.len() {
        let k = keys[i];
        if kept == 0 || keys[kept - 1] < k {
            keys[kept] = k;
            kept += 1;
        } else if kept >= 2 && keys[kept - 2] < k && keys.get(i + 1).is_none_or(|&n| k < n) {
            // The last kept entry is the one out of place (`keys[i + 1]` is not yet
            // overwritten: `kept <= i`).
            late.push(keys[kept - 1]);
            keys[kept - 1] = k;
        } else {
            late.push(k);
        }
    }
    if late.is_empty() {
        return;
    }
    keys.truncate(kept);
    if late.len() * 4 > keys.len() {
        // Most of it out of place: one sort of everything is cheaper than a merge.
        keys.extend_from_slice(late);
        keys.sort_unstable();
        return;
    }
    late.sort_unstable();
    merged.clear();
    merged.reserve(keys.len() + late.len());
    let (mut a, mut b) = (0, 0);
    while a < keys.len() && b < late.len() {
        if keys[a] < late[b] {
            merged.push(keys[a]);
            a += 1;
        } else {
            merged.push(late[b]);
            b += 1;
        }
    }
    merged.extend_from_slice(&keys[a..]);
    merged.extend_from_slice(&late[b..]);
    std::mem::swap(keys, merged);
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
        let at = |i: u32| &items[i as usize];

        // Opaque and masked: by (pass, features, mesh, textures), then near to far (in f32),
        // then by entity; the comparison runs on precomputed keys (the run key's rank among
        // the frame's distinct run keys, the depth's bits, the entity's index). One pass
        // over the positions makes every key, reading only the items stamped since the
        // last build (items are large: reading all of them is most of a re-sort's time).
        self.keys.clear();
        if since.is_none() {
            // Group indices are kept only while `read` refers to them.
            self.groups.clear();
            self.group_of.clear();
        }
        self.blended.clear();
        self.slot_at.clear();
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
                    k
                }
            };
            self.slot_at.push(k.slot);
            if k.group == BLENDED_GROUP {
                self.keys.push((BLENDED, 0, i as u32));
                self.blended.push(i as u32);
                continue;
            }
            self.keys.push((
                (u64::from(k.group) << 32) | u64::from(k.depth),
                k.entity,
                i as u32,
            ));
        }
        // Ranks of the groups in (features, mesh, textures) order.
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
        for k in &mut self.keys {
            if k.0 != BLENDED {
                let rank = self.rank[(k.0 >> 32) as usize];
                k.0 = (u64::from(rank) << 32) | (k.0 & u64::from(u32::MAX));
            }
        }
        self.lay_out_as_last_time();
        sort_nearly_sorted(&mut self.keys, &mut self.late, &mut self.merged);
        self.last_slots.clear();
        let slot_at = &self.slot_at;
        self.last_slots
            .extend(self.keys.iter().map(|k| slot_at[k.2 as usize]));

        // Runs: each stretch of one rank (one run key: what `same_draw` compares).
        self.spans.clear();
        let mut start = 0;
        while start < self.keys.len() {
            let rank = self.keys[start].0 >> 32;
            let mut end = start + 1;
            while end < self.keys.len() && self.keys[end].0 >> 32 == rank {
                end += 1;
            }
            let first = at(self.keys[start].2);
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
            let keys = &self.keys[from as usize..(from + count) as usize];
            self.items.extend(keys.iter().map(|k| k.2));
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
            prev = Some(i);
        }
        self.slots
            .extend(self.items.iter().map(|&i| slot_at[i as usize]));
    }

    /// Puts the opaque keys (by position in `keys`, blended ones [`BLENDED`]) in the last
    /// build's order, found by slot, then the items it did not have in position order: a
    /// sequence sorted wherever nothing changed.
    fn lay_out_as_last_time(&mut self) {
        let n = self.keys.len();
        let slots = self
            .slot_at
            .iter()
            .map(|&s| s as usize + 1)
            .max()
            .unwrap_or(0);
        if self.last_slots.is_empty() || slots > 4 * n + 1024 {
            // Nothing to follow (or slots far sparser than the items, a hand-built frame):
            // position order, blended items left out.
            self.keys.retain(|k| k.0 != BLENDED);
            return;
        }
        self.position.clear();
        self.position.resize(slots, u32::MAX);
        for (i, &slot) in self.slot_at.iter().enumerate() {
            self.position[slot as usize] = i as u32;
        }
        let out = &mut self.merged;
        out.clear();
        out.reserve(n);
        for &slot in &self.last_slots {
            let Some(&p) = self.position.get(slot as usize) else {
                continue;
            };
            if let Some(k) = self.keys.get_mut(p as usize)
                && k.0 != BLENDED
            {
                out.push(*k);
                k.0 = BLENDED;
            }
        }
        out.extend(self.keys.iter().filter(|k| k.0 != BLENDED));
        std::mem::swap(&mut self.keys, out);
    }
}

#[cfg(test)]
mod tests {
    use super::sort_nearly_sorted;

    fn sorted(mut keys: Vec<u32>) -> (Vec<u32>, Vec<u32>) {
        let (mut late, mut merged) = (Vec::new(), Vec::new());
        sort_nearly_sorted(&mut keys, &mut late, &mut merged);
        (keys, late)
    }

    #[test]
    fn a_spike_goes_late_alone_not_every_smaller_entry_after_it() {
        let mut keys: Vec<u32> = (0..100).collect();
        keys.insert(3, 1000);
        let (keys, late) = sorted(keys);
        assert_eq!(late, [1000], "only the spike is out of place");
        assert!(keys.is_sorted() && keys.len() == 101);
    }

    #[test]
    fn a_dip_goes_late_alone() {
        let mut keys: Vec<u32> = (10..110).collect();
        keys.insert(50, 1);
        let (keys, late) = sorted(keys);
        assert_eq!(late, [1], "only the dip is out of place");
        assert!(keys.is_sorted() && keys.len() == 101);
    }

    #[test]
    fn any_order_comes_out_sorted() {
        for keys in [
            vec![],
            vec![3],
            vec![3, 1],
            vec![5, 4, 3, 2, 1],
            vec![2, 9, 1, 8, 3, 7],
        ] {
            let mut want = keys.clone();
            want.sort_unstable();
            assert_eq!(sorted(keys.clone()).0, want, "{keys:?} sorted");
        }
    }
}
