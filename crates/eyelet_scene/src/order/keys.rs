//! The sort keys and how a build keeps them: each opaque or masked item's key is one
//! `u128`, (run key's rank, depth bits, entity index, position) from the high bits down, so
//! keys compare with one integer comparison, in the order the draw order sorts by (the
//! entity, then the position, breaks every tie).
//!
//! The sorted keys are kept for the next build. On a gathered frame, an item not stamped
//! since is the same item at the same position (gather stamps every position it writes),
//! so its kept key still holds. A build whose groups did not change therefore takes out the
//! kept keys of the positions read again and of positions past the end, and merges in the
//! new keys of the items read again ([`DrawOrder::merge_reread`]): one pass over the keys,
//! nothing laid out, nothing sorted but the few new keys. Any other build lays every key
//! out in the last build's order (by slot, as items may have moved anywhere) and sorts what
//! is out of place ([`DrawOrder::sort_all`]).

use super::{BLENDED_GROUP, DrawOrder};

/// The key of a blended item or of one already laid out (no opaque key is this large: a
/// rank is below 2³², and this rank's depth bits would be a NaN's).
pub(super) const BLENDED: u128 = u128::MAX;

/// No position: a slot not in this frame's items.
const NONE: u32 = u32::MAX;

/// One item's sort key.
#[inline]
pub(super) fn key(rank: u32, depth: u32, entity: u32, low: u32) -> u128 {
    (u128::from(rank) << 96)
        | (u128::from(depth) << 64)
        | (u128::from(entity) << 32)
        | u128::from(low)
}

/// The position a key names.
#[inline]
pub(super) fn low_bits(k: u128) -> u32 {
    k as u32
}

/// The run key's rank a key holds.
#[inline]
pub(super) fn rank_bits(k: u128) -> u32 {
    (k >> 96) as u32
}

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

impl DrawOrder {
    /// The kept keys less those of the positions read again or gone, merged with the new
    /// keys of the opaque items read again.
    pub(super) fn merge_reread(&mut self) {
        let n = self.read.len();
        self.dirty.clear();
        self.dirty.resize(n.div_ceil(64), 0);
        self.late.clear();
        for &i in &self.reread {
            self.dirty[i as usize / 64] |= 1 << (i % 64);
            let k = self.read[i as usize];
            if k.group != BLENDED_GROUP {
                let rank = self.rank[k.group as usize];
                self.late.push(key(rank, k.depth, k.entity, i));
            }
        }
        self.late.sort_unstable();
        let (late, dirty) = (&self.late, &self.dirty);
        let out = &mut self.merged;
        out.clear();
        out.reserve(self.keys.len() + late.len());
        let mut b = 0;
        for &k in &self.keys {
            let p = low_bits(k) as usize;
            if p >= n || dirty[p / 64] & (1 << (p % 64)) != 0 {
                continue;
            }
            while b < late.len() && late[b] < k {
                out.push(late[b]);
                b += 1;
            }
            out.push(k);
        }
        out.extend_from_slice(&late[b..]);
        std::mem::swap(&mut self.keys, out);
    }

    /// Every opaque item's key (by position, in `late`), laid out in the last build's order
    /// and sorted.
    pub(super) fn sort_all(&mut self) {
        let rank = &self.rank;
        self.late.clear();
        self.late.extend(self.read.iter().enumerate().map(|(i, k)| {
            if k.group == BLENDED_GROUP {
                BLENDED
            } else {
                key(rank[k.group as usize], k.depth, k.entity, i as u32)
            }
        }));
        self.lay_out_as_last_time();
        sort_nearly_sorted(&mut self.keys, &mut self.late, &mut self.merged);
    }

    /// Puts the opaque keys (in `late` by position, blended ones [`BLENDED`]) into `keys`
    /// in the last build's order, found by slot, then the items it did not have in position
    /// order: a sequence sorted wherever nothing changed. (`late` holds them because the
    /// sort after it starts by emptying it: no buffer of another N keys is kept for this.)
    fn lay_out_as_last_time(&mut self) {
        let n = self.slot_at.len();
        let slots = self
            .slot_at
            .iter()
            .map(|&s| s as usize + 1)
            .max()
            .unwrap_or(0);
        if self.keys.is_empty() || slots > 4 * n + 1024 {
            // Nothing to follow (or slots far sparser than the items, a hand-built frame):
            // position order, blended items left out.
            self.keys.clear();
            self.keys
                .extend(self.late.iter().filter(|&&k| k != BLENDED));
            return;
        }
        self.position.clear();
        self.position.resize(slots, NONE);
        for (i, &slot) in self.slot_at.iter().enumerate() {
            self.position[slot as usize] = i as u32;
        }
        let out = &mut self.merged;
        out.clear();
        out.reserve(n);
        for &k in &self.keys {
            // The slot this key's item had in the last build, and where that slot is now.
            let Some(&slot) = self.last_slot_at.get(low_bits(k) as usize) else {
                continue;
            };
            let Some(&p) = self.position.get(slot as usize) else {
                continue;
            };
            if let Some(k) = self.late.get_mut(p as usize)
                && *k != BLENDED
            {
                out.push(*k);
                *k = BLENDED;
            }
        }
        out.extend(self.late.iter().filter(|&&k| k != BLENDED));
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
