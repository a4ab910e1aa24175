//! The error of one point: its eye images (sRGB8, as a display shows them) against the f64
//! reference at the same settings (the renderer's error) and at the best settings (the
//! setting's error), as DESIGN.md measures accuracy (`eyelet_testkit::compare`).
//!
//! - Both comparisons mask by the reference's coverage per draw item (not per triangle: the
//!   tessellation axis changes the triangles, and the scenes' meshes are smooth, so shading
//!   is continuous across their triangle edges); pixels next to another item or the
//!   background are left out.
//! - A float target's linear values are encoded to sRGB8 as the reference's are
//!   (`eyelet_reference::srgb::encode_srgb8`), so both targets are judged as displayed.
//! - A point rendered smaller (resolution scale) is compared at its own size with the
//!   reference at that size, and, against the best reference, after upsampling to the full
//!   size bilinearly in the stored sRGB8 values with pixel centres aligned, as a compositor
//!   stretches a smaller swapchain image.

use eyelet_reference::EyeImage as ReferenceImage;
use eyelet_testkit::compare::{Comparison, compare_with_reference};

/// One eye as sRGB8 pixels, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Srgb8 {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The pixels.
    pub rgba8: Vec<[u8; 4]>,
}

impl Srgb8 {
    /// A float target's linear RGBA encoded as the reference encodes its own.
    #[must_use]
    pub fn from_linear(width: u32, height: u32, rgba: &[[f32; 4]]) -> Self {
        use eyelet_reference::srgb::{encode_srgb8, unorm8};
        let rgba8 = rgba
            .iter()
            .map(|p| {
                [
                    encode_srgb8(p[0] as f64),
                    encode_srgb8(p[1] as f64),
                    encode_srgb8(p[2] as f64),
                    unorm8(p[3] as f64),
                ]
            })
            .collect();
        Self {
            width,
            height,
            rgba8,
        }
    }

    /// This image stretched to `width × height` by bilinear filtering of the sRGB8 values,
    /// pixel centres aligned (`(x + ½)·w/W − ½`), edges clamped.
    #[must_use]
    pub fn upsampled(&self, width: u32, height: u32) -> Self {
        if (width, height) == (self.width, self.height) {
            return self.clone();
        }
        let (sw, sh) = (self.width as usize, self.height as usize);
        let at = |x: usize, y: usize| self.rgba8[y.min(sh - 1) * sw + x.min(sw - 1)];
        let coord = |d: u32, s: usize, n: u32| {
            let c = ((d as f64 + 0.5) * s as f64 / n as f64 - 0.5).max(0.0);
            (c.floor() as usize, c.fract())
        };
        let mut rgba8 = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            let (y0, fy) = coord(y, sh, height);
            for x in 0..width {
                let (x0, fx) = coord(x, sw, width);
                let (a, b, c, d) = (
                    at(x0, y0),
                    at(x0 + 1, y0),
                    at(x0, y0 + 1),
                    at(x0 + 1, y0 + 1),
                );
                rgba8.push(std::array::from_fn(|k| {
                    let top = a[k] as f64 * (1.0 - fx) + b[k] as f64 * fx;
                    let bottom = c[k] as f64 * (1.0 - fx) + d[k] as f64 * fx;
                    (top * (1.0 - fy) + bottom * fy).round() as u8
                }));
            }
        }
        Self {
            width,
            height,
            rgba8,
        }
    }
}

/// The errors of one comparison over both eyes: the worse eye's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Error {
    /// PSNR over the compared pixels, dB (infinite when identical).
    pub psnr_db: f64,
    /// 99.9th percentile of the absolute error, largest RGB channel, 1/255 steps.
    pub p999: u8,
    /// Largest absolute error, 1/255 steps.
    pub max: u8,
    /// Share of the covered pixels compared.
    pub share: f64,
}

impl Error {
    fn of(c: &Comparison) -> Self {
        Self {
            psnr_db: c.psnr_db,
            p999: c.p999[..3].iter().copied().max().unwrap_or(0),
            max: c.max[..3].iter().copied().max().unwrap_or(0),
            share: c.share,
        }
    }

    fn worse(self, o: Self) -> Self {
        Self {
            psnr_db: self.psnr_db.min(o.psnr_db),
            p999: self.p999.max(o.p999),
            max: self.max.max(o.max),
            share: self.share.min(o.share),
        }
    }
}

/// Both eyes of `gpu` against both of `reference`, upsampled to the reference's size first
/// where smaller.
#[must_use]
pub fn error(gpu: &[Srgb8; 2], reference: &[ReferenceImage; 2]) -> Error {
    let eye = |i: usize| {
        let r = &reference[i];
        let g = gpu[i].upsampled(r.width, r.height);
        Error::of(&compare_with_reference(&g.rgba8, r, false))
    };
    eye(0).worse(eye(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upsampling_keeps_a_flat_image_and_interpolates_a_ramp() {
        let flat = Srgb8 {
            width: 2,
            height: 2,
            rgba8: vec![[100, 50, 25, 255]; 4],
        };
        let up = flat.upsampled(4, 4);
        assert!(up.rgba8.iter().all(|p| *p == [100, 50, 25, 255]), "{up:?}");
        let ramp = Srgb8 {
            width: 2,
            height: 1,
            rgba8: vec![[0, 0, 0, 255], [200, 0, 0, 255]],
        };
        let up = ramp.upsampled(4, 1);
        let red: Vec<u8> = up.rgba8.iter().map(|p| p[0]).collect();
        // Centres at 0.5/4·2 − 0.5 = −0.25 (clamped to 0), 0.25, 0.75, 1.25 (clamped).
        assert_eq!(red, [0, 50, 150, 200]);
    }

    #[test]
    fn float_pixels_encode_as_the_reference_encodes() {
        let img = Srgb8::from_linear(1, 1, &[[0.0, 1.0, 0.214_041_14, 1.0]]);
        assert_eq!(img.rgba8[0], [0, 255, 128, 255]);
    }
}
