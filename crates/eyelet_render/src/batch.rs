//! Batch: the gathered draw items sorted into instanced draws.
//!
//! Opaque and alpha-masked items are sorted by (pass, pipeline features, mesh, texture) and,
//! inside, near to far; each run of equal (features, mesh, texture) becomes one instanced draw,
//! and the draws are ordered by their nearest instance, so the depth test rejects hidden
//! fragments early. Blended items follow, back to front, each at its own place in that order:
//! only consecutive blended items with equal (features, mesh, texture) share a draw.
//!
//! A draw's instances are a range of the draw-order list, whose entries index the instance
//! buffer (which stays in gather order): reordering rewrites only that small list.

use eyelet_scene::{DrawItem, DrawPass, GatheredFrame, Handle, Mesh, Texture};

use crate::LightsBinding;
use crate::pipeline::PipelineKey;

/// One instanced draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Batch {
    /// The pipeline.
    pub key: PipelineKey,
    /// The mesh every instance draws.
    pub mesh: Handle<Mesh>,
    /// The bound base-colour texture.
    pub texture: Option<Handle<Texture>>,
    /// The first entry of the draw-order list.
    pub first: u32,
    /// The number of instances.
    pub count: u32,
}

/// A frame's draws and draw-order list, reused between frames.
#[derive(Debug, Default)]
pub(crate) struct Plan {
    /// Opaque and masked draws, then blended ones, in submission order.
    pub batches: Vec<Batch>,
    /// The distinct pipeline keys of `batches`.
    pub keys: Vec<PipelineKey>,
    /// Item indices (instance slots), draw by draw.
    pub order: Vec<u32>,
    scratch: Vec<u32>,
    /// (nearest depth, start in `scratch`, length) per run of equal draws.
    runs: Vec<(f64, u32, u32)>,
}

/// What makes two items share a draw.
fn same_draw(a: &DrawItem, b: &DrawItem) -> bool {
    a.features == b.features && a.mesh == b.mesh && a.texture == b.texture
}

impl Plan {
    /// Sorts `frame`'s items into draws for passes of the given shape, on a device whose
    /// light array is bound as `lights` and whose pipelines write depth from the fragment
    /// stage where `fragment_depth`.
    pub fn build(
        &mut self,
        frame: &GatheredFrame,
        multiview: bool,
        samples: u32,
        format: wgpu::TextureFormat,
        (lights, fragment_depth): (LightsBinding, bool),
    ) {
        let items = &frame.items;
        self.batches.clear();
        self.order.clear();
        let key = |item: &DrawItem| {
            PipelineKey::new(&item.features, multiview, samples, format)
                .with_lights(lights)
                .with_fragment_depth(fragment_depth)
        };

        // Opaque and masked: by (pass, features, mesh, texture), then near to far.
        let s = &mut self.scratch;
        s.clear();
        s.extend(
            (0..items.len() as u32).filter(|&i| items[i as usize].features.pass != DrawPass::Blend),
        );
        s.sort_unstable_by(|&a, &b| {
            let (x, y) = (&items[a as usize], &items[b as usize]);
            (x.features, x.mesh, x.texture)
                .cmp(&(y.features, y.mesh, y.texture))
                .then(x.view_depth.total_cmp(&y.view_depth))
                .then(a.cmp(&b))
        });
        let runs = &mut self.runs;
        runs.clear();
        let mut start = 0;
        while start < s.len() {
            let first = &items[s[start] as usize];
            let mut end = start + 1;
            while end < s.len() && same_draw(first, &items[s[end] as usize]) {
                end += 1;
            }
            runs.push((first.view_depth, start as u32, (end - start) as u32));
            start = end;
        }
        // Draws near to far by their nearest instance.
        runs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, at, count) in runs.iter() {
            let item = &items[s[at as usize] as usize];
            self.batches.push(Batch {
                key: key(item),
                mesh: item.mesh,
                texture: item.texture,
                first: self.order.len() as u32,
                count,
            });
            self.order
                .extend_from_slice(&s[at as usize..(at + count) as usize]);
        }

        // Blended: back to front; only neighbours in that order may merge.
        s.clear();
        s.extend(
            (0..items.len() as u32).filter(|&i| items[i as usize].features.pass == DrawPass::Blend),
        );
        s.sort_unstable_by(|&a, &b| {
            let (x, y) = (&items[a as usize], &items[b as usize]);
            y.view_depth.total_cmp(&x.view_depth).then(a.cmp(&b))
        });
        let mut prev: Option<usize> = None;
        for &i in s.iter() {
            let item = &items[i as usize];
            match (prev, self.batches.last_mut()) {
                (Some(p), Some(last)) if same_draw(&items[p], item) => last.count += 1,
                _ => self.batches.push(Batch {
                    key: key(item),
                    mesh: item.mesh,
                    texture: item.texture,
                    first: self.order.len() as u32,
                    count: 1,
                }),
            }
            self.order.push(i);
            prev = Some(i as usize);
        }

        self.keys.clear();
        for b in &self.batches {
            if !self.keys.contains(&b.key) {
                self.keys.push(b.key);
            }
        }
    }
}
