//! Image comparison as DESIGN.md measures accuracy: the sRGB8 images a user sees, on pixels
//! away from edges, against the reference's coverage.
//!
//! A covered pixel is compared when the reference's coverage (draw item and triangle) is the
//! same over its whole 3×3 neighbourhood; everything else is left out, and the share of
//! covered pixels compared is reported so nothing hides behind the mask. Background pixels
//! whose 3×3 neighbourhood is all background are checked too, for jumps: an error above
//! [`JUMP`], a surface where the other image has another one or none. (Alpha-mask decisions
//! at a cut-out's contour are next to a coverage edge, so they are judged by
//! [`mask`](crate::mask), on the masked items' whole footprint.)
//!
//! The module works on plain RGBA8 pixels and coverage ids ([`coverage_id`]), so it needs
//! neither renderer.

use serde::Serialize;

/// The coverage id of a pixel no surface covers.
pub const BACKGROUND: u64 = u64::MAX;

/// An error above this many 1/255 steps in any channel is counted as a jump (a surface
/// where the other image has none, or a different one).
pub const JUMP: u8 = 64;

/// The coverage id of `(item, triangle)`; `(u32::MAX, u32::MAX)` is [`BACKGROUND`].
#[must_use]
pub fn coverage_id(item: u32, triangle: u32) -> u64 {
    ((item as u64) << 32) | triangle as u64
}

/// The differences between a rendered image and the reference, in 1/255 steps.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Comparison {
    /// Pixels the reference covers.
    pub covered: usize,
    /// Covered pixels compared (away from coverage edges).
    pub compared: usize,
    /// `compared / covered` (1 when nothing is covered).
    pub share: f64,
    /// Background pixels away from any surface, checked for jumps.
    pub background_checked: usize,
    /// PSNR over the compared pixels' RGB channels, dB (infinite when identical).
    pub psnr_db: f64,
    /// Mean absolute error per channel (R, G, B, A).
    pub mean: [f64; 4],
    /// 99.9th percentile of the error per channel.
    pub p999: [u8; 4],
    /// Largest error per channel.
    pub max: [u8; 4],
    /// Where the largest error (over all channels) is, if any pixel differs.
    pub max_at: Option<(u32, u32)>,
    /// Compared or checked pixels whose error exceeds [`JUMP`] in some channel.
    pub jumps: usize,
}

/// Limits a [`Comparison`] must meet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// Smallest PSNR, dB.
    pub min_psnr_db: f64,
    /// Largest 99.9th-percentile error in any channel, 1/255 steps.
    pub max_p999: u8,
    /// Largest share of compared and checked pixels with a jump.
    pub max_jump_share: f64,
    /// Smallest share of covered pixels compared.
    pub min_share: f64,
}

impl Default for Thresholds {
    /// The GPU-vs-reference bar: 50 dB, 2/255 at the 99.9th percentile, 0.1% jumps, 90% of
    /// covered pixels compared.
    fn default() -> Self {
        Self {
            min_psnr_db: 50.0,
            max_p999: 2,
            max_jump_share: 0.001,
            min_share: 0.9,
        }
    }
}

impl Comparison {
    /// The largest 99.9th-percentile error over the channels.
    #[must_use]
    pub fn p999_max(&self) -> u8 {
        self.p999.into_iter().max().unwrap_or(0)
    }

    /// The largest error over the channels.
    #[must_use]
    pub fn max_error(&self) -> u8 {
        self.max.into_iter().max().unwrap_or(0)
    }

    /// `Ok` if every limit is met, else a message naming each one missed.
    pub fn check(&self, t: &Thresholds) -> Result<(), String> {
        let mut misses = Vec::new();
        if self.psnr_db < t.min_psnr_db {
            misses.push(format!("PSNR {:.1} dB < {}", self.psnr_db, t.min_psnr_db));
        }
        if self.p999_max() > t.max_p999 {
            misses.push(format!("p99.9 error {:?} > {}", self.p999, t.max_p999));
        }
        let checked = (self.compared + self.background_checked).max(1);
        let mask_share = self.jumps as f64 / checked as f64;
        if mask_share > t.max_jump_share {
            misses.push(format!("{} jumps ({:.3}%)", self.jumps, mask_share * 100.0));
        }
        if self.share < t.min_share {
            misses.push(format!(
                "only {:.1}% of covered pixels compared",
                self.share * 100.0
            ));
        }
        if misses.is_empty() {
            Ok(())
        } else {
            Err(format!("{} ({self})", misses.join(", ")))
        }
    }
}

impl std::fmt::Display for Comparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "PSNR {:.1} dB, p99.9 {:?}, max {:?} at {:?}, mean {:.3?}, {}/{} covered compared \
             ({:.1}%), {} jumps",
            self.psnr_db,
            self.p999,
            self.max,
            self.max_at,
            self.mean,
            self.compared,
            self.covered,
            self.share * 100.0,
            self.jumps
        )
    }
}

/// Whether the coverage is the same over the 3×3 neighbourhood of `(x, y)` (clipped to the
/// image).
fn uniform_neighbourhood(
    coverage: &[u64],
    width: usize,
    height: usize,
    x: usize,
    y: usize,
) -> bool {
    let c = coverage[y * width + x];
    let (x0, x1) = (x.saturating_sub(1), (x + 1).min(width - 1));
    let (y0, y1) = (y.saturating_sub(1), (y + 1).min(height - 1));
    (y0..=y1).all(|j| (x0..=x1).all(|i| coverage[j * width + i] == c))
}

/// Compares `image` with `reference` (both `width × height` RGBA8, row-major) on the pixels
/// `coverage` (the reference's, as [`coverage_id`]s) marks as away from edges.
///
/// # Panics
/// If the slices do not all hold `width × height` pixels.
#[must_use]
pub fn compare(
    image: &[[u8; 4]],
    reference: &[[u8; 4]],
    coverage: &[u64],
    width: u32,
    height: u32,
) -> Comparison {
    let (w, h) = (width as usize, height as usize);
    let n = w * h;
    assert!(
        image.len() == n && reference.len() == n && coverage.len() == n,
        "compare: {} / {} / {} pixels for a {width}×{height} image",
        image.len(),
        reference.len(),
        coverage.len()
    );
    let mut out = Comparison::default();
    let mut errors: [Vec<u8>; 4] = Default::default();
    let mut sum = [0u64; 4];
    let mut squared = 0u64;
    let mut worst = 0u8;
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let covered = coverage[i] != BACKGROUND;
            out.covered += covered as usize;
            if !uniform_neighbourhood(coverage, w, h, x, y) {
                continue;
            }
            let e: [u8; 4] = std::array::from_fn(|c| image[i][c].abs_diff(reference[i][c]));
            let jump = e.iter().any(|&d| d > JUMP);
            out.jumps += jump as usize;
            if !covered {
                out.background_checked += 1;
                continue;
            }
            out.compared += 1;
            for c in 0..4 {
                errors[c].push(e[c]);
                sum[c] += e[c] as u64;
                if c < 3 {
                    squared += e[c] as u64 * e[c] as u64;
                }
                if e[c] > out.max[c] {
                    out.max[c] = e[c];
                }
                if e[c] > worst {
                    worst = e[c];
                    out.max_at = Some((x as u32, y as u32));
                }
            }
        }
    }
    out.share = if out.covered == 0 {
        1.0
    } else {
        out.compared as f64 / out.covered as f64
    };
    let count = out.compared.max(1) as f64;
    out.mean = std::array::from_fn(|c| sum[c] as f64 / count);
    for (c, e) in errors.iter_mut().enumerate() {
        e.sort_unstable();
        if !e.is_empty() {
            let k = ((e.len() as f64 * 0.999).ceil() as usize).clamp(1, e.len()) - 1;
            out.p999[c] = e[k];
        }
    }
    let mse = squared as f64 / (3.0 * count);
    out.psnr_db = if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    };
    out
}

/// The ids [`compare`] masks by, from the reference's coverage: item and triangle
/// (DESIGN.md's mask, `by_triangle`) or the item alone (for smooth meshes seen small, where
/// nearly every pixel touches a triangle edge and the shading is continuous across it); the
/// background is [`BACKGROUND`].
#[must_use]
pub fn reference_coverage(coverage: &[eyelet_reference::Coverage], by_triangle: bool) -> Vec<u64> {
    coverage
        .iter()
        .map(|c| {
            if !c.is_covered() {
                BACKGROUND
            } else if by_triangle {
                coverage_id(c.item, c.triangle)
            } else {
                coverage_id(c.item, 0)
            }
        })
        .collect()
}

/// [`compare`] of a renderer's sRGB8 image with the reference's image of the same frame,
/// masked by [`reference_coverage`].
#[must_use]
pub fn compare_with_reference(
    rendered: &[[u8; 4]],
    reference: &eyelet_reference::EyeImage,
    by_triangle: bool,
) -> Comparison {
    compare(
        rendered,
        &reference.srgb8,
        &reference_coverage(&reference.coverage, by_triangle),
        reference.width,
        reference.height,
    )
}

/// PSNR (dB) of `a` against `b` over the RGB channels of every pixel, infinite when they
/// are equal: how far apart two GPU images are (no reference, no edge mask; for that,
/// [`compare`]).
///
/// ```
/// use eyelet_testkit::compare::image_psnr;
///
/// let a = [[0, 0, 0, 255]; 4];
/// assert_eq!(image_psnr(&a, &a), f64::INFINITY);
/// let mut b = a;
/// b[0][0] = 255; // one channel of one pixel off by 255: MSE 255² / 12
/// assert!((image_psnr(&a, &b) - 10.0 * 12f64.log10()).abs() < 1e-12);
/// ```
///
/// # Panics
/// If the images differ in length.
#[must_use]
pub fn image_psnr(a: &[[u8; 4]], b: &[[u8; 4]]) -> f64 {
    assert_eq!(a.len(), b.len(), "images of different sizes");
    let squared: u64 = a
        .iter()
        .zip(b)
        .flat_map(|(p, q)| (0..3).map(move |c| u64::from(p[c].abs_diff(q[c])).pow(2)))
        .sum();
    if squared == 0 {
        return f64::INFINITY;
    }
    let mse = squared as f64 / (3 * a.len()) as f64;
    10.0 * (255.0f64 * 255.0 / mse).log10()
}

/// The largest per-channel difference between two images of the same size (every pixel).
///
/// # Panics
/// If the images differ in length.
#[must_use]
pub fn max_difference(a: &[[u8; 4]], b: &[[u8; 4]]) -> u8 {
    assert_eq!(a.len(), b.len(), "images of different sizes");
    a.iter()
        .zip(b)
        .flat_map(|(p, q)| (0..4).map(move |c| p[c].abs_diff(q[c])))
        .max()
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_left_out_and_interior_compared() {
        // 4×3: left half item 0, right half item 1.
        let cov: Vec<u64> = (0..12)
            .map(|i| if i % 4 < 2 { 0 } else { 1 << 32 })
            .collect();
        let a = vec![[10u8, 10, 10, 255]; 12];
        let mut b = a.clone();
        b[1] = [200, 10, 10, 255]; // on the edge column: ignored
        let c = compare(&a, &b, &cov, 4, 3);
        assert_eq!(c.covered, 12);
        assert_eq!(
            c.compared, 6,
            "only the outer columns have uniform neighbourhoods"
        );
        assert_eq!(c.max_error(), 0);
        assert!(c.psnr_db.is_infinite());
    }

    #[test]
    fn errors_are_measured_in_steps() {
        let cov = vec![0u64; 9];
        let a = vec![[100u8, 100, 100, 255]; 9];
        let mut b = a.clone();
        b[4] = [102, 100, 100, 255];
        let c = compare(&a, &b, &cov, 3, 3);
        assert_eq!(c.compared, 9);
        assert_eq!(c.max, [2, 0, 0, 0]);
        assert_eq!(c.max_at, Some((1, 1)));
        assert_eq!(c.jumps, 0);
        let want = 10.0 * (255.0f64 * 255.0 / (4.0 / 27.0)).log10();
        assert!((c.psnr_db - want).abs() < 1e-9);
    }

    #[test]
    fn a_surface_on_the_background_is_a_jump() {
        let cov = vec![BACKGROUND; 9];
        let a = vec![[0u8, 0, 0, 255]; 9];
        let mut b = a.clone();
        b[4] = [255, 255, 255, 255];
        let c = compare(&b, &a, &cov, 3, 3);
        assert_eq!(c.covered, 0);
        assert_eq!(c.background_checked, 9);
        assert_eq!(c.jumps, 1);
        assert!(c.check(&Thresholds::default()).is_err());
    }
}
