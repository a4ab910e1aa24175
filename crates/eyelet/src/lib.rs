//! eyelet, a small, fast and exact engine for VR-style scenes: the umbrella crate. It
//! re-exports the engine's crates, holds the [`App`] an example is written against, and the
//! [`accuracy`] check behind `eyelet accuracy` and the [`bench`](mod@bench) suites behind
//! `eyelet bench`.
//!
//! - [`scene`]: components, assets, lights, culling and gather (no GPU);
//! - [`shading`]: the lighting model and projections;
//! - [`crate::reference`]: the f64 CPU reference renderer, the oracle;
//! - [`render`]: the wgpu renderer;
//! - [`xr`]: headsets (OpenXR, the desktop window, the mock), the input model, the frame
//!   loop, record and replay;
//! - [`gltf`]: glTF 2.0 files into assets and entities ([`view`] is `eyelet view`).

pub mod accuracy;
mod app;
pub mod bench;
pub mod demo;
mod runner;
pub mod view;

pub use app::{App, RunReport, install_log};
pub use eyelet_gltf as gltf;
pub use eyelet_reference as reference;
pub use eyelet_render as render;
pub use eyelet_scene as scene;
pub use eyelet_shading as shading;
pub use eyelet_xr as xr;
pub use runner::{Mode, RunArgs};

/// What an example needs in one import: the scene model, the app, the headset script and the
/// ECS and math types they are written with.
pub mod prelude {
    pub use crate::{App, Mode, RunArgs};
    pub use bevy_ecs::prelude::*;
    pub use eyelet_scene::*;
    pub use eyelet_xr::{
        Control, ControlKey, FrameClock, FrameTime, Hand, HandInput, HapticPulse, Haptics, Input,
        Keyframe, MockRig, Path, Pose, TrackingOrigin,
    };
    pub use glam::{DQuat, DVec3, Vec3, Vec4};
}

/// Why an [`App`] run or the accuracy check failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `--mode xr` found no headset: no OpenXR loader, no runtime, or no HMD (one line
    /// saying which).
    #[error("no OpenXR headset: {0}")]
    XrUnavailable(String),
    /// `--mode desktop` cannot open a window (no display).
    #[error("no desktop window: {0}")]
    DesktopUnavailable(String),
    /// The flags do not fit together.
    #[error("{0}")]
    Args(String),
    /// A mesh, material or texture was refused.
    #[error(transparent)]
    Asset(#[from] eyelet_scene::AssetError),
    /// A glTF file was refused.
    #[error(transparent)]
    Gltf(#[from] eyelet_gltf::GltfError),
    /// The headset or the headless runner failed.
    #[error(transparent)]
    Xr(#[from] eyelet_xr::XrError),
    /// The GPU renderer failed.
    #[error(transparent)]
    Render(#[from] eyelet_render::RenderError),
    /// The reference renderer refused the frame.
    #[error(transparent)]
    Reference(#[from] eyelet_reference::ReferenceError),
    /// The alpha-mask probe's reference images could not be rendered.
    #[error(transparent)]
    Mask(#[from] eyelet_testkit::mask::MaskError),
    /// The accuracy check compared no pixel of these scenes, so it cannot vouch for them.
    #[error(
        "no pixel of {} was compared at {size}x{size} pixels per eye (none covered, or \
         each next to a coverage edge), so an infinite PSNR would pass as a perfect match; use a larger \
         --size",
        quoted(scenes)
    )]
    NothingCompared {
        /// The scenes' names.
        scenes: Vec<String>,
        /// Pixels per eye side.
        size: u32,
    },
    /// The world lacks the scene resources (`eyelet_scene::init_scene` was not called).
    #[error("the world has no scene resources: call eyelet_scene::init_scene on it first")]
    MissingScene,
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or directory.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// An image could not be written.
    #[error("cannot write {path}: {source}")]
    Image {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: image::ImageError,
    },
}

/// `scene 'a'` or `scenes 'a', 'b'`: names for a message.
fn quoted(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    let noun = if names.len() == 1 { "scene" } else { "scenes" };
    format!("{noun} {}", quoted.join(", "))
}
