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

use super::SceneBuffers;
use crate::GpuContext;
use crate::lights::{list_stride, pack_list};
use crate::pipeline::Layouts;

/// One instance as `shaders/mesh.wgsl` reads it (std430), 144 bytes: the placement and the
/// material numbers. There is no normal matrix: the vertex stage builds it from the
/// placement's columns (their cofactors, see [`normal_scale`]), which saves 48 of the 176
/// bytes it took. (The three rows of the 3 × 4 affine part would save 16 more, but lavapipe's
/// forced multiview then drops a triangle in the right eye of `inside_view`: the rounding
/// of `dot(row, p)` differs from `mat4 × p`'s and the driver's multiview clipping bug,
/// `Capabilities::multiview_broken`, shows; `mat4 × p` is what the engine always computed.)
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuInstance {
    pub origin_from_local: [[f32; 4]; 4],
    pub base_color: [f32; 4],
    pub ka_ns: [f32; 4],
    pub ks_cutoff: [f32; 4],
    /// Emitted radiance; w: [`normal_scale`].
    pub emissive_normal_scale: [f32; 4],
    /// x: the normal map's scale; y: the occlusion strength; zw unused.
    pub maps: [f32; 4],
}

/// What the vertex stage scales the linear part by before taking its cofactors, signed:
/// the cofactor matrix of `k·M` is `k²·det(M)·M⁻ᵀ`, so with `k = 1 / (the longest column)`
/// it is the normal matrix `M⁻ᵀ` times a positive factor for every representable scale
/// (unscaled, the cofactors of a 1e20 scale would overflow f32; products of the scaled
/// columns stay normal f32 while the shortest column is within ~1e18 of the longest), and
/// the sign of `det(M)` (taken from the f64 normal matrix) turns it the right way for a
/// mirroring placement. 0 where the placement is singular (the f64 normal matrix is zero):
/// a zero normal, as before.
fn normal_scale(normal_from_local: &glam::DMat3, origin_from_local: glam::Mat4) -> f32 {
    let det = normal_from_local.determinant();
    // One square root, of the longest squared length: the root is monotonic and correctly
    // rounded, so this is the longest of the three lengths, bit for bit.
    let m = origin_from_local;
    let longest = [m.x_axis, m.y_axis, m.z_axis]
        .iter()
        .map(|c| c.truncate().as_dvec3().length_squared())
        .fold(0.0, f64::max)
        .sqrt();
    if !(det != 0.0 && det.is_finite() && longest > 0.0 && longest.is_finite()) {
        return 0.0;
    }
    (det.signum() / longest) as f32
}

/// The bytes one instance slot takes in the instance buffer (placement and material
/// numbers): what moving one entity uploads.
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
        if self.shadow.seen == seen {
            return InstanceBytes::default();
        }
        // The light-list stride never shrinks. When only stamped items may have changed,
        // the others' lists fit the stride they were written with, so it is kept without a
        // pass over every item; a stamped item whose list outgrows it restarts the frame's
        // comparison with the stride of all items.
        let only_stamped = matches!(self.shadow.seen, Some((stamps, materials))
            if materials == assets.materials.stamp()
                && stamps.base == frame.stamps.base
                && stamps.lights == frame.stamps.lights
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
            let Some(m) = assets.materials.get(item.material) else {
                continue;
            };
            let origin_from_local = item.origin_from_local(frame.render_origin);
            let instance = GpuInstance {
                origin_from_local: origin_from_local.to_cols_array_2d(),
                base_color: m.base_color.to_array(),
                ka_ns: m.ka.extend(m.ns).to_array(),
                ks_cutoff: m.ks.extend(item.alpha_cutoff).to_array(),
                emissive_normal_scale: m
                    .emissive
                    .extend(normal_scale(&item.normal_from_local, origin_from_local))
                    .to_array(),
                maps: [m.normal_scale, m.occlusion_strength, 0.0, 0.0],
            };
            if !shadow.instance_known[slot] || shadow.instances[slot] != instance {
                shadow.instances[slot] = instance;
                shadow.instance_known[slot] = true;
                shadow.dirty_instances.push(item.slot);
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
    use super::{GpuInstance, normal_scale, runs};
    use glam::{DAffine3, DMat3, DQuat, DVec3, Vec3};

    #[test]
    fn the_instance_is_144_bytes_as_the_wgsl_struct() {
        assert_eq!(std::mem::size_of::<GpuInstance>(), 144);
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
        assert_eq!(layouter[handle].size, 144, "WGSL Instance size");
    }

    /// The vertex stage's normal matrix (`normal_from_local` in shaders/mesh.wgsl), written
    /// out here in f32 as the shader evaluates it.
    fn cofactor_normal(m: glam::Mat4, k: f32, n: Vec3) -> Vec3 {
        let s = k.abs();
        let (a, b, c) = (
            m.x_axis.truncate() * s,
            m.y_axis.truncate() * s,
            m.z_axis.truncate() * s,
        );
        (b.cross(c) * n.x + c.cross(a) * n.y + a.cross(b) * n.z)
            * k.signum()
            * (k != 0.0) as u8 as f32
    }

    #[test]
    fn cofactors_scaled_by_the_normal_scale_give_the_normal_matrix_direction_for_any_scale() {
        let rotation = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 0.7);
        let n = Vec3::new(0.2, -0.5, 0.84).normalize();
        for scale in [
            DVec3::ONE,
            DVec3::new(3.0, 0.2, 1.5),
            DVec3::new(-1.0, 2.0, 0.5),
            DVec3::splat(1e20),
            DVec3::splat(1e-15),
            DVec3::new(1e6, 1e-3, -7.0),
        ] {
            let affine = DAffine3::from_scale_rotation_translation(scale, rotation, DVec3::X);
            let normal: DMat3 = affine.matrix3.inverse().transpose();
            let m = glam::DMat4::from(affine).as_mat4();
            let got = cofactor_normal(m, normal_scale(&normal, m), n)
                .as_dvec3()
                .normalize();
            let want = (normal * n.as_dvec3()).normalize();
            assert!(
                got.dot(want) > 1.0 - 1e-6,
                "scale {scale}: the cofactor normal {got} is not the normal matrix's {want}"
            );
        }
        let singular = normal_scale(
            &DMat3::ZERO,
            glam::Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0)),
        );
        assert_eq!(singular, 0.0, "a singular placement's normal scale");
        assert_eq!(
            cofactor_normal(glam::Mat4::IDENTITY, singular, n),
            Vec3::ZERO
        );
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
