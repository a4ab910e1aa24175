//! The mirror: after each rendered frame, the eye images the headset got are blitted into
//! the desktop window and presented, never rendered again. The same mirror shows a
//! flatscreen headset's eyes, so the window shows exactly what the eyes were given.

use std::sync::Arc;
use std::time::Duration;

use bevy_ecs::schedule::Schedule;
use bevy_ecs::world::World;
use eyelet_render::{EyeTargets, GpuContext};
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, WindowEvent};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::Window;

use super::blit::{Blit, ViewMode, letterbox};
use super::controls::Command;
use super::events::Desktop;
use super::window::DesktopWindow;
use crate::{EyeSink, FrameLoop, Headset, Step, XrError};

/// The largest window opened for the eyes, pixels: bigger eye images are shown scaled down.
const MAX_WINDOW: (u32, u32) = (1600, 900);

/// How long [`Mirror::pump`] waits for events while the window is minimized, by default
/// (nothing is presented then, so no vsync paces a flatscreen loop).
const MINIMIZED_WAIT: Duration = Duration::from_millis(50);

/// What the window asked for in a [`Mirror::pump`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WindowState {
    /// Open, with an area: render and present.
    Open,
    /// Open but minimized (no area): nothing is presented.
    Minimized,
    /// The user closed it: end the run.
    Closed,
}

/// The toggle key of a mirror with no keyboard controls: Tab or V, once per press.
#[must_use]
pub fn toggle_key(event: &WindowEvent) -> Option<Command> {
    match event {
        WindowEvent::KeyboardInput { event, .. }
            if event.state == ElementState::Pressed
                && !event.repeat
                && matches!(
                    event.physical_key,
                    PhysicalKey::Code(KeyCode::Tab | KeyCode::KeyV)
                ) =>
        {
            Some(Command::ToggleView)
        }
        _ => None,
    }
}

/// A window that shows the eye images of each rendered frame: the left eye, the right eye,
/// or both side by side ([`ViewMode`], cycled by [`toggle`](Self::toggle)), letterboxed.
#[derive(Debug)]
pub struct Mirror {
    window: DesktopWindow,
    blit: Blit,
    mode: ViewMode,
    presented: u64,
    minimized_wait: Duration,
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
            minimized_wait: MINIMIZED_WAIT,
        })
    }

    /// Opens a window titled `title` sized for eyes of `eye_size` pixels shown as `mode` (at
    /// scale 1 where that fits on a screen, else scaled down keeping the aspect), and a
    /// mirror into it.
    pub fn open(
        desktop: &mut Desktop,
        gpu: &GpuContext,
        title: &str,
        eye_size: (u32, u32),
        mode: ViewMode,
    ) -> Result<Self, XrError> {
        let content = mode.content_size(eye_size.0, eye_size.1);
        let fits = content.0 <= MAX_WINDOW.0 && content.1 <= MAX_WINDOW.1;
        let size = if fits {
            content
        } else {
            letterbox(MAX_WINDOW, content).map_or(content, |r| (r.width, r.height))
        };
        let window = desktop.open_window(
            Window::default_attributes()
                .with_title(title)
                .with_inner_size(PhysicalSize::new(size.0, size.1)),
        )?;
        Self::new(gpu, window, mode)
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

    /// How long [`pump`](Self::pump) waits for events while the window is minimized: 50 ms
    /// by default, for a loop the window paces; zero where a headset paces the loop (a
    /// runtime's frame timing must not wait on a minimized mirror).
    pub fn set_minimized_wait(&mut self, wait: Duration) {
        self.minimized_wait = wait;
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

    /// Handles what the window system sent this window: close, resize (a zero size while
    /// minimized), the toggle key; every other event of this window goes to `input` (the
    /// flatscreen's keyboard and mouse, or [`toggle_key`]), whose [`Command`] is applied.
    /// Waits for events only while minimized (see
    /// [`set_minimized_wait`](Self::set_minimized_wait)).
    pub fn pump(
        &mut self,
        desktop: &mut Desktop,
        gpu: &GpuContext,
        mut input: impl FnMut(&WindowEvent) -> Option<Command>,
    ) -> Result<WindowState, XrError> {
        let minimized = self.window.size() == (0, 0);
        let wait = if minimized {
            self.minimized_wait
        } else {
            Duration::ZERO
        };
        let id = self.window.window().id();
        for (window, event) in desktop.pump(Some(wait))? {
            if window != id {
                continue;
            }
            match event {
                WindowEvent::CloseRequested | WindowEvent::Destroyed => {
                    tracing::info!("window closed");
                    return Ok(WindowState::Closed);
                }
                WindowEvent::Resized(size) => self.resize(gpu, size.width, size.height),
                event => {
                    if input(&event) == Some(Command::ToggleView) {
                        self.toggle();
                    }
                }
            }
        }
        Ok(if self.window.size() == (0, 0) {
            WindowState::Minimized
        } else {
            WindowState::Open
        })
    }

    /// One frame of `world` with `headset` through `frame_loop`, this mirror seeing the eye
    /// images ([`FrameLoop::step`] with this mirror as its sink).
    pub fn step(
        &mut self,
        frame_loop: &mut FrameLoop,
        world: &mut World,
        schedule: &mut Schedule,
        headset: &mut dyn Headset,
    ) -> Result<Step, XrError> {
        frame_loop.step(world, schedule, headset, Some(self))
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

impl EyeSink for Mirror {
    /// Blits the eyes into the window and presents it (nothing while minimized).
    fn eyes_rendered(&mut self, gpu: &GpuContext, targets: &EyeTargets) -> Result<(), XrError> {
        self.show(gpu, targets).map(drop)
    }
}
