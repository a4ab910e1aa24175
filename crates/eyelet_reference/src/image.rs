//! The result of rendering one eye: the linear colour the merge stage left in the target, the
//! sRGB8 bytes a user would see, and which surface covers each pixel.
//!
//! The coverage map is what makes the reference usable as an oracle: a comparison leaves out
//! pixels near an edge (where the coverage changes item or triangle within a neighbourhood),
//! because there the GPU's fixed-point rasterizer may legitimately disagree by a pixel.

use glam::DVec4;

use crate::srgb::{encode_srgb8, unorm8};

/// Which surface's fragment was written last at a pixel centre: an item index into
/// [`GatheredFrame::items`](eyelet_scene::GatheredFrame::items) and a triangle index into that
/// item's mesh (`indices[3t..3t + 3]`). [`Coverage::NONE`] marks the background.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Coverage {
    /// Index of the draw item in the gathered frame.
    pub item: u32,
    /// Index of the triangle in the item's mesh.
    pub triangle: u32,
}

impl Coverage {
    /// No fragment was written: the pixel holds the clear colour.
    pub const NONE: Self = Self {
        item: u32::MAX,
        triangle: u32::MAX,
    };

    /// Whether a surface covers the pixel.
    #[must_use]
    pub fn is_covered(self) -> bool {
        self != Self::NONE
    }
}

impl Default for Coverage {
    fn default() -> Self {
        Self::NONE
    }
}

/// One eye's rendered image, row-major from the top-left pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct EyeImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The linear RGBA stored in the target: exposed and clamped to [0, 1] per fragment,
    /// then merged (blending keeps it in [0, 1]). The clear colour where nothing was drawn.
    pub linear: Vec<DVec4>,
    /// The same pixels as an `Rgba8UnormSrgb` target stores them: colour sRGB-encoded and
    /// rounded to nearest, alpha stored linearly.
    pub srgb8: Vec<[u8; 4]>,
    /// Which surface was written last at each pixel centre.
    pub coverage: Vec<Coverage>,
}

impl EyeImage {
    /// An image from its linear pixels (already in [0, 1]) and coverage; the sRGB8 bytes are
    /// derived here so the two can never disagree.
    pub(crate) fn from_linear(
        width: u32,
        height: u32,
        linear: Vec<DVec4>,
        coverage: Vec<Coverage>,
    ) -> Self {
        let srgb8 = linear.iter().map(|&c| encode_pixel(c)).collect();
        Self {
            width,
            height,
            linear,
            srgb8,
            coverage,
        }
    }

    /// The sRGB8 pixels as one `width × height × 4` byte buffer (RGBA, top row first), the
    /// layout of a GPU readback or a PNG.
    #[must_use]
    pub fn to_rgba8_bytes(&self) -> Vec<u8> {
        self.srgb8.iter().flatten().copied().collect()
    }

    /// The index of pixel `(x, y)` in the pixel vectors, or `None` outside the image.
    #[must_use]
    pub fn index(&self, x: u32, y: u32) -> Option<usize> {
        (x < self.width && y < self.height).then(|| y as usize * self.width as usize + x as usize)
    }

    /// The linear colour at `(x, y)`, or `None` outside the image.
    #[must_use]
    pub fn linear_at(&self, x: u32, y: u32) -> Option<DVec4> {
        self.index(x, y).map(|i| self.linear[i])
    }

    /// The coverage at `(x, y)`, or `None` outside the image.
    #[must_use]
    pub fn coverage_at(&self, x: u32, y: u32) -> Option<Coverage> {
        self.index(x, y).map(|i| self.coverage[i])
    }
}

/// One linear pixel as an sRGB target stores it: sRGB curve on colour, alpha linear.
#[must_use]
pub fn encode_pixel(c: DVec4) -> [u8; 4] {
    [
        encode_srgb8(c.x),
        encode_srgb8(c.y),
        encode_srgb8(c.z),
        unorm8(c.w),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_are_srgb_colour_and_linear_alpha_in_row_order() {
        let linear = vec![
            DVec4::new(0.5, 0.0, 1.0, 0.5),
            DVec4::new(1.0, 1.0, 1.0, 1.0),
        ];
        let img = EyeImage::from_linear(2, 1, linear, vec![Coverage::NONE; 2]);
        let got = img.to_rgba8_bytes();
        let want = vec![188, 0, 255, 128, 255, 255, 255, 255];
        assert_eq!(got, want, "expected {want:?}, got {got:?}");
    }

    #[test]
    fn pixel_lookup_outside_the_image_is_none() {
        let img = EyeImage::from_linear(2, 2, vec![DVec4::ZERO; 4], vec![Coverage::NONE; 4]);
        assert_eq!(img.index(1, 1), Some(3));
        assert_eq!(img.index(2, 0), None);
        assert_eq!(img.linear_at(0, 2), None);
    }
}
