//! Batch: the gathered draw items, in the frame's [`DrawOrder`] (the one the reference
//! renderer follows too), as instanced draws: each run of the order is one draw.
//!
//! A draw's instances are a range of draw positions; the placement buffer holds, at each
//! position, the placement of the instance slot
//! ([`DrawItem::slot`](eyelet_scene::DrawItem::slot)) drawn there (an instance-rate vertex
//! buffer, `upload::placements`): reordering or culling rewrites the placements at the
//! positions whose slot changed, never the slots' material numbers or light lists.
//!
//! A draw whose instances are all lit by the frame's first lights `0..n` and no others (up
//! to [`LightSet::MAX`]; the frame may have more, which reach none of them) gets a pipeline
//! specialised for that [`LightSet`]; the others walk each instance's light list. Light
//! lists change only with the items or the lights, so the choice is made again only when
//! the frame's light-list or light stamp changes.
//!
//! A draw whose instances all have the same material and alpha cutoff gets a pipeline that
//! reads those numbers once for the draw, from its entry in a uniform buffer
//! ([`PipelineKey::shared_material`], [`Batch::material_entry`]), not per fragment from each
//! instance's slot. That choice is made again only when the order was rebuilt or the
//! frame's item-materials stamp changed, so a scene that only moves never looks at it.

mod by_position;

use by_position::ByPosition;
use eyelet_scene::{DrawMaps, DrawOrder, GatheredFrame, Handle, Material, Mesh, Texture};

use crate::pipeline::{LightSet, PipelineKey};

/// What an item's material numbers are packed from: its material and alpha cutoff (bits).
pub(crate) type MaterialOf = (Handle<Material>, u32);

/// What a plan is built for: the frame's order stamp, a unit exposure, a constant clip z,
/// multiview, samples, target format, fragment depth, lighting rate, light sets, shared
/// materials, the hidden area's clip.
type BuiltFor = (
    u64,
    bool,
    bool,
    bool,
    u32,
    wgpu::TextureFormat,
    bool,
    eyelet_scene::LightingRate,
    bool,
    bool,
    bool,
);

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
    /// Where the key has [`shared_material`](PipelineKey::shared_material): the material
    /// all its instances share, and its entry in the draw-material uniform buffer (shared
    /// draws are numbered in submission order).
    pub material_entry: Option<(MaterialOf, u32)>,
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
    built_for: Option<BuiltFor>,
    /// The frame's light-list and light stamps the light sets were last chosen for.
    lit_for: Option<(u64, u64)>,
    /// The light-set length each item is lit by (its list is the frame's lights `0..n`),
    /// or `None`, by position, as last found: only the items stamped since are looked at
    /// again.
    lit_at: ByPosition<Option<u8>>,
    /// The frame's item-materials stamp the shared materials were last chosen for.
    shared_for: Option<u64>,
    /// Each item's material and cutoff by position, as last read.
    material_at: ByPosition<MaterialOf>,
    /// New whenever a build may have changed which draws share a material, or which: the
    /// draw-material entries are written again when it differs from what they were
    /// written for.
    pub shared_stamp: u64,
    /// New whenever a build did anything: the draws or their keys may differ from the
    /// last frame's (a frame with the same count may reuse the last image).
    pub changes: u64,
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
    /// `light_sets` allows and reading one material per draw where `share_materials` does;
    /// nothing to do when the frame's order stamp, the shape and the rate are those of the
    /// last build, and only the light sets (shared materials) are chosen again when the
    /// frame's light-list or light stamp (item-materials stamp) changed. Every key says
    /// whether the frame's exposure is exactly 1 ([`PipelineKey::unit_exposure`]) and whether
    /// the views' clip z is a constant ([`PipelineKey::constant_clip_z`]); a frame that
    /// crosses either line builds again, as one that starts or stops clipping to the hidden
    /// area's octagon (`hidden_clip`, [`PipelineKey::hidden_clip`]).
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
        share_materials: bool,
        hidden_clip: bool,
    ) {
        // The order follows the frame's order stamp (0: a hand-built frame, always sorted).
        let unit_exposure = frame.exposure == 1.0;
        let constant_clip_z = frame.constant_clip_z();
        let shape = (
            frame.stamps.order,
            unit_exposure,
            constant_clip_z,
            multiview,
            samples,
            format,
            fragment_depth,
            lighting,
            light_sets,
            share_materials,
            hidden_clip,
        );
        self.rebuilt = frame.stamps.order == 0 || self.built_for != Some(shape);
        if !self.rebuilt {
            let stamps = (frame.stamps.light_lists, frame.stamps.lights);
            let lit = light_sets && self.lit_for != Some(stamps);
            if lit {
                self.choose_light_sets(frame);
            }
            let shared = share_materials && self.shared_for != Some(frame.stamps.item_materials);
            if shared {
                self.choose_shared_materials(frame);
            }
            if lit || shared {
                self.collect_keys();
                self.changes += 1;
            }
            return;
        }
        self.built_for = Some(shape);
        self.changes += 1;
        let items = &frame.items;
        self.draw_order
            .build_changed(items, &frame.item_stamps, frame.stamps);
        self.batches.clear();
        for run in &self.draw_order.runs {
            let item = &items[self.draw_order.items[run.first as usize] as usize];
            self.batches.push(Batch {
                key: PipelineKey::new(&item.features, multiview, samples, format)
                    .with_fragment_depth(fragment_depth)
                    .with_lighting(lighting)
                    .with_unit_exposure(unit_exposure)
                    .with_constant_clip_z(constant_clip_z)
                    .with_hidden_clip(hidden_clip),
                mesh: item.mesh,
                texture: item.texture,
                maps: item.maps,
                first: run.first,
                count: run.count,
                material_entry: None,
            });
        }
        if light_sets {
            self.choose_light_sets(frame);
        } else {
            self.lit_for = None;
        }
        if share_materials {
            self.choose_shared_materials(frame);
        } else {
            self.shared_for = None;
            self.shared_stamp += 1;
        }
        self.collect_keys();
    }

    /// Gives each draw whose instances all have one material and cutoff the key that reads
    /// it once for the draw ([`PipelineKey::shared_material`]) and the next draw-material
    /// entry, the others the per-instance key. Each item's material is kept by position
    /// and read again only for the items stamped since.
    fn choose_shared_materials(&mut self, frame: &GatheredFrame) {
        self.shared_for = Some(frame.stamps.item_materials);
        self.shared_stamp += 1;
        self.material_at.update(frame, 0, |_, item| {
            (item.material, item.alpha_cutoff.to_bits())
        });
        let one = self.material_at.one_value();
        let order = &self.draw_order.items;
        let mut entries = 0;
        for b in &mut self.batches {
            let positions = &order[b.first as usize..(b.first + b.count) as usize];
            b.material_entry = self.material_at.common(positions, one).map(|m| {
                entries += 1;
                (m, entries - 1)
            });
            b.key = b.key.with_shared_material(b.material_entry.is_some());
        }
    }

    /// Gives each draw the pipeline specialised for the frame's lights `0..n` where every
    /// one of its instances is lit by exactly those, the general one elsewhere. Which `n`
    /// (if any) each item is lit by is kept by position and found again only for the items
    /// stamped since; the common cases (every item lit by the same lights, or none by a
    /// first few) then need no visit of the draws' instances.
    fn choose_light_sets(&mut self, frame: &GatheredFrame) {
        self.lit_for = Some((frame.stamps.light_lists, frame.stamps.lights));
        // An item's `n` is its list's shape alone: a changed list stamps the item, and
        // another set of lights starts another base. What the frame's lights `0..n` are
        // (their kinds) is looked up for each draw below.
        self.lit_at.update(frame, 0, LightSet::first_lights);
        let one = self.lit_at.one_value();
        let order = &self.draw_order.items;
        for b in &mut self.batches {
            let positions = &order[b.first as usize..(b.first + b.count) as usize];
            let n = self.lit_at.common(positions, one).flatten();
            b.key = b
                .key
                .with_light_set(n.and_then(|n| LightSet::first_of(frame, n.into())));
        }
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

#[cfg(test)]
mod tests;
