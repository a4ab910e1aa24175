//! The free runs of one shared mesh buffer ([`MeshArena`](super::mesh_arena::MeshArena)):
//! where a mesh's vertices or indices go, first fit, and how a removed mesh's runs join the
//! free ones beside them.

use std::ops::Range;

/// The free elements of one buffer: sorted, disjoint ranges, none touching another.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct FreeRanges {
    free: Vec<Range<u32>>,
}

impl FreeRanges {
    /// All of `0..capacity` free.
    pub fn new(capacity: u32) -> Self {
        Self {
            free: (capacity > 0).then_some(0..capacity).into_iter().collect(),
        }
    }

    /// Whether `n` consecutive elements are free somewhere.
    pub fn fits(&self, n: u32) -> bool {
        self.free.iter().any(|r| r.len() >= n as usize)
    }

    /// Takes the first free run of `n` elements (first fit); `None` where none is that long.
    pub fn take(&mut self, n: u32) -> Option<Range<u32>> {
        let i = self.free.iter().position(|r| r.len() >= n as usize)?;
        let start = self.free[i].start;
        self.free[i].start += n;
        if self.free[i].is_empty() {
            self.free.remove(i);
        }
        Some(start..start + n)
    }

    /// Gives `r` back, joined to the free runs it touches.
    pub fn give(&mut self, r: Range<u32>) {
        if r.is_empty() {
            return;
        }
        let i = self.free.partition_point(|f| f.start < r.start);
        let joins_before = i > 0 && self.free[i - 1].end == r.start;
        let joins_after = i < self.free.len() && self.free[i].start == r.end;
        match (joins_before, joins_after) {
            (true, true) => {
                self.free[i - 1].end = self.free[i].end;
                self.free.remove(i);
            }
            (true, false) => self.free[i - 1].end = r.end,
            (false, true) => self.free[i].start = r.start,
            (false, false) => self.free.insert(i, r),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::FreeRanges;

    /// The free runs as (start, end).
    fn runs(f: &FreeRanges) -> Vec<(u32, u32)> {
        f.free.iter().map(|r| (r.start, r.end)).collect()
    }

    #[test]
    fn free_ranges_take_the_first_run_long_enough() {
        let mut f = FreeRanges::new(10);
        assert_eq!(f.take(4), Some(0..4));
        assert_eq!(f.take(4), Some(4..8));
        assert_eq!(f.take(3), None, "2 left");
        assert!(f.fits(2) && !f.fits(3));
        assert_eq!(f.take(2), Some(8..10));
        assert_eq!(f, FreeRanges::new(0), "all taken");
        assert_eq!(f.take(1), None);
        // Nothing asked: nothing taken, from wherever.
        assert_eq!(FreeRanges::new(3).take(0), Some(0..0));
    }

    #[test]
    fn free_ranges_given_back_join_their_neighbours() {
        let mut f = FreeRanges::new(12);
        let (a, b, c, d) = (
            f.take(3).unwrap(),
            f.take(3).unwrap(),
            f.take(3).unwrap(),
            f.take(3).unwrap(),
        );
        f.give(b.clone());
        assert_eq!(runs(&f), [(3, 6)]);
        // A run too long for the hole goes nowhere; one that fits takes it.
        assert_eq!(f.take(4), None);
        f.give(d);
        assert_eq!(runs(&f), [(3, 6), (9, 12)], "not touching: kept apart");
        f.give(c);
        assert_eq!(runs(&f), [(3, 12)], "joined on both sides");
        f.give(a);
        assert_eq!(f, FreeRanges::new(12), "all given back: one run");
        f.give(5..5);
        assert_eq!(f, FreeRanges::new(12), "an empty range changes nothing");
        // Joined before only, and after only.
        let mut g = FreeRanges::new(9);
        let (x, y, _z) = (g.take(3).unwrap(), g.take(3).unwrap(), g.take(3).unwrap());
        g.give(x);
        g.give(y);
        assert_eq!(runs(&g), [(0, 6)], "joined to the run before");
        let mut h = FreeRanges::new(9);
        let (_x, y, z) = (h.take(3).unwrap(), h.take(3).unwrap(), h.take(3).unwrap());
        h.give(z);
        h.give(y);
        assert_eq!(runs(&h), [(3, 9)], "joined to the run after");
        // The hole is taken first: first fit.
        assert_eq!(h.take(2), Some(3..5));
    }
}
