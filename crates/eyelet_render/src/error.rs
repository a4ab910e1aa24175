//! The renderer's typed errors: what could not be set up or drawn, and why.

/// Why the renderer could not set up or draw a frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter on the requested backends.
    #[error(
        "no GPU adapter found (backends {backends}): install a Vulkan driver \
         (`apt-get install mesa-vulkan-drivers` gives the lavapipe software adapter) \
         or run with WGPU_BACKEND=gl for llvmpipe through EGL"
    )]
    NoAdapter {
        /// The backends that were searched.
        backends: String,
    },
    /// The adapter refused the device request.
    #[error("the adapter refused the device: {0}")]
    RequestDevice(String),
    /// The eye targets cannot be drawn into.
    #[error("invalid eye targets: {0}")]
    InvalidTargets(String),
    /// The gathered frame cannot be drawn (its shape: the number of views).
    #[error("invalid frame: {0}")]
    InvalidFrame(String),
    /// A value of the gathered frame has no meaning: a NaN or infinite ambient or exposure,
    /// an eye pose that is not finite, an invalid field of view or near plane
    /// ([`GatheredFrame::validate`](eyelet_scene::GatheredFrame::validate)). Nothing is drawn.
    #[error("invalid frame: {0}")]
    Frame(#[from] eyelet_scene::FrameError),
    /// The device reported a validation, out-of-memory or lost-device error.
    #[error("GPU error: {0}")]
    Gpu(String),
    /// Reading an image back failed.
    #[error("readback failed: {0}")]
    Readback(String),
}
