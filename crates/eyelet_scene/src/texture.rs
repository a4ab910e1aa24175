//! Textures: RGBA8 images, sRGB-encoded colour or linear data, with their mipmap chain
//! (made once, when the texture is created or re-encoded; see [`crate::mipmap`]) and their
//! sampler settings (glTF's wrap and filter modes).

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

/// Sampler settings of a texture. Magnification samples level 0 with `mag_filter`;
/// minification samples with `min_filter` inside a level, and `mipmap_filter` picks the
/// level(s): `None` reads level 0 only (glTF's plain `NEAREST` / `LINEAR` min filters),
/// `Nearest` the nearest level, `Linear` blends the two nearest (trilinear with a linear
/// `min_filter`).
///
/// The default is glTF's when a file names no sampler: repeat, linear, trilinear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sampler {
    /// Wrap along u (glTF S).
    pub wrap_u: WrapMode,
    /// Wrap along v (glTF T).
    pub wrap_v: WrapMode,
    /// Filter when a texel covers more than a pixel.
    pub mag_filter: FilterMode,
    /// Filter inside a level when a texel covers less than a pixel.
    pub min_filter: FilterMode,
    /// Filter between mipmap levels when minifying; `None` samples level 0 only.
    pub mipmap_filter: Option<FilterMode>,
}

impl Default for Sampler {
    fn default() -> Self {
        Self {
            wrap_u: WrapMode::Repeat,
            wrap_v: WrapMode::Repeat,
            mag_filter: FilterMode::Linear,
            min_filter: FilterMode::Linear,
            mipmap_filter: Some(FilterMode::Linear),
        }
    }
}

/// One level of a texture's mipmap chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MipLevel<'a> {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// `width × height × 4` bytes, RGBA, row-major from the top-left.
    pub rgba8: &'a [u8],
}

/// How a texture's bytes encode their values.
///
/// Colour (base colour, emissive) is sRGB-encoded, as glTF and PNG store it; data (normal
/// maps, occlusion) is linear: glTF requires it so, and decoding it from sRGB would bend the
/// normals. The GPU uploads an sRGB texture as `Rgba8UnormSrgb`, a linear one as
/// `Rgba16Float` holding `byte / 255` (filtered in float); the reference decodes them the same
/// way.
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
/// linear), with its full mipmap chain.
///
/// The chain is made once in [`new`](Self::new) and again in
/// [`with_encoding`](Self::with_encoding) (about a third more bytes than level 0: a 256×256
/// texture holds 262,144 + 87,380 bytes), filtered in linear space, so every renderer samples
/// the same levels.
///
/// ```
/// use eyelet_scene::{Sampler, Texture, TextureEncoding};
/// let flat_normal = Texture::new(1, 1, vec![128, 128, 255, 255], Sampler::default())
///     .unwrap()
///     .with_encoding(TextureEncoding::Linear);
/// assert_eq!(flat_normal.encoding(), TextureEncoding::Linear);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    width: u32,
    height: u32,
    /// Level 0, then levels 1, 2, … down to 1×1, one after another.
    rgba8: Vec<u8>,
    /// How the texture is sampled.
    pub sampler: Sampler,
    /// How the bytes encode values ([`TextureEncoding::Srgb`] from [`Texture::new`]). Not
    /// public: the chain was filtered for it, so changing it goes through
    /// [`with_encoding`](Texture::with_encoding).
    encoding: TextureEncoding,
}

impl Texture {
    /// An sRGB texture from its size and `width × height × 4` bytes of sRGB colour and linear
    /// alpha; its mipmap chain is generated here. Refused: a zero size or a byte count that
    /// does not match.
    pub fn new(
        width: u32,
        height: u32,
        rgba8: Vec<u8>,
        sampler: Sampler,
    ) -> Result<Self, AssetError> {
        check_size(width, height, rgba8.len())?;
        Ok(Self::with_chain(
            width,
            height,
            rgba8,
            sampler,
            TextureEncoding::Srgb,
        ))
    }

    /// Level 0 `rgba8` (checked) and its chain, filtered for `encoding`.
    fn with_chain(
        width: u32,
        height: u32,
        mut rgba8: Vec<u8>,
        sampler: Sampler,
        encoding: TextureEncoding,
    ) -> Self {
        let srgb = encoding == TextureEncoding::Srgb;
        let chain = crate::mipmap::generate_mipmaps(width, height, &rgba8, srgb);
        rgba8.extend_from_slice(&chain);
        Self {
            width,
            height,
            rgba8,
            sampler,
            encoding,
        }
    }

    /// This texture with its bytes read as `encoding`; the mipmap chain is filtered again
    /// when the encoding changes (linear data is averaged as stored, sRGB colour after
    /// decoding).
    #[must_use]
    pub fn with_encoding(mut self, encoding: TextureEncoding) -> Self {
        if encoding == self.encoding {
            return self;
        }
        self.rgba8.truncate(self.level0_len());
        Self::with_chain(self.width, self.height, self.rgba8, self.sampler, encoding)
    }

    /// How the bytes encode their values.
    #[must_use]
    pub fn encoding(&self) -> TextureEncoding {
        self.encoding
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
    /// The texel bytes of level 0, RGBA, encoded as [`encoding`](Self::encoding) says.
    #[must_use]
    pub fn rgba8(&self) -> &[u8] {
        &self.rgba8[..self.level0_len()]
    }
    /// The number of mipmap levels, level 0 included (down to 1×1).
    #[must_use]
    pub fn level_count(&self) -> u32 {
        crate::mipmap::mip_level_count(self.width, self.height)
    }
    /// Level `level` of the mipmap chain (0 is the image itself), or `None` past the last.
    #[must_use]
    pub fn level(&self, level: u32) -> Option<MipLevel<'_>> {
        if level >= self.level_count() {
            return None;
        }
        let mut start = 0;
        for k in 0..level {
            let (w, h) = crate::mipmap::mip_size(self.width, self.height, k);
            start += w as usize * h as usize * 4;
        }
        let (width, height) = crate::mipmap::mip_size(self.width, self.height, level);
        let end = start + width as usize * height as usize * 4;
        Some(MipLevel {
            width,
            height,
            rgba8: &self.rgba8[start..end],
        })
    }
    /// Every level, 0 first.
    pub fn levels(&self) -> impl Iterator<Item = MipLevel<'_>> {
        (0..self.level_count()).filter_map(|k| self.level(k))
    }
    /// The bytes of every level together (level 0 and the chain, about 4/3 of level 0).
    #[must_use]
    pub fn bytes_with_mipmaps(&self) -> usize {
        self.rgba8.len()
    }
    fn level0_len(&self) -> usize {
        self.width as usize * self.height as usize * 4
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
        check_size(self.width, self.height, self.level0_len())?;
        let chain: usize = (0..self.level_count())
            .map(|k| {
                let (w, h) = crate::mipmap::mip_size(self.width, self.height, k);
                w as usize * h as usize * 4
            })
            .sum();
        if chain != self.rgba8.len() {
            return Err(AssetError::InvalidTexture(format!(
                "{}×{} with its mipmaps needs {chain} bytes, holds {}",
                self.width,
                self.height,
                self.rgba8.len()
            )));
        }
        Ok(())
    }
}

/// A zero size, or a byte count other than `width × height × 4`, is refused.
fn check_size(width: u32, height: u32, len: usize) -> Result<(), AssetError> {
    if width == 0 || height == 0 {
        return Err(AssetError::InvalidTexture(format!(
            "size {width}×{height} has no texels"
        )));
    }
    let want = width as u64 * height as u64 * 4;
    if len as u64 != want {
        return Err(AssetError::InvalidTexture(format!(
            "{width}×{height} RGBA8 needs {want} bytes, got {len}"
        )));
    }
    Ok(())
}
