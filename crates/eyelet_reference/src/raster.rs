//! Rasterization: the viewport transform, facing, and which pixel centres a triangle covers.
//!
//! **Viewport.** Pixel `(x, y)` has its centre at `(x + 0.5, y + 0.5)`; NDC x = −1 is the left
//! edge of the image and NDC y = +1 the *top* row (pixels count y downwards), as in wgpu:
//! `px = (ndc_x + 1)/2 · width`, `py = (1 − ndc_y)/2 · height`.
//!
//! **Facing.** Front faces wind counter-clockwise in NDC (y up), wgpu's `FrontFace::Ccw`.
//! Because the viewport flips y, that is a *negative* signed area in pixel coordinates.
//!
//! **Coverage.** A centre is covered when it is inside all three edges by the edge functions;
//! a centre exactly on an edge belongs to the triangle only if that edge is a *top* or a
//! *left* edge (the D3D / Vulkan top-left rule), so two triangles sharing an edge never both
//! cover, and never both miss, a centre on it. For that to hold in floating point, each edge
//! function is evaluated from the edge's endpoints in one canonical order and negated for the
//! other direction: the two triangles then compute exactly opposite values.
//!
//! The GPU snaps vertices to a fixed-point grid (8 subpixel bits on D3D-class hardware) before
//! this test; the reference does not, so a centre within ~1/256 px of an edge may differ. The
//! comparison leaves out edge pixels for that reason (see [`Coverage`](crate::Coverage)).

use glam::{DVec2, DVec4};

/// A clipped vertex after the perspective divide and the viewport transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenVertex {
    /// Position in pixels: x right, y down, from the image's top-left corner.
    pub pos: DVec2,
    /// NDC depth `z/w`, which is affine in screen space.
    pub depth: f64,
    /// `1/w`, the weight that makes interpolation perspective-correct.
    pub inv_w: f64,
}

/// The viewport transform of a clip-space position with `w > 0`.
///
/// Returns `None` for `w ≤ 0` or a non-finite result: such a point has no place on screen
/// (the clip stage removes them; this guards the division regardless).
#[must_use]
pub fn to_screen(clip: DVec4, width: u32, height: u32) -> Option<ScreenVertex> {
    if clip.w <= 0.0 || clip.w.is_nan() {
        return None;
    }
    let inv_w = 1.0 / clip.w;
    let ndc = clip.truncate() * inv_w;
    let v = ScreenVertex {
        pos: DVec2::new(
            (ndc.x + 1.0) * 0.5 * width as f64,
            (1.0 - ndc.y) * 0.5 * height as f64,
        ),
        depth: ndc.z,
        inv_w,
    };
    (v.pos.is_finite() && v.depth.is_finite() && v.inv_w.is_finite()).then_some(v)
}

/// Twice the signed area of triangle `abc` in pixel coordinates (y down): positive when the
/// triangle winds clockwise *on screen*, negative for counter-clockwise on screen, which is
/// counter-clockwise in NDC too (the y flip reverses the sign).
#[must_use]
pub fn signed_area(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    cross(a, b, c)
}

/// Whether a triangle of pixel-space signed area `area` ([`signed_area`]) is a front face.
///
/// Front faces are counter-clockwise in NDC (negative `area`); a `mirrored` placement turns
/// its triangles' winding over, so for it the clockwise ones are the front faces.
#[must_use]
pub fn is_front_facing(area: f64, mirrored: bool) -> bool {
    (area < 0.0) != mirrored
}

/// `(b − a) × (p − a)`: positive when `p` is to the right of `a → b` on screen (y down).
#[inline]
fn cross(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)
}

/// The edge function of `a → b` at `p`, evaluated in a canonical endpoint order so that
/// `edge(a, b, p) == -edge(b, a, p)` exactly.
#[inline]
fn edge(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    if (a.x, a.y) <= (b.x, b.y) {
        cross(a, b, p)
    } else {
        -cross(b, a, p)
    }
}

/// Whether edge `a → b` of a triangle with positive [`signed_area`] (clockwise on screen) is
/// a top edge (horizontal, interior below: it runs right) or a left edge (it runs up).
#[inline]
fn is_top_left(a: DVec2, b: DVec2) -> bool {
    let d = b - a;
    (d.y == 0.0 && d.x > 0.0) || d.y < 0.0
}

/// One edge prepared for the inside test.
#[derive(Clone, Copy)]
struct Edge {
    a: DVec2,
    b: DVec2,
    /// Whether a centre exactly on the edge is inside (top-left rule).
    owns_boundary: bool,
}

impl Edge {
    fn new(a: DVec2, b: DVec2) -> Self {
        Self {
            a,
            b,
            owns_boundary: is_top_left(a, b),
        }
    }

    /// The edge function at `p` if `p` is on the inside (or on an owned boundary).
    #[inline]
    fn inside(&self, p: DVec2) -> Option<f64> {
        let e = edge(self.a, self.b, p);
        (e > 0.0 || (e == 0.0 && self.owns_boundary)).then_some(e)
    }
}

/// Calls `visit(x, y, λ)` for every pixel of the `width × height` viewport whose centre the
/// triangle `p` covers, row by row from the top. `λ` are the screen-space (affine)
/// barycentric weights of the centre on `p[0], p[1], p[2]`, in that order.
///
/// Either winding is rasterized (facing is decided by the caller); a triangle with zero or
/// non-finite area covers nothing.
pub fn rasterize(
    p: [DVec2; 3],
    width: u32,
    height: u32,
    mut visit: impl FnMut(u32, u32, [f64; 3]),
) {
    let area = signed_area(p[0], p[1], p[2]);
    if area == 0.0 || !area.is_finite() || width == 0 || height == 0 {
        return;
    }
    // Work on a clockwise-on-screen copy (positive area), remembering the swap so the
    // weights come back in the caller's vertex order.
    let swapped = area < 0.0;
    let q = if swapped { [p[0], p[2], p[1]] } else { p };
    // Edge k is opposite vertex k, so its function is vertex k's unnormalized weight.
    let edges = [
        Edge::new(q[1], q[2]),
        Edge::new(q[2], q[0]),
        Edge::new(q[0], q[1]),
    ];

    let lo = q[0].min(q[1]).min(q[2]);
    let hi = q[0].max(q[1]).max(q[2]);
    // Centres x + 0.5 inside [lo.x, hi.x], clamped to the viewport.
    let span = |lo: f64, hi: f64, n: u32| {
        let first = (lo - 0.5).ceil().max(0.0);
        let last = (hi - 0.5).floor().min(n as f64 - 1.0);
        (first <= last).then_some((first as u32, last as u32))
    };
    let (Some((x0, x1)), Some((y0, y1))) = (span(lo.x, hi.x, width), span(lo.y, hi.y, height))
    else {
        return;
    };

    for y in y0..=y1 {
        let cy = y as f64 + 0.5;
        for x in x0..=x1 {
            let c = DVec2::new(x as f64 + 0.5, cy);
            let (Some(e0), Some(e1), Some(e2)) =
                (edges[0].inside(c), edges[1].inside(c), edges[2].inside(c))
            else {
                continue;
            };
            // The three functions sum to twice the area; dividing by their sum keeps the
            // weights summing to 1 to the last bit available.
            let sum = e0 + e1 + e2;
            let l = [e0 / sum, e1 / sum, e2 / sum];
            visit(x, y, if swapped { [l[0], l[2], l[1]] } else { l });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn covered(p: [DVec2; 3], w: u32, h: u32) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        rasterize(p, w, h, |x, y, _| out.push((x, y)));
        out
    }

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn viewport_puts_ndc_top_left_at_pixel_origin() {
        let s = to_screen(DVec4::new(-2.0, 2.0, 1.0, 2.0), 64, 32).expect("w > 0");
        assert_eq!(s.pos, DVec2::ZERO, "ndc (-1, +1) is the top-left corner");
        let s = to_screen(DVec4::new(1.0, -1.0, 0.5, 1.0), 64, 32).expect("w > 0");
        assert_eq!(
            s.pos,
            DVec2::new(64.0, 32.0),
            "ndc (+1, -1) is the bottom-right corner"
        );
        assert_eq!(s.depth, 0.5);
        assert_eq!(
            to_screen(DVec4::new(0.0, 0.0, 0.1, 0.0), 8, 8),
            None,
            "w = 0"
        );
        assert_eq!(
            to_screen(DVec4::new(0.0, 0.0, 0.1, -1.0), 8, 8),
            None,
            "w < 0"
        );
    }

    #[test]
    fn ccw_in_ndc_is_the_front_face() {
        // NDC (0,0) -> (1,0) -> (0,1) is counter-clockwise with y up.
        let a = to_screen(DVec4::new(0.0, 0.0, 0.5, 1.0), 10, 10)
            .unwrap()
            .pos;
        let b = to_screen(DVec4::new(1.0, 0.0, 0.5, 1.0), 10, 10)
            .unwrap()
            .pos;
        let c = to_screen(DVec4::new(0.0, 1.0, 0.5, 1.0), 10, 10)
            .unwrap()
            .pos;
        let area = signed_area(a, b, c);
        assert!(is_front_facing(area, false), "area {area} should be front");
        assert!(
            !is_front_facing(area, true),
            "mirrored: the same winding is a back face"
        );
        assert!(!is_front_facing(signed_area(a, c, b), false));
    }

    #[test]
    fn centres_on_shared_edges_are_covered_exactly_once() {
        // A 4x4 square split along its diagonal, with the square's edges and the diagonal
        // passing exactly through pixel centres.
        let (a, b, c, d) = (v(0.5, 0.5), v(4.5, 0.5), v(4.5, 4.5), v(0.5, 4.5));
        let mut count = [[0u32; 6]; 6];
        for tri in [[a, b, c], [a, c, d]] {
            for (x, y) in covered(tri, 6, 6) {
                count[y as usize][x as usize] += 1;
            }
        }
        for (y, row) in count.iter().enumerate() {
            for (x, &n) in row.iter().enumerate() {
                // Top-left rule: the top row (y = 0) and left column (x = 0) are owned, the
                // right column (x = 4) and bottom row (y = 4) are not.
                let want = u32::from(x < 4 && y < 4);
                assert_eq!(n, want, "pixel ({x}, {y}): expected {want} hits, got {n}");
            }
        }
    }

    #[test]
    fn fill_rule_does_not_depend_on_winding_or_vertex_order() {
        let (a, b, c) = (v(0.5, 0.5), v(6.5, 1.5), v(2.5, 5.5));
        let reference = {
            let mut r = covered([a, b, c], 8, 8);
            r.sort();
            r
        };
        for tri in [[b, c, a], [c, a, b], [a, c, b], [c, b, a], [b, a, c]] {
            let mut got = covered(tri, 8, 8);
            got.sort();
            assert_eq!(got, reference, "order {tri:?}");
        }
    }

    #[test]
    fn barycentrics_come_back_in_the_callers_order() {
        let p = [v(0.0, 0.0), v(0.0, 8.0), v(8.0, 0.0)];
        let mut seen = false;
        rasterize(p, 8, 8, |x, y, l| {
            if (x, y) == (0, 0) {
                seen = true;
                // Centre (0.5, 0.5): weights 1 - 1/16 - 1/16, 1/16, 1/16.
                let want = [0.875, 0.0625, 0.0625];
                for k in 0..3 {
                    assert!(
                        (l[k] - want[k]).abs() < 1e-15,
                        "λ = {l:?}, expected {want:?}"
                    );
                }
            }
        });
        assert!(seen, "pixel (0, 0) should be covered");
    }

    #[test]
    fn degenerate_and_offscreen_triangles_cover_nothing() {
        assert!(covered([v(0.0, 0.0), v(4.0, 4.0), v(8.0, 8.0)], 8, 8).is_empty());
        assert!(covered([v(-9.0, 0.0), v(-1.0, 0.0), v(-5.0, 8.0)], 8, 8).is_empty());
        let nan = v(f64::NAN, 0.0);
        assert!(covered([nan, v(4.0, 4.0), v(8.0, 0.0)], 8, 8).is_empty());
    }

    #[test]
    fn huge_triangles_are_clamped_to_the_viewport() {
        let got = covered([v(-1e12, -1e12), v(1e12, -1e12), v(0.0, 1e12)], 4, 3);
        assert_eq!(got.len(), 12, "every pixel of a 4x3 viewport, got {got:?}");
    }
}
