//! Mipmaps: the chain of ever smaller copies of a texture that minification samples, made
//! once on the CPU when a [`Texture`](crate::Texture) is created, so the GPU and the f64
//! reference read byte-identical levels.
//!
//! - **Sizes**: level `k + 1` is `max(1, ⌊w/2⌋) × max(1, ⌊h/2⌋)` of level `k` (what Vulkan,
//!   GL and wgpu expect), down to 1×1: `⌊log2(max(w, h))⌋ + 1` levels.
//! - **Filter**: a box filter over the exact footprint. Along an axis of `n` texels shrinking
//!   to `m`, destination texel `i` covers source interval `[i·n/m, (i+1)·n/m)` and averages
//!   the source texels weighted by their overlap with it. For even `n` that is the usual
//!   2-tap ½ + ½; for odd `n` (`n = 2m + 1`) each destination texel spans `2 + 1/m`
//!   texels, so it takes 3 taps with fractional end weights and no source texel is dropped
//!   or counted twice; a side of 1 is copied. The 2-D filter is the product of the two axes'.
//! - **Colour space**: sRGB colour is decoded to linear, averaged, and re-encoded with the
//!   piecewise IEC 61966-2-1 curve and round-to-nearest (`⌊255·srgb(x) + ½⌋`); data that is
//!   not sRGB (normal, occlusion maps) and alpha are averaged as stored and rounded the same.
//!   Colour is not weighted by alpha (the GPU filters straight, not premultiplied, colour).
//!
//! Everything is f64 arithmetic in a fixed order, so the result is the same on every host.
//! The sRGB curve is [`eyelet_shading::srgb`]'s, the one the reference renderer decodes with.

use eyelet_shading::srgb::{encode_srgb8, srgb8_decode_table, unorm8};

/// The number of levels of a full chain for a `width × height` texture (both at least 1):
/// `⌊log2(max(width, height))⌋ + 1`.
///
/// ```
/// assert_eq!(eyelet_scene::mip_level_count(256, 256), 9);
/// assert_eq!(eyelet_scene::mip_level_count(5, 3), 3); // 5×3, 2×1, 1×1
/// assert_eq!(eyelet_scene::mip_level_count(1, 1), 1);
/// ```
#[must_use]
pub fn mip_level_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// The size of level `level` of a `width × height` texture: each side halved (rounded down)
/// `level` times, at least 1.
#[must_use]
pub fn mip_size(width: u32, height: u32, level: u32) -> (u32, u32) {
    let half = |n: u32| n.checked_shr(level).unwrap_or(0).max(1);
    (half(width), half(height))
}

/// Every level after level 0 of the `width × height` RGBA8 image `level0` (row-major from
/// the top-left), appended one after another in order 1, 2, … down to 1×1, each
/// [`mip_size`]d. `srgb` says whether the RGB channels are sRGB-encoded (decoded, averaged
/// in linear, re-encoded) or linear data (averaged as stored); alpha is always linear.
///
/// `level0.len()` must be `width · height · 4` (a [`Texture`](crate::Texture) checks it).
#[must_use]
pub fn generate_mipmaps(width: u32, height: u32, level0: &[u8], srgb: bool) -> Vec<u8> {
    debug_assert_eq!(level0.len() as u64, width as u64 * height as u64 * 4);
    let decode = decode_table(srgb);
    let mut out = Vec::with_capacity(level0.len() / 3 + 4);
    // The previous level's bytes (level 0 first); each tap decodes through the table, so
    // no decoded copy of a level is ever held (a large texture would need 32 bytes a texel).
    let mut prev: Option<Vec<u8>> = None;
    let (mut w, mut h) = (width, height);
    while w > 1 || h > 1 {
        let src = prev.as_deref().unwrap_or(level0);
        let (dw, dh) = (half(w), half(h));
        let (wx, wy) = (box_weights(w, dw), box_weights(h, dh));
        let mut dst = Vec::with_capacity(dw as usize * dh as usize * 4);
        for taps_y in &wy {
            for taps_x in &wx {
                let mut acc = [0.0f64; 4];
                for &(y, fy) in taps_y {
                    for &(x, fx) in taps_x {
                        let i = (y as usize * w as usize + x as usize) * 4;
                        let f = fx * fy;
                        for c in 0..3 {
                            acc[c] += decode[src[i + c] as usize] * f;
                        }
                        acc[3] += src[i + 3] as f64 / 255.0 * f;
                    }
                }
                // Re-encoded from the exact average; the next level filters these rounded
                // bytes, so each level is what a file holding them would give.
                dst.extend([
                    encode(acc[0], srgb),
                    encode(acc[1], srgb),
                    encode(acc[2], srgb),
                    unorm8(acc[3]),
                ]);
            }
        }
        out.extend_from_slice(&dst);
        prev = Some(dst);
        (w, h) = (dw, dh);
    }
    out
}

fn half(n: u32) -> u32 {
    (n / 2).max(1)
}

/// For each of the `m` destination texels along an axis of `n` source texels, its source
/// taps `(index, weight)`: the overlap of source texel `j`'s `[j, j+1)` with the destination
/// footprint `[i·n/m, (i+1)·n/m)`, divided by the footprint's length, so the weights sum to 1.
fn box_weights(n: u32, m: u32) -> Vec<Vec<(u32, f64)>> {
    (0..m)
        .map(|i| {
            // Integer bounds of the footprint, exact: i·n/m as a rational.
            let (lo_num, hi_num) = (i as u64 * n as u64, (i as u64 + 1) * n as u64);
            let first = (lo_num / m as u64) as u32;
            let last = hi_num.div_ceil(m as u64) as u32; // one past
            (first..last)
                .map(|j| {
                    // Overlap of [j, j+1) with [lo, hi) in units of 1/m texel (exact), over
                    // the footprint's length n/m: (b − a)/n.
                    let a = (j as u64 * m as u64).max(lo_num);
                    let b = ((j as u64 + 1) * m as u64).min(hi_num);
                    (j, (b - a) as f64 / n as f64)
                })
                .collect()
        })
        .collect()
}

fn decode_table(srgb: bool) -> [f64; 256] {
    if srgb {
        srgb8_decode_table()
    } else {
        std::array::from_fn(|i| i as f64 / 255.0)
    }
}

fn encode(x: f64, srgb: bool) -> u8 {
    if srgb { encode_srgb8(x) } else { unorm8(x) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_weights_cover_each_source_texel_exactly_once() {
        for n in 1..40u32 {
            let m = half(n);
            let w = box_weights(n, m);
            let mut per_source = vec![0.0f64; n as usize];
            for taps in &w {
                let sum: f64 = taps.iter().map(|t| t.1).sum();
                assert!((sum - 1.0).abs() < 1e-12, "n = {n}: weights sum to {sum}");
                for &(j, f) in taps {
                    per_source[j as usize] += f * n as f64 / m as f64;
                }
            }
            for (j, c) in per_source.iter().enumerate() {
                assert!(
                    (c - 1.0).abs() < 1e-12,
                    "n = {n}: source texel {j} counted {c} times, expected once"
                );
            }
        }
        assert_eq!(
            box_weights(4, 2),
            vec![vec![(0, 0.5), (1, 0.5)], vec![(2, 0.5), (3, 0.5)]]
        );
        // 5 → 2: each destination texel spans 2.5 texels: 1, 1, ½ and ½, 1, 1 (over 2.5).
        assert_eq!(
            box_weights(5, 2),
            vec![
                vec![(0, 0.4), (1, 0.4), (2, 0.2)],
                vec![(2, 0.2), (3, 0.4), (4, 0.4)]
            ]
        );
    }

    #[test]
    fn the_srgb_curve_round_trips_every_code() {
        for i in 0..=255u8 {
            let back = encode(eyelet_shading::srgb::srgb_to_linear(i as f64 / 255.0), true);
            assert_eq!(back, i, "sRGB code {i} decoded and encoded gave {back}");
        }
    }
}
