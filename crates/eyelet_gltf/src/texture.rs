//! Images and textures: every image's bytes found (a file beside the glTF, a `data:` URI or
//! a buffer view) and its header checked against [`MAX_TEXELS`](crate::limits::MAX_TEXELS)
//! before decoding; the images materials use are decoded (PNG or JPEG) into
//! sRGB RGBA8 [`Texture`]s with their sampler's wrap and filter modes.
//!
//! Every texture gets its mipmap chain when it is made ([`Texture::new`]); the sampler's
//! min filter says how minification uses it (see [`sampler`]).

use std::io::Cursor;

use eyelet_scene::{FilterMode, Sampler, Texture, WrapMode};
use gltf::texture::{MagFilter, MinFilter, WrappingMode};

use crate::error::{At, ErrorKind, fail};
use crate::limits::{MAX_FILE_BYTES, MAX_TEXELS, MAX_TEXTURE_SIDE};
use crate::read::{Parsed, read_uri};

/// An image's encoded bytes, found and size-checked.
pub(crate) struct EncodedImage {
    bytes: Vec<u8>,
    format: image::ImageFormat,
    width: u32,
    height: u32,
}

impl EncodedImage {
    /// Texels once decoded.
    pub(crate) fn texels(&self) -> u64 {
        self.width as u64 * self.height as u64
    }
}

/// Finds and checks every image of the document (a missing or oversized one is an error
/// even when no texture uses it).
pub(crate) fn find_images(parsed: &Parsed, buffers: &[Vec<u8>]) -> Result<Vec<EncodedImage>, At> {
    let json = parsed.doc.as_json();
    let mut out = Vec::with_capacity(json.images.len());
    for (i, img) in json.images.iter().enumerate() {
        let ptr = format!("/images/{i}");
        let (bytes, mime) = match (&img.uri, &img.buffer_view) {
            (Some(uri), _) => read_uri(&parsed.dir, uri, MAX_FILE_BYTES, &format!("{ptr}/uri"))
                .map_err(|mut e| {
                    if e.kind == ErrorKind::Buffer {
                        e.kind = ErrorKind::Image;
                    }
                    e
                })?,
            (None, Some(view)) => {
                let Some(view) = parsed.doc.views().nth(view.value()) else {
                    return fail(
                        ErrorKind::Reference,
                        format!("{ptr}/bufferView"),
                        "no such buffer view",
                    );
                };
                let data = &buffers[view.buffer().index()];
                let bytes = data[view.offset()..view.offset() + view.length()].to_vec();
                (bytes, img.mime_type.as_ref().map(|m| m.0.clone()))
            }
            (None, None) => {
                return fail(
                    ErrorKind::Image,
                    ptr,
                    "image has neither a uri nor a bufferView",
                );
            }
        };
        out.push(check_image(bytes, mime.as_deref(), &ptr)?);
    }
    Ok(out)
}

fn check_image(bytes: Vec<u8>, mime: Option<&str>, ptr: &str) -> Result<EncodedImage, At> {
    let format = match image::guess_format(&bytes) {
        Ok(f @ (image::ImageFormat::Png | image::ImageFormat::Jpeg)) => f,
        Ok(other) => {
            return fail(
                ErrorKind::Image,
                ptr,
                format!("{other:?} image: eyelet reads PNG and JPEG"),
            );
        }
        Err(_) => {
            return fail(
                ErrorKind::Image,
                ptr,
                format!(
                    "not a PNG or JPEG image (declared {})",
                    mime.unwrap_or("no MIME type")
                ),
            );
        }
    };
    let (width, height) = image::ImageReader::with_format(Cursor::new(&bytes), format)
        .into_dimensions()
        .map_err(|e| {
            At::new(
                ErrorKind::Image,
                ptr,
                format!("unreadable {format:?} header: {e}"),
            )
        })?;
    if width == 0 || height == 0 {
        return fail(ErrorKind::Image, ptr, format!("image is {width}×{height}"));
    }
    if width > MAX_TEXTURE_SIDE
        || height > MAX_TEXTURE_SIDE
        || width as u64 * height as u64 > MAX_TEXELS
    {
        return fail(
            ErrorKind::Limit,
            ptr,
            format!(
                "image header says {width}×{height} ({} bytes of RGBA8), over the limits of {MAX_TEXTURE_SIDE} a side and {MAX_TEXELS} texels; not decoded",
                width as u64 * height as u64 * 4
            ),
        );
    }
    Ok(EncodedImage {
        bytes,
        format,
        width,
        height,
    })
}

/// Decodes image `index` (already size-checked) into an sRGB RGBA8 texture with `sampler`.
pub(crate) fn decode(img: &EncodedImage, index: usize, sampler: Sampler) -> Result<Texture, At> {
    let ptr = format!("/images/{index}");
    let mut reader = image::ImageReader::with_format(Cursor::new(&img.bytes), img.format);
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(MAX_TEXTURE_SIDE);
    limits.max_alloc = Some(MAX_TEXELS * 8);
    reader.limits(limits);
    let decoded = reader.decode().map_err(|e| {
        At::new(
            ErrorKind::Image,
            ptr.clone(),
            format!("cannot decode {:?}: {e}", img.format),
        )
    })?;
    let rgba = decoded.into_rgba8();
    if rgba.dimensions() != (img.width, img.height) {
        return fail(
            ErrorKind::Image,
            ptr,
            "decoded size differs from the header's",
        );
    }
    let (w, h) = rgba.dimensions();
    Texture::new(w, h, rgba.into_raw(), sampler)
        .map_err(|e| At::new(ErrorKind::Image, ptr, e.to_string()))
}

/// A glTF sampler as eyelet's [`Sampler`]. glTF's min filters map to a filter inside a level
/// and one between levels:
///
/// | glTF `minFilter` | `min_filter` | `mipmap_filter` |
/// |---|---|---|
/// | `NEAREST` | Nearest | None (level 0 only) |
/// | `LINEAR` | Linear | None (level 0 only) |
/// | `NEAREST_MIPMAP_NEAREST` | Nearest | Nearest |
/// | `LINEAR_MIPMAP_NEAREST` | Linear | Nearest |
/// | `NEAREST_MIPMAP_LINEAR` | Nearest | Linear |
/// | `LINEAR_MIPMAP_LINEAR` or unspecified | Linear | Linear (trilinear) |
///
/// An unspecified `magFilter` is `LINEAR`, unspecified wraps `REPEAT` (glTF's defaults, and
/// [`Sampler::default`]).
#[must_use]
pub fn sampler(s: &gltf::texture::Sampler<'_>) -> Sampler {
    let wrap = |w: WrappingMode| match w {
        WrappingMode::ClampToEdge => WrapMode::ClampToEdge,
        WrappingMode::MirroredRepeat => WrapMode::MirroredRepeat,
        WrappingMode::Repeat => WrapMode::Repeat,
    };
    let mag = match s.mag_filter() {
        Some(MagFilter::Nearest) => FilterMode::Nearest,
        _ => FilterMode::Linear,
    };
    use FilterMode::{Linear, Nearest};
    let (min, mip) = match s.min_filter() {
        Some(MinFilter::Nearest) => (Nearest, None),
        Some(MinFilter::Linear) => (Linear, None),
        Some(MinFilter::NearestMipmapNearest) => (Nearest, Some(Nearest)),
        Some(MinFilter::LinearMipmapNearest) => (Linear, Some(Nearest)),
        Some(MinFilter::NearestMipmapLinear) => (Nearest, Some(Linear)),
        Some(MinFilter::LinearMipmapLinear) | None => (Linear, Some(Linear)),
    };
    Sampler {
        wrap_u: wrap(s.wrap_s()),
        wrap_v: wrap(s.wrap_t()),
        mag_filter: mag,
        min_filter: min,
        mipmap_filter: mip,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A glTF whose samplers carry each `minFilter` (and one names none) in order.
    fn samplers() -> Vec<Sampler> {
        let json = r#"{
            "asset": {"version": "2.0"},
            "samplers": [
                {"minFilter": 9728}, {"minFilter": 9729},
                {"minFilter": 9984}, {"minFilter": 9985},
                {"minFilter": 9986}, {"minFilter": 9987},
                {},
                {"magFilter": 9728, "minFilter": 9729, "wrapS": 33071, "wrapT": 33648}
            ]
        }"#;
        let doc = gltf::Gltf::from_slice(json.as_bytes()).expect("valid glTF");
        doc.samplers().map(|s| sampler(&s)).collect()
    }

    #[test]
    fn gltf_min_filters_map_to_a_level_filter_and_a_mipmap_filter() {
        use FilterMode::{Linear, Nearest};
        let want = [
            ("NEAREST", Nearest, None),
            ("LINEAR", Linear, None),
            ("NEAREST_MIPMAP_NEAREST", Nearest, Some(Nearest)),
            ("LINEAR_MIPMAP_NEAREST", Linear, Some(Nearest)),
            ("NEAREST_MIPMAP_LINEAR", Nearest, Some(Linear)),
            ("LINEAR_MIPMAP_LINEAR", Linear, Some(Linear)),
            ("unspecified", Linear, Some(Linear)),
        ];
        let got = samplers();
        for ((name, min, mip), s) in want.iter().zip(&got) {
            assert_eq!(
                (s.min_filter, s.mipmap_filter),
                (*min, *mip),
                "minFilter {name}: expected ({min:?}, {mip:?}), got ({:?}, {:?})",
                s.min_filter,
                s.mipmap_filter
            );
            assert_eq!(s.mag_filter, Linear, "{name}: magFilter defaults to LINEAR");
        }
        assert_eq!(
            got[6],
            Sampler::default(),
            "no filters named: glTF's trilinear default"
        );
        let last = got[7];
        assert_eq!(
            (last.mag_filter, last.min_filter, last.mipmap_filter),
            (Nearest, Linear, None)
        );
        assert_eq!(
            (last.wrap_u, last.wrap_v),
            (WrapMode::ClampToEdge, WrapMode::MirroredRepeat)
        );
    }
}
