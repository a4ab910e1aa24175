//! The OpenXR headset (OpenXR 1.0 with `XR_KHR_vulkan_enable2`), one module per stage:
//!
//! - [`loader`]: the loader library and the clear errors when it or a runtime is missing;
//! - [`instance`]: instance, HMD system, stereo views, recommended sizes, Vulkan range;
//! - [`vulkan`]: the runtime's Vulkan instance and device lifted into wgpu;
//! - [`swapchain`]: 2-layer colour (sRGB) and depth swapchains wrapped as wgpu textures;
//! - [`convert`]: `XrPosef` / `XrFovf` / `XrView` as the engine's poses and eye views;
//! - [`visibility`]: `XR_KHR_visibility_mask` as the engine's hidden area;
//! - [`actions`]: both hands' poses, trigger, squeeze, stick, buttons and haptics;
//! - `headset` and `frame`: [`OpenXrHeadset`], its session events and frames.
//!
//! `unsafe` in the engine lives only here (the loader, the Vulkan lift, the swapchain images
//! and one chained struct), each block with its safety argument.
//!
//! ```no_run
//! use eyelet_xr::openxr::{OpenXrHeadset, OpenXrSettings};
//! use eyelet_xr::XrError;
//! match OpenXrHeadset::new(&OpenXrSettings::default()) {
//!     Ok(headset) => println!("{}x{} per eye", headset.eye_size().0, headset.eye_size().1),
//!     // "no OpenXR loader: install libopenxr-loader1" or
//!     // "no OpenXR runtime: set XR_RUNTIME_JSON or install one"
//!     Err(e @ (XrError::NoOpenXrLoader | XrError::NoOpenXrRuntime)) => eprintln!("{e}"),
//!     Err(e) => eprintln!("OpenXR failed: {e}"),
//! }
//! ```

pub mod actions;
pub mod convert;
mod frame;
mod headset;
pub mod instance;
pub mod loader;
pub mod swapchain;
pub mod visibility;
pub mod vulkan;

pub use headset::{OpenXrHeadset, OpenXrSettings};
