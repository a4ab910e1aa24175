//! The OpenXR instance and what the runtime offers: `XR_KHR_vulkan_enable2` (required),
//! `XR_KHR_visibility_mask` and `XR_KHR_composition_layer_depth` (used where offered), the
//! head-mounted system, its stereo view configuration with the per-eye recommended sizes,
//! an opaque blend mode, and the Vulkan version range the runtime accepts.

use openxr as xr;

use super::loader::{self, means_no_runtime, xr_err};
use crate::XrError;

/// The view configuration the engine renders: two eyes.
pub const VIEW_TYPE: xr::ViewConfigurationType = xr::ViewConfigurationType::PRIMARY_STEREO;

/// The Vulkan version the instance is created with. wgpu-hal needs timeline semaphores
/// (core in 1.2); with 1.1 it aborts at the first submit.
pub const VULKAN_VERSION: (u32, u32) = (1, 3);

/// Width and height in pixels.
pub type Size = (u32, u32);

/// An OpenXR instance with its HMD system, and what the engine read from it.
pub struct XrSystem {
    /// The instance (reference-counted: sessions and spaces hold it too).
    pub instance: xr::Instance,
    /// The head-mounted display.
    pub system: xr::SystemId,
    /// `"<runtime> <version>: <system name>"`, for logs.
    pub name: String,
    /// The runtime's recommended colour size per eye (both eyes get the larger of the two).
    pub recommended: (u32, u32),
    /// The largest image the runtime accepts per eye.
    pub max: (u32, u32),
    /// The blend mode frames are submitted with (`OPAQUE` where offered).
    pub blend_mode: xr::EnvironmentBlendMode,
    /// Whether `XR_KHR_visibility_mask` is enabled.
    pub visibility_mask: bool,
    /// Whether `XR_KHR_composition_layer_depth` is enabled.
    pub depth_layer: bool,
}

impl XrSystem {
    /// Loads the loader, creates the instance and checks the system. Errors: no loader, no
    /// runtime, no `XR_KHR_vulkan_enable2`, no HMD, no stereo view configuration, or a
    /// runtime that does not accept Vulkan 1.3.
    pub fn new(app_name: &str) -> Result<Self, XrError> {
        let entry = loader::load_entry()?;
        let available = loader::runtime_extensions(&entry)?;
        if !available.khr_vulkan_enable2 {
            return Err(XrError::OpenXrUnsupported(
                "the runtime has no XR_KHR_vulkan_enable2".into(),
            ));
        }
        let mut enabled = xr::ExtensionSet::default();
        enabled.khr_vulkan_enable2 = true;
        enabled.khr_visibility_mask = available.khr_visibility_mask;
        enabled.khr_composition_layer_depth = available.khr_composition_layer_depth;
        let name: String = app_name.chars().take(100).collect();
        let instance = entry
            .create_instance(
                &xr::ApplicationInfo {
                    application_name: &name,
                    application_version: 0,
                    engine_name: "eyelet",
                    engine_version: 0,
                    api_version: xr::Version::new(1, 0, 0),
                },
                &enabled,
                &[],
                &(),
            )
            .map_err(|result| {
                if means_no_runtime(result) {
                    XrError::NoOpenXrRuntime
                } else {
                    XrError::OpenXr {
                        call: "xrCreateInstance",
                        result,
                    }
                }
            })?;
        let props = instance
            .properties()
            .map_err(xr_err("xrGetInstanceProperties"))?;
        let system = instance
            .system(xr::FormFactor::HEAD_MOUNTED_DISPLAY)
            .map_err(|result| match result {
                xr::sys::Result::ERROR_FORM_FACTOR_UNAVAILABLE => XrError::OpenXrUnsupported(
                    "no head-mounted display is connected (XR_ERROR_FORM_FACTOR_UNAVAILABLE)"
                        .into(),
                ),
                result => XrError::OpenXr {
                    call: "xrGetSystem",
                    result,
                },
            })?;
        let sys_props = instance
            .system_properties(system)
            .map_err(xr_err("xrGetSystemProperties"))?;
        let configs = instance
            .enumerate_view_configurations(system)
            .map_err(xr_err("xrEnumerateViewConfigurations"))?;
        if !configs.contains(&VIEW_TYPE) {
            return Err(XrError::OpenXrUnsupported(format!(
                "the system has no PRIMARY_STEREO view configuration (it offers {configs:?})"
            )));
        }
        let views = instance
            .enumerate_view_configuration_views(system, VIEW_TYPE)
            .map_err(xr_err("xrEnumerateViewConfigurationViews"))?;
        let (recommended, max) = eye_sizes(&views)?;
        let blend_modes = instance
            .enumerate_environment_blend_modes(system, VIEW_TYPE)
            .map_err(xr_err("xrEnumerateEnvironmentBlendModes"))?;
        let blend_mode = pick_blend_mode(&blend_modes)?;
        check_vulkan_version(&instance, system)?;
        let name = format!(
            "{} {}: {}",
            props.runtime_name, props.runtime_version, sys_props.system_name
        );
        tracing::info!(
            "OpenXR: {name}, {}x{} per eye (max {}x{}), visibility mask {}, depth layer {}",
            recommended.0,
            recommended.1,
            max.0,
            max.1,
            enabled.khr_visibility_mask,
            enabled.khr_composition_layer_depth,
        );
        Ok(Self {
            instance,
            system,
            name,
            recommended,
            max,
            blend_mode,
            visibility_mask: enabled.khr_visibility_mask,
            depth_layer: enabled.khr_composition_layer_depth,
        })
    }
}

/// The recommended and the largest per-eye size of a stereo configuration: both eyes share
/// one 2-layer swapchain, so each is the larger of the two eyes'.
fn eye_sizes(views: &[xr::ViewConfigurationView]) -> Result<(Size, Size), XrError> {
    if views.len() != 2 {
        return Err(XrError::OpenXrUnsupported(format!(
            "PRIMARY_STEREO has {} views, not 2",
            views.len()
        )));
    }
    let rec = (
        views[0]
            .recommended_image_rect_width
            .max(views[1].recommended_image_rect_width),
        views[0]
            .recommended_image_rect_height
            .max(views[1].recommended_image_rect_height),
    );
    let max = (
        views[0]
            .max_image_rect_width
            .min(views[1].max_image_rect_width),
        views[0]
            .max_image_rect_height
            .min(views[1].max_image_rect_height),
    );
    if rec.0 == 0 || rec.1 == 0 {
        return Err(XrError::OpenXrUnsupported(format!(
            "the runtime recommends an empty eye image ({}x{})",
            rec.0, rec.1
        )));
    }
    Ok((rec, max))
}

/// `OPAQUE` where offered (the engine draws an opaque scene), else the runtime's first.
fn pick_blend_mode(
    modes: &[xr::EnvironmentBlendMode],
) -> Result<xr::EnvironmentBlendMode, XrError> {
    if modes.contains(&xr::EnvironmentBlendMode::OPAQUE) {
        return Ok(xr::EnvironmentBlendMode::OPAQUE);
    }
    modes.first().copied().ok_or_else(|| {
        XrError::OpenXrUnsupported("the system offers no environment blend mode".into())
    })
}

/// Checks that the runtime accepts the Vulkan version the instance is created with
/// (`xrGetVulkanGraphicsRequirements2KHR`, which the spec requires before the session).
fn check_vulkan_version(instance: &xr::Instance, system: xr::SystemId) -> Result<(), XrError> {
    let reqs = instance
        .graphics_requirements::<xr::Vulkan>(system)
        .map_err(xr_err("xrGetVulkanGraphicsRequirements2KHR"))?;
    let want = xr::Version::new(VULKAN_VERSION.0 as u16, VULKAN_VERSION.1 as u16, 0);
    if !version_in_range(
        want,
        reqs.min_api_version_supported,
        reqs.max_api_version_supported,
    ) {
        return Err(XrError::OpenXrUnsupported(format!(
            "the runtime accepts Vulkan {} to {}, the engine needs {want}",
            reqs.min_api_version_supported, reqs.max_api_version_supported
        )));
    }
    Ok(())
}

/// The spec's rule for `XrGraphicsRequirementsVulkan2KHR`: at least the minimum, and a major
/// version no newer than the maximum's (minor versions past the maximum are allowed).
#[must_use]
pub fn version_in_range(want: xr::Version, min: xr::Version, max: xr::Version) -> bool {
    let key = |v: xr::Version| (v.major(), v.minor(), v.patch());
    key(want) >= key(min) && want.major() <= max.major()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vulkan_version_range_follows_the_spec() {
        let v = |a, b| xr::Version::new(a, b, 0);
        assert!(version_in_range(v(1, 3), v(1, 0), v(1, 1)));
        assert!(version_in_range(v(1, 3), v(1, 3), v(1, 3)));
        assert!(!version_in_range(v(1, 3), v(1, 4), v(1, 4)));
        assert!(!version_in_range(v(1, 3), v(0, 9), v(0, 9)));
    }

    #[test]
    fn opaque_is_preferred_and_an_empty_list_refused() {
        use xr::EnvironmentBlendMode as B;
        assert_eq!(
            pick_blend_mode(&[B::ADDITIVE, B::OPAQUE]).unwrap(),
            B::OPAQUE
        );
        assert_eq!(pick_blend_mode(&[B::ADDITIVE]).unwrap(), B::ADDITIVE);
        assert!(pick_blend_mode(&[]).is_err());
    }

    #[test]
    fn both_eyes_share_the_larger_recommended_size() {
        let view = |w, h| xr::ViewConfigurationView {
            recommended_image_rect_width: w,
            max_image_rect_width: 4096,
            recommended_image_rect_height: h,
            max_image_rect_height: 4096,
            recommended_swapchain_sample_count: 1,
            max_swapchain_sample_count: 1,
        };
        let (rec, max) = eye_sizes(&[view(320, 240), view(330, 230)]).unwrap();
        assert_eq!(rec, (330, 240));
        assert_eq!(max, (4096, 4096));
        assert!(eye_sizes(&[view(320, 240)]).is_err());
        assert!(eye_sizes(&[view(0, 240), view(0, 240)]).is_err());
    }
}
