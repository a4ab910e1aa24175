//! Textures: RGBA8 images in sRGB with their sampler settings (glTF's wrap and filter modes).

use crate::{Asset, AssetError};

/// How texture coordinates outside [0, 1] wrap (glTF `wrapS` / `wrapT`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum WrapMode {
    /// Tile: `u − floor(u)`.
    #[default]
    Repeat,
    /// Tile, mirroring every other copy.
    MirroredRepeat,
    /// Hold the edge texel.
    ClampToEdge,
}

/// How texels are filtered between texel centres.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FilterMode {
    /// The nearest texel.
    Nearest,
    /// Bilinear between the four nearest texels.
    #[default]
    Linear,
}

/// Sampler settings of a texture. Textures have one level (no mipmaps): minification samples
/// level 0 with `min_filter`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Sampler {
    /// Wrap along u (glTF S).
    pub wrap_u: WrapMode,
    /// Wrap along v (glTF T).
    pub wrap_v: WrapMode,
    /// Filter when a texel covers more than a pixel.
    pub mag_filter: FilterMode,
    /// Filter when a texel covers less than a pixel.
    pub min_filter: FilterMode,
}

/// An RGBA8 image whose colour channels are sRGB-encoded (alpha is linear), row-major from
/// the top-left texel, as glTF and PNG store them.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    width: u32,
    height: u32,
    rgba8: Vec<u8>,
    /// How the texture is sampled.
    pub sampler: Sampler,
}

impl Texture {
    /// A texture from its size and `width × height × 4` bytes. Refused: a zero size or a byte
    /// count that does not match.
    pub fn new(
        width: u32,
        height: u32,
        rgba8: Vec<u8>,
        sampler: Sampler,
    ) -> Result<Self, AssetError> {
        let t = Self {
            width,
            height,
            rgba8,
            sampler,
        };
        t.validate()?;
        Ok(t)
    }

    /// Width in texels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in texels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }
    /// The texel bytes, RGBA, sRGB colour.
    #[must_use]
    pub fn rgba8(&self) -> &[u8] {
        &self.rgba8
    }
    /// The texel at column `x`, row `y` (which must be in range).
    #[must_use]
    pub fn texel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [
            self.rgba8[i],
            self.rgba8[i + 1],
            self.rgba8[i + 2],
            self.rgba8[i + 3],
        ]
    }
}

impl Asset for Texture {
    const KIND: &'static str = "texture";

    fn validate(&self) -> Result<(), AssetError> {
        if self.width == 0 || self.height == 0 {
            return Err(AssetError::InvalidTexture(format!(
                "size {}×{} has no texels",
                self.width, self.height
            )));
        }
        let want = self.width as u64 * self.height as u64 * 4;
        if self.rgba8.len() as u64 != want {
            return Err(AssetError::InvalidTexture(format!(
                "{}×{} RGBA8 needs {want} bytes, got {}",
                self.width,
                self.height,
                self.rgba8.len()
            )));
        }
        Ok(())
    }
}
