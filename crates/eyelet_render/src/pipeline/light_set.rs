//! Light sets: the lights a pipeline is specialised for. Where every instance of a draw is
//! lit by all of the frame's lights (the common case: a sun, a few lights of unlimited
//! range), its fragment (or per-vertex) stage adds lights `0..N` of the frame's light array
//! one after the other, each with its kind as a constant, instead of walking the instance's
//! light list through a dynamic index with a branch per kind. The equations are the same
//! WGSL (`shaders/lighting.wgsl`'s `add_light`), in the same order, so the result is too.

use eyelet_scene::{DrawItem, GatheredFrame};
use eyelet_shading::LightKind;

/// The lights of a specialised pipeline: the frame's lights `0..len`, light `k` of kind
/// `kinds[k]`. A draw uses it only where every one of its instances has exactly that light
/// list ([`GatheredFrame::lights_of`] is `0..len`).
///
/// ```
/// use eyelet_render::LightSet;
/// use eyelet_shading::LightKind;
///
/// let set = LightSet::new(&[LightKind::Directional, LightKind::Point]).unwrap();
/// assert_eq!(set.len(), 2);
/// assert_eq!(set.kinds().collect::<Vec<_>>(), [LightKind::Directional, LightKind::Point]);
/// assert!(LightSet::new(&[LightKind::Point; LightSet::MAX + 1]).is_none());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LightSet {
    len: u8,
    /// Unused entries are `Directional`, so equal sets compare equal.
    kinds: [LightKind; LightSet::MAX],
}

impl LightSet {
    /// The most lights a specialised pipeline unrolls; a frame with more lights draws with
    /// the general pipelines (each unrolled light costs every fragment, lit or not).
    pub const MAX: usize = 8;

    /// The set of lights `0..kinds.len()` with these kinds, or `None` for more than
    /// [`MAX`](Self::MAX).
    #[must_use]
    pub fn new(kinds: &[LightKind]) -> Option<Self> {
        if kinds.len() > Self::MAX {
            return None;
        }
        let mut set = Self {
            len: kinds.len() as u8,
            kinds: [LightKind::Directional; Self::MAX],
        };
        set.kinds[..kinds.len()].copy_from_slice(kinds);
        Some(set)
    }

    /// All of `frame`'s lights, or `None` where there are more than [`MAX`](Self::MAX).
    #[must_use]
    pub fn of_frame(frame: &GatheredFrame) -> Option<Self> {
        if frame.lights.len() > Self::MAX {
            return None;
        }
        let mut set = Self {
            len: frame.lights.len() as u8,
            kinds: [LightKind::Directional; Self::MAX],
        };
        for (k, l) in set.kinds.iter_mut().zip(&frame.lights) {
            *k = l.origin.kind;
        }
        Some(set)
    }

    /// Whether `item` is lit by exactly this set: its light list is `0..len`.
    #[must_use]
    pub fn lights(&self, frame: &GatheredFrame, item: &DrawItem) -> bool {
        let list = frame.lights_of(item);
        list.len() == self.len() && list.iter().enumerate().all(|(i, &l)| l == i as u32)
    }

    /// The number of lights.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// Whether the set has no light (only emissive and ambient light the draw).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The kind of each light, in order.
    pub fn kinds(&self) -> impl Iterator<Item = LightKind> + '_ {
        self.kinds[..self.len()].iter().copied()
    }
}
