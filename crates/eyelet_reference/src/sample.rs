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
//! **No mipmaps.** Textures have one level, and the GPU side binds level 0 only. Which filter
//! a GPU applies then still depends on its level-of-detail estimate: magnifying uses
//! `mag_filter`, minifying `min_filter`. [`Sampled::sample_footprint`] makes the same choice
//! from the pixel's UV footprint, as Vulkan defines it: with the UV steps `dx`, `dy` of one
//! pixel along screen x and y, in texels,
//! `ρ = max(|dx·size|, |dy·size|)` (Euclidean lengths) and `λ = log2 ρ`; `λ > 0` minifies.
//! The renderer takes the footprint from differences across the pixel's 2×2 quad, as GPUs
//! do. [`Sampled::sample`] always uses `mag_filter` (a zero footprint).

use eyelet_scene::{FilterMode, Texture, TextureEncoding, WrapMode};
use glam::{DVec2, DVec4};

/// A texture prepared for sampling: its texels decoded to linear once, so filtering reads
/// linear values (and the decode is done once per texel, not once per sample).
#[derive(Clone, Debug)]
pub struct Sampled {
    width: u32,
    height: u32,
    /// Linear RGBA per texel, row-major from the top-left.
    texels: Vec<DVec4>,
    wrap_u: WrapMode,
    wrap_v: WrapMode,
    filter: FilterMode,
    min_filter: FilterMode,
}

impl Sampled {
    /// Decodes `texture`'s texels (colour from sRGB, or as stored for a linear texture;
    /// alpha as stored) and keeps its sampler.
    #[must_use]
    pub fn new(texture: &Texture) -> Self {
        let srgb = crate::srgb::srgb8_decode_table();
        let linear: [f64; 256] = std::array::from_fn(|i| i as f64 / 255.0);
        let table = match texture.encoding {
            TextureEncoding::Srgb => &srgb,
            TextureEncoding::Linear => &linear,
        };
        let texels = texture
            .rgba8()
            .chunks_exact(4)
            .map(|t| {
                DVec4::new(
                    table[t[0] as usize],
                    table[t[1] as usize],
                    table[t[2] as usize],
                    t[3] as f64 / 255.0,
                )
            })
            .collect();
        let s = texture.sampler;
        Self {
            width: texture.width(),
            height: texture.height(),
            texels,
            wrap_u: s.wrap_u,
            wrap_v: s.wrap_v,
            filter: s.mag_filter,
            min_filter: s.min_filter,
        }
    }

    /// Whether sampling this texture depends on the footprint (`min_filter` differs from
    /// `mag_filter`); when it does not, [`sample`](Self::sample) is the same and cheaper.
    #[must_use]
    pub fn needs_footprint(&self) -> bool {
        self.min_filter != self.filter
    }

    /// The linear RGBA at `uv` for a pixel whose UV changes by `dx` one pixel to the right
    /// and by `dy` one pixel down: `min_filter` where that footprint minifies (`λ > 0`, see
    /// the module docs), `mag_filter` otherwise. A non-finite footprint magnifies.
    #[must_use]
    pub fn sample_footprint(&self, uv: DVec2, dx: DVec2, dy: DVec2) -> DVec4 {
        let size = DVec2::new(self.width as f64, self.height as f64);
        let rho = (dx * size).length().max((dy * size).length());
        let filter = if rho > 1.0 {
            self.min_filter
        } else {
            self.filter
        };
        self.filtered(uv, filter)
    }

    /// The linear RGBA of the texture at `uv`, filtered with the sampler's `mag_filter`.
    ///
    /// Any `uv` gives a value: coordinates far outside [0, 1] wrap (or clamp), and a NaN
    /// coordinate reads texel 0 of that axis.
    #[must_use]
    pub fn sample(&self, uv: DVec2) -> DVec4 {
        self.filtered(uv, self.filter)
    }

    fn filtered(&self, uv: DVec2, filter: FilterMode) -> DVec4 {
        let (w, h) = (self.width as f64, self.height as f64);
        match filter {
            FilterMode::Nearest => {
                let i = wrap(floor_index(uv.x * w), self.width, self.wrap_u);
                let j = wrap(floor_index(uv.y * h), self.height, self.wrap_v);
                self.texel(i, j)
            }
            FilterMode::Linear => {
                let x = uv.x * w - 0.5;
                let y = uv.y * h - 0.5;
                let (x0, y0) = (x.floor(), y.floor());
                let (fx, fy) = (finite_or_zero(x - x0), finite_or_zero(y - y0));
                let (i0, j0) = (floor_index(x0), floor_index(y0));
                let i = [
                    wrap(i0, self.width, self.wrap_u),
                    wrap(i0.saturating_add(1), self.width, self.wrap_u),
                ];
                let j = [
                    wrap(j0, self.height, self.wrap_v),
                    wrap(j0.saturating_add(1), self.height, self.wrap_v),
                ];
                let top = self.texel(i[0], j[0]) * (1.0 - fx) + self.texel(i[1], j[0]) * fx;
                let bottom = self.texel(i[0], j[1]) * (1.0 - fx) + self.texel(i[1], j[1]) * fx;
                top * (1.0 - fy) + bottom * fy
            }
        }
    }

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
}
