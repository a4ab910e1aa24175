//! The accuracy numbers of one scene, both eyes together, from eyelet_render's
//! [`compare`](eyelet_testkit::compare) (the measure of DESIGN.md: sRGB8 images, pixels away
//! from the reference's coverage edges, 1/255 steps), plus the alpha-mask decisions.
//!
//! `compare` leaves out every pixel next to a coverage edge, and a mask's cut-out contour is
//! one, so decisions that differ right at the cutoff would not show. They are judged by the
//! test kit's [`mask`](eyelet_testkit::mask) probe instead, on the masked item's footprint.

use eyelet_reference::{Coverage, EyeImage as ReferenceImage};
use eyelet_render::EyeImage;
use eyelet_testkit::compare::{BACKGROUND, Comparison, compare, coverage_id};
pub use eyelet_testkit::mask::{MaskProbe, abs_diff};

/// The numbers of one scene, both eyes together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// Compared pixels over covered pixels (1 where nothing is covered).
    pub compared_share: f64,
    /// Pixels compared, both eyes: with none, the other numbers say nothing (PSNR reads
    /// infinite), and [`run`](crate::accuracy::run) refuses the scene.
    pub compared: usize,
    /// `10·log10(255² / MSE)` over the compared RGB samples of both eyes, dB; infinite when
    /// they are equal.
    pub psnr: f64,
    /// Mean absolute RGB error, 1/255 steps.
    pub mean: f64,
    /// 99.9th percentile of the error, the worse channel and eye, 1/255 steps.
    pub p999: u8,
    /// Largest error over the channels, 1/255 steps.
    pub max: u8,
    /// Largest error of R, G, B and A, 1/255 steps.
    pub max_per_channel: [u8; 4],
    /// Pixels where the GPU kept a masked fragment the reference discarded, or the reverse.
    pub mask_disagreements: u64,
    /// Pixels where a mask decision was judged.
    pub mask_decided: u64,
}

/// Compares one GPU eye with the reference's image of the same eye.
#[must_use]
pub fn compare_eye(gpu: &EyeImage, reference: &ReferenceImage) -> Comparison {
    let coverage: Vec<u64> = reference.coverage.iter().map(|&c| id(c)).collect();
    compare(
        &gpu.rgba8,
        &reference.srgb8,
        &coverage,
        reference.width,
        reference.height,
    )
}

fn id(c: Coverage) -> u64 {
    if c.is_covered() {
        coverage_id(c.item, c.triangle)
    } else {
        BACKGROUND
    }
}

fn mse(c: &Comparison) -> f64 {
    if c.psnr_db.is_finite() {
        255.0 * 255.0 / 10f64.powf(c.psnr_db / 10.0)
    } else {
        0.0
    }
}

/// Both eyes' comparisons as one: PSNR and mean over all compared pixels of both, the worse
/// eye's percentile and maximum; the mask counts are left at zero.
#[must_use]
pub fn combine(eyes: &[Comparison]) -> Metrics {
    let compared: usize = eyes.iter().map(|c| c.compared).sum();
    let covered: usize = eyes.iter().map(|c| c.covered).sum();
    let weight = |c: &Comparison| c.compared as f64 / compared.max(1) as f64;
    let mse: f64 = eyes.iter().map(|c| mse(c) * weight(c)).sum();
    let mean: f64 = eyes
        .iter()
        .map(|c| (c.mean[0] + c.mean[1] + c.mean[2]) / 3.0 * weight(c))
        .sum();
    let mut max_per_channel = [0u8; 4];
    for c in eyes {
        for (m, &e) in max_per_channel.iter_mut().zip(&c.max) {
            *m = (*m).max(e);
        }
    }
    Metrics {
        compared_share: if covered == 0 {
            1.0
        } else {
            compared as f64 / covered as f64
        },
        compared,
        psnr: if mse == 0.0 {
            f64::INFINITY
        } else {
            10.0 * (255.0f64 * 255.0 / mse).log10()
        },
        mean,
        p999: eyes.iter().map(Comparison::p999_max).max().unwrap_or(0),
        max: max_per_channel.into_iter().max().unwrap_or(0),
        max_per_channel,
        mask_disagreements: 0,
        mask_decided: 0,
    }
}

/// `|gpu − reference| × gain` per colour channel, clamped, opaque: a picture of where the
/// error is.
#[must_use]
pub fn amplified_difference(gpu: &[[u8; 4]], reference: &[[u8; 4]], gain: u32) -> Vec<[u8; 4]> {
    gpu.iter()
        .zip(reference)
        .map(|(&g, &r)| {
            let [a, b, c] = abs_diff(g, r).map(|d| (d as u32 * gain).min(255) as u8);
            [a, b, c, 255]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec4;

    fn image(w: u32, h: u32, srgb8: Vec<[u8; 4]>, coverage: Vec<Coverage>) -> ReferenceImage {
        ReferenceImage {
            width: w,
            height: h,
            linear: vec![DVec4::ZERO; (w * h) as usize],
            srgb8,
            coverage,
        }
    }

    fn comparison(compared: usize, psnr_db: f64, max: u8) -> Comparison {
        Comparison {
            covered: compared * 2,
            compared,
            psnr_db,
            max: [max, 0, 0, 0],
            p999: [max, 0, 0, 0],
            ..Comparison::default()
        }
    }

    #[test]
    fn eyes_combine_by_compared_pixels() {
        let exact = comparison(100, f64::INFINITY, 0);
        let m = combine(&[exact.clone(), exact]);
        assert_eq!((m.psnr, m.max, m.compared_share), (f64::INFINITY, 0, 0.5));
        // One eye exact, the other at 40 dB with as many pixels: half its MSE, +3.01 dB.
        let m = combine(&[comparison(50, f64::INFINITY, 0), comparison(50, 40.0, 3)]);
        assert!(
            (m.psnr - (40.0 + 10.0 * 2f64.log10())).abs() < 1e-9,
            "{}",
            m.psnr
        );
        assert_eq!((m.p999, m.max, m.max_per_channel), (3, 3, [3, 0, 0, 0]));
    }

    #[test]
    fn mask_decisions_are_judged_on_the_unmasked_footprint() {
        // 5×1... as 5×3: a masked item 0 (white) over black covers everything unmasked; the
        // reference keeps the left 3 columns, the GPU the left 2.
        let (w, h) = (5u32, 3u32);
        let n = (w * h) as usize;
        let item = Coverage {
            item: 0,
            triangle: 0,
        };
        let white = [255, 255, 255, 255];
        let black = [0, 0, 0, 255];
        let unmasked = image(w, h, vec![white; n], vec![item; n]);
        let behind = image(w, h, vec![black; n], vec![Coverage::NONE; n]);
        let col = |i: usize| i % w as usize;
        let masked_cov = (0..n).map(|i| if col(i) < 3 { item } else { Coverage::NONE });
        let masked = image(w, h, vec![black; n], masked_cov.collect());
        let gpu: Vec<[u8; 4]> = (0..n)
            .map(|i| if col(i) < 2 { white } else { black })
            .collect();
        let probe = MaskProbe {
            masked: &masked,
            unmasked: &unmasked,
            behind: &behind,
            mask_items: &[0],
        };
        let d = probe.judge(&gpu);
        assert_eq!((d.decided, d.disagreements), (15, 3));
    }

    #[test]
    fn difference_image_amplifies_and_clamps() {
        let d = amplified_difference(&[[10, 10, 10, 0]], &[[11, 18, 200, 9]], 32);
        assert_eq!(d, vec![[32, 255, 255, 255]]);
    }
}
