//! The material numbers of the draws whose instances all share one material: one entry per
//! such draw ([`Batch::material_entry`]) in a uniform buffer, bound at the draw's dynamic
//! offset, so the shaders read them once for the draw instead of from each instance's slot
//! (`PipelineKey::shared_material`), with the material's `emissive + kA·La` under the
//! frame's ambient term. Written only when the plan's choice of shared draws, the material
//! store or the frame's lights stamp (the ambient term) changed, and then only the entries
//! whose numbers differ.

use bytemuck::{Pod, Zeroable};
use eyelet_scene::{GatheredFrame, SceneAssets};
use glam::Vec3;

use super::SceneBuffers;
use super::instances::{GpuInstance, gpu_instance};
use crate::GpuContext;
use crate::batch::Batch;
use crate::pipeline::Layouts;

/// One shared-material draw's entry as `DrawMaterial` in the generated shader reads it
/// (`pipeline::source`), 96 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuDrawMaterial {
    pub material: GpuInstance,
    /// `emissive + kA·La` (f32, the product first: what the fragment stage computes per
    /// pixel where kA and the emissive colour are not scaled there); w unused.
    pub ambient_emissive: [f32; 4],
}

/// The bytes the shaders read of one draw-material entry.
pub const DRAW_MATERIAL_SIZE: u64 = std::mem::size_of::<GpuDrawMaterial>() as u64;

/// The entry of a draw of `material` under the ambient term `ambient` (linear, f32, as the
/// lights' uniform block holds it).
pub(crate) fn gpu_draw_material(material: GpuInstance, ambient: Vec3) -> GpuDrawMaterial {
    let ka = Vec3::from_slice(&material.ka_ns[..3]);
    let emissive = Vec3::from_slice(&material.emissive[..3]);
    // Component by component, as the shader's `s.emissive + s.ka * La`.
    let product = ka * ambient;
    GpuDrawMaterial {
        material,
        ambient_emissive: (emissive + product).extend(0.0).to_array(),
    }
}

/// What the draw-material buffer holds.
#[derive(Default)]
pub(crate) struct Written {
    /// The plan's shared stamp, the material store's stamp and the frame's lights stamp
    /// (new when the ambient term changed, as the lights' upload reads it) the entries were
    /// written for.
    seen: Option<(u64, u64, u64)>,
    /// The buffer's contents as last written, `stride` bytes per entry; `known[e]`: entry
    /// `e` holds what `bytes` says.
    bytes: Vec<u8>,
    known: Vec<bool>,
}

impl SceneBuffers {
    /// Writes the entries of `batches`' shared-material draws whose numbers changed since
    /// the plan's `shared_stamp`, the material store and `frame`'s lights stamp (its ambient
    /// term) were last seen; returns the bytes written.
    pub fn upload_draw_materials(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        (batches, shared_stamp): (&[Batch], u64),
        assets: &SceneAssets,
        frame: &GatheredFrame,
    ) -> u64 {
        let seen = Some((shared_stamp, assets.materials.stamp(), frame.stamps.lights));
        if self.materials.seen == seen {
            return 0;
        }
        self.materials.seen = seen;
        // As the lights' uniform block holds it.
        let ambient = frame.ambient.as_vec3();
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
            let entry = gpu_draw_material(gpu_instance(m, f32::from_bits(cutoff)), ambient);
            let e = e as usize;
            let at = e * stride..e * stride + DRAW_MATERIAL_SIZE as usize;
            let new = bytemuck::bytes_of(&entry);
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

#[cfg(test)]
mod tests {
    use super::{DRAW_MATERIAL_SIZE, gpu_draw_material};
    use crate::upload::instances::gpu_instance;
    use eyelet_scene::{Material, ShadingModel};
    use glam::Vec3;

    #[test]
    fn the_entry_holds_emissive_plus_ka_times_the_ambient_in_f32() {
        let mut m = Material::new(ShadingModel::Lambert, Vec3::new(0.5, 0.45, 0.4));
        m.ka = Vec3::new(0.3, 0.7, 0.1);
        m.emissive = Vec3::new(0.2, 0.0, 1e-8);
        let ambient = Vec3::new(0.1, 0.35, 3.0);
        let entry = gpu_draw_material(gpu_instance(&m, 0.0), ambient);
        let expected = [
            0.2f32 + 0.3f32 * 0.1f32,
            0.0f32 + 0.7f32 * 0.35f32,
            1e-8f32 + 0.1f32 * 3.0f32,
        ];
        for (i, e) in expected.iter().enumerate() {
            assert_eq!(
                entry.ambient_emissive[i].to_bits(),
                e.to_bits(),
                "component {i}: expected {e} (the product first, then the sum), got {}",
                entry.ambient_emissive[i]
            );
        }
        assert_eq!(entry.ambient_emissive[3], 0.0);
        assert_eq!(
            entry.material,
            gpu_instance(&m, 0.0),
            "the material's numbers unchanged"
        );
        assert_eq!(
            DRAW_MATERIAL_SIZE, 96,
            "the shader's DrawMaterial: Instance and a vec4"
        );
    }
}
