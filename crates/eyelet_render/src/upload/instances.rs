//! Per-slot material numbers and light lists, each written in proportion to what changed,
//! and each slot's placement as the draw positions are written from it ([`placements`]).
//!
//! Every drawn entity owns a stable slot ([`DrawItem::slot`]) in the instance buffer and in
//! the light-list buffer. The renderer keeps a copy of what each slot holds on the GPU; when
//! the frame's items, lights or materials changed, it packs the changed items and writes only
//! the slots whose bytes differ, one `write_buffer` per run of neighbouring slots. So a
//! material edit writes the slots that use it, a light edit the light array and the lists
//! that changed, a moved entity only its placement (at its draw position; its material
//! numbers are not even packed again), and culling none of them: only the placements at the
//! draw positions whose slot changed.
//!
//! [`placements`]: super::placements
//!
//! [`DrawItem::slot`]: eyelet_scene::DrawItem::slot

use bytemuck::{Pod, Zeroable};
use eyelet_scene::{GatheredFrame, Handle, Material, SceneAssets};

use super::SceneBuffers;
use super::placements::{GpuPlacement, placement, write_if_changed};
use crate::GpuContext;
use crate::lights::{list_stride, pack_list};
use crate::pipeline::Layouts;

/// One instance slot's material numbers as `shaders/mesh.wgsl` reads them (std430), 80
/// bytes. The placement is not here: it is an instance-rate vertex attribute in draw order
/// (`GpuPlacement` in [`placements`](super::placements)), which the fragment stage does
/// not read; the slot reaches the fragment stage as a flat varying.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuInstance {
    pub base_color: [f32; 4],
    pub ka_ns: [f32; 4],
    pub ks_cutoff: [f32; 4],
    /// Emitted radiance; w unused.
    pub emissive: [f32; 4],
    /// x: the normal map's scale; y: the occlusion strength; zw unused.
    pub maps: [f32; 4],
}

/// The material numbers a slot (or a shared-material draw's entry) holds for `m` drawn with
/// alpha cutoff `cutoff`.
pub(crate) fn gpu_instance(m: &Material, cutoff: f32) -> GpuInstance {
    GpuInstance {
        base_color: m.base_color.to_array(),
        ka_ns: m.ka.extend(m.ns).to_array(),
        ks_cutoff: m.ks.extend(cutoff).to_array(),
        emissive: m.emissive.extend(0.0).to_array(),
        maps: [m.normal_scale, m.occlusion_strength, 0.0, 0.0],
    }
}

/// The bytes one instance slot takes in the instance buffer (material numbers): what a
/// material edit uploads per slot that uses it.
pub const INSTANCE_SIZE: u64 = std::mem::size_of::<GpuInstance>() as u64;

/// Bytes written by [`SceneBuffers::upload_instances`], by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct InstanceBytes {
    /// Instance slots (material numbers).
    pub instances: u64,
    /// Light-list slots.
    pub light_lists: u64,
}

/// What the GPU holds in each slot, as last written, and the scratch lists that find the
/// slots to write (kept between frames, so a frame that writes allocates nothing).
#[derive(Default)]
pub(crate) struct SlotShadow {
    pub instances: Vec<GpuInstance>,
    /// Whether `instances[slot]` is what the GPU holds (false: write it when next drawn).
    pub instance_known: Vec<bool>,
    /// The material and alpha cutoff (bits) `instances[slot]` was packed from: a stamped
    /// item with the same ones, under an unchanged material store, skips the packing.
    material_of: Vec<Option<(Handle<Material>, u32)>>,
    /// Each slot's placement as last computed (the placement buffer, by position, is
    /// written from these).
    pub placements: Vec<GpuPlacement>,
    /// The slots whose placement changed in the last
    /// [`upload_instances`](SceneBuffers::upload_instances).
    pub moved: Vec<u32>,
    /// `stride` words per slot.
    pub lists: Vec<u32>,
    pub list_known: Vec<bool>,
    pub stride: u32,
    /// The frame and material stamps at the last comparison.
    pub seen: Option<(eyelet_scene::FrameStamps, u64)>,
    dirty_instances: Vec<u32>,
    dirty_lists: Vec<u32>,
    list: Vec<u32>,
}

impl SlotShadow {
    /// Forgets what the GPU holds, so every slot is written when next drawn.
    pub fn forget(&mut self) {
        self.instance_known.fill(false);
        self.list_known.fill(false);
        self.seen = None;
    }
}

/// A light list longer than the stride the slots were compared with.
struct Outgrown;

/// Calls `write(first_slot, slots)` once per run of consecutive slots in `dirty` (sorted).
fn runs(dirty: &[u32], mut write: impl FnMut(u32, u32)) {
    let mut i = 0;
    while i < dirty.len() {
        let mut j = i + 1;
        while j < dirty.len() && dirty[j] == dirty[j - 1] + 1 {
            j += 1;
        }
        write(dirty[i], (j - i) as u32);
        i = j;
    }
}

impl SceneBuffers {
    /// Writes the instance and light-list slots of `frame`'s items whose contents changed;
    /// returns the bytes written.
    pub fn upload_instances(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        frame: &GatheredFrame,
        assets: &SceneAssets,
    ) -> InstanceBytes {
        // Slots, lists and their stride change only with the frame's stamps (a new entity,
        // a moved one, a light) or the material store: otherwise nothing to compare.
        // (The order stamp is not theirs: a re-sort alone writes no slot.)
        let stamps = eyelet_scene::FrameStamps {
            order: 0,
            ..frame.stamps
        };
        let seen = Some((stamps, assets.materials.stamp()));
        self.shadow.moved.clear();
        if self.shadow.seen == seen {
            return InstanceBytes::default();
        }
        // The light-list stride never shrinks. When only stamped items may have changed,
        // the others' lists fit the stride they were written with, so it is kept without a
        // pass over every item; a stamped item whose list outgrows it restarts the frame's
        // comparison with the stride of all items.
        let only_stamped = matches!(self.shadow.seen, Some((stamps, materials))
            if materials == assets.materials.stamp()
                && frame.stamps.base != 0
                && stamps.base == frame.stamps.base
                && frame.item_stamps.len() == frame.items.len())
            && self.shadow.stride > 0;
        let mut stride = if only_stamped {
            self.shadow.stride
        } else {
            list_stride(frame).max(self.shadow.stride)
        };
        loop {
            match self.write_slots(ctx, layouts, frame, assets, seen, stride) {
                Ok(bytes) => return bytes,
                // With every item's stride no list can outgrow it: a second round ends.
                Err(Outgrown) => stride = list_stride(frame).max(self.shadow.stride),
            }
        }
    }

    /// [`upload_instances`](Self::upload_instances) with light lists of `stride` words;
    /// `Err` (having written nothing to the GPU, and forgotten the slots it compared) when
    /// an item's list does not fit.
    fn write_slots(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        frame: &GatheredFrame,
        assets: &SceneAssets,
        seen: Option<(eyelet_scene::FrameStamps, u64)>,
        stride: u32,
    ) -> Result<InstanceBytes, Outgrown> {
        let slots = frame.slots as usize;
        let tally = &mut self.tally;
        let grown_instances =
            self.instances
                .reserve(&ctx.device, slots as u64 * INSTANCE_SIZE, tally);
        let grown_lists =
            self.light_lists
                .reserve(&ctx.device, slots as u64 * stride as u64 * 4, tally);
        if grown_instances || grown_lists {
            self.rebind(ctx, layouts);
        }
        let shadow = &mut self.shadow;
        // Only the items stamped after the last upload changed, unless the slots were
        // forgotten, the material numbers changed, or the frame is another base's or a
        // hand-built one (base 0, whose stamps say nothing). (The lights' values are not in
        // the slots: a light that moved stamps the items whose list it changed, and one
        // that came or went starts another base.)
        let since = match shadow.seen {
            Some((stamps, materials))
                if !(grown_instances || grown_lists)
                    && stride == shadow.stride
                    && materials == assets.materials.stamp()
                    && frame.stamps.base != 0
                    && stamps.base == frame.stamps.base
                    && frame.item_stamps.len() == frame.items.len() =>
            {
                Some(stamps.items)
            }
            _ => None,
        };
        // Where no item's material (or cutoff) and no item's light list changed since the
        // last comparison (and none came), a stamped item only moved: its material numbers
        // and its list stand, and only its placement is computed.
        let kept = |stamp: fn(&eyelet_scene::FrameStamps) -> u64| {
            since.is_some()
                && shadow
                    .seen
                    .is_some_and(|(seen, _)| stamp(&seen) == stamp(&frame.stamps))
        };
        let materials_kept = kept(|s| s.item_materials);
        let lists_kept = kept(|s| s.light_lists);
        if grown_instances {
            shadow.instance_known.fill(false);
        }
        // Which material each slot was packed from says its numbers stand only under the
        // store it was packed under: after an edit to the store, a slot empty at the time
        // (its entity gone) keeps the old numbers, and the next entity given that slot with
        // that material must have them packed again.
        if shadow
            .seen
            .is_some_and(|(_, materials)| materials != assets.materials.stamp())
        {
            shadow.material_of.fill(None);
        }
        if grown_lists || stride != shadow.stride {
            shadow.list_known.fill(false);
            shadow.stride = stride;
        }
        shadow.seen = seen;
        shadow.instances.resize(slots, GpuInstance::default());
        shadow.instance_known.resize(slots, false);
        shadow.material_of.resize(slots, None);
        shadow.placements.resize(slots, GpuPlacement::default());
        shadow.list_known.resize(slots, false);
        shadow.lists.resize(slots * stride as usize, 0);

        // Compare every visible item's slot with what the GPU holds.
        let words = stride as usize;
        shadow.dirty_instances.clear();
        shadow.dirty_lists.clear();
        shadow.list.resize(words, 0);
        for (p, item) in frame.items.iter().enumerate() {
            if let Some(since) = since
                && frame.item_stamps[p] <= since
            {
                continue;
            }
            if item.lights.len() >= words {
                // The count and the indices do not fit: compare again with a wider stride
                // (the slots compared so far are written then).
                for &s in &shadow.dirty_instances {
                    shadow.instance_known[s as usize] = false;
                }
                for &s in &shadow.dirty_lists {
                    shadow.list_known[s as usize] = false;
                }
                shadow.seen = None;
                return Err(Outgrown);
            }
            let slot = item.slot as usize;
            let at = &mut shadow.placements[slot];
            if write_if_changed(at, placement(item, frame.render_origin, at)) {
                shadow.moved.push(item.slot);
            }
            if materials_kept && lists_kept {
                continue;
            }
            // Under the same material store (`since`), the same material and cutoff pack
            // the same numbers: a moved entity skips them.
            let material = (item.material, item.alpha_cutoff.to_bits());
            let numbers_stand = materials_kept
                || (since.is_some()
                    && shadow.instance_known[slot]
                    && shadow.material_of[slot] == Some(material));
            if !numbers_stand {
                let Some(m) = assets.materials.get(item.material) else {
                    continue;
                };
                let instance = gpu_instance(m, item.alpha_cutoff);
                shadow.material_of[slot] = Some(material);
                if !shadow.instance_known[slot] || shadow.instances[slot] != instance {
                    shadow.instances[slot] = instance;
                    shadow.instance_known[slot] = true;
                    shadow.dirty_instances.push(item.slot);
                }
            }
            if lists_kept {
                continue;
            }
            pack_list(frame, item, stride, &mut shadow.list);
            let at = slot * words..(slot + 1) * words;
            // A few words: compared in line (a slice comparison calls memcmp).
            let differs = shadow.lists[at.clone()]
                .iter()
                .zip(&shadow.list)
                .any(|(a, b)| a != b);
            if !shadow.list_known[slot] || differs {
                shadow.lists[at].copy_from_slice(&shadow.list);
                shadow.list_known[slot] = true;
                shadow.dirty_lists.push(item.slot);
            }
        }
        shadow.dirty_instances.sort_unstable();
        shadow.dirty_lists.sort_unstable();

        // One write per run of neighbouring slots, straight from the shadow copies.
        let mut bytes = InstanceBytes::default();
        let queue = &ctx.queue;
        runs(&shadow.dirty_instances, |first, n| {
            let data = &shadow.instances[first as usize..(first + n) as usize];
            let b: &[u8] = bytemuck::cast_slice(data);
            queue.write_buffer(&self.instances.buffer, first as u64 * INSTANCE_SIZE, b);
            bytes.instances += b.len() as u64;
        });
        runs(&shadow.dirty_lists, |first, n| {
            let (a, b) = (first as usize * words, (first + n) as usize * words);
            let data: &[u8] = bytemuck::cast_slice(&shadow.lists[a..b]);
            queue.write_buffer(&self.light_lists.buffer, a as u64 * 4, data);
            bytes.light_lists += data.len() as u64;
        });
        Ok(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::{GpuInstance, runs};

    #[test]
    fn the_instance_is_80_bytes_as_the_wgsl_struct() {
        assert_eq!(std::mem::size_of::<GpuInstance>(), 80);
        let key = crate::pipeline::PipelineKey::new(
            &eyelet_scene::DrawFeatures {
                pass: eyelet_scene::DrawPass::Opaque,
                model: eyelet_scene::ShadingModel::Lambert,
                textured: false,
                vertex_colors: false,
                double_sided: false,
                mirrored: false,
                ..eyelet_scene::DrawFeatures::default()
            },
            false,
            1,
            wgpu::TextureFormat::Rgba8UnormSrgb,
        );
        let module = naga::front::wgsl::parse_str(&crate::pipeline::shader_source(&key))
            .expect("the shader parses");
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("the types lay out");
        let (handle, _) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some("Instance"))
            .expect("mesh.wgsl declares Instance");
        assert_eq!(layouter[handle].size, 80, "WGSL Instance size");
    }

    #[test]
    fn neighbouring_slots_are_written_in_one_run() {
        let mut got = Vec::new();
        runs(&[0, 1, 2, 5, 7, 8], |first, n| got.push((first, n)));
        assert_eq!(got, [(0, 3), (5, 1), (7, 2)]);
        got.clear();
        runs(&[], |first, n| got.push((first, n)));
        assert!(got.is_empty());
    }
}
