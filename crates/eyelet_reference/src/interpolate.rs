//! Interpolation of depth and varyings across a covered pixel centre.
//!
//! The rasterizer gives screen-space (affine) barycentrics `λ`. Two things are interpolated
//! differently, as on the GPU:
//!
//! - **Depth** `z/w` is affine in screen space, so it takes `λ` directly.
//! - **Varyings** (world position, normal, UV, vertex colour, tangent) are affine on the triangle in
//!   3D, not on the screen: their perspective-correct weights are `λ_i/w_i` normalized to sum
//!   to 1. Because every clipped vertex also carries its weights on the original triangle
//!   ([`ClipVertex::bary`](crate::clip::ClipVertex)), these weights are first mapped back to
//!   the original three vertices, and every varying is interpolated from those.

use glam::{DVec2, DVec3, DVec4};

/// What a vertex hands the fragment stage, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Varyings {
    /// World position (metres).
    pub position: DVec3,
    /// The normal matrix times the vertex normal, not normalized: the fragment stage
    /// renormalizes the interpolated normal.
    pub normal: DVec3,
    /// Texture coordinates (zero when the mesh has none).
    pub uv: DVec2,
    /// Linear RGBA vertex colour (white when the mesh has none).
    pub color: DVec4,
    /// The tangent in world space (the placement's linear part times the vertex tangent,
    /// not normalized) and its handedness in w, negated under a mirroring placement; zero
    /// when the mesh has none.
    pub tangent: DVec4,
}

impl Varyings {
    /// The varyings at weights `b` on the three vertices `v` (`b` sums to 1).
    #[must_use]
    pub fn interpolate(v: &[Varyings; 3], b: DVec3) -> Self {
        Self {
            position: v[0].position * b.x + v[1].position * b.y + v[2].position * b.z,
            normal: v[0].normal * b.x + v[1].normal * b.y + v[2].normal * b.z,
            uv: v[0].uv * b.x + v[1].uv * b.y + v[2].uv * b.z,
            color: v[0].color * b.x + v[1].color * b.y + v[2].color * b.z,
            tangent: v[0].tangent * b.x + v[1].tangent * b.y + v[2].tangent * b.z,
        }
    }
}

/// The NDC depth at screen weights `l` on vertex depths `depth`.
#[must_use]
#[inline]
pub fn depth(l: [f64; 3], depth: [f64; 3]) -> f64 {
    l[0] * depth[0] + l[1] * depth[1] + l[2] * depth[2]
}

/// Perspective-correct weights: `λ_i / w_i`, normalized to sum to 1.
///
/// `inv_w` are the vertices' `1/w` (all positive after clipping, so the sum is positive for
/// any point inside the triangle).
#[must_use]
#[inline]
pub fn perspective_weights(l: [f64; 3], inv_w: [f64; 3]) -> [f64; 3] {
    let q = [l[0] * inv_w[0], l[1] * inv_w[1], l[2] * inv_w[2]];
    let sum = q[0] + q[1] + q[2];
    [q[0] / sum, q[1] / sum, q[2] / sum]
}

/// The weights on the original triangle of a point with weights `w` on a clipped
/// sub-triangle whose vertices have original weights `bary`.
#[must_use]
#[inline]
pub fn on_original(w: [f64; 3], bary: [DVec3; 3]) -> DVec3 {
    bary[0] * w[0] + bary[1] * w[1] + bary[2] * w[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perspective_weights_favour_the_nearer_vertex() {
        // Halfway on screen between a vertex at w = 1 and one at w = 3, the point on the
        // segment is a quarter of the way in 3D: 1/1 : 1/3 -> 0.75 : 0.25.
        let w = perspective_weights([0.5, 0.5, 0.0], [1.0, 1.0 / 3.0, 1.0]);
        assert!(
            (w[0] - 0.75).abs() < 1e-15 && (w[1] - 0.25).abs() < 1e-15,
            "got {w:?}"
        );
    }

    #[test]
    fn equal_w_keeps_the_screen_weights() {
        let l = [0.2, 0.3, 0.5];
        let w = perspective_weights(l, [0.5; 3]);
        for k in 0..3 {
            assert!((w[k] - l[k]).abs() < 1e-15, "expected {l:?}, got {w:?}");
        }
    }

    #[test]
    fn weights_map_back_to_the_original_vertices() {
        let bary = [
            DVec3::X,
            DVec3::new(0.5, 0.5, 0.0),
            DVec3::new(0.0, 0.5, 0.5),
        ];
        let b = on_original([0.5, 0.25, 0.25], bary);
        let want = DVec3::new(0.625, 0.25, 0.125);
        assert!(
            (b - want).abs().max_element() < 1e-15,
            "expected {want}, got {b}"
        );
    }
}
