//! Where lights are packed: one per-frame light array (a header with the count and the
//! light-list stride, then every gathered light, its kind as a number), read
//! by the fragment stage from a read-only storage buffer that grows with the scene; and per
//! instance slot a light list (a count, then indices into the array) in a buffer of its own.
//!
//! Beside it, a small uniform block ([`FrameLights`]) holds the ambient term and the frame's
//! first [`LightSet::MAX`](crate::LightSet::MAX) lights again: every pipeline reads the
//! ambient there, and one specialised for a light set reads its lights there, by constant
//! index. A uniform read is one load for the whole draw; on a CPU rasterizer a storage read
//! is a bounds-checked gather per lane, even at a constant index (`docs/benchmarks.md`).
//!
//! The number and kinds of lights are data: changing them builds no pipeline, except where
//! draws lit by all of the frame's lights use pipelines specialised for that light set
//! ([`LightSet`](crate::LightSet), `RendererSettings::specialise_lights`). The lists
//! are the gathered frame's ([`eyelet_scene::light_lists`]), so the reference renderer shades
//! every item with exactly the same lights.

use bytemuck::{Pod, Zeroable};
use eyelet_scene::{DrawItem, GatheredFrame};
use eyelet_shading::LightKind;
use eyelet_shading::lighting::f32::Light;

/// One light as `shaders/lighting.wgsl` reads it (four `vec4`s).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuLight {
    /// Position relative to the render origin, and the range (0: no range window).
    pub position_range: [f32; 4],
    /// The direction the light shines along (a directional light's normalized, or zero), and
    /// `cos(inner cone)`.
    pub direction_cos_inner: [f32; 4],
    /// Colour times intensity, and `cos(outer cone)`.
    pub radiance_cos_outer: [f32; 4],
    /// `LightKind::index` in `x`.
    pub kind: [u32; 4],
}

/// The header before the lights: the count and the stride of the light lists (the ambient
/// term is in [`FrameLights`], which every pipeline reads).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct LightsHeader {
    /// `x`: the number of lights; `y`: the words per instance slot in the light-list buffer.
    pub count_stride: [u32; 4],
}

/// The smallest light buffer: the header and one light, so the binding is never empty.
pub(crate) const LIGHTS_MIN_SIZE: u64 =
    (std::mem::size_of::<LightsHeader>() + std::mem::size_of::<GpuLight>()) as u64;

/// The ambient term and the frame's first lights as a uniform block (`FrameLights` in
/// `shaders/lighting.wgsl`): lights past the frame's count are zero, and no pipeline reads
/// them (a specialised one reads its set's `0..N`, all of them the frame's).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct FrameLights {
    /// Ambient `La` (linear), `w` unused.
    pub ambient: [f32; 4],
    /// Lights `0..LightSet::MAX` of the frame.
    pub first: [GpuLight; crate::LightSet::MAX],
}

/// The bytes of [`FrameLights`].
pub(crate) const FRAME_LIGHTS_SIZE: u64 = std::mem::size_of::<FrameLights>() as u64;

/// The frame's [`FrameLights`].
pub(crate) fn frame_lights(frame: &GatheredFrame) -> FrameLights {
    let mut out = FrameLights {
        ambient: frame.ambient.as_vec3().extend(0.0).to_array(),
        ..FrameLights::default()
    };
    for (to, l) in out.first.iter_mut().zip(&frame.lights) {
        *to = gpu_light(&l.origin);
    }
    out
}

/// One light in its GPU layout. A range that is infinite or not positive has no window and
/// is packed as 0, which the shader reads as "no window" like
/// [`range_attenuation`](eyelet_shading::lighting::f32::range_attenuation). A directional
/// light's direction is packed normalized (or zero), so the shader's `l` is its negation:
/// the model's `(-direction).normalize_or_zero()` exactly (negation is exact), worked
/// out once here instead of for every pixel. A spot light's direction is packed as given,
/// as the model's cone reads it.
pub(crate) fn gpu_light(l: &Light) -> GpuLight {
    let range = if l.range > 0.0 && l.range.is_finite() {
        l.range
    } else {
        0.0
    };
    let direction = match l.kind {
        LightKind::Directional => l.direction.normalize_or_zero(),
        LightKind::Point | LightKind::Spot => l.direction,
    };
    GpuLight {
        position_range: l.position.extend(range).to_array(),
        direction_cos_inner: direction.extend(l.cos_inner).to_array(),
        radiance_cos_outer: l.radiance.extend(l.cos_outer).to_array(),
        kind: [l.kind.index(), 0, 0, 0],
    }
}

/// Writes the light array's bytes for `frame` into `bytes`: the header (with the light-list
/// `stride` in words) and every light.
pub(crate) fn pack(frame: &GatheredFrame, stride: u32, bytes: &mut Vec<u8>) {
    let header = LightsHeader {
        count_stride: [frame.lights.len() as u32, stride, 0, 0],
    };
    bytes.clear();
    bytes.extend_from_slice(bytemuck::bytes_of(&header));
    for l in &frame.lights {
        bytes.extend_from_slice(bytemuck::bytes_of(&gpu_light(&l.origin)));
    }
}

/// The words per slot a light-list buffer needs for `frame`: a count and the longest list,
/// rounded up to a power of two so it rarely changes (a change relays every list).
#[must_use]
pub(crate) fn list_stride(frame: &GatheredFrame) -> u32 {
    let longest = frame
        .items
        .iter()
        .map(|i| i.lights.len())
        .max()
        .unwrap_or(0);
    (longest as u32 + 1).next_power_of_two()
}

/// `item`'s light list as the shader reads it, `stride` words: the count, the indices, and
/// zeros after them.
pub(crate) fn pack_list(frame: &GatheredFrame, item: &DrawItem, stride: u32, out: &mut [u32]) {
    debug_assert_eq!(out.len(), stride as usize);
    let list = frame.lights_of(item);
    let n = list.len().min(stride as usize - 1);
    out[0] = n as u32;
    out[1..=n].copy_from_slice(&list[..n]);
    out[n + 1..].fill(0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn infinite_range_packs_as_no_window() {
        let l = Light {
            kind: LightKind::Point,
            radiance: Vec3::ONE,
            position: Vec3::ZERO,
            direction: Vec3::NEG_Z,
            range: f32::INFINITY,
            cos_inner: 1.0,
            cos_outer: 0.5,
        };
        assert_eq!(gpu_light(&l).position_range[3], 0.0);
        assert_eq!(gpu_light(&Light { range: 4.0, ..l }).position_range[3], 4.0);
        assert_eq!(gpu_light(&l).kind[0], 1);
    }

    #[test]
    fn a_directional_lights_direction_packs_as_the_models_unit_vector_and_a_spots_as_given() {
        let sun = |direction: Vec3| Light {
            kind: LightKind::Directional,
            radiance: Vec3::ONE,
            position: Vec3::ZERO,
            direction,
            range: f32::INFINITY,
            cos_inner: 1.0,
            cos_outer: 0.5,
        };
        for d in [
            Vec3::new(0.0, 0.0, -2.0),
            Vec3::new(0.3, -0.6, -1.0),
            Vec3::new(1e-30, 0.0, 0.0),
            Vec3::ZERO,
            Vec3::new(f32::MAX, f32::MAX, 0.0),
        ] {
            let packed = Vec3::from_slice(&gpu_light(&sun(d)).direction_cos_inner);
            let model = eyelet_shading::lighting::f32::incident(&sun(d), Vec3::ZERO).l;
            // The shader's `l` is the packed direction negated: the model's numbers (a zero
            // comes out as −0, which shades as 0).
            assert_eq!(-packed, model, "direction {d}: packed {packed}");
        }
        let spot = Light {
            kind: LightKind::Spot,
            ..sun(Vec3::new(0.0, 0.0, -2.0))
        };
        assert_eq!(gpu_light(&spot).direction_cos_inner, [0.0, 0.0, -2.0, 1.0]);
    }

    #[test]
    fn layouts_are_std430_sized() {
        assert_eq!(std::mem::size_of::<GpuLight>(), 64);
        assert_eq!(std::mem::size_of::<LightsHeader>(), 16);
        assert_eq!(FRAME_LIGHTS_SIZE, 16 + 64 * crate::LightSet::MAX as u64);
    }

    #[test]
    fn the_uniform_block_holds_the_ambient_and_the_first_lights_and_zeros_after_them() {
        let light = |x: f32| eyelet_scene::GatheredLight {
            entity: bevy_ecs::entity::Entity::PLACEHOLDER,
            world: eyelet_shading::lighting::f64::Light {
                kind: LightKind::Point,
                radiance: glam::DVec3::ONE,
                position: glam::DVec3::new(x as f64, 0.0, 0.0),
                direction: glam::DVec3::NEG_Z,
                range: f64::INFINITY,
                cos_inner: 1.0,
                cos_outer: 0.5,
            },
            origin: Light {
                kind: LightKind::Point,
                radiance: Vec3::ONE,
                position: Vec3::new(x, 0.0, 0.0),
                direction: Vec3::NEG_Z,
                range: f32::INFINITY,
                cos_inner: 1.0,
                cos_outer: 0.5,
            },
        };
        let mut frame = GatheredFrame {
            ambient: glam::DVec3::new(0.1, 0.2, 0.3),
            ..GatheredFrame::default()
        };
        frame.lights = (0..crate::LightSet::MAX + 2)
            .map(|i| light(i as f32))
            .collect();
        let block = frame_lights(&frame);
        assert_eq!(block.ambient, [0.1, 0.2, 0.3, 0.0]);
        for (i, l) in block.first.iter().enumerate() {
            assert_eq!(*l, gpu_light(&frame.lights[i].origin), "light {i}");
        }
        frame.lights.truncate(1);
        let block = frame_lights(&frame);
        assert_eq!(block.first[0], gpu_light(&frame.lights[0].origin));
        assert!(
            block.first[1..].iter().all(|l| *l == GpuLight::default()),
            "zeros past the frame's lights"
        );
    }

    #[test]
    fn the_stride_holds_the_count_and_the_longest_list_as_a_power_of_two() {
        let mut frame = GatheredFrame::default();
        assert_eq!(list_stride(&frame), 1, "no items: the count alone");
        let mut meshes = eyelet_scene::Assets::default();
        let mut materials = eyelet_scene::Assets::default();
        let mesh = meshes.insert(eyelet_scene::Mesh::cube(1.0)).unwrap();
        let material = materials.insert(eyelet_scene::Material::default()).unwrap();
        let item = |lights| DrawItem {
            entity: bevy_ecs::entity::Entity::PLACEHOLDER,
            slot: 0,
            mesh,
            material,
            texture: None,
            maps: eyelet_scene::DrawMaps::default(),
            features: eyelet_scene::DrawFeatures {
                pass: eyelet_scene::DrawPass::Opaque,
                model: eyelet_scene::ShadingModel::Lambert,
                ..Default::default()
            },
            alpha_cutoff: 0.0,
            world_from_local: glam::DAffine3::IDENTITY,
            view_depth: 0.0,
            lights,
        };
        frame.items = vec![item(0..3), item(3..4)];
        frame.light_indices = vec![4, 5, 6, 9];
        assert_eq!(list_stride(&frame), 4);
        let mut out = [7u32; 4];
        pack_list(&frame, &frame.items[0], 4, &mut out);
        assert_eq!(out, [3, 4, 5, 6]);
        pack_list(&frame, &frame.items[1], 4, &mut out);
        assert_eq!(out, [1, 9, 0, 0], "zeros after the list");
    }
}
