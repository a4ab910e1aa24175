//! A value read from each draw item, kept by item position between frames, and whether
//! they are all one: the plan's light-set lengths and shared materials are chosen from
//! these without visiting the draws' instances in the common cases.

use eyelet_scene::{DrawItem, GatheredFrame};

/// `T` for each item position, as last read, and how many positions differ from one
/// reference value: so whether every item has one value is known without visiting them
/// (no hashing: a churning frame's changes cost a compare each).
#[derive(Debug)]
pub(super) struct ByPosition<T> {
    pub at: Vec<T>,
    pub reference: Option<T>,
    pub differing: usize,
    /// The frame's items stamp and base (and a stamp of what else `read` depends on) that
    /// `at` holds.
    read_for: Option<(u64, u64, u64)>,
}

impl<T> Default for ByPosition<T> {
    fn default() -> Self {
        Self {
            at: Vec::new(),
            reference: None,
            differing: 0,
            read_for: None,
        }
    }
}

impl<T: Copy + PartialEq> ByPosition<T> {
    fn count(&mut self, v: T) {
        if *self.reference.get_or_insert(v) != v {
            self.differing += 1;
        }
    }

    fn uncount(&mut self, v: T) {
        if self.reference != Some(v) {
            self.differing -= 1;
        }
    }

    /// Whether every position holds one value. Where none holds the reference any more,
    /// they are counted again against the first.
    pub fn one_value(&mut self) -> bool {
        if !self.at.is_empty() && self.differing == self.at.len() {
            self.reference = None;
            self.differing = 0;
            for p in 0..self.at.len() {
                self.count(self.at[p]);
            }
        }
        self.differing == 0
    }

    /// Brings the values up to `frame`'s items, reading again only the items stamped since
    /// the last update, while the frame's base and `also` (a stamp of whatever else `read`
    /// depends on) are those of the last update; every item otherwise, and in a hand-built
    /// frame (no stamps, or a zero base, which gather never hands out).
    pub fn update(
        &mut self,
        frame: &GatheredFrame,
        also: u64,
        read: impl Fn(&GatheredFrame, &DrawItem) -> T,
    ) {
        let s = frame.stamps;
        let n = frame.items.len();
        let stamped = s.base != 0 && frame.item_stamps.len() == n;
        let since = match self.read_for {
            Some((items, base, was)) if stamped && base == s.base && was == also => Some(items),
            _ => None,
        };
        self.read_for = stamped.then_some((s.items, s.base, also));
        if since.is_none() {
            self.at.clear();
            self.reference = None;
            self.differing = 0;
        }
        while self.at.len() > n {
            if let Some(gone) = self.at.pop() {
                self.uncount(gone);
            }
        }
        let kept = self.at.len();
        for (p, item) in frame.items.iter().enumerate() {
            // Only the stamps are read for the items that stayed as they were.
            if let Some(since) = since
                && p < kept
                && frame.item_stamps[p] <= since
            {
                continue;
            }
            let v = read(frame, item);
            match self.at.get(p) {
                Some(&old) if old == v => continue,
                Some(&old) => {
                    self.uncount(old);
                    self.at[p] = v;
                }
                None => self.at.push(v),
            }
            self.count(v);
        }
    }

    /// Whether the items at `positions` all hold one value (`one`: every item does), and
    /// that value.
    pub fn common(&self, positions: &[u32], one: bool) -> Option<T> {
        let &first = positions.first()?;
        let v = self.at[first as usize];
        (one || positions.iter().all(|&p| self.at[p as usize] == v)).then_some(v)
    }
}
