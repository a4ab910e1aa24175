//! The hidden area as clip planes: each eye's visible area (what its hidden-area triangles
//! leave of the view) lies inside an octagon, the eight half-planes `n_k · p ≤ h_k` of
//! normalized device coordinates with `n_k` at 45° steps. Where the device has clip
//! distances, the scene's vertex stage writes the eight distances `h_k·w − n_k · (x, y)`
//! (`shaders/mesh.wgsl`), so the rasterizer makes no fragment outside the octagon.
//!
//! Why: the hidden area's depth ends a hidden fragment before it is shaded only where the
//! depth test runs early. On GL the fragment stage writes the depth (reversed-Z's precision),
//! so hidden fragments were shaded and then dropped, and even an early test costs a software
//! rasterizer every fragment. The octagon takes most of a lens-shaped mask's pixels out of
//! the rasterizer; the depth-only hidden area still covers the rest.
//!
//! The octagon is conservative: it holds every cell of a 128 × 128 grid over the view that
//! the hidden triangles do not cover, with a margin of one cell, so no visible sample is
//! clipped and the image is the same (`tests/hidden_area.rs` compares it with the octagon
//! on and off).

use glam::{DVec2, Vec2};

/// Clip planes per eye (GL and Vulkan guarantee at least 8 clip distances).
pub(crate) const PLANES: usize = 8;

/// Cells per side of the grid the visible area is found on.
const GRID: usize = 128;

/// The reach of a plane that clips nothing in view (every point of the view square has
/// `n · p ≤ √2`).
pub(crate) const NO_CLIP: f32 = 2.0;

/// The planes' directions: `(cos, sin)` of `k · 45°`.
fn directions() -> [DVec2; PLANES] {
    std::array::from_fn(|k| {
        let a = k as f64 * std::f64::consts::FRAC_PI_4;
        DVec2::new(a.cos(), a.sin())
    })
}

/// The reach `h_k` of each plane for one eye's hidden triangles (normalized device
/// coordinates, three corners each): every cell of the view that the triangles do not
/// cover lies within `n_k · p ≤ h_k`, one cell's width to spare. [`NO_CLIP`] everywhere
/// when nothing is hidden; `-NO_CLIP` everywhere when everything is (then nothing is seen).
#[must_use]
pub(crate) fn reach(triangles: &[Vec2]) -> [f32; PLANES] {
    if triangles.len() < 3 {
        return [NO_CLIP; PLANES];
    }
    let cell = 2.0 / GRID as f64;
    let index = |v: f64| ((v + 1.0) / cell).floor().clamp(0.0, GRID as f64 - 1.0) as usize;
    // Each cell's overlapping triangles, counter-clockwise.
    let mut near: Vec<Vec<[DVec2; 3]>> = vec![Vec::new(); GRID * GRID];
    for t in triangles.chunks_exact(3) {
        let mut p = [t[0].as_dvec2(), t[1].as_dvec2(), t[2].as_dvec2()];
        let area = (p[1] - p[0]).perp_dot(p[2] - p[0]);
        if !(area.is_finite() && area != 0.0) {
            continue;
        }
        if area < 0.0 {
            p.swap(1, 2);
        }
        let (lo, hi) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
        if hi.x < -1.0 || hi.y < -1.0 || lo.x > 1.0 || lo.y > 1.0 {
            continue;
        }
        for j in index(lo.y)..=index(hi.y) {
            for i in index(lo.x)..=index(hi.x) {
                near[j * GRID + i].push(p);
            }
        }
    }
    let dirs = directions();
    let mut reach = [f64::NEG_INFINITY; PLANES];
    for (k, tris) in near.iter().enumerate() {
        let corner = DVec2::new((k % GRID) as f64, (k / GRID) as f64) * cell - 1.0;
        if covered(corner, cell, tris) {
            continue;
        }
        let centre = corner + cell / 2.0;
        for (r, d) in reach.iter_mut().zip(&dirs) {
            // The cell's farthest corner along d, and one more cell.
            let far = d.dot(centre) + (d.x.abs() + d.y.abs()) * cell * 1.5;
            *r = r.max(far);
        }
    }
    reach.map(|r| {
        if r == f64::NEG_INFINITY {
            -NO_CLIP
        } else {
            (r as f32).min(NO_CLIP)
        }
    })
}

/// How far past the octagon the hidden triangles drawn with it reach (normalized device
/// coordinates): the scene's fragments end at the planes, computed in f32 on the GPU, and a
/// hidden pixel just inside must still be covered.
const DRAWN_MARGIN: f64 = 1.0 / 256.0;

/// Calls `emit` with the corners (three per triangle) of the parts of `triangles` inside the
/// octagon of `reach`, widened by a margin: all of the hidden area that the octagon's clip
/// planes leave to the depth test.
pub(crate) fn inside_octagon(
    triangles: &[Vec2],
    reach: &[f32; PLANES],
    mut emit: impl FnMut(Vec2),
) {
    let dirs = directions();
    for t in triangles.chunks_exact(3) {
        let mut poly: Vec<DVec2> = t.iter().map(|v| v.as_dvec2()).collect();
        for (d, &r) in dirs.iter().zip(reach) {
            poly = keep_below(&poly, *d, f64::from(r) + DRAWN_MARGIN);
            if poly.len() < 3 {
                break;
            }
        }
        for i in 1..poly.len().saturating_sub(1) {
            for p in [poly[0], poly[i], poly[i + 1]] {
                emit(p.as_vec2());
            }
        }
    }
}

/// The part of the convex polygon `poly` where `n · p ≤ h`.
fn keep_below(poly: &[DVec2], n: DVec2, h: f64) -> Vec<DVec2> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for (i, &p) in poly.iter().enumerate() {
        let q = poly[(i + 1) % poly.len()];
        let (sp, sq) = (h - n.dot(p), h - n.dot(q));
        if sp >= 0.0 {
            out.push(p);
        }
        if (sp >= 0.0) != (sq >= 0.0) {
            out.push(p + (q - p) * (sp / (sp - sq)));
        }
    }
    out
}

/// Whether the triangles `tris` (counter-clockwise) cover the square cell at `corner`:
/// the cell minus each triangle in turn (a convex piece minus a triangle is up to three
/// convex pieces, one outside each edge) leaves nothing but slivers of rounding
/// (below 1e-9 of the cell's area, which no sample can tell from nothing).
fn covered(corner: DVec2, cell: f64, tris: &[[DVec2; 3]]) -> bool {
    if tris.is_empty() {
        return false;
    }
    let tiny = 1e-9 * cell * cell;
    let square = vec![
        corner,
        corner + DVec2::new(cell, 0.0),
        corner + DVec2::splat(cell),
        corner + DVec2::new(0.0, cell),
    ];
    let mut pieces = vec![square];
    for t in tris {
        let mut next = Vec::new();
        for piece in pieces {
            let mut rest = piece;
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                // Left of a → b is inside the counter-clockwise triangle.
                let outside = clip(&rest, a, b, false);
                if area(&outside) > tiny {
                    next.push(outside);
                }
                rest = clip(&rest, a, b, true);
                if area(&rest) <= tiny {
                    break;
                }
            }
        }
        pieces = next;
        if pieces.is_empty() {
            return true;
        }
    }
    false
}

/// The part of the convex polygon `poly` left of the line a → b (`left`), or right of it.
fn clip(poly: &[DVec2], a: DVec2, b: DVec2, left: bool) -> Vec<DVec2> {
    // Left of a → b: m · p ≥ m · a, with m = (b − a) turned a quarter left.
    let m = (b - a).perp();
    let n = if left { -m } else { m };
    keep_below(poly, n, n.dot(a))
}

/// The area of a convex polygon (0 for fewer than three corners).
fn area(poly: &[DVec2]) -> f64 {
    if poly.len() < 3 {
        return 0.0;
    }
    let mut twice = 0.0;
    for (i, &p) in poly.iter().enumerate() {
        twice += p.perp_dot(poly[(i + 1) % poly.len()]);
    }
    twice.abs() / 2.0
}

/// Whether planes of `reach` clip anything in view: some plane lies inside the view square.
#[must_use]
pub(crate) fn clips(reach: &[f32; PLANES]) -> bool {
    reach
        .iter()
        .zip(directions())
        .any(|(&r, d)| f64::from(r) < d.x.abs() + d.y.abs() - 1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lens: what lies outside the polygon of `segments` corners on the unit circle, as a
    /// ring of quads out to twice the radius.
    fn lens(segments: u32) -> Vec<Vec2> {
        let mut v = Vec::new();
        for k in 0..segments {
            let a = |k: u32| k as f32 / segments as f32 * std::f32::consts::TAU;
            let (p, q) = (Vec2::from_angle(a(k)), Vec2::from_angle(a(k + 1)));
            v.extend([p, p * 2.0, q, q, p * 2.0, q * 2.0]);
        }
        v
    }

    fn inside(reach: &[f32; PLANES], p: DVec2) -> bool {
        reach
            .iter()
            .zip(directions())
            .all(|(&r, d)| d.dot(p) <= f64::from(r))
    }

    #[test]
    fn nothing_hidden_clips_nothing() {
        assert_eq!(reach(&[]), [NO_CLIP; PLANES]);
        assert!(!clips(&reach(&[])));
    }

    #[test]
    fn a_lens_keeps_every_visible_point_and_clips_the_corners() {
        let r = reach(&lens(32));
        assert!(
            clips(&r),
            "the lens's octagon should cut the corners: {r:?}"
        );
        // Every point of the inscribed polygon (the visible area) is kept, on a fine grid.
        let inner = (std::f64::consts::PI / 32.0).cos();
        for j in 0..=400 {
            for i in 0..=400 {
                let p = DVec2::new(i as f64, j as f64) / 200.0 - 1.0;
                if p.length() <= inner {
                    assert!(inside(&r, p), "visible point {p} clipped by {r:?}");
                }
            }
        }
        // The corners of the view are clipped, and the diagonal planes lie within two cells
        // and a half of the circle.
        assert!(!inside(&r, DVec2::new(0.95, 0.95)));
        for k in [1, 3, 5, 7] {
            assert!(
                r[k] < 1.0 + 2.5 * 2.0 / GRID as f32,
                "diagonal plane {k} reaches {}, the circle 1",
                r[k]
            );
        }
    }

    #[test]
    fn everything_hidden_clips_everything_and_degenerate_triangles_hide_nothing() {
        let square = [
            Vec2::new(-3.0, -3.0),
            Vec2::new(3.0, -3.0),
            Vec2::new(3.0, 3.0),
            Vec2::new(-3.0, -3.0),
            Vec2::new(3.0, 3.0),
            Vec2::new(-3.0, 3.0),
        ];
        assert_eq!(reach(&square), [-NO_CLIP; PLANES]);
        let sliver = [Vec2::ZERO, Vec2::ONE, Vec2::splat(2.0)];
        assert!(
            !clips(&reach(&sliver)),
            "a zero-area triangle hides nothing"
        );
        let nan = [Vec2::NAN, Vec2::ONE, Vec2::X];
        assert!(!clips(&reach(&nan)), "a NaN corner hides nothing");
    }

    #[test]
    fn two_triangles_sharing_an_edge_hide_what_they_cover_together() {
        // Two triangles that together hide the right half: the cells along their shared
        // diagonal are in neither wholly, yet covered.
        let right = [
            Vec2::new(0.0, -1.0),
            Vec2::new(1.0, -1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, -1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let r = reach(&right);
        let cell = 2.0 / GRID as f32;
        assert!(
            r[0] >= 0.0 && r[0] <= 2.0 * cell,
            "the plane facing +x lies within two cells right of x = 0: {r:?}"
        );
        assert!(inside(&r, DVec2::new(0.0, 0.99)));
        assert!(inside(&r, DVec2::new(-1.0, -1.0)));
        assert!(!inside(&r, DVec2::new(0.5, 0.0)));
    }
}
