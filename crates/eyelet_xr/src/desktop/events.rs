//! The window system's event loop, pumped from the frame loop: [`Desktop`] owns winit's one
//! event loop of the process and hands the window events it collected to whoever steps the
//! frames, so the frame loop stays a plain loop (no callbacks) for every headset.

use std::sync::Arc;
use std::time::{Duration, Instant};

use eyelet_render::GpuContext;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::platform::pump_events::{EventLoopExtPumpEvents, PumpStatus};
use winit::window::{Window, WindowAttributes, WindowId};

use crate::XrError;

/// How long [`Desktop::open_window`] waits for the window system to create a window.
const OPEN_TIMEOUT: Duration = Duration::from_secs(10);

/// The connection to the window system: winit's event loop (one per process, created and
/// pumped on the main thread) and the windows opened on it.
///
/// ```no_run
/// let mut desktop = eyelet_xr::desktop::Desktop::new()?;
/// let gpu = desktop.gpu_context()?;
/// # Ok::<(), eyelet_xr::XrError>(())
/// ```
pub struct Desktop {
    event_loop: EventLoop<()>,
    pump: Pump,
}

impl std::fmt::Debug for Desktop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Desktop").finish_non_exhaustive()
    }
}

/// What winit's callbacks do: create the windows asked for, and queue the window events.
#[derive(Default)]
struct Pump {
    pending: Vec<WindowAttributes>,
    created: Vec<Result<Window, String>>,
    events: Vec<(WindowId, WindowEvent)>,
}

impl Pump {
    fn create_pending(&mut self, event_loop: &ActiveEventLoop) {
        for attributes in self.pending.drain(..) {
            let window = event_loop
                .create_window(attributes)
                .map_err(|e| e.to_string());
            self.created.push(window);
        }
    }
}

impl ApplicationHandler for Pump {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        self.create_pending(event_loop);
    }

    fn window_event(&mut self, _: &ActiveEventLoop, id: WindowId, event: WindowEvent) {
        self.events.push((id, event));
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        self.create_pending(event_loop);
    }
}

impl Desktop {
    /// Connects to the window system (the X server `DISPLAY` names). Refused with
    /// [`XrError::NoDisplay`] when there is none (one line: what `DISPLAY` says and what
    /// the connection said), and with [`XrError::Window`] when an event loop was already
    /// created in this process (winit allows one: keep this `Desktop` and open windows on
    /// it).
    pub fn new() -> Result<Self, XrError> {
        let display = std::env::var("DISPLAY").unwrap_or_default();
        let event_loop = EventLoop::new().map_err(|e| match e {
            winit::error::EventLoopError::RecreationAttempt => XrError::Window(
                "an event loop was already created in this process (winit allows one): keep \
                 that Desktop and open windows on it"
                    .into(),
            ),
            _ if display.is_empty() => {
                XrError::NoDisplay("DISPLAY is not set (no X server to open a window on)".into())
            }
            e => {
                // winit's message leads with its source file: keep what the connection said.
                let text = e.to_string();
                let why = text.rsplit_once(": ").map_or(text.as_str(), |(_, why)| why);
                XrError::NoDisplay(format!("cannot open DISPLAY={display}: {why}"))
            }
        })?;
        Ok(Self {
            event_loop,
            pump: Pump::default(),
        })
    }

    /// A renderer device whose instance knows this window system, so its adapter can
    /// present to the windows opened here, on the backend `WGPU_BACKEND` names (`vulkan`,
    /// `gl`) or, without it, Vulkan, else GL, as [`GpuContext::headless`] chooses.
    ///
    /// The GL backend needs this (through EGL it presents only to the display its instance
    /// was created with); on Vulkan any instance would do.
    pub fn gpu_context(&self) -> Result<GpuContext, XrError> {
        let on = |backends: wgpu::Backends| {
            let display = self.event_loop.owned_display_handle();
            let mut desc =
                wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(display));
            desc.backends = backends;
            GpuContext::from_instance(wgpu::Instance::new(desc), None)
        };
        let gpu = match wgpu::Backends::from_env().filter(|b| !b.is_empty()) {
            Some(backends) => on(backends),
            None => on(wgpu::Backends::PRIMARY).or_else(|_| on(wgpu::Backends::SECONDARY)),
        }?;
        tracing::info!(
            "desktop device: {} ({})",
            gpu.caps.adapter_name,
            gpu.backend_name()
        );
        Ok(gpu)
    }

    /// Opens a window (visible, of `attributes`), waiting until the window system has
    /// created it.
    pub fn open_window(&mut self, attributes: WindowAttributes) -> Result<Arc<Window>, XrError> {
        self.pump.pending.push(attributes);
        let start = Instant::now();
        while self.pump.created.is_empty() {
            if start.elapsed() > OPEN_TIMEOUT {
                return Err(XrError::Window(format!(
                    "the window system did not create the window in {OPEN_TIMEOUT:?}"
                )));
            }
            self.pump_events(Some(Duration::from_millis(5)))?;
        }
        let window = self.pump.created.remove(0).map_err(XrError::Window)?;
        Ok(Arc::new(window))
    }

    /// Processes what the window system sent, waiting at most `timeout` for something to
    /// arrive (`None`: until something does), and returns the window events collected, in
    /// order. An event loop that exited is [`XrError::Window`].
    pub fn pump(
        &mut self,
        timeout: Option<Duration>,
    ) -> Result<Vec<(WindowId, WindowEvent)>, XrError> {
        self.pump_events(timeout)?;
        Ok(std::mem::take(&mut self.pump.events))
    }

    fn pump_events(&mut self, timeout: Option<Duration>) -> Result<(), XrError> {
        match self.event_loop.pump_app_events(timeout, &mut self.pump) {
            PumpStatus::Continue => Ok(()),
            PumpStatus::Exit(code) => Err(XrError::Window(format!(
                "the window system's event loop exited (code {code})"
            ))),
        }
    }
}
