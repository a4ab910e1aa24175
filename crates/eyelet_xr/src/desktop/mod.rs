//! The desktop window (winit): as a *mirror* it shows the eye images a headset was given,
//! blitted after each rendered frame, never rendered again; as *flatscreen* it is the
//! headset, its eyes driven by keyboard and mouse.
//!
//! One module per concern: [`events`](Desktop) pumps the window system's event loop from
//! the frame loop; `window` owns the surface (resize, minimize, close); `blit` draws one eye
//! or both, letterboxed, keeping the eye image's sRGB values; `mirror` is the sink that
//! blits each rendered frame.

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
