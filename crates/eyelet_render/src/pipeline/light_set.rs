//! Light sets: the lights a pipeline is specialised for. Where every instance of a draw is
//! lit by the frame's first lights `0..N` and no others (the common cases: a sun, a few
//! lights of unlimited range, or a sun and lights that reach none of the draw's instances),
//! its fragment (or per-vertex) stage adds those lights one after the other, each with its
//! kind as a constant, instead of walking the instance's light list through a dynamic index
//! with a branch per kind. The equations are the same WGSL (`shaders/lighting.wgsl`'s
//! `add_light`), in the same order, so the result is too.

use eyelet_scene::{DrawItem, GatheredFrame};
use eyelet_shading::LightKind;

/// The lights of a specialised pipeline: the frame's lights `0..len`, light `k` of kind
/// `kinds[k]`. A draw uses it only where every one of its instances has exactly that light
/// list ([`GatheredFrame::lights_of`] is `0..len`; the frame may have more lights).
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

    /// `frame`'s first `len` lights, or `None` where `len` is more than
    /// [`MAX`](Self::MAX) or than the frame has.
    #[must_use]
    pub fn first_of(frame: &GatheredFrame, len: usize) -> Option<Self> {
        if len > Self::MAX || len > frame.lights.len() {
            return None;
        }
        let mut set = Self {
            len: len as u8,
            kinds: [LightKind::Directional; Self::MAX],
        };
        for (k, l) in set.kinds.iter_mut().zip(&frame.lights[..len]) {
            *k = l.origin.kind;
        }
        Some(set)
    }

    /// The length of the set `item` is lit by: `Some(n)` where its light list is exactly
    /// `0..n` with `n` at most [`MAX`](Self::MAX), `None` for any other list.
    #[must_use]
    pub fn first_lights(frame: &GatheredFrame, item: &DrawItem) -> Option<u8> {
        let list = frame.lights_of(item);
        let first = list.len() <= Self::MAX && list.iter().enumerate().all(|(i, &l)| l == i as u32);
        first.then_some(list.len() as u8)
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
