//! Swapchains with 2 array layers (layer 0 left, layer 1 right): colour in an sRGB format
//! the runtime offers (the shader writes linear colour, the format encodes it), and depth
//! (`D32_SFLOAT`) for `XR_KHR_composition_layer_depth`. Each image is wrapped as a wgpu
//! texture that the runtime owns: wgpu never destroys the `VkImage`.
//!
//! Between `xrWaitSwapchainImage` and `xrReleaseSwapchainImage` the Vulkan binding guarantees
//! (and expects back) `COLOR_ATTACHMENT_OPTIMAL` for colour and
//! `DEPTH_STENCIL_ATTACHMENT_OPTIMAL` for depth: the textures are wrapped in those states,
//! and [`XrSwapchain::restore_layout`] records the transition back before release.

use ash::vk::{self, Handle};
use eyelet_render::EyeTargets;
use openxr as xr;
use wgpu::hal;
use wgpu::hal::api::Vulkan;

use super::loader::xr_err;
use crate::XrError;

/// The colour formats the engine can render, as (Vulkan, wgpu), most preferred first when
/// the runtime's order does not decide.
const COLOR_FORMATS: [(vk::Format, wgpu::TextureFormat); 2] = [
    (
        vk::Format::R8G8B8A8_SRGB,
        wgpu::TextureFormat::Rgba8UnormSrgb,
    ),
    (
        vk::Format::B8G8R8A8_SRGB,
        wgpu::TextureFormat::Bgra8UnormSrgb,
    ),
];

/// The depth format: the renderer's (`Depth32Float`).
const DEPTH_FORMAT: (vk::Format, wgpu::TextureFormat) =
    (vk::Format::D32_SFLOAT, wgpu::TextureFormat::Depth32Float);

/// The first format in the runtime's list (its preference order) that the engine renders:
/// `R8G8B8A8_SRGB` or `B8G8R8A8_SRGB`.
pub fn pick_color_format(offered: &[u32]) -> Result<(vk::Format, wgpu::TextureFormat), XrError> {
    offered
        .iter()
        .find_map(|&f| {
            COLOR_FORMATS
                .iter()
                .copied()
                .find(|(vkf, _)| vkf.as_raw() as u32 == f)
        })
        .ok_or_else(|| {
            XrError::OpenXrUnsupported(format!(
                "the runtime offers no sRGB colour swapchain format (R8G8B8A8_SRGB or \
                 B8G8R8A8_SRGB); it offers VkFormat {offered:?}"
            ))
        })
}

/// Whether the swapchain holds colour or depth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Colour: `COLOR_ATTACHMENT | SAMPLED | TRANSFER_SRC`.
    Color,
    /// Depth: `DEPTH_STENCIL_ATTACHMENT | TRANSFER_SRC`.
    Depth,
}

/// One OpenXR swapchain of 2-layer images wrapped as wgpu textures, and which image is
/// acquired.
pub struct XrSwapchain {
    /// Declared first: the wgpu textures go before the swapchain that owns their images.
    textures: Vec<wgpu::Texture>,
    targets: Vec<Option<EyeTargets>>,
    handle: xr::Swapchain<xr::Vulkan>,
    kind: Kind,
    width: u32,
    height: u32,
    acquired: Option<usize>,
}

impl XrSwapchain {
    /// Creates a `width × height` swapchain of 2 layers of `kind` on `session`, in `format`
    /// (Vulkan and wgpu spellings of one format), and wraps its images in `device`.
    pub fn new(
        session: &xr::Session<xr::Vulkan>,
        device: &wgpu::Device,
        kind: Kind,
        format: (vk::Format, wgpu::TextureFormat),
        width: u32,
        height: u32,
    ) -> Result<Self, XrError> {
        let (xr_usage, hal_usage, usage, state) = match kind {
            Kind::Color => (
                xr::SwapchainUsageFlags::COLOR_ATTACHMENT
                    | xr::SwapchainUsageFlags::SAMPLED
                    | xr::SwapchainUsageFlags::TRANSFER_SRC,
                wgpu::TextureUses::COLOR_TARGET
                    | wgpu::TextureUses::RESOURCE
                    | wgpu::TextureUses::COPY_SRC,
                wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                wgpu::TextureUses::COLOR_TARGET,
            ),
            Kind::Depth => (
                xr::SwapchainUsageFlags::DEPTH_STENCIL_ATTACHMENT
                    | xr::SwapchainUsageFlags::TRANSFER_SRC,
                wgpu::TextureUses::DEPTH_STENCIL_WRITE | wgpu::TextureUses::COPY_SRC,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                wgpu::TextureUses::DEPTH_STENCIL_WRITE,
            ),
        };
        let handle = session
            .create_swapchain(&xr::SwapchainCreateInfo {
                create_flags: xr::SwapchainCreateFlags::EMPTY,
                usage_flags: xr_usage,
                format: format.0.as_raw() as u32,
                sample_count: 1,
                width,
                height,
                face_count: 1,
                array_size: 2,
                mip_count: 1,
            })
            .map_err(xr_err("xrCreateSwapchain"))?;
        let images = handle
            .enumerate_images()
            .map_err(xr_err("xrEnumerateSwapchainImages"))?;
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 2,
        };
        let label = match kind {
            Kind::Color => "openxr colour swapchain",
            Kind::Depth => "openxr depth swapchain",
        };
        let hal_desc = hal::TextureDescriptor {
            label: Some(label),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: format.1,
            usage: hal_usage,
            memory_flags: hal::MemoryFlags::empty(),
            view_formats: Vec::new(),
        };
        let desc = wgpu::TextureDescriptor {
            label: Some(label),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: format.1,
            usage,
            view_formats: &[],
        };
        let mut textures = Vec::with_capacity(images.len());
        for image in images {
            // SAFETY: `as_hal` only borrows the hal device while the texture is wrapped.
            let hal_device = unsafe { device.as_hal::<Vulkan>() }
                .ok_or_else(|| XrError::Vulkan("the wgpu device is not a Vulkan device".into()))?;
            // SAFETY: the image was created by the runtime for this swapchain exactly as
            // `hal_desc` describes it (format, size, 2 layers, 1 mip, 1 sample, the usages
            // asked for above; no MUTABLE_FORMAT, so no view formats); the no-op drop callback
            // leaves it to the runtime, and the texture is dropped before the swapchain
            // (field order, and `Drop` of the headset); its memory is the runtime's
            // (`External`).
            let raw = unsafe {
                hal_device.texture_from_raw(
                    vk::Image::from_raw(image),
                    &hal_desc,
                    Some(Box::new(|| {})),
                    hal::vulkan::TextureMemory::External,
                )
            };
            drop(hal_device);
            // SAFETY: `raw` was created on this device and respects `desc` (the same
            // format, size and usages); the spec guarantees the image is in the attachment
            // layout `state` names whenever the app may use it (after xrWaitSwapchainImage).
            textures.push(unsafe { device.create_texture_from_hal::<Vulkan>(raw, &desc, state) });
        }
        let targets = textures
            .iter()
            .map(|t| match kind {
                // The compositor owns an image between release and acquire: what was drawn
                // in it is not ours to count on.
                Kind::Color => EyeTargets::from_texture(t).map(|e| {
                    Some(EyeTargets {
                        keeps_image: false,
                        ..e
                    })
                }),
                Kind::Depth => Ok(None),
            })
            .collect::<Result<Vec<_>, _>>()?;
        tracing::debug!(
            "{label}: {} images of {width}x{height}x2 {:?}",
            textures.len(),
            format.1
        );
        Ok(Self {
            textures,
            targets,
            handle,
            kind,
            width,
            height,
            acquired: None,
        })
    }

    /// Acquires the next image and waits until the compositor is done with it.
    pub fn acquire(&mut self) -> Result<usize, XrError> {
        if let Some(i) = self.acquired {
            return Ok(i);
        }
        let index = self
            .handle
            .acquire_image()
            .map_err(xr_err("xrAcquireSwapchainImage"))? as usize;
        self.handle
            .wait_image(xr::Duration::INFINITE)
            .map_err(xr_err("xrWaitSwapchainImage"))?;
        if index >= self.textures.len() {
            return Err(XrError::OpenXrUnsupported(format!(
                "the runtime acquired image {index} of {}",
                self.textures.len()
            )));
        }
        self.acquired = Some(index);
        Ok(index)
    }

    /// The acquired image's texture.
    #[must_use]
    pub fn texture(&self) -> Option<&wgpu::Texture> {
        self.acquired.map(|i| &self.textures[i])
    }

    /// The acquired colour image's eye views (`None` for depth or when nothing is acquired).
    #[must_use]
    pub fn targets(&self) -> Option<&EyeTargets> {
        self.acquired.and_then(|i| self.targets[i].as_ref())
    }

    /// Any image's views (the first), for callers that need targets before a frame.
    #[must_use]
    pub fn any_targets(&self) -> Option<&EyeTargets> {
        self.targets.first().and_then(Option::as_ref)
    }

    /// Records the transition of the acquired image back to the attachment layout OpenXR
    /// expects at release (a copy or a mirror's sampling may have moved it).
    pub fn restore_layout(&self, encoder: &mut wgpu::CommandEncoder) {
        let Some(texture) = self.texture() else {
            return;
        };
        let state = match self.kind {
            Kind::Color => wgpu::TextureUses::COLOR_TARGET,
            Kind::Depth => wgpu::TextureUses::DEPTH_STENCIL_WRITE,
        };
        encoder.transition_resources(
            std::iter::empty(),
            std::iter::once(wgpu::TextureTransition {
                texture,
                selector: None,
                state,
            }),
        );
    }

    /// Releases the acquired image to the compositor (no-op when none is acquired).
    pub fn release(&mut self) -> Result<(), XrError> {
        if self.acquired.take().is_some() {
            self.handle
                .release_image()
                .map_err(xr_err("xrReleaseSwapchainImage"))?;
        }
        Ok(())
    }

    /// The swapchain, for composition layers.
    #[must_use]
    pub fn handle(&self) -> &xr::Swapchain<xr::Vulkan> {
        &self.handle
    }

    /// The image rectangle of one eye (the whole layer).
    #[must_use]
    pub fn rect(&self) -> xr::Rect2Di {
        xr::Rect2Di {
            offset: xr::Offset2Di { x: 0, y: 0 },
            extent: xr::Extent2Di {
                width: self.width as i32,
                height: self.height as i32,
            },
        }
    }

    /// The wgpu textures (one per image), for waiting on them at teardown.
    pub fn drop_textures(&mut self) {
        self.targets.clear();
        self.textures.clear();
    }
}

/// The depth format (Vulkan, wgpu) where the runtime offers it.
#[must_use]
pub fn depth_format(offered: &[u32]) -> Option<(vk::Format, wgpu::TextureFormat)> {
    offered
        .contains(&(DEPTH_FORMAT.0.as_raw() as u32))
        .then_some(DEPTH_FORMAT)
}

/// `XrCompositionLayerDepthInfoKHR`'s range for the renderer's reversed-Z depth with an
/// infinite far plane: `(minDepth, maxDepth, nearZ, farZ)`.
///
/// The spec (OpenXR 1.0, `XrCompositionLayerDepthInfoKHR`): `minDepth` and `maxDepth` are
/// the window-space depths of the near and far frustum planes, with `minDepth < maxDepth`;
/// `nearZ` and `farZ` are those planes' distances in metres, in `(0, +inf]`; "a reversed
/// mapping of depth, such that points closer to the view have a window space depth that is
/// greater than points further away can be achieved by making nearZ > farZ". The renderer
/// stores `near / distance`: depth 0 at infinity and 1 at `near`. So depth 0 (`minDepth`)
/// is at `nearZ = +inf` and depth 1 (`maxDepth`) at `farZ = near`.
#[must_use]
pub fn reversed_z_depth_range(near: f32) -> (f32, f32, f32, f32) {
    (0.0, 1.0, f32::INFINITY, near)
}

/// The window depth the spec's mapping gives a point `distance` metres in front of the eye
/// for `(minDepth, maxDepth, nearZ, farZ)`: the perspective map with depth `a` at `n` and
/// `b` at `f`, `a + (b − a)·(1/n − 1/d)/(1/n − 1/f)` (its matrix form in the spec).
#[must_use]
pub fn spec_window_depth(range: (f32, f32, f32, f32), distance: f64) -> f64 {
    let (a, b, n, f) = (
        f64::from(range.0),
        f64::from(range.1),
        f64::from(range.2),
        f64::from(range.3),
    );
    a + (b - a) * (1.0 / n - 1.0 / distance) / (1.0 / n - 1.0 / f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_runtimes_first_srgb_format_wins() {
        let r8 = vk::Format::R8G8B8A8_SRGB.as_raw() as u32;
        let b8 = vk::Format::B8G8R8A8_SRGB.as_raw() as u32;
        let unorm = vk::Format::R8G8B8A8_UNORM.as_raw() as u32;
        let f16 = vk::Format::R16G16B16A16_SFLOAT.as_raw() as u32;
        // Monado's order: 16-bit formats first, then R8G8B8A8_SRGB, B8G8R8A8_SRGB.
        assert_eq!(
            pick_color_format(&[f16, r8, b8, unorm]).unwrap().1,
            wgpu::TextureFormat::Rgba8UnormSrgb
        );
        assert_eq!(
            pick_color_format(&[unorm, b8, r8]).unwrap().1,
            wgpu::TextureFormat::Bgra8UnormSrgb
        );
        let err = pick_color_format(&[unorm, f16]).unwrap_err().to_string();
        assert!(err.contains("no sRGB colour swapchain format"), "{err}");
    }

    #[test]
    fn the_depth_range_maps_distance_as_the_renderer_does() {
        let near = 0.05f32;
        let range = reversed_z_depth_range(near);
        assert!(range.0 < range.1, "minDepth < maxDepth");
        assert!(range.2 > range.3, "nearZ > farZ: reversed");
        let fov = eyelet_scene::Fov::symmetric(1.5, 1.4);
        let proj = eyelet_shading::projection::reverse_z_infinite(&fov, f64::from(near));
        for d in [0.05, 0.1, 1.0, 7.5, 100.0, 1e6] {
            let clip = proj * glam::DVec4::new(0.0, 0.0, -d, 1.0);
            let renderer = clip.z / clip.w;
            let spec = spec_window_depth(range, d);
            assert!(
                (renderer - spec).abs() < 1e-7,
                "at {d} m the renderer stores {renderer}, the spec reads {spec}"
            );
        }
        assert!((spec_window_depth(range, 0.05) - 1.0).abs() < 1e-7);
        assert!(spec_window_depth(range, f64::INFINITY).abs() < 1e-12);
    }

    #[test]
    fn depth_is_offered_only_as_d32() {
        let d32 = vk::Format::D32_SFLOAT.as_raw() as u32;
        let d16 = vk::Format::D16_UNORM.as_raw() as u32;
        assert!(depth_format(&[d16, d32]).is_some());
        assert!(depth_format(&[d16]).is_none());
    }
}
