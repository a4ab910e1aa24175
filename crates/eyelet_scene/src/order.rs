//! Draw order: the one sequence in which both renderers draw a frame's items.
//!
//! Opaque and alpha-masked items are sorted by (pass, features, mesh, textures) and, inside,
//! near to far; each run of equal (features, mesh, textures) is one instanced draw on the GPU,
//! and the runs are ordered by their nearest item, so the depth test rejects hidden fragments
//! before they are shaded. Blended items follow, back to front; only neighbours in that order
//! share a run. Ties go by entity, which is stable across frames and table moves.
//!
//! The order decides which of two fragments at exactly equal depth stays (the first drawn,
//! under the `Greater` depth test) and how blended layers stack, so the GPU renderer and
//! the reference both follow it: that is what keeps coplanar surfaces (a decal on a wall)
//! the same in both.

use std::collections::HashMap;

use crate::{DrawFeatures, DrawItem, DrawMaps, DrawPass, Handle, Mesh, Texture};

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
/// assert!(order.items.is_empty() && order.runs.is_empty());
/// ```
#[derive(Clone, Debug, Default)]
pub struct DrawOrder {
    /// Item indices in draw order.
    pub items: Vec<u32>,
    /// The runs, in draw order, covering `items`.
    pub runs: Vec<DrawRun>,
    scratch: Vec<u32>,
    /// (nearest depth, start in `scratch`, length) per run of opaque draws.
    spans: Vec<(f64, u32, u32)>,
    /// Sort keys, 16 bytes each: (run key's rank above the depth's bits, the entity's
    /// index (unique among live entities), the item's index).
    keys: Vec<(u64, u32, u32)>,
    /// The distinct run keys of the opaque items, and each one's index in `groups`.
    groups: Vec<RunKey>,
    group_of: HashMap<RunKey, u32>,
    rank: Vec<u32>,
    by_key: Vec<u32>,
}

/// What makes two items share a draw.
#[must_use]
pub fn same_draw(a: &DrawItem, b: &DrawItem) -> bool {
    a.features == b.features && a.mesh == b.mesh && a.texture == b.texture && a.maps == b.maps
}

impl DrawOrder {
    /// Sorts `items` into draw order.
    pub fn build(&mut self, items: &[DrawItem]) {
        self.items.clear();
        self.runs.clear();
        let at = |i: u32| &items[i as usize];

        // Opaque and masked: by (pass, features, mesh, textures), then near to far (in f32),
        // then by entity; the comparison runs on precomputed keys (the run key's rank among
        // the frame's distinct run keys, the depth's bits, the entity's index).
        self.keys.clear();
        self.groups.clear();
        self.group_of.clear();
        let mut last: Option<(RunKey, u32)> = None;
        for (i, item) in items.iter().enumerate() {
            if item.features.pass == DrawPass::Blend {
                continue;
            }
            let key = (item.features, item.mesh, item.texture, item.maps);
            let g = match last {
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
            };
            self.keys.push((
                (u64::from(g) << 32) | u64::from(depth_bits(item.view_depth)),
                item.entity.index_u32(),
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
            let rank = self.rank[(k.0 >> 32) as usize];
            k.0 = (u64::from(rank) << 32) | (k.0 & u64::from(u32::MAX));
        }
        self.keys.sort_unstable();
        let s = &mut self.scratch;
        s.clear();
        s.extend(self.keys.iter().map(|k| k.2));
        self.spans.clear();
        let mut start = 0;
        while start < s.len() {
            let first = at(s[start]);
            let mut end = start + 1;
            while end < s.len() && same_draw(first, at(s[end])) {
                end += 1;
            }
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
            self.items
                .extend_from_slice(&s[from as usize..(from + count) as usize]);
        }

        // Blended: back to front; only neighbours in that order share a run.
        s.clear();
        s.extend((0..items.len() as u32).filter(|&i| at(i).features.pass == DrawPass::Blend));
        s.sort_unstable_by(|&a, &b| {
            let (x, y) = (at(a), at(b));
            y.view_depth
                .total_cmp(&x.view_depth)
                .then(x.entity.cmp(&y.entity))
        });
        let mut prev: Option<u32> = None;
        for &i in s.iter() {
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
    }
}
