//! Per-instance data and the draw order: the instance buffer written when an item, a
//! material, a transform or a light list changed; the order list when the order changed.

use bytemuck::{Pod, Zeroable};
use eyelet_scene::{GatheredFrame, SceneAssets};

use super::{SceneBuffers, cols3, cols4};
use crate::GpuContext;
use crate::lights::light_mask;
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
    pub light_mask: [u32; 4],
}

/// The size of one instance in the storage buffer.
pub(crate) const INSTANCE_SIZE: u64 = std::mem::size_of::<GpuInstance>() as u64;

impl SceneBuffers {
    /// Writes the instance buffer if an item, material, transform or light list changed
    /// (or the item count differs from the last upload); returns the bytes written.
    pub fn upload_instances(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        frame: &GatheredFrame,
        assets: &SceneAssets,
    ) -> u64 {
        let materials = assets.materials.stamp();
        // Stamps, not the per-frame flags: a frame gathered but not rendered keeps its changes.
        let stale = self.frame_stamps != Some(frame.stamps)
            || self.material_stamp != Some(materials)
            || self.instance_count != frame.items.len();
        if !stale {
            return 0;
        }
        self.frame_stamps = Some(frame.stamps);
        self.material_stamp = Some(materials);
        self.instance_count = frame.items.len();
        let data: Vec<GpuInstance> = frame
            .items
            .iter()
            .map(|item| {
                let Some(m) = assets.materials.get(item.material) else {
                    return GpuInstance::default();
                };
                GpuInstance {
                    origin_from_local: cols4(item.origin_from_local),
                    normal_from_local: cols3(item.normal_from_local_f32),
                    base_color: m.base_color.to_array(),
                    ka_ns: m.ka.extend(m.ns).to_array(),
                    ks_cutoff: m.ks.extend(item.alpha_cutoff).to_array(),
                    emissive: m.emissive.extend(0.0).to_array(),
                    light_mask: light_mask(frame, item),
                }
            })
            .collect();
        let bytes: &[u8] = bytemuck::cast_slice(&data);
        if self
            .instances
            .reserve(&ctx.device, bytes.len() as u64, &mut self.tally)
        {
            self.rebind(ctx, layouts);
        }
        if !bytes.is_empty() {
            ctx.queue.write_buffer(&self.instances.buffer, 0, bytes);
        }
        bytes.len() as u64
    }

    /// Writes the draw-order list if it differs from the last one; returns the bytes written.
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
