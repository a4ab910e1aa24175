//! eyelet's headsets: the [`Headset`] trait the one [`FrameLoop`] drives, and its three
//! kinds: the OpenXR headset ([`openxr`]), the desktop window ([`desktop`]: a flatscreen view
//! or a mirror), and the [`MockHeadset`], a scripted head, hands and session with
//! deterministic timing whose eye images are read back to CPU images, driven by the
//! [`headless`] runner in tests and batch renders. Beside them: the one input model
//! ([`Input`], [`Haptics`]), the session state machine ([`SessionMachine`]), the
//! [`TrackingOrigin`], and [`record`]ing and replay.
//!
//! ```no_run
//! use bevy_ecs::prelude::*;
//! use eyelet_scene::*;
//! use eyelet_xr::{MockHeadset, MockRig, Path, Pose};
//!
//! let mut world = World::new();
//! init_scene(&mut world);
//! let mut schedule = Schedule::default();
//! add_scene_systems(&mut schedule);
//! let gpu = eyelet_render::GpuContext::headless()?;
//! let rig = MockRig::new(Path::turn_in_place(glam::DVec3::new(0.0, 1.6, 0.0), 1.0, 1.0));
//! let mut headset = MockHeadset::new(&gpu, rig, 128, 128)?;
//! eyelet_xr::headless::run(&gpu, &mut world, &mut schedule, &mut headset, 3, "out".as_ref())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::PathBuf;

mod clock;
mod controls;
pub mod desktop;
pub mod frame_loop;
pub mod headless;
mod input;
mod mock;
pub mod openxr;
mod origin;
pub mod record;
mod rig;
mod script;
mod session;

pub use clock::FrameClock;
pub use controls::{Control, ControlKey, sample_controls};
pub use eyelet_render::{EyeImage, EyeTargets, GpuContext};
pub use eyelet_scene::{HiddenArea, HiddenMesh};
pub use frame_loop::{EyeSink, FrameLoop, Step};
pub use input::{Hand, HandInput, HapticPulse, Haptics, Input};
pub use mock::MockHeadset;
pub use origin::TrackingOrigin;
pub use record::{Recorder, Recording};
pub use rig::{
    DEFAULT_EYE_HEIGHT, DEFAULT_IPD, FrameTime, FrameViews, LEFT_EYE_FOV, MockRig, RIGHT_EYE_FOV,
    mirrored,
};
pub use script::{Keyframe, Path, Pose};
pub use session::{SessionAction, SessionMachine, SessionState};

/// What [`Headset::begin_frame`] found. Returned by value once a frame: boxing the views
/// would cost an allocation per frame for nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum FrameBegin {
    /// Render this frame: draw into [`Headset::eye_targets`], then call
    /// [`Headset::end_frame`].
    Render(FrameViews),
    /// The runtime says not to render this frame (a session not yet visible, a dropped
    /// frame); still call [`Headset::end_frame`].
    Skip(FrameTime),
    /// The session is over: leave the frame loop (no `end_frame`).
    Exit,
}

/// A display the engine renders both eyes for: it predicts where the eyes will be when the
/// frame is shown, owns the 2-layer colour texture the renderer draws into, and takes the
/// image back when the frame is done. The OpenXR headset, the desktop flatscreen window and
/// the scripted mock all are one; [`FrameLoop`] drives any of them the same way.
///
/// A frame is `begin_frame`, then (on [`FrameBegin::Render`]) rendering into
/// `eye_targets`, then `end_frame`, which is also due after [`FrameBegin::Skip`].
pub trait Headset {
    /// Waits for the next frame and predicts its eye poses, fields of view, input and
    /// display time.
    fn begin_frame(&mut self) -> Result<FrameBegin, XrError>;

    /// The colour views the renderer draws this frame into: layer 0 left, layer 1 right.
    /// The headset owns them (a swapchain image, or a texture of its own).
    fn eye_targets(&self) -> &EyeTargets;

    /// Hands the rendered frame over: to the compositor, to a window, or (the mock) back to
    /// the CPU.
    fn end_frame(&mut self) -> Result<(), XrError>;

    /// A new hidden-area mesh: at the first frame and after the runtime changed it, else
    /// `None` (the last one still holds).
    fn hidden_area_update(&mut self) -> Option<HiddenArea> {
        None
    }

    /// Vibrates controllers (a no-op where there are none).
    fn haptics(&mut self, _pulses: &[HapticPulse]) -> Result<(), XrError> {
        Ok(())
    }

    /// A short name for logs ("mock", "openxr: Monado: Simulated HMD", "flatscreen").
    fn name(&self) -> String;
}

/// Why a headset or the headless runner failed.
#[derive(Debug, thiserror::Error)]
pub enum XrError {
    /// A scripted path's keyframes are unusable.
    #[error("invalid path: {0}")]
    InvalidPath(String),
    /// A headset setting is out of range.
    #[error("invalid headset configuration: {0}")]
    InvalidConfig(String),
    /// `begin_frame` and `end_frame` were not called in turn.
    #[error("frame order: {0}")]
    FrameOrder(&'static str),
    /// The world lacks the scene resources (`eyelet_scene::init_scene` was not called).
    #[error("the world has no scene resources: call eyelet_scene::init_scene on it first")]
    MissingScene,
    /// The renderer failed (no adapter, device lost, readback).
    #[error(transparent)]
    Render(#[from] eyelet_render::RenderError),
    /// An image could not be written.
    #[error("cannot write {path}: {source}")]
    Image {
        /// The file.
        path: PathBuf,
        /// Why.
        source: image::ImageError,
    },
    /// A file or directory could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A recording file was refused.
    #[error("recording {path}: {reason}")]
    Recording {
        /// The file.
        path: PathBuf,
        /// What was wrong with it.
        reason: String,
    },
    /// No window system to open a desktop window on (no `DISPLAY`, or its server refused).
    #[error("no display for a desktop window: {0}")]
    NoDisplay(String),
    /// A desktop window or its surface failed.
    #[error("desktop window: {0}")]
    Window(String),
    /// The statistics could not be serialized.
    #[error("cannot serialize frame statistics: {0}")]
    Json(#[from] serde_json::Error),
    /// Neither `libopenxr_loader.so` nor `libopenxr_loader.so.1` could be opened.
    #[error("no OpenXR loader: install libopenxr-loader1")]
    NoOpenXrLoader,
    /// The OpenXR loader found no runtime (no active runtime, or `XR_RUNTIME_JSON` names
    /// a manifest that cannot be read or loaded).
    #[error("no OpenXR runtime: set XR_RUNTIME_JSON or install one")]
    NoOpenXrRuntime,
    /// An OpenXR call failed with the runtime's result code.
    #[error("OpenXR {call} failed: {result}")]
    OpenXr {
        /// The function (`"xrCreateSession"`).
        call: &'static str,
        /// The runtime's answer.
        result: ::openxr::sys::Result,
    },
    /// The OpenXR runtime lacks something the engine needs (an extension, a stereo view
    /// configuration, an sRGB swapchain format, a Vulkan version in range).
    #[error("the OpenXR runtime cannot be used: {0}")]
    OpenXrUnsupported(String),
    /// Creating the Vulkan instance or device through OpenXR, or lifting it into wgpu, failed.
    #[error("Vulkan through OpenXR: {0}")]
    Vulkan(String),
}
