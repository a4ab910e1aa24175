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

/// The [`LightSet`] length each item is lit by (its list is `0..n`), or `None`, by item
/// position, and how many positions differ from one reference length: so whether every item
/// has one length is known without visiting them (no hashing: a churning frame's changes
/// cost a compare each).
#[derive(Debug, Default)]
struct LitByPosition {
    at: Vec<Option<u8>>,
    reference: Option<Option<u8>>,
    differing: usize,
}

impl LitByPosition {
    fn count(&mut self, n: Option<u8>) {
        if *self.reference.get_or_insert(n) != n {
            self.differing += 1;
        }
    }

    fn uncount(&mut self, n: Option<u8>) {
        if self.reference != Some(n) {
            self.differing -= 1;
        }
    }

    /// Whether every position holds one length. Where none holds the reference any more,
    /// they are counted again against the first.
    fn one_length(&mut self) -> bool {
        if !self.at.is_empty() && self.differing == self.at.len() {
            self.reference = None;
            self.differing = 0;
            for p in 0..self.at.len() {
                self.count(self.at[p]);
            }
        }
        self.differing == 0
    }

    /// Brings the lengths up to `frame`'s items, reading each item stamped after `since`
    /// (every item where `since` is `None`).
    fn update(&mut self, frame: &GatheredFrame, since: Option<u64>) {
        let n = frame.items.len();
        if since.is_none() {
            *self = Self::default();
        }
        while self.at.len() > n {
            let gone = self.at.pop().flatten();
            self.uncount(gone);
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
            let v = LightSet::first_lights(frame, item);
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
    /// The light-set length each item is lit by, by position, as last found: only the
    /// items stamped since are looked at again.
    lit_at: LitByPosition,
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

    /// Gives each draw the pipeline specialised for the frame's lights `0..n` where every
    /// one of its instances is lit by exactly those, the general one elsewhere. Which `n`
    /// (if any) each item is lit by is kept by position and found again only for the items
    /// stamped since (every item when the lights change); the common cases (every item lit
    /// by the same lights, or none by a first few) then need no visit of the draws'
    /// instances.
    fn choose_light_sets(&mut self, frame: &GatheredFrame) {
        self.lit_for = Some((frame.stamps.light_lists, frame.stamps.lights));
        self.find_lit(frame);
        let one = self.lit_at.one_length();
        let (order, lit_at) = (&self.draw_order.items, &self.lit_at.at);
        for b in &mut self.batches {
            let items = &order[b.first as usize..(b.first + b.count) as usize];
            let n = items.first().and_then(|&first| {
                let n = lit_at[first as usize];
                (one || items.iter().all(|&i| lit_at[i as usize] == n)).then_some(n)?
            });
            b.key = b
                .key
                .with_light_set(n.and_then(|n| LightSet::first_of(frame, n.into())));
        }
        self.collect_keys();
    }

    /// Brings `lit_at` up to date, reading the items stamped since it was last.
    fn find_lit(&mut self, frame: &GatheredFrame) {
        let s = frame.stamps;
        // A hand-built frame (no stamps, or a zero base, which gather never hands out) is
        // looked at whole.
        let stamped = s.base != 0 && frame.item_stamps.len() == frame.items.len();
        let since = match self.lit_at_for {
            Some((items, base, lights)) if stamped && base == s.base && lights == s.lights => {
                Some(items)
            }
            _ => None,
        };
        self.lit_at_for = stamped.then_some((s.items, s.base, s.lights));
        self.lit_at.update(frame, since);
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
mod tests {
    use super::*;
    use eyelet_scene::{LightingRate, ShadingModel, Transform};
    use eyelet_testkit::scenes::TestScene;
    use glam::{DVec3, Vec3};

    fn build(plan: &mut Plan, scene: &TestScene) {
        let format = wgpu::TextureFormat::Rgba8UnormSrgb;
        let rate = LightingRate::PerPixel;
        plan.build(scene.frame(), false, 1, format, false, rate, true);
    }

    /// The draws' light-set lengths, after checking the plan's kept lengths and their count
    /// against the frame's items read afresh.
    fn light_sets(plan: &Plan, scene: &TestScene) -> Vec<Option<usize>> {
        let frame = scene.frame();
        let lit: Vec<_> = frame
            .items
            .iter()
            .map(|item| LightSet::first_lights(frame, item))
            .collect();
        assert_eq!(plan.lit_at.at, lit, "the kept light-set lengths drifted");
        let differing = lit.iter().filter(|&&n| Some(n) != plan.lit_at.reference);
        assert_eq!(
            plan.lit_at.differing,
            differing.count(),
            "the count of light-set lengths other than the reference drifted"
        );
        plan.batches
            .iter()
            .map(|b| b.key.light_set.map(|l| l.len()))
            .collect()
    }

    /// Spawns, despawns and moves in and out of a point light's reach: the kept light-set
    /// lengths and their count stay those of the frame, and a draw is specialised exactly
    /// while its instances are lit by the same first lights of the frame.
    #[test]
    fn the_light_set_choice_follows_spawns_despawns_and_moves() {
        let mut s = TestScene::new("cubes");
        let cube = s.mesh(eyelet_scene::Mesh::cube(0.3));
        let m = s.material(eyelet_scene::Material::new(
            ShadingModel::Lambert,
            Vec3::ONE,
        ));
        let at = |i: usize| Transform::from_xyz(i as f64 * 0.5 - 2.0, 1.6, -4.0);
        let cubes: Vec<_> = (0..8).map(|i| s.spawn(cube, m, at(i))).collect();
        s.directional_light(DVec3::NEG_Z, Vec3::ONE, 1.0);
        // Light 1 of the frame, reaching 0.5 m around a point beside the row.
        s.point_light(DVec3::new(2.4, 1.6, -4.0), Vec3::ONE, 1.0, Some(0.5));
        s.update();
        let mut plan = Plan::default();
        build(&mut plan, &s);
        assert_eq!(
            light_sets(&plan, &s),
            [Some(1)],
            "the sun alone on every cube"
        );

        // One cube in the point light's reach: its list is 0, 1; the others' 0.
        s.world
            .entity_mut(cubes[3])
            .insert(Transform::from_xyz(2.4, 1.6, -4.0));
        s.update();
        build(&mut plan, &s);
        assert_eq!(light_sets(&plan, &s), [None], "one cube lit by both lights");

        // That cube despawned (a swap-remove moves the last item into its place).
        s.world.despawn(cubes[3]);
        s.update();
        build(&mut plan, &s);
        assert_eq!(light_sets(&plan, &s), [Some(1)], "the sun alone again");

        let late = s.spawn(cube, m, Transform::from_xyz(2.5, 1.6, -4.0));
        s.update();
        build(&mut plan, &s);
        assert_eq!(
            light_sets(&plan, &s),
            [None],
            "a cube spawned in the point light"
        );

        // Every cube in the point light's reach: every list is 0, 1.
        for &c in cubes.iter().filter(|&&c| c != cubes[3]).chain([&late]) {
            s.world
                .entity_mut(c)
                .insert(Transform::from_xyz(2.4, 1.6, -4.2));
        }
        s.update();
        build(&mut plan, &s);
        assert_eq!(
            light_sets(&plan, &s),
            [Some(2)],
            "both lights on every cube"
        );
        assert!(plan.lit_at.one_length(), "one length across the items");
    }
}
