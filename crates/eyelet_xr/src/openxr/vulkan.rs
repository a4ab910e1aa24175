//! The Vulkan instance and device that OpenXR creates (`XR_KHR_vulkan_enable2`), lifted into
//! wgpu through `wgpu::hal`, so that the renderer draws with the device the runtime composits
//! from. This file and the swapchain wrapping are the only places with `unsafe`.
//!
//! The steps (DESIGN.md, "Headsets"): wgpu-hal names the instance extensions it wants, OpenXR
//! creates the instance with them (API version 1.3), wgpu-hal wraps it
//! (`Instance::from_raw`) and exposes the physical device OpenXR picks; wgpu-hal names the
//! device extensions and features, OpenXR creates the device with them, wgpu-hal wraps it
//! (`device_from_raw`) and wgpu takes both (`from_hal`, `create_adapter_from_hal`,
//! `create_device_from_hal`).
//!
//! Ownership: wgpu never destroys the Vulkan objects (each is wrapped with a drop callback).
//! [`DeviceGuard`] destroys the device once the last of wgpu's device and the OpenXR session
//! (which holds a guard) is gone, and [`InstanceGuard`] the instance after the device, then
//! lets the `XrInstance` go: the runtime's command pools live on the device, so it must
//! outlive the session whatever order the application drops things in.

use std::ffi::{CStr, c_char};
use std::sync::Arc;

use ash::vk::{self, Handle};
use openxr as xr;
use wgpu::hal;
use wgpu::hal::api::Vulkan;

use super::instance::{VULKAN_VERSION, XrSystem};
use super::loader::xr_err;
use crate::XrError;

/// Destroys the Vulkan instance when dropped, then releases the `XrInstance` it came from.
pub struct InstanceGuard {
    instance: ash::Instance,
    _entry: ash::Entry,
    _xr: xr::Instance,
}

impl Drop for InstanceGuard {
    fn drop(&mut self) {
        tracing::debug!("vkDestroyInstance");
        // SAFETY: every object created from the instance is gone: the device (its guard holds
        // this one), and wgpu-hal's instance, whose drop callback held the other reference.
        unsafe { self.instance.destroy_instance(None) };
    }
}

/// Destroys the Vulkan device when the last holder (wgpu's device, the OpenXR session) lets
/// go of it.
pub struct DeviceGuard {
    device: ash::Device,
    _instance: Arc<InstanceGuard>,
}

impl Drop for DeviceGuard {
    fn drop(&mut self) {
        tracing::debug!("vkDestroyDevice");
        // SAFETY: wgpu's device (and with it every wgpu resource) and the OpenXR session
        // (whose swapchains and command pools live on this device) have both been dropped,
        // each holding a reference to this guard until then; waiting idle first ends any work
        // still in flight.
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device.destroy_device(None);
        }
    }
}

/// wgpu's instance, adapter, device and queue on the runtime's Vulkan device, and what the
/// session needs to bind to it.
pub struct XrVulkan {
    /// The wgpu instance around OpenXR's `VkInstance`.
    pub instance: wgpu::Instance,
    /// The physical device OpenXR chose.
    pub adapter: wgpu::Adapter,
    /// The logical device OpenXR created.
    pub device: wgpu::Device,
    /// Its queue (the one given to the session).
    pub queue: wgpu::Queue,
    /// The handles for `XrGraphicsBindingVulkanKHR`.
    pub binding: xr::vulkan::SessionCreateInfo,
    /// Keeps the Vulkan device alive for the session.
    pub device_guard: Arc<DeviceGuard>,
}

fn vk_err(what: &'static str) -> impl FnOnce(vk::Result) -> XrError {
    move |e| XrError::Vulkan(format!("{what}: {e}"))
}

/// The features the renderer uses where the adapter has them (as `GpuContext::headless`
/// asks for them): multiview, multisampled arrays, timestamps.
fn wanted_features(exposed: &hal::ExposedAdapter<Vulkan>) -> wgpu::Features {
    let have = exposed.features;
    let mut want = wgpu::Features::empty();
    if have.contains(wgpu::Features::MULTIVIEW)
        && exposed.capabilities.limits.max_multiview_view_count >= 2
    {
        want |= wgpu::Features::MULTIVIEW;
    }
    for f in [
        wgpu::Features::MULTISAMPLE_ARRAY,
        wgpu::Features::TIMESTAMP_QUERY,
    ] {
        if have.contains(f) {
            want |= f;
        }
    }
    want
}

/// `vkGetInstanceProcAddr` as OpenXR's bindings type it.
fn get_instance_proc_addr(entry: &ash::Entry) -> xr::sys::platform::VkGetInstanceProcAddr {
    let f: vk::PFN_vkGetInstanceProcAddr = entry.static_fn().get_instance_proc_addr;
    // SAFETY: both types are `unsafe extern "system" fn(instance handle, *const c_char)
    // -> optional function pointer`: a dispatchable handle is a pointer in both bindings and
    // `PFN_vkVoidFunction` is `Option<unsafe extern "system" fn()>` in both, so the ABI is
    // identical.
    unsafe {
        std::mem::transmute::<vk::PFN_vkGetInstanceProcAddr, xr::sys::platform::VkGetInstanceProcAddr>(
            f,
        )
    }
}

/// Creates the Vulkan instance and device through OpenXR and wraps them in wgpu.
pub fn create(xr: &XrSystem) -> Result<XrVulkan, XrError> {
    // SAFETY: loading libvulkan.so.1 runs the Khronos Vulkan loader's initialisers only; the
    // entry points it returns are used with the signatures of the Vulkan version ash targets.
    let entry = unsafe { ash::Entry::load() }
        .map_err(|e| XrError::Vulkan(format!("cannot load libvulkan.so.1: {e}")))?;
    let api_version = vk::make_api_version(0, VULKAN_VERSION.0, VULKAN_VERSION.1, 0);
    let flags = wgpu::InstanceFlags::empty().with_env();
    let extensions = hal::vulkan::Instance::desired_extensions(&entry, api_version, flags)
        .map_err(|e| XrError::Vulkan(format!("instance extensions: {e}")))?;
    let layers = validation_layers(&entry, flags);
    let ext_ptrs: Vec<*const c_char> = extensions.iter().map(|e| e.as_ptr()).collect();
    let layer_ptrs: Vec<*const c_char> = layers.iter().map(|l| l.as_ptr()).collect();
    let app_info = vk::ApplicationInfo::default()
        .application_name(c"eyelet")
        .engine_name(c"eyelet")
        .api_version(api_version);
    let create_info = vk::InstanceCreateInfo::default()
        .application_info(&app_info)
        .enabled_extension_names(&ext_ptrs)
        .enabled_layer_names(&layer_ptrs);
    let gipa = get_instance_proc_addr(&entry);

    // SAFETY: `create_info` and everything it points to (the application info, the extension
    // and layer names, all 'static C strings) outlive the call; the system id is the one this
    // instance returned; `gipa` is the loader's `vkGetInstanceProcAddr`.
    let raw_instance = unsafe {
        xr.instance
            .create_vulkan_instance(xr.system, gipa, std::ptr::from_ref(&create_info).cast())
    }
    .map_err(xr_err("xrCreateVulkanInstanceKHR"))?
    .map_err(|r| vk_err("vkCreateInstance (through OpenXR)")(vk::Result::from_raw(r)))?;
    // SAFETY: `raw_instance` is a live VkInstance just created from this entry's loader.
    let ash_instance = unsafe {
        ash::Instance::load(
            entry.static_fn(),
            vk::Instance::from_raw(raw_instance as u64),
        )
    };
    let instance_guard = Arc::new(InstanceGuard {
        instance: ash_instance.clone(),
        _entry: entry.clone(),
        _xr: xr.instance.clone(),
    });
    let for_hal = instance_guard.clone();

    // SAFETY: the instance was created from `entry` with `api_version`, exactly `extensions`
    // (a superset of `desired_extensions`, being them) and `flags`; it stays valid until the
    // drop callback runs, because the callback holds its guard.
    let hal_instance = unsafe {
        hal::vulkan::Instance::from_raw(
            entry.clone(),
            ash_instance.clone(),
            api_version,
            0,
            None,
            extensions,
            flags,
            wgpu::MemoryBudgetThresholds::default(),
            false,
            Some(Box::new(move || drop(for_hal))),
        )
    }
    .map_err(|e| XrError::Vulkan(format!("wgpu-hal instance: {e}")))?;

    // SAFETY: the VkInstance is the one `xrCreateVulkanInstanceKHR` returned for this system.
    let raw_physical = unsafe { xr.instance.vulkan_graphics_device(xr.system, raw_instance) }
        .map_err(xr_err("xrGetVulkanGraphicsDevice2KHR"))?;
    let physical = vk::PhysicalDevice::from_raw(raw_physical as u64);
    let exposed = hal_instance
        .expose_adapter(physical)
        .ok_or_else(|| XrError::Vulkan("wgpu cannot use the Vulkan device OpenXR chose".into()))?;
    tracing::info!("OpenXR's Vulkan device: {}", exposed.info.name);

    let features = wanted_features(&exposed);
    let limits = exposed.capabilities.limits.clone();
    let device_exts: Vec<&'static CStr> = exposed.adapter.required_device_extensions(features);
    let mut phd_features = exposed
        .adapter
        .physical_device_features(&device_exts, features);
    // SAFETY: `physical` is a valid physical device of this instance.
    let families = unsafe { ash_instance.get_physical_device_queue_family_properties(physical) };
    let family = families
        .iter()
        .position(|f| {
            f.queue_flags
                .contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE)
        })
        .ok_or_else(|| XrError::Vulkan("the device has no graphics queue".into()))?
        as u32;
    let priorities = [1.0f32];
    let queue_infos = [vk::DeviceQueueCreateInfo::default()
        .queue_family_index(family)
        .queue_priorities(&priorities)];
    let dev_ext_ptrs: Vec<*const c_char> = device_exts.iter().map(|e| e.as_ptr()).collect();
    let device_info = vk::DeviceCreateInfo::default()
        .queue_create_infos(&queue_infos)
        .enabled_extension_names(&dev_ext_ptrs);
    let device_info = phd_features.add_to_device_create(device_info);

    // SAFETY: `device_info` and its chain (queue infos, extension names, the feature structs
    // in `phd_features`) outlive the call; `physical` is the device OpenXR chose for this
    // system and instance; `gipa` is the loader's.
    let raw_device = unsafe {
        xr.instance.create_vulkan_device(
            xr.system,
            gipa,
            raw_physical,
            std::ptr::from_ref(&device_info).cast(),
        )
    }
    .map_err(xr_err("xrCreateVulkanDeviceKHR"))?
    .map_err(|r| vk_err("vkCreateDevice (through OpenXR)")(vk::Result::from_raw(r)))?;
    // SAFETY: `raw_device` is a live VkDevice just created on this instance.
    let ash_device = unsafe {
        ash::Device::load(
            ash_instance.fp_v1_0(),
            vk::Device::from_raw(raw_device as u64),
        )
    };
    let device_guard = Arc::new(DeviceGuard {
        device: ash_device.clone(),
        _instance: instance_guard,
    });
    let for_hal = device_guard.clone();

    // SAFETY: the device was created from this adapter's physical device with queue family
    // `family` (one queue, index 0), exactly `device_exts` (what `required_device_extensions`
    // returned) and the features `physical_device_features` chose; the drop callback holds
    // its guard, so it stays valid until wgpu-hal lets go of it.
    let open = unsafe {
        exposed.adapter.device_from_raw(
            ash_device,
            Some(Box::new(move || drop(for_hal))),
            &device_exts,
            features,
            &limits,
            &wgpu::MemoryHints::Performance,
            family,
            0,
        )
    }
    .map_err(|e| XrError::Vulkan(format!("wgpu-hal device: {e}")))?;

    // SAFETY: a valid Vulkan hal instance, handed over whole: wgpu owns the hal object, which
    // (through its drop callback) never destroys the VkInstance.
    let instance = unsafe { wgpu::Instance::from_hal::<Vulkan>(hal_instance) };
    // SAFETY: `exposed` came from the hal instance this wgpu instance now wraps.
    let adapter = unsafe { instance.create_adapter_from_hal(exposed) };
    let desc = wgpu::DeviceDescriptor {
        label: Some("eyelet (OpenXR)"),
        required_features: features,
        required_limits: limits,
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    };
    // SAFETY: `open` was created from this adapter's hal adapter with exactly `features`.
    let (device, queue) = unsafe { adapter.create_device_from_hal(open, &desc) }
        .map_err(|e| XrError::Vulkan(format!("wgpu device: {e}")))?;

    Ok(XrVulkan {
        instance,
        adapter,
        device,
        queue,
        binding: xr::vulkan::SessionCreateInfo {
            instance: raw_instance,
            physical_device: raw_physical,
            device: raw_device,
            queue_family_index: family,
            queue_index: 0,
        },
        device_guard,
    })
}

/// The Khronos validation layer where `WGPU_VALIDATION` asks for validation and the layer is
/// installed (Debian's `vulkan-validationlayers`); else none.
fn validation_layers(entry: &ash::Entry, flags: wgpu::InstanceFlags) -> Vec<&'static CStr> {
    const LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";
    if !flags.contains(wgpu::InstanceFlags::VALIDATION) {
        return Vec::new();
    }
    // SAFETY: a plain query of the loader; no handles are involved.
    let available = unsafe { entry.enumerate_instance_layer_properties() }.unwrap_or_default();
    if available
        .iter()
        .any(|l| l.layer_name_as_c_str() == Ok(LAYER))
    {
        tracing::info!("Vulkan validation layer enabled");
        vec![LAYER]
    } else {
        tracing::debug!("WGPU_VALIDATION set but {LAYER:?} is not installed");
        Vec::new()
    }
}
