//! Per-instance data, light lists and the draw order, each written in proportion to what
//! changed.
//!
//! Every drawn entity owns a stable slot ([`DrawItem::slot`]) in the instance buffer and in
//! the light-list buffer. The renderer keeps a copy of what each slot holds on the GPU; when
//! the frame's items, lights or materials changed, it packs the visible items and writes only
//! the slots whose bytes differ, one `write_buffer` per run of neighbouring slots. So a moved
//! entity writes its own slot, a material edit the slots that use it, a light edit the light
//! array and the lists that changed, and culling none of them: only the draw-order list.
//!
//! [`DrawItem::slot`]: eyelet_scene::DrawItem::slot

use bytemuck::{Pod, Zeroable};
use eyelet_scene::{GatheredFrame, SceneAssets};

use super::{SceneBuffers, cols3, cols4};
use crate::GpuContext;
use crate::lights::{list_stride, pack_list};
use crate::pipeline::Layouts;

/// One instance as `shaders/mesh.wgsl` reads it (std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuInstance {
    pub origin_from_local: [[f32; 4]; 4],
    pub normal_from_local: [[f32; 4]; 3],
    pub base_color: [f32; 4],
    pub ka_ns: [f32; 4],
    pub ks_cutoff: [f32; 4],
    pub emissive: [f32; 4],
}

/// The bytes one instance slot takes in the instance buffer (placement, normal matrix and
/// material numbers): what moving one entity uploads.
pub const INSTANCE_SIZE: u64 = std::mem::size_of::<GpuInstance>() as u64;

/// Bytes written by [`SceneBuffers::upload_instances`], by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct InstanceBytes {
    /// Instance slots (placement and material numbers).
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
        if self.shadow.seen == seen {
            return InstanceBytes::default();
        }
        let slots = frame.slots as usize;
        let stride = list_stride(frame).max(self.shadow.stride);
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
        // forgotten, the material numbers changed, or the frame is another base's.
        let since = match shadow.seen {
            Some((stamps, materials))
                if !(grown_instances || grown_lists)
                    && stride == shadow.stride
                    && materials == assets.materials.stamp()
                    && stamps.base == frame.stamps.base
                    && stamps.lights == frame.stamps.lights
                    && frame.item_stamps.len() == frame.items.len() =>
            {
                Some(stamps.items)
            }
            _ => None,
        };
        if grown_instances {
            shadow.instance_known.fill(false);
        }
        if grown_lists || stride != shadow.stride {
            shadow.list_known.fill(false);
            shadow.stride = stride;
        }
        shadow.seen = seen;
        shadow.instances.resize(slots, GpuInstance::default());
        shadow.instance_known.resize(slots, false);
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
            let slot = item.slot as usize;
            let Some(m) = assets.materials.get(item.material) else {
                continue;
            };
            let instance = GpuInstance {
                origin_from_local: cols4(item.origin_from_local(frame.render_origin)),
                normal_from_local: cols3(item.normal_from_local_f32()),
                base_color: m.base_color.to_array(),
                ka_ns: m.ka.extend(m.ns).to_array(),
                ks_cutoff: m.ks.extend(item.alpha_cutoff).to_array(),
                emissive: m.emissive.extend(0.0).to_array(),
            };
            if !shadow.instance_known[slot] || shadow.instances[slot] != instance {
                shadow.instances[slot] = instance;
                shadow.instance_known[slot] = true;
                shadow.dirty_instances.push(item.slot);
            }
            pack_list(frame, item, stride, &mut shadow.list);
            let at = slot * words..(slot + 1) * words;
            if !shadow.list_known[slot] || shadow.lists[at.clone()] != shadow.list[..] {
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
        bytes
    }

    /// Writes the draw-order list (instance slots, draw by draw) if it differs from the last
    /// one; returns the bytes written.
    pub fn upload_order(&mut self, ctx: &GpuContext, layouts: &Layouts, order: &[u32]) -> u64 {
        if order == self.last_order.as_slice() {
            return 0;
        }
        let bytes: &[u8] = bytemuck::cast_slice(order);
        if self
            .order
            .reserve(&ctx.device, bytes.len() as u64, &mut self.tally)
        {
            self.rebind(ctx, layouts);
        }
        if !bytes.is_empty() {
            ctx.queue.write_buffer(&self.order.buffer, 0, bytes);
        }
        self.last_order.clear();
        self.last_order.extend_from_slice(order);
        bytes.len() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::runs;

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
