//! Texture sampling with glTF's sampler rules, as wgpu (Vulkan / D3D) implements them.
//!
//! Texture space: `u` runs left to right and `v` top to bottom over the image (glTF), texel
//! `(i, j)` covers `[i, i + 1) × [j, j + 1)` in units of texels, so its centre is at
//! `((i + 0.5)/w, (j + 0.5)/h)` in UV.
//!
//! - **Nearest** takes the texel containing the point: `i = floor(u·w)`.
//! - **Linear** is bilinear between the four texels around the point: with
//!   `x = u·w − 0.5`, `i0 = floor(x)`, weight `x − i0` on `i0 + 1`.
//! - Wrapping is applied to each integer texel index, per axis, as the Vulkan specification
//!   defines it, so a bilinear footprint that straddles the border wraps texel by texel.
//! - Colour channels are decoded from sRGB to linear **before** filtering (what an
//!   `Rgba8UnormSrgb` texture does); alpha is linear and filtered as stored. A
//!   [`TextureEncoding::Linear`] texture (normal and occlusion maps, `Rgba8Unorm` on the
//!   GPU) reads every channel as `byte / 255`.
//!
//! **Mipmaps.** Each texture carries its mipmap chain, made once when it was created
//! (`eyelet_scene::mipmap`), and the GPU uploads the same bytes, so both renderers filter
//! identical levels. The level of detail comes from the pixel's UV footprint, as Vulkan
//! defines it: with the UV steps `dx`, `dy` of one pixel along screen x and y,
//! `ρ = max(|dx·size|, |dy·size|)` (Euclidean lengths, in level-0 texels) and
//! `λ = log2 ρ`, computed as `½·log2_linear(ρ²)` with the piecewise-linear `log2` that
//! llvmpipe uses ([`log2_linear`]; measured on the horizon floor: 60.7 dB against lavapipe
//! with it, 53.4 dB with the exact `log2`). `λ ≤ 0` magnifies: `mag_filter` in level 0. `λ > 0` minifies:
//! `min_filter` inside the level(s) that `d = min(λ, levels − 1)` picks through the
//! sampler's `mipmap_filter` (see [`Sampled::sample_footprint`]); without one (or with
//! mipmaps switched off in the settings) level 0 only. The renderer takes the footprint
//! from differences across the pixel's 2×2 quad (UV at the quad's top-left pixel centre and
//! at its right and lower neighbours, on the triangle's plane even outside it), as GPUs take
//! coarse derivatives: one footprint, so one λ, per quad. Measured against lavapipe on the
//! horizon floor (exact `log2`): coarse quad differences 53.4 dB, fine (per row and column
//! of the quad) 53.3, each pixel's own forward differences 52.3, central differences at the
//! pixel centre 50.4; `ρ` as the largest component (`max |∂u|, |∂v|`) 37.4. [`Sampled::sample`] always uses
//! `mag_filter` (a zero footprint).

use eyelet_scene::{FilterMode, Texture, TextureEncoding, WrapMode};
use glam::{DVec2, DVec4};

/// A texture prepared for sampling: the texels of each mipmap level it samples decoded to
/// linear once, so filtering reads linear values (and the decode is done once per texel,
/// not once per sample).
#[derive(Clone, Debug)]
pub struct Sampled {
    /// Level 0, then the chain (only level 0 when mipmaps are off).
    levels: Vec<Level>,
    wrap_u: WrapMode,
    wrap_v: WrapMode,
    filter: FilterMode,
    min_filter: FilterMode,
    mipmap_filter: FilterMode,
}

/// One mipmap level, decoded.
#[derive(Clone, Debug)]
struct Level {
    width: u32,
    height: u32,
    /// Linear RGBA per texel, row-major from the top-left.
    texels: Vec<DVec4>,
}

impl Sampled {
    /// Decodes `texture`'s texels (colour from sRGB, or as stored for a linear texture;
    /// alpha as stored), every level of its mipmap chain, and keeps its sampler.
    #[must_use]
    pub fn new(texture: &Texture) -> Self {
        Self::with_mipmaps(texture, true)
    }

    /// [`new`](Self::new), with `mipmaps` off decoding and sampling level 0 only (as the GPU
    /// renderer's `RendererSettings::mipmaps` does). A sampler without a `mipmap_filter`
    /// samples level 0 only either way.
    #[must_use]
    pub fn with_mipmaps(texture: &Texture, mipmaps: bool) -> Self {
        let srgb = crate::srgb::srgb8_decode_table();
        let linear: [f64; 256] = std::array::from_fn(|i| i as f64 / 255.0);
        let table = match texture.encoding() {
            TextureEncoding::Srgb => &srgb,
            TextureEncoding::Linear => &linear,
        };
        let s = texture.sampler;
        let count = if mipmaps && s.mipmap_filter.is_some() {
            texture.level_count()
        } else {
            1
        };
        let levels = (texture.levels().take(count as usize))
            .map(|l| Level {
                width: l.width,
                height: l.height,
                texels: (l.rgba8.chunks_exact(4))
                    .map(|t| {
                        DVec4::new(
                            table[t[0] as usize],
                            table[t[1] as usize],
                            table[t[2] as usize],
                            t[3] as f64 / 255.0,
                        )
                    })
                    .collect(),
            })
            .collect();
        Self {
            levels,
            wrap_u: s.wrap_u,
            wrap_v: s.wrap_v,
            filter: s.mag_filter,
            min_filter: s.min_filter,
            mipmap_filter: s.mipmap_filter.unwrap_or(FilterMode::Nearest),
        }
    }

    /// Whether sampling this texture depends on the footprint (`min_filter` differs from
    /// `mag_filter`, or it has mipmap levels to choose from); when it does not,
    /// [`sample`](Self::sample) is the same and cheaper.
    #[must_use]
    pub fn needs_footprint(&self) -> bool {
        self.min_filter != self.filter || self.levels.len() > 1
    }

    /// The number of levels sampled (1 when mipmaps are off).
    #[must_use]
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    /// The unclamped level of detail `λ ≈ log2 ρ` of a footprint (see the module docs):
    /// `ρ = max(|dx·size|, |dy·size|)` with level 0's size, and
    /// `λ = ½·log2_linear(ρ²)` with the piecewise-linear [`log2_linear`]. Non-finite for a
    /// zero or non-finite footprint.
    #[must_use]
    pub fn lod(&self, dx: DVec2, dy: DVec2) -> f64 {
        let base = &self.levels[0];
        let size = DVec2::new(base.width as f64, base.height as f64);
        let rho2 = (dx * size)
            .length_squared()
            .max((dy * size).length_squared());
        0.5 * log2_linear(rho2)
    }

    /// The linear RGBA at `uv` for a pixel whose UV changes by `dx` one pixel to the right
    /// and by `dy` one pixel down. Where the footprint magnifies (`λ ≤ 0`, see
    /// [`lod`](Self::lod)) level 0 with `mag_filter`; where it minifies, `min_filter` in
    /// the level(s) `d = min(λ, levels − 1)` names: the nearest, `⌈d + ½⌉ − 1`, or a blend
    /// of `⌊d⌋` and `⌊d⌋ + 1` by `d − ⌊d⌋` (Vulkan's rules). A non-finite footprint
    /// magnifies.
    #[must_use]
    pub fn sample_footprint(&self, uv: DVec2, dx: DVec2, dy: DVec2) -> DVec4 {
        let lambda = self.lod(dx, dy);
        if lambda.is_nan() || lambda <= 0.0 {
            return self.filtered(0, uv, self.filter);
        }
        let q = (self.levels.len() - 1) as f64;
        let d = lambda.min(q);
        match self.mipmap_filter {
            FilterMode::Nearest => {
                let level = ((d + 0.5).ceil() - 1.0).max(0.0) as usize;
                self.filtered(level, uv, self.min_filter)
            }
            FilterMode::Linear => {
                let lo = d.floor();
                let delta = d - lo;
                let lo = lo as usize;
                let a = self.filtered(lo, uv, self.min_filter);
                if delta == 0.0 {
                    return a;
                }
                let b = self.filtered(lo + 1, uv, self.min_filter);
                a * (1.0 - delta) + b * delta
            }
        }
    }

    /// The linear RGBA of the texture at `uv`, filtered with the sampler's `mag_filter` in
    /// level 0.
    ///
    /// Any `uv` gives a value: coordinates far outside [0, 1] wrap (or clamp), and a NaN
    /// coordinate reads texel 0 of that axis.
    #[must_use]
    pub fn sample(&self, uv: DVec2) -> DVec4 {
        self.filtered(0, uv, self.filter)
    }

    fn filtered(&self, level: usize, uv: DVec2, filter: FilterMode) -> DVec4 {
        let l = &self.levels[level];
        let (w, h) = (l.width as f64, l.height as f64);
        match filter {
            FilterMode::Nearest => {
                let i = wrap(floor_index(uv.x * w), l.width, self.wrap_u);
                let j = wrap(floor_index(uv.y * h), l.height, self.wrap_v);
                l.texel(i, j)
            }
            FilterMode::Linear => {
                let x = uv.x * w - 0.5;
                let y = uv.y * h - 0.5;
                let (x0, y0) = (x.floor(), y.floor());
                let (fx, fy) = (finite_or_zero(x - x0), finite_or_zero(y - y0));
                let (i0, j0) = (floor_index(x0), floor_index(y0));
                let i = [
                    wrap(i0, l.width, self.wrap_u),
                    wrap(i0.saturating_add(1), l.width, self.wrap_u),
                ];
                let j = [
                    wrap(j0, l.height, self.wrap_v),
                    wrap(j0.saturating_add(1), l.height, self.wrap_v),
                ];
                let top = l.texel(i[0], j[0]) * (1.0 - fx) + l.texel(i[1], j[0]) * fx;
                let bottom = l.texel(i[0], j[1]) * (1.0 - fx) + l.texel(i[1], j[1]) * fx;
                top * (1.0 - fy) + bottom * fy
            }
        }
    }
}

impl Level {
    /// The decoded texel at column `i`, row `j` (both already wrapped into range).
    fn texel(&self, i: u32, j: u32) -> DVec4 {
        self.texels[j as usize * self.width as usize + i as usize]
    }
}

/// `floor(x)` as an integer texel index. Saturates far outside the i64 range and maps NaN to
/// 0 (Rust's float-to-int cast), so hostile coordinates still name a texel.
fn floor_index(x: f64) -> i64 {
    x.floor() as i64
}

/// `log2 x` approximated linearly between powers of two: with `x = m·2^e`, `m` in [1, 2),
/// `e + (m − 1)`. Exact at powers of two, below `log2 x` elsewhere by at most 0.086. Vulkan
/// lets an implementation approximate `log2` in the level of detail, and llvmpipe (under
/// lavapipe and the GL backend alike) takes this one of `ρ²`; matching it is worth 7 dB on
/// the horizon floor (60.7 dB against 53.4 dB with the exact `log2`, lavapipe).
///
/// Zero gives −∞, +∞ gives +∞, NaN and negative values NaN (the exact `log2`'s edge
/// values), as does a subnormal `x` (exact `log2` there).
#[must_use]
pub fn log2_linear(x: f64) -> f64 {
    if !x.is_finite() || x <= 0.0 {
        return x.log2();
    }
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    if biased == 0 {
        return x.log2();
    }
    let m = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
    (biased - 1023) as f64 + (m - 1.0)
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}

/// An integer texel index brought into `0..size` by `mode` (Vulkan's wrap rules on texel
/// indices):
/// - Repeat: `i mod size`;
/// - MirroredRepeat: every other copy reversed, `m = i mod 2·size`,
///   `m < size ? m : 2·size − 1 − m` (so index −1 reads texel 0 and `size` reads `size − 1`);
/// - ClampToEdge: `clamp(i, 0, size − 1)`.
///
/// `size` must be at least 1 (a [`Texture`] always is).
#[must_use]
pub fn wrap(i: i64, size: u32, mode: WrapMode) -> u32 {
    let n = i64::from(size.max(1));
    let k = match mode {
        WrapMode::Repeat => i.rem_euclid(n),
        WrapMode::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            if m < n { m } else { 2 * n - 1 - m }
        }
        WrapMode::ClampToEdge => i.clamp(0, n - 1),
    };
    // In 0..n by construction, and n fits in u32.
    k as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use eyelet_scene::Sampler;

    #[test]
    fn wrap_modes_map_indices_as_vulkan_defines() {
        let cases = [
            (
                WrapMode::Repeat,
                [(-1, 3), (0, 0), (3, 3), (4, 0), (-5, 3), (9, 1)],
            ),
            (
                WrapMode::MirroredRepeat,
                [(-1, 0), (-4, 3), (-5, 3), (4, 3), (7, 0), (8, 0)],
            ),
            (
                WrapMode::ClampToEdge,
                [(-1, 0), (-100, 0), (0, 0), (3, 3), (4, 3), (1000, 3)],
            ),
        ];
        for (mode, pairs) in cases {
            for (i, want) in pairs {
                let got = wrap(i, 4, mode);
                assert_eq!(
                    got, want,
                    "{mode:?} wrap({i}, 4): expected {want}, got {got}"
                );
            }
        }
        assert_eq!(wrap(i64::MIN, 4, WrapMode::MirroredRepeat), 0);
        assert_eq!(wrap(i64::MAX, 4, WrapMode::Repeat), 3);
    }

    fn two_texels(filter: FilterMode, wrap_u: WrapMode) -> Sampled {
        // Texel 0 is black with alpha 0, texel 1 is sRGB 188 (linear ~0.5) with alpha 255.
        let bytes = vec![0, 0, 0, 0, 188, 188, 188, 255];
        let sampler = Sampler {
            wrap_u,
            wrap_v: WrapMode::ClampToEdge,
            mag_filter: filter,
            min_filter: filter,
            mipmap_filter: None,
        };
        Sampled::new(&Texture::new(2, 1, bytes, sampler).expect("valid texture"))
    }

    #[test]
    fn linear_filtering_blends_decoded_texels_not_encoded_ones() {
        let t = two_texels(FilterMode::Linear, WrapMode::ClampToEdge);
        let mid = t.sample(DVec2::new(0.5, 0.5));
        let lin188 = crate::srgb::srgb_to_linear(188.0 / 255.0);
        let want = lin188 / 2.0;
        assert!(
            (mid.x - want).abs() < 1e-15,
            "expected {want}, got {}",
            mid.x
        );
        assert!(
            (mid.w - 0.5).abs() < 1e-15,
            "alpha: expected 0.5, got {}",
            mid.w
        );
    }

    #[test]
    fn linear_filtering_wraps_each_texel_of_the_footprint() {
        // At u = 0 the footprint is texels -1 and 0, half each.
        let lin188 = crate::srgb::srgb_to_linear(188.0 / 255.0);
        for (mode, want) in [
            (WrapMode::Repeat, lin188 / 2.0),
            (WrapMode::MirroredRepeat, 0.0),
            (WrapMode::ClampToEdge, 0.0),
        ] {
            let got = two_texels(FilterMode::Linear, mode)
                .sample(DVec2::new(0.0, 0.5))
                .x;
            assert!(
                (got - want).abs() < 1e-15,
                "{mode:?}: expected {want}, got {got}"
            );
        }
    }

    #[test]
    fn nearest_takes_the_texel_containing_the_point() {
        let t = two_texels(FilterMode::Nearest, WrapMode::Repeat);
        let lin188 = crate::srgb::srgb_to_linear(188.0 / 255.0);
        for (u, want) in [(0.49, 0.0), (0.5, lin188), (1.2, 0.0), (-0.2, lin188)] {
            let got = t.sample(DVec2::new(u, 0.5)).x;
            assert_eq!(got, want, "u = {u}: expected {want}, got {got}");
        }
    }

    #[test]
    fn hostile_coordinates_still_read_a_texel() {
        let t = two_texels(FilterMode::Linear, WrapMode::MirroredRepeat);
        for u in [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -1e300] {
            let got = t.sample(DVec2::new(u, u));
            assert!(got.is_finite(), "uv = {u}: got {got}");
        }
    }

    #[test]
    fn a_minifying_footprint_switches_to_the_min_filter() {
        // Texel 0 black, texel 1 white; magnified bilinear, minified nearest.
        let t = Texture::new(
            2,
            1,
            vec![0, 0, 0, 255, 255, 255, 255, 255],
            eyelet_scene::Sampler {
                wrap_u: WrapMode::ClampToEdge,
                wrap_v: WrapMode::ClampToEdge,
                mag_filter: FilterMode::Linear,
                min_filter: FilterMode::Nearest,
                mipmap_filter: None,
            },
        )
        .unwrap();
        let s = Sampled::new(&t);
        assert!(s.needs_footprint());
        let at = DVec2::new(0.6, 0.5);
        let blend = s.sample(at).x;
        assert!(blend > 0.0 && blend < 1.0, "{blend}");
        let small = DVec2::new(0.1, 0.0); // 0.2 texels a pixel: magnified
        assert_eq!(s.sample_footprint(at, small, DVec2::ZERO), s.sample(at));
        let big = DVec2::new(0.0, 3.0); // 3 texels a pixel along v: minified
        assert_eq!(
            s.sample_footprint(at, DVec2::ZERO, big).x,
            1.0,
            "nearest reads texel 1"
        );
        let nan = DVec2::splat(f64::NAN);
        assert_eq!(s.sample_footprint(at, nan, nan), s.sample(at));
    }

    #[test]
    fn log2_linear_is_exact_at_powers_of_two_and_below_log2_elsewhere() {
        for e in -20..20 {
            let x = 2f64.powi(e);
            assert_eq!(log2_linear(x), e as f64, "2^{e}");
        }
        for i in 1..2000 {
            let x = i as f64 * 0.37;
            let (a, b) = (log2_linear(x), x.log2());
            assert!(
                a <= b + 1e-12 && b - a < 0.0861,
                "x = {x}: approx {a}, log2 {b}"
            );
        }
        assert_eq!(log2_linear(0.0), f64::NEG_INFINITY);
        assert_eq!(log2_linear(f64::INFINITY), f64::INFINITY);
        assert!(log2_linear(f64::NAN).is_nan() && log2_linear(-1.0).is_nan());
    }

    /// A 4×1 row black, black, white, white, trilinear: level 1 is black, white and
    /// level 2 the linear mean 0.5.
    fn row(mipmap_filter: Option<FilterMode>) -> Texture {
        let bytes = [0u8, 0, 255, 255]
            .iter()
            .flat_map(|&c| [c, c, c, 255])
            .collect();
        let sampler = Sampler {
            wrap_u: WrapMode::ClampToEdge,
            wrap_v: WrapMode::ClampToEdge,
            mag_filter: FilterMode::Linear,
            min_filter: FilterMode::Nearest,
            mipmap_filter,
        };
        Texture::new(4, 1, bytes, sampler).expect("valid texture")
    }

    #[test]
    fn the_footprint_picks_the_mipmap_levels_as_vulkan_rounds_them() {
        // ρ² a power of two keeps λ exact: ρ = 2^λ texels of level 0 per pixel along u.
        let dx = |lambda: f64| DVec2::new(2f64.powf(lambda) / 4.0, 0.0);
        let at = DVec2::new(0.6, 0.5); // level 1: texel 1 (white); level 0: texel 2 (white)
        let level2 = crate::srgb::srgb_to_linear(f64::from(crate::srgb::encode_srgb8(0.5)) / 255.0);
        let nearest = Sampled::new(&row(Some(FilterMode::Nearest)));
        assert_eq!(nearest.level_count(), 3);
        assert_eq!(nearest.lod(dx(1.5), DVec2::ZERO), 1.5);
        for (lambda, want) in [(1.0, 1.0), (1.5, 1.0), (2.0, level2), (5.0, level2)] {
            let got = nearest.sample_footprint(at, dx(lambda), DVec2::ZERO).x;
            assert!(
                (got - want).abs() < 1e-12,
                "nearest mip at λ = {lambda}: expected {want}, got {got}"
            );
        }
        let linear = Sampled::new(&row(Some(FilterMode::Linear)));
        let got = linear.sample_footprint(at, dx(1.5), DVec2::ZERO).x;
        let want = 0.5 * 1.0 + 0.5 * level2;
        assert!(
            (got - want).abs() < 1e-12,
            "trilinear at λ = 1.5: expected half of level 1 and half of level 2, {want}, got {got}"
        );
        // Without a mipmap filter, or with mipmaps off, minification stays in level 0.
        for s in [
            Sampled::new(&row(None)),
            Sampled::with_mipmaps(&row(Some(FilterMode::Linear)), false),
        ] {
            assert_eq!(s.level_count(), 1);
            assert_eq!(s.sample_footprint(at, dx(1.5), DVec2::ZERO).x, 1.0);
        }
        assert!(Sampled::new(&row(Some(FilterMode::Linear))).needs_footprint());
    }
}
