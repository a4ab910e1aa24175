//! The mirror: after each rendered frame, the eye images the headset got are blitted into
//! the desktop window and presented, never rendered again. The same mirror shows a
//! flatscreen headset's eyes, so the window shows exactly what the eyes were given.

use std::sync::Arc;

use eyelet_render::{EyeTargets, GpuContext};
use winit::window::Window;

use super::blit::{Blit, ViewMode};
use super::window::DesktopWindow;
use crate::XrError;

/// A window that shows the eye images of each rendered frame: the left eye, the right eye,
/// or both side by side ([`ViewMode`], cycled by [`toggle`](Self::toggle)), letterboxed.
#[derive(Debug)]
pub struct Mirror {
    window: DesktopWindow,
    blit: Blit,
    mode: ViewMode,
    presented: u64,
}

impl Mirror {
    /// A mirror into `window`, whose surface is created from `gpu`'s instance, showing
    /// `mode` first.
    pub fn new(gpu: &GpuContext, window: Arc<Window>, mode: ViewMode) -> Result<Self, XrError> {
        let window = DesktopWindow::new(gpu, window)?;
        let blit = Blit::new(gpu, window.format())?;
        Ok(Self {
            window,
            blit,
            mode,
            presented: 0,
        })
    }

    /// The window and its surface.
    #[must_use]
    pub fn window(&self) -> &DesktopWindow {
        &self.window
    }

    /// What is shown.
    #[must_use]
    pub fn mode(&self) -> ViewMode {
        self.mode
    }

    /// Shows `mode` from the next frame on.
    pub fn set_mode(&mut self, mode: ViewMode) {
        self.mode = mode;
    }

    /// The toggle key: left, right, both, left, ...
    pub fn toggle(&mut self) {
        self.mode = self.mode.next();
        tracing::info!("mirror shows {:?}", self.mode);
    }

    /// How many frames were presented.
    #[must_use]
    pub fn presented(&self) -> u64 {
        self.presented
    }

    /// The window's inner size changed to `width × height` (zero while minimized).
    pub fn resize(&mut self, gpu: &GpuContext, width: u32, height: u32) {
        self.window.resize(gpu, width, height);
    }

    /// Blits `targets` (this frame's eye images, already rendered) into the window and
    /// presents it. `false` when nothing was presented: the window is minimized, occluded,
    /// or its surface was outdated (reconfigured for the next frame).
    pub fn show(&mut self, gpu: &GpuContext, targets: &EyeTargets) -> Result<bool, XrError> {
        let Some(frame) = self.window.acquire(gpu)? else {
            return Ok(false);
        };
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("mirror blit"),
            });
        let size = (frame.texture.width(), frame.texture.height());
        self.blit
            .encode(gpu, &mut encoder, targets, self.mode, &view, size)?;
        gpu.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(XrError::Window(format!("the mirror blit: {e}")));
        }
        self.window.window().pre_present_notify();
        gpu.queue.present(frame);
        self.presented += 1;
        Ok(true)
    }
}
