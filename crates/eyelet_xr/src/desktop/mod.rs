//! The desktop window (winit 0.30, X11): as a *mirror* it shows the eye images a headset was
//! given, blitted after each rendered frame, never rendered again; as *flatscreen* it is the
//! headset, its stereo eyes driven by keyboard and mouse.
//!
//! One module per concern: `events` ([`Desktop`]) owns winit's one event loop of the
//! process and is pumped from the frame loop, so the loop stays a plain loop; `window`
//! ([`DesktopWindow`]) owns the surface (made from the renderer's instance; resize;
//! minimized = zero size, nothing presented); `blit` ([`Blit`], `shaders/mirror.wgsl`) draws
//! one eye or both, letterboxed, keeping the eye image's 8-bit sRGB values on sRGB and
//! UNORM surfaces alike; `mirror` ([`Mirror`]) is the [`EyeSink`](crate::EyeSink) that
//! blits each rendered frame and handles the window's events; `controls`
//! ([`KeyboardMouse`]) turns keys and mouse into a head pose and the right hand's trigger
//! and squeeze; `flatscreen` ([`FlatscreenHeadset`]) is the [`Headset`](crate::Headset)
//! they drive; `run` has the two runs the App calls.
//!
//! Keys: W/A/S/D (or the arrows) walk, E or Space up, Q or Ctrl down, the mouse looks, the
//! left button is the right hand's trigger and the right button its squeeze, Tab or V
//! cycles the view (left eye, right eye, both). Closing the window ends the run with `Ok`.
//!
//! An App's `--mode desktop` (flatscreen), recording when asked:
//!
//! ```no_run
//! use eyelet_xr::desktop::*;
//! use eyelet_xr::{FrameLoop, Recorder};
//! # fn scene() -> (bevy_ecs::world::World, bevy_ecs::schedule::Schedule) { todo!() }
//! # let (mut world, mut schedule) = scene();
//! # let (eye_size, frames, record) = ((256, 256), 0, None::<std::path::PathBuf>);
//! // On the main thread, once per process (winit allows one event loop).
//! let mut desktop = Desktop::new()?; // XrError::NoDisplay without an X server
//! let gpu = desktop.gpu_context()?; // the window's surface shares this instance
//! let settings = FlatscreenSettings { width: eye_size.0, height: eye_size.1, ..Default::default() };
//! let mut headset = FlatscreenHeadset::new(&gpu, settings)?;
//! let mut frame_loop = FrameLoop::new(&gpu, Default::default());
//! if let Some(path) = &record {
//!     frame_loop.record(Recorder::create(path, eye_size)?);
//! }
//! let options = DesktopOptions { title: "eyelet".into(), view: ViewMode::Both, frames };
//! let run = run_flatscreen(&mut desktop, &mut frame_loop, &mut world, &mut schedule,
//!                          &mut headset, &options)?;
//! if let Some(recorder) = frame_loop.take_recorder() {
//!     recorder.finish()?;
//! }
//! println!("{:?} after {} frames", run.end, run.rendered);
//! # Ok::<(), eyelet_xr::XrError>(())
//! ```
//!
//! A mirror of another headset is [`run_mirror`]; for a loop of one's own, [`Mirror::open`],
//! then per frame [`Mirror::pump`] (events; [`WindowState::Closed`] ends it) and
//! [`Mirror::step`] (one [`FrameLoop::step`](crate::FrameLoop::step) with the mirror as its
//! sink).

mod blit;
mod controls;
mod events;
mod flatscreen;
mod mirror;
mod run;
mod window;

pub use blit::{Blit, Rect, ViewMode, letterbox};
pub use controls::{Command, ControlSettings, KeyboardMouse};
pub use events::Desktop;
pub use flatscreen::{FlatscreenHeadset, FlatscreenSettings, RIGHT_HAND_OFFSET};
pub use mirror::{Mirror, WindowState, toggle_key};
pub use run::{DesktopOptions, DesktopRun, RunEnd, run_flatscreen, run_mirror};
pub use window::DesktopWindow;
/// winit's window types, for opening windows with [`Desktop::open_window`].
pub use winit::{dpi, event, keyboard, window as winit_window};
