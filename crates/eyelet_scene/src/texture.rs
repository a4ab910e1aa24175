//! Textures: RGBA8 images, sRGB-encoded colour or linear data, with their sampler settings
//! (glTF's wrap and filter modes).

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

/// How a texture's bytes encode their values.
///
/// Colour (base colour, emissive) is sRGB-encoded, as glTF and PNG store it; data (normal
/// maps, occlusion) is linear: glTF requires it so, and decoding it from sRGB would bend the
/// normals. The GPU uploads an sRGB texture as `Rgba8UnormSrgb`, a linear one as
/// `Rgba8Unorm`; the reference decodes them the same way.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TextureEncoding {
    /// Colour channels sRGB-encoded, decoded to linear before filtering; alpha linear.
    #[default]
    Srgb,
    /// Every channel linear: `byte / 255`.
    Linear,
}

/// An RGBA8 image, row-major from the top-left texel, as glTF and PNG store them; its colour
/// channels are sRGB-encoded or linear as [`encoding`](Self::encoding) says (alpha is always
/// linear).
///
/// ```
/// use eyelet_scene::{Sampler, Texture, TextureEncoding};
/// let flat_normal = Texture::new(1, 1, vec![128, 128, 255, 255], Sampler::default())
///     .unwrap()
///     .with_encoding(TextureEncoding::Linear);
/// assert_eq!(flat_normal.encoding, TextureEncoding::Linear);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    width: u32,
    height: u32,
    rgba8: Vec<u8>,
    /// How the texture is sampled.
    pub sampler: Sampler,
    /// How the bytes encode values ([`TextureEncoding::Srgb`] from [`Texture::new`]).
    pub encoding: TextureEncoding,
}

impl Texture {
    /// An sRGB texture from its size and `width × height × 4` bytes. Refused: a zero size or
    /// a byte count that does not match.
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
            encoding: TextureEncoding::Srgb,
        };
        t.validate()?;
        Ok(t)
    }

    /// This texture with its bytes read as `encoding`.
    #[must_use]
    pub fn with_encoding(self, encoding: TextureEncoding) -> Self {
        Self { encoding, ..self }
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
    /// The texel bytes, RGBA, encoded as [`encoding`](Self::encoding) says.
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
