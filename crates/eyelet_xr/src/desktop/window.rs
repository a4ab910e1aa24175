//! The desktop window's surface: a winit window and the wgpu surface that presents to it,
//! created from the renderer's own instance and checked against its adapter, configured for
//! the window's size, reconfigured on resize, and left unconfigured while the window has no
//! area (minimized), when frames are not presented.

use std::sync::Arc;

use eyelet_render::GpuContext;
use winit::window::Window;

use crate::XrError;

/// A window with a surface the renderer's device presents to.
#[derive(Debug)]
pub struct DesktopWindow {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// Whether the surface is configured (not while the window has zero size).
    configured: bool,
    /// The last texture was suboptimal: reconfigure for the window's size before the next.
    stale: bool,
}

impl DesktopWindow {
    /// The surface of `window`, created from `gpu`'s instance. Refused, naming the adapter,
    /// when that adapter cannot present to it (for the GL backend the instance must have
    /// been created with the window system's display: see
    /// [`Desktop::gpu_context`](super::Desktop::gpu_context)).
    ///
    /// The surface format is the first sRGB one the surface offers, else its first format
    /// (the blit then encodes sRGB itself); presentation is FIFO (vsync), which every
    /// surface supports.
    pub fn new(gpu: &GpuContext, window: Arc<Window>) -> Result<Self, XrError> {
        let surface = gpu
            .instance
            .create_surface(window.clone())
            .map_err(|e| XrError::Window(format!("cannot create a surface: {e}")))?;
        let adapter = &gpu.caps.adapter_name;
        if !gpu.adapter.is_surface_supported(&surface) {
            return Err(XrError::Window(format!(
                "the adapter '{adapter}' ({}) cannot present to this window",
                gpu.backend_name()
            )));
        }
        let caps = surface.get_capabilities(&gpu.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| XrError::Window(format!("the surface offers '{adapter}' no format")))?;
        let alpha_mode = if caps.alpha_modes.contains(&wgpu::CompositeAlphaMode::Opaque) {
            wgpu::CompositeAlphaMode::Opaque
        } else {
            wgpu::CompositeAlphaMode::Auto
        };
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: size.width,
            height: size.height,
            present_mode: wgpu::PresentMode::Fifo,
            desired_maximum_frame_latency: 2,
            alpha_mode,
            view_formats: vec![],
        };
        tracing::info!(
            "window surface: {format:?} ({}), {}x{}, on {adapter} ({})",
            if format.is_srgb() {
                "sRGB"
            } else {
                "not sRGB: the blit encodes"
            },
            size.width,
            size.height,
            gpu.backend_name()
        );
        let mut this = Self {
            window,
            surface,
            config,
            configured: false,
            stale: false,
        };
        this.resize(gpu, size.width, size.height);
        Ok(this)
    }

    /// The winit window.
    #[must_use]
    pub fn window(&self) -> &Window {
        &self.window
    }

    /// The surface's texture format.
    #[must_use]
    pub fn format(&self) -> wgpu::TextureFormat {
        self.config.format
    }

    /// The surface's size in pixels; (0, 0) while the window is minimized.
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        if self.configured {
            (self.config.width, self.config.height)
        } else {
            (0, 0)
        }
    }

    /// Reconfigures the surface for `width × height` pixels (the window's new inner size);
    /// a zero size leaves it unconfigured, and [`acquire`](Self::acquire) gives no texture
    /// until the window has an area again.
    pub fn resize(&mut self, gpu: &GpuContext, width: u32, height: u32) {
        if width == 0 || height == 0 {
            self.configured = false;
            return;
        }
        let max = gpu.device.limits().max_texture_dimension_2d;
        self.config.width = width.min(max);
        self.config.height = height.min(max);
        self.surface.configure(&gpu.device, &self.config);
        self.configured = true;
    }

    /// The texture to draw this frame into, or `None` when nothing should be presented: the
    /// window has no area, the surface timed out or is occluded, or it was outdated (it is
    /// reconfigured for the next frame). A lost surface or a validation error is an error.
    pub fn acquire(&mut self, gpu: &GpuContext) -> Result<Option<wgpu::SurfaceTexture>, XrError> {
        if self.stale {
            self.stale = false;
            let size = self.window.inner_size();
            self.resize(gpu, size.width, size.height);
        }
        if !self.configured {
            return Ok(None);
        }
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => Ok(Some(t)),
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
                // Present this one; the next frame gets a surface fitted to the window.
                self.stale = true;
                Ok(Some(t))
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                Ok(None)
            }
            wgpu::CurrentSurfaceTexture::Outdated => {
                let size = self.window.inner_size();
                self.resize(gpu, size.width, size.height);
                Ok(None)
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                Err(XrError::Window("the window's surface was lost".into()))
            }
            wgpu::CurrentSurfaceTexture::Validation => Err(XrError::Window(
                "acquiring the window's surface texture failed validation".into(),
            )),
        }
    }
}
