//! The OpenXR headset (OpenXR 1.0 with `XR_KHR_vulkan_enable2`): one module per stage.
//!
//! - [`loader`]: the loader library and the clear errors when it or a runtime is missing;
//! - [`instance`]: instance, HMD system, stereo views, recommended sizes, Vulkan range;
//! - [`vulkan`]: the runtime's Vulkan instance and device lifted into wgpu;
//! - [`swapchain`]: 2-layer colour (sRGB) and depth swapchains wrapped as wgpu textures;
//! - [`convert`]: `XrPosef` / `XrFovf` / `XrView` as the engine's poses and eye views.

pub mod convert;
pub mod instance;
pub mod loader;
pub mod swapchain;
pub mod vulkan;
