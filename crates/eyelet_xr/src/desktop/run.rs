//! The desktop runs the App calls: flatscreen (the window is the headset) and mirror (a
//! headset renders, the window shows its eyes). Both are one plain loop of
//! [`Mirror::pump`] and [`Mirror::step`]; closing the window ends them with `Ok`.

use bevy_ecs::schedule::Schedule;
use bevy_ecs::world::World;
use eyelet_render::FrameStats;
use winit::event::WindowEvent;

use super::blit::ViewMode;
use super::controls::Command;
use super::events::Desktop;
use super::flatscreen::FlatscreenHeadset;
use super::mirror::{Mirror, WindowState, toggle_key};
use crate::{FrameLoop, Headset, Step, XrError};

/// How a desktop run is set up.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DesktopOptions {
    /// The window's title.
    pub title: String,
    /// What the window shows first (Tab or V cycles left, right, both).
    pub view: ViewMode,
    /// How many frames to render; 0 runs until the window is closed (or the headset's
    /// session ends).
    pub frames: u64,
}

impl Default for DesktopOptions {
    /// Titled "eyelet", both eyes side by side, until closed.
    fn default() -> Self {
        Self {
            title: "eyelet".into(),
            view: ViewMode::Both,
            frames: 0,
        }
    }
}

/// Why a desktop run ended (each is a normal end: the App exits 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunEnd {
    /// The user closed the window.
    Closed,
    /// The frames asked for were rendered.
    Frames,
    /// The headset's session ended by itself (a runtime's exit; never the flatscreen).
    SessionEnded,
}

/// What a desktop run did.
#[derive(Clone, Debug, PartialEq)]
pub struct DesktopRun {
    /// Why it ended.
    pub end: RunEnd,
    /// How many frames were rendered.
    pub rendered: u64,
    /// The statistics of the last rendered frame (a run until closed keeps no history).
    pub last: Option<FrameStats>,
}

/// Runs `world` with `headset` as the view: a window opens showing its eyes, its keyboard
/// and mouse drive the head, until it is closed or `options.frames` frames were rendered.
/// While the window is minimized nothing is rendered.
///
/// `frame_loop` (recording if the App set a recorder) renders on the device the headset was
/// made with, which must come from [`Desktop::gpu_context`], so the window's surface shares
/// its instance.
///
/// ```no_run
/// use eyelet_xr::desktop::*;
/// use eyelet_xr::FrameLoop;
/// # fn scene() -> (bevy_ecs::world::World, bevy_ecs::schedule::Schedule) { todo!() }
/// let (mut world, mut schedule) = scene();
/// let mut desktop = Desktop::new()?;
/// let gpu = desktop.gpu_context()?;
/// let mut headset = FlatscreenHeadset::new(&gpu, FlatscreenSettings::default())?;
/// let mut frames = FrameLoop::new(&gpu, Default::default());
/// let run = run_flatscreen(&mut desktop, &mut frames, &mut world, &mut schedule,
///                          &mut headset, &DesktopOptions::default())?;
/// println!("{:?} after {} frames", run.end, run.rendered);
/// # Ok::<(), eyelet_xr::XrError>(())
/// ```
pub fn run_flatscreen(
    desktop: &mut Desktop,
    frame_loop: &mut FrameLoop,
    world: &mut World,
    schedule: &mut Schedule,
    headset: &mut FlatscreenHeadset,
    options: &DesktopOptions,
) -> Result<DesktopRun, XrError> {
    let settings = *headset.settings();
    tracing::info!(
        "flatscreen: {}x{} per eye; WASD walk, Q/E down/up, mouse look, left/right button \
         trigger/squeeze, Tab view",
        settings.width,
        settings.height
    );
    let loop_ = Loop {
        frame_loop,
        world,
        schedule,
        options,
        pause_when_minimized: true,
    };
    loop_.run(
        desktop,
        headset,
        |h: &mut FlatscreenHeadset, e| h.controls_mut().window_event(e),
        |_| Ok(false),
    )
}

/// Runs `world` with `headset` (the OpenXR one, or any other) while a window mirrors the eye
/// images of each rendered frame, blitted, never rendered again. The headset keeps its own
/// pace while the window is minimized (the mirror presents nothing).
///
/// When the window is closed or `options.frames` frames were rendered, `request_exit` is
/// called once: `Ok(false)` ends the run there; `Ok(true)` says the headset will end its
/// session itself (OpenXR: `request_exit`, then the runtime goes through STOPPING and
/// EXITING), and frames go on (without the window, if it was closed) until the headset's
/// [`Step::Exit`]. A session that ends by itself ends the run as [`RunEnd::SessionEnded`].
///
/// The headset's eye textures must allow sampling (`TEXTURE_BINDING`; OpenXR swapchains
/// with `SAMPLED`), and its device's instance must be able to present to the window: on
/// Vulkan any instance can, so OpenXR's device works as it is; on GL use
/// [`Desktop::gpu_context`].
///
/// ```no_run
/// # use eyelet_xr::desktop::*;
/// # use eyelet_xr::{FrameLoop, openxr::{OpenXrHeadset, OpenXrSettings}};
/// # fn scene() -> (bevy_ecs::world::World, bevy_ecs::schedule::Schedule) { todo!() }
/// # let (mut world, mut schedule) = scene();
/// let mut headset = OpenXrHeadset::new(&OpenXrSettings::default())?;
/// let mut desktop = Desktop::new()?;
/// let mut frames = FrameLoop::new(headset.gpu(), Default::default());
/// let run = run_mirror(&mut desktop, &mut frames, &mut world, &mut schedule, &mut headset,
///                      &DesktopOptions::default(), |h| h.request_exit().map(|()| true))?;
/// # Ok::<(), eyelet_xr::XrError>(())
/// ```
pub fn run_mirror<H: Headset>(
    desktop: &mut Desktop,
    frame_loop: &mut FrameLoop,
    world: &mut World,
    schedule: &mut Schedule,
    headset: &mut H,
    options: &DesktopOptions,
    request_exit: impl FnMut(&mut H) -> Result<bool, XrError>,
) -> Result<DesktopRun, XrError> {
    tracing::info!("mirror of {}: Tab cycles left, right, both", headset.name());
    let loop_ = Loop {
        frame_loop,
        world,
        schedule,
        options,
        pause_when_minimized: false,
    };
    loop_.run(desktop, headset, |_: &mut H, e| toggle_key(e), request_exit)
}

/// The loop both runs share.
struct Loop<'a> {
    frame_loop: &'a mut FrameLoop,
    world: &'a mut World,
    schedule: &'a mut Schedule,
    options: &'a DesktopOptions,
    /// Render nothing while minimized (the flatscreen); else the headset keeps its pace.
    pause_when_minimized: bool,
}

impl Loop<'_> {
    fn run<H: Headset>(
        self,
        desktop: &mut Desktop,
        headset: &mut H,
        mut input: impl FnMut(&mut H, &WindowEvent) -> Option<Command>,
        mut request_exit: impl FnMut(&mut H) -> Result<bool, XrError>,
    ) -> Result<DesktopRun, XrError> {
        let gpu = self.frame_loop.gpu().clone();
        let targets = headset.eye_targets();
        let size = (targets.width, targets.height);
        let title = &self.options.title;
        let mut mirror = Mirror::open(desktop, &gpu, title, size, self.options.view)?;
        if !self.pause_when_minimized {
            mirror.set_minimized_wait(std::time::Duration::ZERO);
        }
        let mut mirror = Some(mirror);
        let mut run = DesktopRun {
            end: RunEnd::SessionEnded,
            rendered: 0,
            last: None,
        };
        // Set once the run should end: why, and whether frames go on until the headset exits.
        let mut ending: Option<RunEnd> = None;
        loop {
            let mut state = WindowState::Open;
            if let Some(m) = mirror.as_mut() {
                state = m.pump(desktop, &gpu, |e| input(headset, e))?;
            }
            if state == WindowState::Closed {
                mirror = None;
                if ending.is_none() {
                    ending = Some(RunEnd::Closed);
                    if !request_exit(headset)? {
                        run.end = RunEnd::Closed;
                        return Ok(run);
                    }
                }
            }
            if state == WindowState::Minimized && self.pause_when_minimized {
                continue;
            }
            let sink = mirror.as_mut().map(|m| m as &mut dyn crate::EyeSink);
            match self
                .frame_loop
                .step(self.world, self.schedule, headset, sink)?
            {
                Step::Rendered(stats) => {
                    run.rendered += 1;
                    run.last = Some(stats);
                }
                Step::Skipped(_) => {}
                Step::Exit => {
                    run.end = ending.unwrap_or(RunEnd::SessionEnded);
                    return Ok(run);
                }
            }
            let done = self.options.frames > 0 && run.rendered >= self.options.frames;
            if done && ending.is_none() {
                ending = Some(RunEnd::Frames);
                if !request_exit(headset)? {
                    run.end = RunEnd::Frames;
                    return Ok(run);
                }
            }
        }
    }
}
