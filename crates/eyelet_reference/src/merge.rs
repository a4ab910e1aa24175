//! Merging: the depth test and blending into one eye's target.
//!
//! - **Depth** is reversed-Z: cleared to 0 (infinitely far), a fragment passes when its depth
//!   is *greater* than the stored one (`CompareFunction::Greater`; a fragment at exactly the
//!   stored depth fails, so of two coplanar surfaces the first drawn stays). Opaque and mask
//!   fragments write depth; blended fragments test but do not write it. The stored depth is
//!   f64 here and `Depth32Float` on the GPU.
//! - **Colour** is stored linear. Opaque and mask fragments replace it; blended ones are
//!   composited with the *over* operator, wgpu's `BlendState::ALPHA_BLENDING`:
//!   `rgb = src.rgb·src.a + dst.rgb·(1 − src.a)`, `a = src.a + dst.a·(1 − src.a)`. On an
//!   sRGB target the GPU does this in linear space too, but on the 8-bit stored value; the
//!   reference keeps dst in f64.
//!
//! The depth test runs before shading (a fragment that fails it is never shaded). That is an
//! optimization with no visible effect: shading has no side effects, and a discarded masked
//! fragment writes nothing.

use eyelet_scene::DrawPass;
use glam::DVec4;

use crate::image::{Coverage, EyeImage};

/// One eye's colour, depth and coverage buffers, row-major from the top-left.
#[derive(Clone, Debug)]
pub struct Target {
    width: u32,
    height: u32,
    color: Vec<DVec4>,
    depth: Vec<f64>,
    coverage: Vec<Coverage>,
}

impl Target {
    /// A `width × height` target cleared to `clear` (linear RGBA), depth 0, no coverage.
    #[must_use]
    pub fn new(width: u32, height: u32, clear: DVec4) -> Self {
        let n = width as usize * height as usize;
        Self {
            width,
            height,
            color: vec![clear; n],
            depth: vec![0.0; n],
            coverage: vec![Coverage::NONE; n],
        }
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// Whether a fragment at `depth` passes the depth test at `(x, y)` (`Greater`).
    #[must_use]
    pub fn depth_test(&self, x: u32, y: u32, depth: f64) -> bool {
        depth > self.depth[self.index(x, y)]
    }

    /// Merges a shaded fragment that passed the depth test: opaque and mask replace colour
    /// and write depth, blend composites over the stored colour and leaves depth alone.
    pub fn write(
        &mut self,
        x: u32,
        y: u32,
        pass: DrawPass,
        src: DVec4,
        depth: f64,
        coverage: Coverage,
    ) {
        let i = self.index(x, y);
        match pass {
            DrawPass::Opaque | DrawPass::Mask => {
                self.color[i] = src;
                self.depth[i] = depth;
            }
            DrawPass::Blend => self.color[i] = over(src, self.color[i]),
        }
        self.coverage[i] = coverage;
    }

    /// Marks `(x, y)` hidden: depth at the near plane (reversed-Z 1), which no fragment
    /// passes, and [`Coverage::HIDDEN`].
    pub fn hide(&mut self, x: u32, y: u32) {
        let i = self.index(x, y);
        self.depth[i] = 1.0;
        self.coverage[i] = Coverage::HIDDEN;
    }

    /// The finished image.
    #[must_use]
    pub fn into_image(self) -> EyeImage {
        EyeImage::from_linear(self.width, self.height, self.color, self.coverage)
    }
}

/// The over operator with straight (non-premultiplied) source alpha, as
/// `BlendState::ALPHA_BLENDING` computes it.
#[must_use]
pub fn over(src: DVec4, dst: DVec4) -> DVec4 {
    let a = src.w;
    let rgb = src.truncate() * a + dst.truncate() * (1.0 - a);
    rgb.extend(a + dst.w * (1.0 - a))
}

#[cfg(test)]
mod tests {
    use super::*;

    const HIT: Coverage = Coverage {
        item: 0,
        triangle: 0,
    };

    #[test]
    fn nearer_is_greater_and_equal_depth_fails() {
        let mut t = Target::new(1, 1, DVec4::ZERO);
        assert!(
            t.depth_test(0, 0, 0.25),
            "anything in front of the cleared depth passes"
        );
        t.write(0, 0, DrawPass::Opaque, DVec4::ONE, 0.5, HIT);
        assert!(t.depth_test(0, 0, 0.75));
        assert!(!t.depth_test(0, 0, 0.5), "Greater: equal depth fails");
        assert!(!t.depth_test(0, 0, 0.25));
    }

    #[test]
    fn blended_fragments_do_not_write_depth() {
        let mut t = Target::new(1, 1, DVec4::ZERO);
        t.write(
            0,
            0,
            DrawPass::Blend,
            DVec4::new(1.0, 0.0, 0.0, 0.5),
            0.5,
            HIT,
        );
        assert!(t.depth_test(0, 0, 0.25), "depth is still the cleared 0");
        let got = t.into_image().linear[0];
        let want = DVec4::new(0.5, 0.0, 0.0, 0.5);
        assert_eq!(got, want, "expected {want}, got {got}");
    }

    #[test]
    fn over_matches_the_blend_equation() {
        let src = DVec4::new(0.2, 0.4, 0.6, 0.25);
        let dst = DVec4::new(1.0, 0.5, 0.0, 0.5);
        let got = over(src, dst);
        let want = DVec4::new(0.8, 0.475, 0.15, 0.625);
        assert!(
            (got - want).abs().max_element() < 1e-15,
            "expected {want}, got {got}"
        );
    }
}
