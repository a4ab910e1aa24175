//! The sRGB transfer functions, exactly as IEC 61966-2-1 writes them.
//!
//! Textures store sRGB-encoded colour and the eye targets are sRGB formats, so a colour is
//! decoded once when a texel is read ([`srgb_to_linear`], before any filtering, as a GPU's
//! `*Srgb` texture format does) and encoded once when the final image is stored
//! ([`linear_to_srgb`], [`encode_srgb8`]). Everything in between is linear. The piecewise
//! definition is used, not a pure power curve, because that is what the hardware implements.
//!
//! Shared by the reference renderer (texel decoding, image encoding) and the scene's mipmap
//! generation (sRGB texels averaged in linear light), so both use one curve.

/// Decodes one sRGB-encoded channel in [0, 1] to linear:
/// `c ≤ 0.04045 ? c/12.92 : ((c + 0.055)/1.055)^2.4`.
///
/// Values outside [0, 1] follow the same formula (negative values take the linear branch).
#[must_use]
#[inline]
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Encodes one linear channel to sRGB: `x ≤ 0.0031308 ? 12.92x : 1.055·x^(1/2.4) − 0.055`.
///
/// The input is clamped to [0, 1] first (NaN becomes 0), as storing into an `Unorm` target
/// does, so the result is always in [0, 1].
#[must_use]
#[inline]
pub fn linear_to_srgb(x: f64) -> f64 {
    let x = clamp01(x);
    if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// A linear channel as the 8-bit value an sRGB target stores: [`linear_to_srgb`], then
/// round to nearest (`floor(y·255 + 0.5)`).
#[must_use]
#[inline]
pub fn encode_srgb8(x: f64) -> u8 {
    unorm8(linear_to_srgb(x))
}

/// A value in [0, 1] (clamped; NaN becomes 0) as an 8-bit unorm, rounded to nearest. Alpha
/// is stored this way, without the sRGB curve.
#[must_use]
#[inline]
pub fn unorm8(x: f64) -> u8 {
    // In [0, 255.5], so the cast cannot saturate except at exactly 255.5, which floors to 255.
    (clamp01(x) * 255.0 + 0.5).floor().min(255.0) as u8
}

/// The linear value of every 8-bit sRGB code, `srgb_to_linear(i / 255)`.
///
/// Texel decoding looks its values up here; the table holds exactly what the formula gives.
#[must_use]
pub fn srgb8_decode_table() -> [f64; 256] {
    std::array::from_fn(|i| srgb_to_linear(i as f64 / 255.0))
}

/// Clamps to [0, 1]; `max` returns the non-NaN operand, so NaN maps to 0 (as `saturate` does).
/// `f64::clamp` would pass NaN through, which is why it is not used.
///
/// ```
/// use eyelet_shading::srgb::clamp01;
/// assert_eq!((clamp01(f64::NAN), clamp01(-1.0), clamp01(0.25), clamp01(9.0)), (0.0, 0.0, 0.25, 1.0));
/// ```
#[must_use]
#[inline]
#[allow(clippy::manual_clamp)]
pub fn clamp01(x: f64) -> f64 {
    x.max(0.0).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_of_known_values_matches_the_standard() {
        // 0.5 linear is 0.7353569830524495 sRGB, 187.52 -> 188.
        for (linear, want) in [(0.0, 0u8), (1.0, 255), (0.5, 188), (0.0031308, 10)] {
            let got = encode_srgb8(linear);
            assert_eq!(
                got, want,
                "encode_srgb8({linear}): expected {want}, got {got}"
            );
        }
    }

    #[test]
    fn decode_then_encode_round_trips_every_code() {
        let table = srgb8_decode_table();
        for (i, &lin) in table.iter().enumerate() {
            let got = encode_srgb8(lin);
            assert_eq!(
                got as usize, i,
                "code {i} decodes to {lin} and re-encodes to {got}"
            );
        }
    }

    #[test]
    fn branches_meet_within_the_standards_rounding() {
        // The standard's rounded constants leave the two branches ~2.3e-9 apart at the
        // threshold (a known property of sRGB); a wrong constant would show as far more.
        let below = srgb_to_linear(0.04045);
        let above = srgb_to_linear(0.04045 + 1e-12);
        assert!(
            (below - above).abs() < 1e-8,
            "decode jumps: {below} vs {above}"
        );
        let below = linear_to_srgb(0.0031308);
        let above = linear_to_srgb(0.0031308 + 1e-12);
        assert!(
            (below - above).abs() < 1e-6,
            "encode jumps: {below} vs {above}"
        );
    }

    #[test]
    fn out_of_range_and_nan_encode_to_the_clamped_value() {
        assert_eq!(encode_srgb8(f64::NAN), 0, "NaN");
        assert_eq!(encode_srgb8(-3.0), 0, "negative");
        assert_eq!(encode_srgb8(7.0), 255, "above 1");
        assert_eq!(unorm8(f64::INFINITY), 255, "infinity");
        assert_eq!(unorm8(0.5), 128, "0.5 rounds half up: 127.5 + 0.5 -> 128");
    }
}
