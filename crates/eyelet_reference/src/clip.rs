//! Clipping: cuts a clip-space triangle to the part the GPU's depth clip keeps,
//! `0 ≤ z ≤ w`.
//!
//! With eyelet's reversed-Z infinite projection `z_clip = near` and `w_clip = −z_view`, so
//! `z ≤ w` is the near plane (`w ≥ near`): everything behind it, including points behind the
//! eye (`w < 0`), is cut away before any division by `w`. `z ≥ 0` is the far plane at
//! infinity; it never cuts with that projection but is kept so any clip matrix behaves as on
//! the GPU. The side planes are not clipped: after the near clip `|x/w|` is finite, and the
//! rasterizer only visits pixels inside the viewport, which gives the same coverage.
//!
//! Each output vertex carries its barycentric weights on the *original* triangle. Clip space
//! is an affine image of the triangle's plane, so a point cut at parameter `t` along an edge
//! has the weights `lerp(b_a, b_b, t)` exactly; the later stages interpolate every varying
//! from these weights, which keeps interpolation perspective-correct through the cut.

use glam::{DVec3, DVec4};

/// A vertex of a clipped polygon: its clip-space position and its barycentric weights on
/// the original triangle's three vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipVertex {
    /// Clip-space position `(x, y, z, w)`.
    pub clip: DVec4,
    /// Weights on the original vertices 0, 1, 2 (summing to 1).
    pub bary: DVec3,
}

/// The most vertices clipping a triangle by two planes can give (3 + 1 per plane).
pub const MAX_CLIPPED: usize = 5;

/// A convex polygon of at most [`MAX_CLIPPED`] vertices, in the triangle's winding order.
#[derive(Clone, Copy, Debug)]
pub struct Polygon {
    vertices: [ClipVertex; MAX_CLIPPED],
    len: usize,
}

impl Polygon {
    fn empty() -> Self {
        let zero = ClipVertex {
            clip: DVec4::ZERO,
            bary: DVec3::ZERO,
        };
        Self {
            vertices: [zero; MAX_CLIPPED],
            len: 0,
        }
    }

    fn push(&mut self, v: ClipVertex) {
        // A convex polygon cut by one plane gains at most one vertex, so with a triangle and
        // two planes this never exceeds MAX_CLIPPED; the guard keeps that an invariant.
        if self.len < MAX_CLIPPED {
            self.vertices[self.len] = v;
            self.len += 1;
        }
    }

    /// The polygon's vertices.
    #[must_use]
    pub fn vertices(&self) -> &[ClipVertex] {
        &self.vertices[..self.len]
    }

    /// The polygon as a fan of triangles `(v0, vi, vi+1)`, each in the polygon's winding.
    /// A convex polygon's fan covers it exactly; the shared inner edges are resolved by the
    /// rasterizer's fill rule, so no pixel is drawn twice.
    pub fn fan(&self) -> impl Iterator<Item = [ClipVertex; 3]> + '_ {
        let v = self.vertices();
        (1..v.len().saturating_sub(1)).map(move |i| [v[0], v[i], v[i + 1]])
    }
}

/// The signed distances of a clip-space point to the two planes; inside is `≥ 0`.
fn distances(c: DVec4) -> [f64; 2] {
    [c.w - c.z, c.z]
}

/// Clips triangle `clip` (clip-space positions of vertices 0, 1, 2) to `0 ≤ z ≤ w`.
///
/// Returns an empty polygon when nothing is left, or when a position is not finite (a NaN
/// cannot be placed on either side of a plane; such a triangle is not drawn).
#[must_use]
pub fn clip_triangle(clip: [DVec4; 3]) -> Polygon {
    let mut poly = Polygon::empty();
    if !clip.iter().all(|c| c.is_finite()) {
        return poly;
    }
    let weights = [DVec3::X, DVec3::Y, DVec3::Z];
    for (c, b) in clip.into_iter().zip(weights) {
        poly.push(ClipVertex { clip: c, bary: b });
    }
    // Trivial accept: the common case costs only the distance checks.
    if clip.iter().all(|&c| distances(c).iter().all(|&d| d >= 0.0)) {
        return poly;
    }
    for plane in 0..2 {
        poly = clip_by_plane(&poly, plane);
        if poly.len == 0 {
            break;
        }
    }
    poly
}

/// One Sutherland–Hodgman pass: keeps the part of `poly` with distance `≥ 0` to `plane`.
fn clip_by_plane(poly: &Polygon, plane: usize) -> Polygon {
    let mut out = Polygon::empty();
    let v = poly.vertices();
    for (i, &a) in v.iter().enumerate() {
        let b = v[(i + 1) % v.len()];
        let da = distances(a.clip)[plane];
        let db = distances(b.clip)[plane];
        if da >= 0.0 {
            out.push(a);
        }
        // The edge crosses the plane strictly: add the crossing point.
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            out.push(ClipVertex {
                clip: a.clip.lerp(b.clip, t),
                bary: a.bary.lerp(b.bary, t),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clip-space point as eyelet's projection gives it: `z = near`, `w = −z_view`.
    fn at(x: f64, y: f64, z_view: f64, near: f64) -> DVec4 {
        DVec4::new(x, y, near, -z_view)
    }

    #[test]
    fn triangle_in_front_is_kept_whole() {
        let tri = [
            at(0.0, 0.0, -1.0, 0.1),
            at(1.0, 0.0, -2.0, 0.1),
            at(0.0, 1.0, -3.0, 0.1),
        ];
        let p = clip_triangle(tri);
        assert_eq!(p.vertices().len(), 3);
        assert_eq!(p.vertices()[1].bary, DVec3::Y);
    }

    #[test]
    fn triangle_behind_the_eye_is_removed() {
        let tri = [
            at(0.0, 0.0, 1.0, 0.1),
            at(1.0, 0.0, 2.0, 0.1),
            at(0.0, 1.0, 0.05, 0.1),
        ];
        assert_eq!(clip_triangle(tri).vertices().len(), 0);
    }

    #[test]
    fn triangle_crossing_the_eye_plane_is_cut_at_the_near_plane() {
        let near = 0.1;
        // One vertex behind the eye (w < 0), two in front.
        let tri = [
            at(0.0, 0.0, 1.0, near),
            at(1.0, 0.0, -2.0, near),
            at(0.0, 1.0, -3.0, near),
        ];
        let p = clip_triangle(tri);
        assert_eq!(p.vertices().len(), 4, "one vertex cut gives a quad");
        for v in p.vertices() {
            assert!(
                v.clip.w >= near - 1e-12,
                "w = {} is behind the near plane",
                v.clip.w
            );
            let sum = v.bary.x + v.bary.y + v.bary.z;
            assert!((sum - 1.0).abs() < 1e-12, "weights sum to {sum}");
            // The weights reproduce the clip position from the original vertices.
            let c = tri[0] * v.bary.x + tri[1] * v.bary.y + tri[2] * v.bary.z;
            assert!(
                (c - v.clip).abs().max_element() < 1e-12,
                "{c} vs {}",
                v.clip
            );
        }
        assert_eq!(p.fan().count(), 2);
    }

    #[test]
    fn non_finite_positions_draw_nothing() {
        let tri = [DVec4::NAN, at(1.0, 0.0, -2.0, 0.1), at(0.0, 1.0, -3.0, 0.1)];
        assert_eq!(clip_triangle(tri).vertices().len(), 0);
    }
}
