//! Placements in draw order: the instance-rate vertex buffer the vertex stage fetches.
//!
//! Position `p` of the buffer holds the placement of the item drawn `p`-th in the frame's
//! [`DrawOrder`](eyelet_scene::DrawOrder) (a batch draws instances `first..first + count`),
//! so the vertex stage reads it as the bare-wgpu floor does, with no storage read through an
//! order list. What a frame writes is in proportion to what changed:
//!
//! - a moved entity: its placement at its draw position (found from its slot), 56 bytes;
//! - a changed draw order: the positions whose slot changed (from each slot's placement as
//!   last computed, kept on the CPU by slot, so no item is read again);
//! - nothing changed: nothing, and no pass over the positions.

use bytemuck::{Pod, Zeroable};
use eyelet_scene::DrawItem;
use glam::{DMat3, DVec3};

use super::SceneBuffers;
use crate::GpuContext;

/// One draw position as `Placement` in `shaders/mesh.wgsl` reads it (instance-rate vertex
/// attributes at locations 5–9), 56 bytes: the linear part's columns (local to
/// render-origin-relative space, f32) with the signed normal scale `k` (see
/// [`normal_scale`]) in `x_k`'s w, the translation, and the instance slot.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuPlacement {
    pub x_k: [f32; 4],
    pub y: [f32; 3],
    pub z: [f32; 3],
    pub t: [f32; 3],
    pub slot: u32,
}

/// The bytes one draw position takes in the placement buffer: what moving one entity
/// uploads.
pub const PLACEMENT_SIZE: u64 = std::mem::size_of::<GpuPlacement>() as u64;

/// What the vertex stage scales the linear part by before taking its cofactors, signed:
/// the cofactor matrix of `k·M` is `k²·det(M)·M⁻ᵀ`, so with `k = 1 / (the longest column)`
/// it is the normal matrix `M⁻ᵀ` times a positive factor for every representable scale
/// (unscaled, the cofactors of a 1e20 scale would overflow f32; products of the scaled
/// columns stay normal f32 while the shortest column is within ~1e18 of the longest), and
/// the sign of `det(M)` (of the f64 linear part) turns it the right way for a mirroring
/// placement. 0 where the placement is singular (a zero or non-finite determinant, where the
/// f64 normal matrix is zero): a zero normal.
#[must_use]
pub(crate) fn normal_scale(linear: &DMat3, columns: [[f32; 3]; 3]) -> f32 {
    let Some(sign) = determinant_sign(linear) else {
        return 0.0;
    };
    // One square root, of the longest squared length: the root is monotonic and correctly
    // rounded, so this is the longest of the three lengths, bit for bit.
    let longest = columns
        .iter()
        .map(|c| glam::Vec3::from_array(*c).as_dvec3().length_squared())
        .fold(0.0, f64::max)
        .sqrt();
    if !(longest > 0.0 && longest.is_finite()) {
        return 0.0;
    }
    (sign / longest) as f32
}

/// The sign (±1) of the linear part's determinant; `None` where it is zero or not finite
/// (a singular placement, whose normal scale is 0).
fn determinant_sign(linear: &DMat3) -> Option<f64> {
    let det = linear.determinant();
    (det != 0.0 && det.is_finite()).then(|| det.signum())
}

/// `item`'s placement relative to `origin`: [`DrawItem::origin_from_local`]'s columns (the
/// translation made relative in f64, then every number cast to f32) and the normal scale.
/// `previous` is the slot's last placement: where its columns are these bit for bit and
/// its nonzero scale has the sign of this determinant, [`normal_scale`] would give its
/// scale again (the longest column is the same), so the square root and the division are
/// skipped (a moved entity that only translated).
#[must_use]
#[inline]
pub(crate) fn placement(item: &DrawItem, origin: DVec3, previous: &GpuPlacement) -> GpuPlacement {
    let a = &item.world_from_local;
    // Each number cast on its own, as `DrawItem::origin_from_local` casts its matrix.
    let column = |v: DVec3| v.as_vec3().to_array();
    let linear = &a.matrix3;
    let (x, y, z) = (
        column(linear.x_axis),
        column(linear.y_axis),
        column(linear.z_axis),
    );
    let was = previous.x_k[3];
    let previous_x = [previous.x_k[0], previous.x_k[1], previous.x_k[2]];
    let same_columns = same_bits(&[previous_x, previous.y, previous.z], &[x, y, z]);
    let kept = (same_columns && was != 0.0)
        .then(|| determinant_sign(linear))
        .flatten()
        .is_some_and(|sign| sign == f64::from(was.signum()));
    let k = if kept {
        was
    } else {
        normal_scale(linear, [x, y, z])
    };
    GpuPlacement {
        x_k: [x[0], x[1], x[2], k],
        y,
        z,
        t: column(a.translation - origin),
        slot: item.slot,
    }
}

/// Whether two sets of columns hold the same bits (so the normal scale computed from one
/// holds for the other). The float `==` on arrays that was here compared element by element
/// through branches, and was 33 of the 211 instructions `upload_instances` spent per moved
/// entity (callgrind, 10k moving cubes).
#[inline]
fn same_bits(a: &[[f32; 3]; 3], b: &[[f32; 3]; 3]) -> bool {
    same_words(bytemuck::cast_slice(a), bytemuck::cast_slice(b))
}

/// Whether two word slices of one length are equal, compared without short-circuits (a
/// slice comparison would call `memcmp`, and `&&` would branch per word).
#[inline]
fn same_words(a: &[u32], b: &[u32]) -> bool {
    let mut same = a.len() == b.len();
    for (x, y) in a.iter().zip(b) {
        same &= x == y;
    }
    same
}

/// Writes `new` over `at` where they differ bit for bit (a NaN the GPU holds is not
/// written again; a zero of the other sign is); returns whether they differed.
#[inline]
pub(crate) fn write_if_changed(at: &mut GpuPlacement, new: GpuPlacement) -> bool {
    let same = same_words(
        bytemuck::cast_slice(std::slice::from_ref(at)),
        bytemuck::cast_slice(std::slice::from_ref(&new)),
    );
    if !same {
        *at = new;
    }
    !same
}

/// Bytes written by [`SceneBuffers::upload_placements`], by cause.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct PlacementBytes {
    /// Positions whose slot kept its place but moved.
    pub moved: u64,
    /// Positions whose slot changed (the draw order changed).
    pub order: u64,
}

/// What the GPU holds at each draw position, and the scratch that finds what to write.
#[derive(Default)]
pub(crate) struct PositionShadow {
    /// The slot drawn at each position, as last written (empty: nothing known); what the
    /// position holds is that slot's placement, so no copy by position is kept.
    order: Vec<u32>,
    /// Each slot's position in `order` (`u32::MAX`: not drawn).
    position_of: Vec<u32>,
    /// One bit per position to write this frame.
    dirty: Vec<u64>,
}

impl PositionShadow {
    /// Forgets what the GPU holds, so every position is written next time.
    pub fn forget(&mut self) {
        self.order.clear();
        self.position_of.fill(u32::MAX);
    }
}

impl SceneBuffers {
    /// Writes the placements at the draw positions of `order` (instance slots, draw by
    /// draw) whose slot changed (`rebuilt`: the order may have changed) or whose slot's
    /// placement changed this frame (the moved slots [`upload_instances`] found); returns the
    /// bytes written.
    ///
    /// [`upload_instances`]: SceneBuffers::upload_instances
    pub fn upload_placements(
        &mut self,
        ctx: &GpuContext,
        order: &[u32],
        rebuilt: bool,
    ) -> PlacementBytes {
        let mut bytes = PlacementBytes::default();
        let moved = &self.shadow.moved;
        if !rebuilt && moved.is_empty() {
            return bytes;
        }
        let n = order.len();
        let at = &mut self.positions;
        if self
            .placements
            .reserve(&ctx.device, n as u64 * PLACEMENT_SIZE, &mut self.tally)
        {
            // A new buffer holds nothing.
            at.forget();
        }
        let slots = &self.shadow.placements;
        // (A replaced buffer, or a forgotten one, has an empty order: every position differs.)
        let reordered = (rebuilt || at.order.len() != n) && order != at.order.as_slice();
        at.dirty.clear();
        at.dirty.resize(n.div_ceil(64), 0);
        let set = |dirty: &mut [u64], p: usize| {
            let (w, b) = (p / 64, 1u64 << (p % 64));
            let new = dirty[w] & b == 0;
            dirty[w] |= b;
            new
        };
        if reordered {
            // The positions whose slot changed, found 64 at a time (a chunk compare is a
            // memcmp): their old slots leave, then (once all have left, as a slot may only
            // have changed places) the new ones arrive.
            let old_len = at.order.len();
            for (c, new) in order.chunks(64).enumerate() {
                let from = c * 64;
                let old = &at.order[from.min(old_len)..(from + new.len()).min(old_len)];
                if old == new {
                    continue;
                }
                for (i, &slot) in new.iter().enumerate() {
                    let was = old.get(i).copied();
                    if was != Some(slot) {
                        if let Some(was) = was {
                            at.position_of[was as usize] = u32::MAX;
                        }
                        set(&mut at.dirty, from + i);
                        bytes.order += PLACEMENT_SIZE;
                    }
                }
            }
            for &was in at.order.get(n..).unwrap_or_default() {
                at.position_of[was as usize] = u32::MAX;
            }
            at.order.resize(n, 0);
            if at.position_of.len() < slots.len() {
                at.position_of.resize(slots.len(), u32::MAX);
            }
            for (w, &word) in at.dirty.iter().enumerate() {
                let mut bits = word;
                while bits != 0 {
                    let p = w * 64 + bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    at.order[p] = order[p];
                    at.position_of[order[p] as usize] = p as u32;
                }
            }
        }
        for &slot in moved {
            if let Some(&p) = at.position_of.get(slot as usize)
                && p != u32::MAX
                && set(&mut at.dirty, p as usize)
            {
                bytes.moved += PLACEMENT_SIZE;
            }
        }
        // One write per run of neighbouring positions, each slot's placement copied
        // straight into wgpu's staging memory (no copy by position kept here).
        let queue = &ctx.queue;
        let buffer = &self.placements.buffer;
        let write = |(first, end): (usize, usize)| {
            let size = (end - first) as u64 * PLACEMENT_SIZE;
            let Some(size) = wgpu::BufferSize::new(size) else {
                return;
            };
            let Some(mut view) =
                queue.write_buffer_with(buffer, first as u64 * PLACEMENT_SIZE, size)
            else {
                return;
            };
            // Gathered by slot 64 at a time on the stack, then one copy each.
            let mut chunk = [GpuPlacement::default(); 64];
            let mut at_byte = 0;
            for drawn in at.order[first..end].chunks(64) {
                for (to, &slot) in chunk.iter_mut().zip(drawn) {
                    *to = slots[slot as usize];
                }
                let data: &[u8] = bytemuck::cast_slice(&chunk[..drawn.len()]);
                view.slice(at_byte..at_byte + data.len())
                    .copy_from_slice(data);
                at_byte += data.len();
            }
        };
        let mut run: Option<(usize, usize)> = None;
        for (w, &word) in at.dirty.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let p = w * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                run = match run {
                    Some((first, end)) if end == p => Some((first, p + 1)),
                    Some(r) => {
                        write(r);
                        Some((p, p + 1))
                    }
                    None => Some((p, p + 1)),
                };
            }
        }
        if let Some(r) = run {
            write(r);
        }
        bytes
    }
}

#[cfg(test)]
mod tests {
    use super::{GpuPlacement, normal_scale, placement, write_if_changed};
    use eyelet_scene::DrawItem;
    use glam::{DAffine3, DMat3, DQuat, DVec3, Vec3};

    fn item_at(world_from_local: DAffine3) -> DrawItem {
        let mut meshes = eyelet_scene::Assets::default();
        let mut materials = eyelet_scene::Assets::default();
        DrawItem {
            entity: bevy_ecs::entity::Entity::PLACEHOLDER,
            slot: 3,
            mesh: meshes.insert(eyelet_scene::Mesh::cube(1.0)).unwrap(),
            material: materials.insert(eyelet_scene::Material::default()).unwrap(),
            texture: None,
            maps: eyelet_scene::DrawMaps::default(),
            features: eyelet_scene::DrawFeatures::default(),
            alpha_cutoff: 0.0,
            world_from_local,
            view_depth: 0.0,
            lights: 0..0,
        }
    }

    #[test]
    fn a_placement_reusing_the_previous_normal_scale_equals_a_fresh_one() {
        let origin = DVec3::new(10.0, -2.0, 3.0);
        let rotation = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 0.7);
        let none = GpuPlacement::default();
        for scale in [
            DVec3::ONE,
            DVec3::new(3.0, 0.2, 1.5),
            DVec3::new(-1.0, 2.0, 0.5),
            DVec3::ZERO,
            DVec3::splat(1e-30),
        ] {
            let at = |t: DVec3| {
                item_at(DAffine3::from_scale_rotation_translation(
                    scale, rotation, t,
                ))
            };
            let fresh = placement(&at(DVec3::X), origin, &none);
            // Translated: the columns stand, the scale is reused.
            let moved = placement(&at(DVec3::Y), origin, &fresh);
            assert_eq!(
                moved,
                placement(&at(DVec3::Y), origin, &none),
                "scale {scale}"
            );
            // A previous scale of the wrong sign or zero (another slot's, a default) is
            // never reused.
            let mut flipped = fresh;
            flipped.x_k[3] = -flipped.x_k[3];
            assert_eq!(
                placement(&at(DVec3::X), origin, &flipped),
                fresh,
                "scale {scale}, flipped"
            );
            let mut zero = fresh;
            zero.x_k[3] = 0.0;
            assert_eq!(
                placement(&at(DVec3::X), origin, &zero),
                fresh,
                "scale {scale}, zero"
            );
        }
    }

    #[test]
    fn the_previous_normal_scale_is_reused_only_where_the_columns_match_bit_for_bit() {
        let item = item_at(DAffine3::from_translation(DVec3::new(1.0, 2.0, 3.0)));
        let fresh = placement(&item, DVec3::ZERO, &GpuPlacement::default());
        // A previous scale of the right sign but the wrong size shows whether it was reused.
        let mut marked = fresh;
        marked.x_k[3] = 2.0 * fresh.x_k[3];
        assert_eq!(
            placement(&item, DVec3::ZERO, &marked).x_k[3],
            marked.x_k[3],
            "the same columns, bit for bit: the previous scale stands"
        );
        // -0.0 == 0.0, but not bit for bit: the scale is computed again.
        marked.x_k[1] = -0.0;
        assert_eq!(
            placement(&item, DVec3::ZERO, &marked),
            fresh,
            "a column that differs only in a zero's sign"
        );
    }

    #[test]
    fn a_placement_holds_the_origin_relative_matrix_cast_number_by_number() {
        // Far from the origin, where casting before the subtraction would lose the metres.
        let origin = DVec3::new(1e7, -3.0e6, 42.5);
        let rotation = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 0.7);
        let item = item_at(DAffine3::from_scale_rotation_translation(
            DVec3::new(2.0, 0.5, -1.0),
            rotation,
            origin + DVec3::new(0.123_456_789, -7.0, 3.5),
        ));
        let m = item.origin_from_local(origin);
        let p = placement(&item, origin, &GpuPlacement::default());
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&p.x_k[..3]), bits(&m.x_axis.truncate().to_array()));
        assert_eq!(bits(&p.y), bits(&m.y_axis.truncate().to_array()));
        assert_eq!(bits(&p.z), bits(&m.z_axis.truncate().to_array()));
        assert_eq!(bits(&p.t), bits(&m.w_axis.truncate().to_array()));
        assert_eq!(p.slot, 3);
    }

    #[test]
    fn a_placement_is_written_when_its_bits_differ_and_only_then() {
        let a = GpuPlacement {
            x_k: [1.0, 0.0, 0.0, 1.0],
            y: [0.0, 1.0, 0.0],
            z: [0.0, 0.0, 1.0],
            t: [f32::NAN, 2.0, 3.0],
            slot: 7,
        };
        let mut at = a;
        // The same bits, a NaN among them: nothing to write.
        assert!(!write_if_changed(&mut at, a));
        // A zero of the other sign compares equal as a float, but the GPU should hold it.
        let mut negative_zero = a;
        negative_zero.x_k[1] = -0.0;
        assert!(write_if_changed(&mut at, negative_zero));
        assert_eq!(at.x_k[1].to_bits(), (-0.0f32).to_bits());
        // Another slot at the same numbers.
        let mut other_slot = negative_zero;
        other_slot.slot = 8;
        assert!(write_if_changed(&mut at, other_slot));
        assert_eq!(at.slot, 8);
    }

    #[test]
    fn the_placement_is_56_bytes_as_the_vertex_layout() {
        assert_eq!(std::mem::size_of::<GpuPlacement>(), 56);
        assert_eq!(std::mem::offset_of!(GpuPlacement, y), 16);
        assert_eq!(std::mem::offset_of!(GpuPlacement, z), 28);
        assert_eq!(std::mem::offset_of!(GpuPlacement, t), 40);
        assert_eq!(std::mem::offset_of!(GpuPlacement, slot), 52);
    }

    /// The vertex stage's normal matrix (`normal_from_local` in shaders/mesh.wgsl), written
    /// out here in f32 as the shader evaluates it.
    fn cofactor_normal(m: glam::Mat3, k: f32, n: Vec3) -> Vec3 {
        let s = k.abs();
        let (a, b, c) = (m.x_axis * s, m.y_axis * s, m.z_axis * s);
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
            let m = affine.matrix3.as_mat3();
            let got = cofactor_normal(m, normal_scale(&affine.matrix3, m.to_cols_array_2d()), n)
                .as_dvec3()
                .normalize();
            let want = (normal * n.as_dvec3()).normalize();
            assert!(
                got.dot(want) > 1.0 - 1e-6,
                "scale {scale}: the cofactor normal {got} is not the normal matrix's {want}"
            );
        }
        let singular = normal_scale(&DMat3::ZERO, glam::Mat3::ZERO.to_cols_array_2d());
        assert_eq!(singular, 0.0, "a singular placement's normal scale");
        assert_eq!(
            cofactor_normal(glam::Mat3::IDENTITY, singular, n),
            Vec3::ZERO
        );
    }
}
