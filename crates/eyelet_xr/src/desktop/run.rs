//! The desktop runs the App calls: flatscreen (the window is the headset) and mirror (a
//! headset renders, the window shows its eyes). Both are a plain loop of
//! [`Mirror::pump`] and [`Mirror::step`]; closing the window ends them with `Ok`.

use bevy_ecs::schedule::Schedule;
use bevy_ecs::world::World;

use super::blit::ViewMode;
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
    /// The headset's session ended (a runtime's exit; never the flatscreen).
    SessionEnded,
}

/// Runs `world` with `headset` as the view: a window opens showing its eyes, its keyboard
/// and mouse drive the head, until it is closed or `options.frames` frames were rendered.
/// While the window is minimized nothing is rendered.
///
/// `frame_loop` renders on the device the headset was made with, which must come from
/// [`Desktop::gpu_context`] (so the window's surface shares its instance).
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
/// let end = run_flatscreen(&mut desktop, &mut frames, &mut world, &mut schedule,
///                          &mut headset, &DesktopOptions::default())?;
/// # Ok::<(), eyelet_xr::XrError>(())
/// ```
pub fn run_flatscreen(
    desktop: &mut Desktop,
    frame_loop: &mut FrameLoop,
    world: &mut World,
    schedule: &mut Schedule,
    headset: &mut FlatscreenHeadset,
    options: &DesktopOptions,
) -> Result<RunEnd, XrError> {
    let gpu = frame_loop.gpu().clone();
    let settings = *headset.settings();
    let size = (settings.width, settings.height);
    let mut mirror = Mirror::open(desktop, &gpu, &options.title, size, options.view)?;
    tracing::info!(
        "flatscreen: {}x{} per eye; WASD walk, Q/E down/up, mouse look, left/right button \
         trigger/squeeze, Tab view",
        size.0,
        size.1
    );
    let mut rendered = 0;
    loop {
        match mirror.pump(desktop, &gpu, |e| headset.controls_mut().window_event(e))? {
            WindowState::Closed => return Ok(RunEnd::Closed),
            WindowState::Minimized => continue,
            WindowState::Open => {}
        }
        match mirror.step(frame_loop, world, schedule, headset)? {
            Step::Rendered(_) => rendered += 1,
            Step::Skipped(_) => {}
            Step::Exit => return Ok(RunEnd::SessionEnded),
        }
        if options.frames > 0 && rendered >= options.frames {
            return Ok(RunEnd::Frames);
        }
    }
}

/// Runs `world` with `headset` (the OpenXR one, or any other) while a window mirrors the eye
/// images of each rendered frame, blitted, never rendered again. Ends when the window is
/// closed, the headset's session ends, or `options.frames` frames were rendered. The
/// headset keeps its own pace while the window is minimized (the mirror presents nothing).
///
/// The headset's eye textures must allow sampling (`TEXTURE_BINDING`), and its device's
/// instance must be able to present to the window: on Vulkan any instance can, so OpenXR's
/// device works as it is.
pub fn run_mirror(
    desktop: &mut Desktop,
    frame_loop: &mut FrameLoop,
    world: &mut World,
    schedule: &mut Schedule,
    headset: &mut dyn Headset,
    options: &DesktopOptions,
) -> Result<RunEnd, XrError> {
    let gpu = frame_loop.gpu().clone();
    let targets = headset.eye_targets();
    let size = (targets.width, targets.height);
    let mut mirror = Mirror::open(desktop, &gpu, &options.title, size, options.view)?;
    tracing::info!("mirror of {}: Tab cycles left, right, both", headset.name());
    let mut rendered = 0;
    loop {
        if mirror.pump(desktop, &gpu, toggle_key)? == WindowState::Closed {
            return Ok(RunEnd::Closed);
        }
        match mirror.step(frame_loop, world, schedule, headset)? {
            Step::Rendered(_) => rendered += 1,
            Step::Skipped(_) => {}
            Step::Exit => return Ok(RunEnd::SessionEnded),
        }
        if options.frames > 0 && rendered >= options.frames {
            return Ok(RunEnd::Frames);
        }
    }
}
