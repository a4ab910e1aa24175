//! The material numbers of the draws whose instances all share one material: one entry per
//! such draw ([`Batch::material_entry`]) in a uniform buffer, bound at the draw's dynamic
//! offset, so the shaders read them once for the draw instead of from each instance's slot
//! (`PipelineKey::shared_material`). Written only when the plan's choice of shared draws
//! or the material store changed, and then only the entries whose numbers differ.

use eyelet_scene::SceneAssets;

use super::SceneBuffers;
use super::instances::{GpuInstance, gpu_instance};
use crate::GpuContext;
use crate::batch::Batch;
use crate::pipeline::Layouts;

/// What the draw-material buffer holds.
#[derive(Default)]
pub(crate) struct Written {
    /// The plan's shared stamp and the material store's stamp the entries were written for.
    seen: Option<(u64, u64)>,
    /// The buffer's contents as last written, `stride` bytes per entry; `known[e]`: entry
    /// `e` holds what `bytes` says.
    bytes: Vec<u8>,
    known: Vec<bool>,
}

impl SceneBuffers {
    /// Writes the entries of `batches`' shared-material draws whose numbers changed since
    /// the plan's `shared_stamp` and the material store were last seen; returns the bytes
    /// written.
    pub fn upload_draw_materials(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        (batches, shared_stamp): (&[Batch], u64),
        assets: &SceneAssets,
    ) -> u64 {
        let seen = Some((shared_stamp, assets.materials.stamp()));
        if self.materials.seen == seen {
            return 0;
        }
        self.materials.seen = seen;
        let stride = self.material_stride as usize;
        let entries = batches
            .iter()
            .filter_map(|b| b.material_entry)
            .map(|(_, e)| e as usize + 1)
            .max()
            .unwrap_or(0);
        let need = (entries * stride) as u64;
        if self
            .draw_materials
            .reserve(&ctx.device, need, &mut self.tally)
        {
            // A new buffer holds nothing yet.
            self.materials.known.clear();
            self.rebind(ctx, layouts);
        }
        let w = &mut self.materials;
        w.bytes.resize(entries * stride, 0);
        w.known.resize(entries, false);
        let mut dirty: Option<(usize, usize)> = None;
        for b in batches {
            let Some(((material, cutoff), e)) = b.material_entry else {
                continue;
            };
            let Some(m) = assets.materials.get(material) else {
                continue;
            };
            let instance: GpuInstance = gpu_instance(m, f32::from_bits(cutoff));
            let e = e as usize;
            let at = e * stride..e * stride + std::mem::size_of::<GpuInstance>();
            let new = bytemuck::bytes_of(&instance);
            if w.known[e] && w.bytes[at.clone()] == *new {
                continue;
            }
            w.bytes[at].copy_from_slice(new);
            w.known[e] = true;
            dirty = Some(dirty.map_or((e, e), |(lo, hi)| (lo.min(e), hi.max(e))));
        }
        // One write from the first changed entry to the last (a few draws' worth).
        let Some((lo, hi)) = dirty else {
            return 0;
        };
        let range = lo * stride..(hi + 1) * stride;
        let n = range.len() as u64;
        ctx.queue.write_buffer(
            &self.draw_materials.buffer,
            range.start as u64,
            &w.bytes[range],
        );
        n
    }
}
