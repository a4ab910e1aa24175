//! Where lights are packed: one uniform array per frame (a header with the ambient term and
//! the count, then up to [`MAX_LIGHTS`] lights, their kinds as numbers), and per instance a
//! 128-bit mask of the lights that can reach it.
//!
//! The number and kinds of lights are data: changing them never builds a pipeline.

use bytemuck::{Pod, Zeroable};
use eyelet_scene::{DrawItem, GatheredFrame};
use eyelet_shading::lighting::f32::Light;

/// The most lights a frame's uniform array holds; lights past it are not drawn (and counted
/// in [`FrameStats::lights_dropped`](crate::FrameStats::lights_dropped)).
pub const MAX_LIGHTS: usize = 128;

/// One light as `shaders/lighting.wgsl` reads it (std140: four `vec4`s).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuLight {
    /// Position relative to the render origin, and the range (0: no range window).
    pub position_range: [f32; 4],
    /// Unit direction the light shines along, and `cos(inner cone)`.
    pub direction_cos_inner: [f32; 4],
    /// Colour times intensity, and `cos(outer cone)`.
    pub radiance_cos_outer: [f32; 4],
    /// `LightKind::index` in `x`.
    pub kind: [u32; 4],
}

/// The header before the lights: `La` and the count.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct LightsHeader {
    /// Ambient `La` (linear), `w` unused.
    pub ambient: [f32; 4],
    /// The number of lights in `x`.
    pub count: [u32; 4],
}

/// The size of the lights uniform buffer: the header and [`MAX_LIGHTS`] lights.
pub(crate) const LIGHTS_BUFFER_SIZE: u64 =
    (std::mem::size_of::<LightsHeader>() + MAX_LIGHTS * std::mem::size_of::<GpuLight>()) as u64;

/// One light in its GPU layout. A range that is infinite or not positive has no window and
/// is packed as 0, which the shader reads as "no window" like
/// [`range_attenuation`](eyelet_shading::lighting::f32::range_attenuation).
pub(crate) fn gpu_light(l: &Light) -> GpuLight {
    let range = if l.range > 0.0 && l.range.is_finite() {
        l.range
    } else {
        0.0
    };
    GpuLight {
        position_range: l.position.extend(range).to_array(),
        direction_cos_inner: l.direction.extend(l.cos_inner).to_array(),
        radiance_cos_outer: l.radiance.extend(l.cos_outer).to_array(),
        kind: [l.kind.index(), 0, 0, 0],
    }
}

/// The bytes of the lights uniform for `frame`: the header and the lights in use (the rest
/// of the buffer is never read). Returns the bytes and the number of lights packed.
pub(crate) fn pack(frame: &GatheredFrame) -> (Vec<u8>, usize) {
    let count = frame.lights.len().min(MAX_LIGHTS);
    let header = LightsHeader {
        ambient: frame.ambient.as_vec3().extend(0.0).to_array(),
        count: [count as u32, 0, 0, 0],
    };
    let mut bytes = Vec::with_capacity(
        std::mem::size_of::<LightsHeader>() + count * std::mem::size_of::<GpuLight>(),
    );
    bytes.extend_from_slice(bytemuck::bytes_of(&header));
    for l in frame.lights.iter().take(count) {
        bytes.extend_from_slice(bytemuck::bytes_of(&gpu_light(&l.origin)));
    }
    (bytes, count)
}

/// The mask of lights that reach `item`: bit `i % 32` of word `i / 32` for light `i`
/// (lights past [`MAX_LIGHTS`] are left out).
pub(crate) fn light_mask(frame: &GatheredFrame, item: &DrawItem) -> [u32; 4] {
    let mut mask = [0u32; 4];
    for &i in frame.lights_of(item) {
        let i = i as usize;
        if i < MAX_LIGHTS {
            mask[i / 32] |= 1 << (i % 32);
        }
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;
    use eyelet_shading::LightKind;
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
    fn layouts_are_std140_sized() {
        assert_eq!(std::mem::size_of::<GpuLight>(), 64);
        assert_eq!(std::mem::size_of::<LightsHeader>(), 32);
    }
}
