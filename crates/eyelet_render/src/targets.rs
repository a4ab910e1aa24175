//! Eye targets: the 2-layer colour texture a headset hands the renderer each frame
//! ([`EyeTargets`]), and the depth and MSAA attachments the renderer owns beside it.
//!
//! Depth is `Depth32Float` with reversed-Z (cleared to 0, tested with `Greater`). With 4×
//! MSAA the renderer draws into multisampled attachments and resolves into the given layers:
//! one 2-layer multisampled texture where the adapter has `Features::MULTISAMPLE_ARRAY`,
//! else one multisampled texture per eye (and then one pass per eye). Where the driver's
//! resolve cannot address a target layer ([`Capabilities::layer_resolve_broken`]), two-pass
//! MSAA keeps one multisampled texture per eye and resolves each by a draw
//! ([`crate::resolve`]).
//!
//! [`Capabilities::layer_resolve_broken`]: crate::Capabilities::layer_resolve_broken

use crate::resolve::ShaderResolve;
use crate::{GpuContext, RenderError};

/// The depth format of every eye: reversed-Z, cleared to 0, compared with `Greater`.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// `Ok` when the renderer can draw eye targets of `format`, else
/// [`RenderError::InvalidTargets`] naming it.
///
/// The fragment shader writes linear colour, so the target must either encode it for
/// display (an sRGB format such as `Rgba8UnormSrgb` or `Bgra8UnormSrgb`: the hardware
/// applies the sRGB curve on write) or keep it linear as it is (`Rgba16Float` or
/// `Rgba32Float`: NaN/Inf scans, HDR swapchains). A plain UNORM format (`Rgba8Unorm`) would
/// store the linear values as if they were sRGB-encoded and show a picture too dark; it,
/// and every other format (SNORM, integer, depth), is refused.
///
/// ```
/// use eyelet_render::check_target_format;
/// use wgpu::TextureFormat;
/// assert!(check_target_format(TextureFormat::Bgra8UnormSrgb).is_ok());
/// assert!(check_target_format(TextureFormat::Rgba16Float).is_ok());
/// assert!(check_target_format(TextureFormat::Rgba8Unorm).is_err());
/// ```
pub fn check_target_format(format: wgpu::TextureFormat) -> Result<(), RenderError> {
    use wgpu::TextureFormat as F;
    let float = matches!(format, F::Rgba16Float | F::Rgba32Float);
    if (format.is_srgb() && !format.is_compressed()) || float {
        return Ok(());
    }
    Err(RenderError::InvalidTargets(format!(
        "format {format:?}: eye targets must be an sRGB format (the shader writes linear \
         colour, which it encodes) or Rgba16Float / Rgba32Float (kept linear)"
    )))
}

/// The colour targets of one frame, owned by whoever hands them over (the headset's
/// swapchain image, or an [`EyeTextures`]). The renderer draws into these views and never
/// assumes it created them.
#[derive(Clone, Debug)]
pub struct EyeTargets {
    /// One 2D view per eye: layer 0 (left) and layer 1 (right).
    pub layers: [wgpu::TextureView; 2],
    /// A 2D-array view of both layers, for the multiview pass.
    pub array: wgpu::TextureView,
    /// The views' format: an sRGB format such as `Rgba8UnormSrgb`, or `Rgba16Float` for
    /// NaN/Inf scans ([`check_target_format`] says which).
    pub format: wgpu::TextureFormat,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// A depth target the frame's depth is kept in (an OpenXR depth swapchain image for
    /// `XR_KHR_composition_layer_depth`); `None`: the renderer's own, discarded after the
    /// pass. Used where the renderer draws one sample per pixel.
    pub depth: Option<DepthTargets>,
    /// Whether the textures keep what the renderer last drew into them until it draws
    /// into them again: nothing else writes them (another renderer included), and their
    /// owner does not discard them between frames. Where they do, a frame whose image is
    /// the last one draws nothing
    /// ([`RendererSettings::reuse_still_frames`](crate::RendererSettings::reuse_still_frames)).
    /// `true` from [`from_texture`](Self::from_texture); `false` for an OpenXR swapchain's
    /// images, which the compositor owns between release and the next acquire.
    pub keeps_image: bool,
}

/// The views of a 2-layer [`DEPTH_FORMAT`] texture the renderer stores each eye's reversed-Z
/// depth in (`near / distance`: 1 at the near plane, 0 at infinity).
#[derive(Clone, Debug)]
pub struct DepthTargets {
    /// One 2D view per eye.
    pub layers: [wgpu::TextureView; 2],
    /// Both layers, for the multiview pass.
    pub array: wgpu::TextureView,
}

fn layer_views(
    texture: &wgpu::Texture,
    label: &str,
) -> ([wgpu::TextureView; 2], wgpu::TextureView) {
    let layer = |i: u32| {
        texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some(label),
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_array_layer: i,
            array_layer_count: Some(1),
            ..Default::default()
        })
    };
    let array = texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some(label),
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        base_array_layer: 0,
        array_layer_count: Some(2),
        ..Default::default()
    });
    ([layer(0), layer(1)], array)
}

impl EyeTargets {
    /// These targets keeping their depth in `texture`: 2 layers of [`DEPTH_FORMAT`], the
    /// colour's size, `RENDER_ATTACHMENT` usage.
    pub fn with_depth(self, texture: &wgpu::Texture) -> Result<Self, RenderError> {
        if texture.format() != DEPTH_FORMAT
            || texture.depth_or_array_layers() != 2
            || (texture.width(), texture.height()) != (self.width, self.height)
            || !texture
                .usage()
                .contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
        {
            return Err(RenderError::InvalidTargets(format!(
                "a depth target must be a {}x{}x2 {DEPTH_FORMAT:?} RENDER_ATTACHMENT texture, got \
                 {}x{}x{} {:?}",
                self.width,
                self.height,
                texture.width(),
                texture.height(),
                texture.depth_or_array_layers(),
                texture.format()
            )));
        }
        let (layers, array) = layer_views(texture, "eye depth layer");
        Ok(Self {
            depth: Some(DepthTargets { layers, array }),
            ..self
        })
    }

    /// The views of a 2-layer 2D texture created with `RENDER_ATTACHMENT` usage, in a
    /// format [`check_target_format`] accepts.
    pub fn from_texture(texture: &wgpu::Texture) -> Result<Self, RenderError> {
        check_target_format(texture.format())?;
        if texture.depth_or_array_layers() != 2 || texture.dimension() != wgpu::TextureDimension::D2
        {
            return Err(RenderError::InvalidTargets(format!(
                "eye targets need a 2D texture with 2 layers, got {:?} with {}",
                texture.dimension(),
                texture.depth_or_array_layers()
            )));
        }
        if !texture
            .usage()
            .contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
        {
            return Err(RenderError::InvalidTargets(
                "eye targets need RENDER_ATTACHMENT usage".into(),
            ));
        }
        let (layers, array) = layer_views(texture, "eye layer");
        Ok(Self {
            layers,
            array,
            format: texture.format(),
            width: texture.width(),
            height: texture.height(),
            depth: None,
            keeps_image: true,
        })
    }
}

/// A 2-layer colour texture created here for headless rendering (the mock headset, tests),
/// readable with [`read_eyes`](crate::read_eyes).
#[derive(Debug)]
pub struct EyeTextures {
    /// The texture: 2 layers, `RENDER_ATTACHMENT | COPY_SRC | TEXTURE_BINDING`.
    pub texture: wgpu::Texture,
    targets: EyeTargets,
}

impl EyeTextures {
    /// A `width × height` 2-layer texture of `format` (`Rgba8UnormSrgb` for what a user sees,
    /// `Rgba16Float` for NaN/Inf scans).
    pub fn new(
        ctx: &GpuContext,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        check_target_format(format)?;
        let max = ctx.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::InvalidTargets(format!(
                "eye size {width}×{height} is outside 1..={max}"
            )));
        }
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("eye textures"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 2,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let targets = EyeTargets::from_texture(&texture)?;
        Ok(Self { texture, targets })
    }

    /// The views to hand to [`Renderer::render`](crate::Renderer::render).
    #[must_use]
    pub fn targets(&self) -> &EyeTargets {
        &self.targets
    }
}

/// The attachments of one eye (or of both, as 2-layer array views) for a pass.
pub(crate) struct PassAttachments<'a> {
    /// Where fragments are written: the target view itself, or an MSAA view.
    pub color: &'a wgpu::TextureView,
    /// The target view an MSAA view resolves into.
    pub resolve: Option<&'a wgpu::TextureView>,
    /// Depth.
    pub depth: &'a wgpu::TextureView,
    /// Whether the depth is kept after the pass (a target's [`DepthTargets`]).
    pub store_depth: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct AttachmentKey {
    width: u32,
    height: u32,
    format: wgpu::TextureFormat,
    samples: u32,
    array: bool,
    shader_resolve: bool,
}

/// The renderer-owned depth and MSAA attachments, recreated when the eye size, format or
/// sample count changes.
pub(crate) struct OwnedAttachments {
    key: AttachmentKey,
    _textures: Vec<wgpu::Texture>,
    depth_layers: [wgpu::TextureView; 2],
    depth_array: Option<wgpu::TextureView>,
    msaa_layers: Option<[wgpu::TextureView; 2]>,
    msaa_array: Option<wgpu::TextureView>,
    /// The draw that resolves each eye's MSAA image into its layer, where the pass's resolve
    /// attachment cannot (then [`eye`](Self::eye) gives no resolve target).
    pub resolver: Option<ShaderResolve>,
    /// Bytes these textures hold.
    pub bytes: u64,
}

fn texture(
    ctx: &GpuContext,
    label: &str,
    key: &AttachmentKey,
    format: wgpu::TextureFormat,
    layers: u32,
    usage: wgpu::TextureUsages,
) -> (wgpu::Texture, u64) {
    let t = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: key.width,
            height: key.height,
            depth_or_array_layers: layers,
        },
        mip_level_count: 1,
        sample_count: key.samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    });
    let texel = format.block_copy_size(None).unwrap_or(4) as u64;
    let bytes = key.width as u64 * key.height as u64 * layers as u64 * key.samples as u64 * texel;
    (t, bytes)
}

fn views(
    textures: &[wgpu::Texture],
    array: bool,
) -> ([wgpu::TextureView; 2], Option<wgpu::TextureView>) {
    let view = |t: &wgpu::Texture, layer: u32| {
        t.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_array_layer: layer,
            array_layer_count: Some(1),
            ..Default::default()
        })
    };
    if array {
        let t = &textures[0];
        let all = t.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            base_array_layer: 0,
            array_layer_count: Some(2),
            ..Default::default()
        });
        ([view(t, 0), view(t, 1)], Some(all))
    } else {
        ([view(&textures[0], 0), view(&textures[1], 0)], None)
    }
}

impl OwnedAttachments {
    /// Attachments for `targets` with `samples` per pixel; `array` makes them 2-layer
    /// textures (required for a multiview pass); `shader_resolve` (one pass per eye, MSAA,
    /// not with `array`) keeps one multisampled texture per eye, bindable, for
    /// [`resolver`](Self::resolver).
    pub fn new(
        ctx: &GpuContext,
        targets: &EyeTargets,
        samples: u32,
        array: bool,
        shader_resolve: bool,
    ) -> Self {
        let shader_resolve = shader_resolve && samples > 1 && !array;
        let key = AttachmentKey {
            width: targets.width,
            height: targets.height,
            format: targets.format,
            samples,
            array,
            shader_resolve,
        };
        let mut textures = Vec::new();
        let mut bytes = 0;
        let mut make = |label: &str, format, usage| {
            if array {
                let (t, b) = texture(ctx, label, &key, format, 2, usage);
                bytes += b;
                vec![t]
            } else {
                (0..2)
                    .map(|_| {
                        let (t, b) = texture(ctx, label, &key, format, 1, usage);
                        bytes += b;
                        t
                    })
                    .collect()
            }
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let depth = make("eye depth", DEPTH_FORMAT, attachment);
        let msaa_usage = if shader_resolve {
            attachment | wgpu::TextureUsages::TEXTURE_BINDING
        } else {
            attachment
        };
        let msaa = (samples > 1).then(|| make("eye msaa", targets.format, msaa_usage));
        let (depth_layers, depth_array) = views(&depth, array);
        let (msaa_layers, msaa_array) = match &msaa {
            Some(m) => {
                let (l, a) = views(m, array);
                (Some(l), a)
            }
            None => (None, None),
        };
        let resolver = match &msaa_layers {
            Some(layers) if shader_resolve => Some(ShaderResolve::new(ctx, layers, targets.format)),
            _ => None,
        };
        textures.extend(depth);
        textures.extend(msaa.into_iter().flatten());
        Self {
            key,
            _textures: textures,
            depth_layers,
            depth_array,
            msaa_layers,
            msaa_array,
            resolver,
            bytes,
        }
    }

    /// Whether these attachments fit `targets` with `samples`, `array` and
    /// `shader_resolve` (as passed to [`new`](Self::new)).
    pub fn fits(
        &self,
        targets: &EyeTargets,
        samples: u32,
        array: bool,
        shader_resolve: bool,
    ) -> bool {
        self.key
            == AttachmentKey {
                width: targets.width,
                height: targets.height,
                format: targets.format,
                samples,
                array,
                shader_resolve: shader_resolve && samples > 1 && !array,
            }
    }

    /// The attachments of eye `eye` (0 or 1) for a one-eye pass. With a
    /// [`resolver`](Self::resolver) the MSAA view has no resolve target: it is stored and
    /// resolved by the draw after the pass.
    pub fn eye<'a>(&'a self, targets: &'a EyeTargets, eye: usize) -> PassAttachments<'a> {
        match &self.msaa_layers {
            Some(m) => PassAttachments {
                color: &m[eye],
                resolve: self.resolver.is_none().then_some(&targets.layers[eye]),
                depth: &self.depth_layers[eye],
                store_depth: false,
            },
            None => match &targets.depth {
                Some(d) => PassAttachments {
                    color: &targets.layers[eye],
                    resolve: None,
                    depth: &d.layers[eye],
                    store_depth: true,
                },
                None => PassAttachments {
                    color: &targets.layers[eye],
                    resolve: None,
                    depth: &self.depth_layers[eye],
                    store_depth: false,
                },
            },
        }
    }

    /// The 2-layer attachments for a multiview pass; `None` unless created with `array`.
    pub fn both<'a>(&'a self, targets: &'a EyeTargets) -> Option<PassAttachments<'a>> {
        let depth = self.depth_array.as_ref()?;
        Some(match &self.msaa_array {
            Some(m) => PassAttachments {
                color: m,
                resolve: Some(&targets.array),
                depth,
                store_depth: false,
            },
            None => PassAttachments {
                color: &targets.array,
                resolve: None,
                depth: targets.depth.as_ref().map_or(depth, |d| &d.array),
                store_depth: targets.depth.is_some(),
            },
        })
    }
}
