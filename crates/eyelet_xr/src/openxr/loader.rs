//! Finding the OpenXR loader: `libopenxr_loader.so` (from `libopenxr-dev`) or, failing that,
//! `libopenxr_loader.so.1` (from `libopenxr-loader1`, what a user's machine has), opened at
//! run time so that the engine builds and runs without any OpenXR package installed.
//!
//! No loader is [`XrError::NoOpenXrLoader`]; a loader with no runtime behind it is
//! [`XrError::NoOpenXrRuntime`] (the loader answers the first call that needs the runtime,
//! listing its extensions, with `XR_ERROR_RUNTIME_UNAVAILABLE`, or `XR_ERROR_RUNTIME_FAILURE`
//! in loaders before 1.0.29, when no manifest can be found or loaded).

use std::path::Path;

use openxr as xr;

use crate::XrError;

/// The loader's file names, tried in this order.
pub const LOADER_NAMES: [&str; 2] = ["libopenxr_loader.so", "libopenxr_loader.so.1"];

/// Opens the first loader of [`LOADER_NAMES`] that the dynamic linker finds.
pub fn load_entry() -> Result<xr::Entry, XrError> {
    for name in LOADER_NAMES {
        // SAFETY: `load_from` dlopens the library and reads its `xrGetInstanceProcAddr`,
        // `xrCreateInstance` and `xrEnumerateInstanceExtensionProperties`; the names are the
        // Khronos loader's, whose exports have exactly the OpenXR signatures the crate
        // declares. Loading runs the library's initialisers, which for the loader only set
        // up its logging.
        match unsafe { xr::Entry::load_from(Path::new(name), &()) } {
            Ok(entry) => {
                tracing::debug!("OpenXR loader: {name}");
                return Ok(entry);
            }
            Err(e) => tracing::debug!("OpenXR loader {name}: {e}"),
        }
    }
    Err(XrError::NoOpenXrLoader)
}

/// Whether a result from the loader's first calls means that no runtime is installed.
#[must_use]
pub fn means_no_runtime(result: xr::sys::Result) -> bool {
    matches!(
        result,
        xr::sys::Result::ERROR_RUNTIME_UNAVAILABLE | xr::sys::Result::ERROR_RUNTIME_FAILURE
    )
}

/// The runtime's extensions, or [`XrError::NoOpenXrRuntime`] when the loader has none.
pub fn runtime_extensions(entry: &xr::Entry) -> Result<xr::ExtensionSet, XrError> {
    entry.enumerate_extensions().map_err(|result| {
        if means_no_runtime(result) {
            XrError::NoOpenXrRuntime
        } else {
            XrError::OpenXr {
                call: "xrEnumerateInstanceExtensionProperties",
                result,
            }
        }
    })
}

/// Shorthand: the error for a failed OpenXR call.
pub(crate) fn xr_err(call: &'static str) -> impl FnOnce(xr::sys::Result) -> XrError {
    move |result| XrError::OpenXr { call, result }
}
