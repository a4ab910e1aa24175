//! Batch: the gathered draw items, in the frame's [`DrawOrder`] (the one the reference
//! renderer follows too), as instanced draws: each run of the order is one draw.
//!
//! A draw's instances are a range of draw positions; the placement buffer holds, at each
//! position, the placement of the instance slot
//! ([`DrawItem::slot`](eyelet_scene::DrawItem::slot)) drawn there (an instance-rate vertex
//! buffer, `upload::placements`): reordering or culling rewrites the placements at the
//! positions whose slot changed, never the slots' material numbers or light lists.
//!
//! A draw whose instances are all lit by every light of the frame (up to
//! [`LightSet::MAX`]) gets a pipeline specialised for that [`LightSet`]; the others walk
//! each instance's light list. Light lists change only with the items or the lights, so the
//! choice is made again only when the frame's light-list or light stamp changes.

use eyelet_scene::{DrawMaps, DrawOrder, GatheredFrame, Handle, Mesh, Texture};

use crate::pipeline::{LightSet, PipelineKey};

/// One instanced draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Batch {
    /// The pipeline.
    pub key: PipelineKey,
    /// The mesh every instance draws.
    pub mesh: Handle<Mesh>,
    /// The bound base-colour texture.
    pub texture: Option<Handle<Texture>>,
    /// The bound normal, occlusion and emissive maps.
    pub maps: DrawMaps,
    /// The first draw position (instance index).
    pub first: u32,
    /// The number of instances.
    pub count: u32,
}

/// A frame's draws and draw order, reused between frames.
#[derive(Debug, Default)]
pub(crate) struct Plan {
    /// Opaque and masked draws, then blended ones, in submission order.
    pub batches: Vec<Batch>,
    /// The distinct pipeline keys of `batches`.
    pub keys: Vec<PipelineKey>,
    /// Whether [`order`](Self::order) changed in the last [`build`](Self::build) (it was
    /// rebuilt).
    pub rebuilt: bool,
    draw_order: DrawOrder,
    /// The frame's order stamp and the pass shape the plan was last built for.
    built_for: Option<(
        u64,
        bool,
        u32,
        wgpu::TextureFormat,
        bool,
        eyelet_scene::LightingRate,
        bool,
    )>,
    /// The frame's light-list and light stamps the light sets were last chosen for.
    lit_for: Option<(u64, u64)>,
    /// Whether the item at each position is lit by exactly the frame's [`LightSet`], as
    /// last found: only the items stamped since are looked at again.
    lit_at: Vec<bool>,
    /// The frame's items stamp, base and lights stamp `lit_at` holds.
    lit_at_for: Option<(u64, u64, u64)>,
}

impl Plan {
    /// Instance slots, draw position by draw position.
    pub fn order(&self) -> &[u32] {
        &self.draw_order.slots
    }

    /// Forgets the last build, so the next one sorts again.
    pub fn forget(&mut self) {
        self.built_for = None;
    }

    /// Sorts `frame`'s items into draws for passes of the given shape and lighting rate
    /// (part of every pipeline key), with pipelines specialised for their light set where
    /// `light_sets` allows; nothing to do when the frame's order stamp, the shape and the
    /// rate are those of the last build, and only the light sets are chosen again when the
    /// frame's light-list or light stamp changed.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        &mut self,
        frame: &GatheredFrame,
        multiview: bool,
        samples: u32,
        format: wgpu::TextureFormat,
        fragment_depth: bool,
        lighting: eyelet_scene::LightingRate,
        light_sets: bool,
    ) {
        // The order follows the frame's order stamp (0: a hand-built frame, always sorted).
        let shape = (
            frame.stamps.order,
            multiview,
            samples,
            format,
            fragment_depth,
            lighting,
            light_sets,
        );
        self.rebuilt = frame.stamps.order == 0 || self.built_for != Some(shape);
        if !self.rebuilt {
            let stamps = (frame.stamps.light_lists, frame.stamps.lights);
            if light_sets && self.lit_for != Some(stamps) {
                self.choose_light_sets(frame);
            }
            return;
        }
        self.built_for = Some(shape);
        let items = &frame.items;
        self.draw_order
            .build_changed(items, &frame.item_stamps, frame.stamps);
        self.batches.clear();
        for run in &self.draw_order.runs {
            let item = &items[self.draw_order.items[run.first as usize] as usize];
            self.batches.push(Batch {
                key: PipelineKey::new(&item.features, multiview, samples, format)
                    .with_fragment_depth(fragment_depth)
                    .with_lighting(lighting),
                mesh: item.mesh,
                texture: item.texture,
                maps: item.maps,
                first: run.first,
                count: run.count,
            });
        }
        if light_sets {
            self.choose_light_sets(frame);
        } else {
            self.lit_for = None;
            self.collect_keys();
        }
    }

    /// Gives each draw the pipeline specialised for the frame's lights where every one of
    /// its instances is lit by all of them, the general one elsewhere. Whether each item is
    /// lit by all is kept by position and found again only for the items stamped since
    /// (every item when the lights change); the common cases (every item lit by every
    /// light, or none) then need no visit of the draws' instances.
    fn choose_light_sets(&mut self, frame: &GatheredFrame) {
        self.lit_for = Some((frame.stamps.light_lists, frame.stamps.lights));
        let set = LightSet::of_frame(frame);
        let lit = set.map_or(0, |set| self.find_lit(frame, set));
        let (order, lit_at) = (&self.draw_order.items, &self.lit_at);
        for b in &mut self.batches {
            let all_lit = set.filter(|_| {
                lit == frame.items.len()
                    || (lit > 0
                        && order[b.first as usize..(b.first + b.count) as usize]
                            .iter()
                            .all(|&i| lit_at[i as usize]))
            });
            b.key = b.key.with_light_set(all_lit);
        }
        self.collect_keys();
    }

    /// Brings `lit_at` up to date for `set` (the frame's), reading the items stamped since
    /// it was last; returns how many items `set` lights.
    fn find_lit(&mut self, frame: &GatheredFrame, set: LightSet) -> usize {
        let s = frame.stamps;
        let n = frame.items.len();
        // A hand-built frame (no stamps, or a zero base, which gather never hands out) is
        // looked at whole.
        let stamped = s.base != 0 && frame.item_stamps.len() == n;
        let since = match self.lit_at_for {
            Some((items, base, lights)) if stamped && base == s.base && lights == s.lights => {
                Some(items)
            }
            _ => None,
        };
        self.lit_at_for = stamped.then_some((s.items, s.base, s.lights));
        self.lit_at.truncate(n);
        for (p, item) in frame.items.iter().enumerate() {
            if let Some(since) = since
                && p < self.lit_at.len()
                && frame.item_stamps[p] <= since
            {
                continue;
            }
            let lit = set.lights(frame, item);
            match self.lit_at.get_mut(p) {
                Some(l) => *l = lit,
                None => self.lit_at.push(lit),
            }
        }
        self.lit_at.iter().filter(|&&l| l).count()
    }

    /// The distinct keys of the draws.
    fn collect_keys(&mut self) {
        self.keys.clear();
        for b in &self.batches {
            if !self.keys.contains(&b.key) {
                self.keys.push(b.key);
            }
        }
    }
}
