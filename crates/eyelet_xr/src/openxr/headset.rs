//! [`OpenXrHeadset`]: a session on the runtime's HMD with its swapchains, reference spaces and
//! actions, and the order it is all torn down in.

use std::sync::Arc;

use eyelet_render::{EyeTargets, GpuContext};
use eyelet_scene::HiddenArea;
use openxr as xr;

use super::actions::Actions;
use super::instance::XrSystem;
use super::loader::xr_err;
use super::swapchain::{self, Kind, XrSwapchain};
use super::vulkan::{self, DeviceGuard};
use crate::{SessionMachine, SessionState, XrError};

/// How the OpenXR headset is set up.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenXrSettings {
    /// The application name the runtime is told.
    pub app_name: String,
    /// Pixels per eye; `None`: the runtime's recommended size (clamped to its maximum).
    pub eye_size: Option<(u32, u32)>,
    /// Near plane, metres (the far plane is at infinity).
    pub near: f64,
    /// Submit a depth swapchain with each projection layer where the runtime has
    /// `XR_KHR_composition_layer_depth`. The renderer keeps its own depth attachment, so the
    /// submitted image is cleared to 0 (reversed-Z: everything at infinity) each frame until
    /// the renderer can draw into a depth target it is given; off by default, because a
    /// compositor that reprojects with it would take every pixel as infinitely far.
    pub submit_depth: bool,
    /// Create the controller actions (both hands).
    pub actions: bool,
}

impl Default for OpenXrSettings {
    fn default() -> Self {
        Self {
            app_name: "eyelet".into(),
            eye_size: None,
            near: 0.05,
            submit_depth: false,
            actions: true,
        }
    }
}

/// What the headset remembers between `begin_frame` and `end_frame`.
pub(super) enum InFrame {
    /// Render: end with a projection layer of these views.
    Render {
        time: xr::Time,
        views: [xr::View; 2],
    },
    /// The runtime said not to render: end with no layers.
    Skip(xr::Time),
}

/// A head-mounted display through an OpenXR runtime: the runtime's Vulkan device lifted into
/// wgpu (the renderer draws with it, see [`gpu`](Self::gpu)), a session on the stereo view
/// configuration, one 2-layer sRGB colour swapchain (plus depth, see
/// [`OpenXrSettings::submit_depth`]), the world in the STAGE reference space (LOCAL, lowered
/// to the default eye height, where the runtime has no STAGE), both hands' actions and the
/// visibility mask.
///
/// ```no_run
/// use eyelet_xr::openxr::{OpenXrHeadset, OpenXrSettings};
/// use eyelet_xr::{FrameLoop, Headset};
/// let mut headset = OpenXrHeadset::new(&OpenXrSettings::default())?;
/// let gpu = headset.gpu().clone();
/// let frame_loop = FrameLoop::new(&gpu, eyelet_render::RendererSettings::default());
/// # Ok::<(), eyelet_xr::XrError>(())
/// ```
///
/// Fields are dropped in declaration order after [`Drop`] waited for the GPU: the wgpu
/// textures, the swapchains, actions and spaces, the session, then wgpu's handles and the
/// Vulkan device and instance (when wgpu lets go of them too), and last the `XrInstance`.
pub struct OpenXrHeadset {
    pub(super) color: XrSwapchain,
    pub(super) depth: Option<XrSwapchain>,
    pub(super) actions: Option<Actions>,
    pub(super) view_space: xr::Space,
    pub(super) world_space: xr::Space,
    pub(super) frame_stream: xr::FrameStream<xr::Vulkan>,
    pub(super) frame_waiter: xr::FrameWaiter,
    pub(super) session: xr::Session<xr::Vulkan>,
    pub(super) gpu: GpuContext,
    _device: Arc<DeviceGuard>,
    pub(super) system: XrSystem,
    pub(super) machine: SessionMachine,
    pub(super) events: xr::EventDataBuffer,
    pub(super) world_space_type: xr::ReferenceSpaceType,
    pub(super) near: f64,
    pub(super) frame: Option<InFrame>,
    pub(super) next_frame: u64,
    pub(super) first_time: Option<i64>,
    pub(super) last_display_time: f64,
    pub(super) hidden_area: Option<HiddenArea>,
    pub(super) states: Vec<SessionState>,
    pub(super) exited: bool,
    pub(super) exit_deadline: Option<std::time::Instant>,
    pub(super) recentred: u32,
    pub(super) input: crate::Input,
}

impl OpenXrHeadset {
    /// Opens the runtime: instance, system, the Vulkan device in wgpu, the session, the
    /// swapchains, spaces, actions and visibility mask. Fails with
    /// [`XrError::NoOpenXrLoader`] or [`XrError::NoOpenXrRuntime`] (one clear line each) when
    /// the machine has no OpenXR, and with a typed error for anything the runtime refuses.
    pub fn new(settings: &OpenXrSettings) -> Result<Self, XrError> {
        if !settings.near.is_finite() || settings.near <= 0.0 {
            return Err(XrError::InvalidConfig("near must be finite and > 0".into()));
        }
        let system = XrSystem::new(&settings.app_name)?;
        let vk = vulkan::create(&system)?;
        let gpu = GpuContext::from_parts(vk.instance, vk.adapter, vk.device, vk.queue);
        // SAFETY: the binding names the VkInstance, physical device and VkDevice that
        // XR_KHR_vulkan_enable2 created for this system, and the queue family and index the
        // device was created with and wgpu submits on; they outlive the session (the device
        // guard is held in `_device`, dropped after `session`).
        let (session, frame_waiter, frame_stream) = unsafe {
            system
                .instance
                .create_session::<xr::Vulkan>(system.system, &vk.binding)
        }
        .map_err(xr_err("xrCreateSession"))?;

        let (width, height) = eye_size(settings.eye_size, system.recommended, system.max)?;
        let formats = session
            .enumerate_swapchain_formats()
            .map_err(xr_err("xrEnumerateSwapchainFormats"))?;
        let color_format = swapchain::pick_color_format(&formats)?;
        let color = XrSwapchain::new(
            &session,
            &gpu.device,
            Kind::Color,
            color_format,
            width,
            height,
        )?;
        if color.any_targets().is_none() {
            return Err(XrError::OpenXrUnsupported(
                "the colour swapchain has no images".into(),
            ));
        }
        let depth = match swapchain::depth_format(&formats) {
            Some(f) if settings.submit_depth && system.depth_layer => Some(XrSwapchain::new(
                &session,
                &gpu.device,
                Kind::Depth,
                f,
                width,
                height,
            )?),
            _ => None,
        };
        let (world_space, world_space_type) = world_space(&session)?;
        let view_space = session
            .create_reference_space(xr::ReferenceSpaceType::VIEW, xr::Posef::IDENTITY)
            .map_err(xr_err("xrCreateReferenceSpace"))?;
        let actions = if settings.actions {
            Some(Actions::new(&system.instance, &session)?)
        } else {
            None
        };
        let hidden_area = if system.visibility_mask {
            Some(super::visibility::read(&session)?)
        } else {
            None
        };
        tracing::info!(
            "OpenXR session: {width}x{height} per eye, {:?}, world space {world_space_type:?}, \
             depth layer {}",
            color_format.1,
            depth.is_some()
        );
        Ok(Self {
            color,
            depth,
            actions,
            view_space,
            world_space,
            frame_stream,
            frame_waiter,
            session,
            gpu,
            _device: vk.device_guard,
            system,
            machine: SessionMachine::new(),
            events: xr::EventDataBuffer::new(),
            world_space_type,
            near: settings.near,
            frame: None,
            next_frame: 0,
            first_time: None,
            last_display_time: 0.0,
            hidden_area,
            states: Vec::new(),
            exited: false,
            exit_deadline: None,
            recentred: 0,
            input: crate::Input::default(),
        })
    }

    /// The wgpu device the runtime composits from: build the renderer (the frame loop) on
    /// it. Cheap to clone.
    #[must_use]
    pub fn gpu(&self) -> &GpuContext {
        &self.gpu
    }

    /// Pixels per eye of the swapchain images.
    #[must_use]
    pub fn eye_size(&self) -> (u32, u32) {
        let t = self.eye_targets_any();
        (t.width, t.height)
    }

    /// Every session state the runtime reported, in order.
    #[must_use]
    pub fn states(&self) -> &[SessionState] {
        &self.states
    }

    /// The reference space the world is in (`STAGE`, or `LOCAL` where it is missing).
    #[must_use]
    pub fn world_space_type(&self) -> xr::ReferenceSpaceType {
        self.world_space_type
    }

    /// Whether a depth swapchain is submitted with each projection layer.
    #[must_use]
    pub fn submits_depth(&self) -> bool {
        self.depth.is_some()
    }

    /// How many times the runtime announced that the world's reference space moves
    /// (`XrEventDataReferenceSpaceChangePending`: the user recentred, or the play area
    /// changed).
    #[must_use]
    pub fn recentre_count(&self) -> u32 {
        self.recentred
    }

    /// The acquired colour image (between a rendered `begin_frame` and `end_frame`), for
    /// reading it back inside the acquired span.
    #[must_use]
    pub fn color_texture(&self) -> Option<&wgpu::Texture> {
        self.color.texture()
    }

    /// The app wants to quit: `xrRequestExitSession` while the session runs (the runtime
    /// then goes through STOPPING, IDLE and EXITING, and `begin_frame` returns
    /// [`FrameBegin::Exit`](crate::FrameBegin::Exit) at EXITING); not running, the next
    /// `begin_frame` exits at once.
    pub fn request_exit(&mut self) -> Result<(), XrError> {
        if self.machine.is_running() {
            self.session
                .request_exit()
                .map_err(xr_err("xrRequestExitSession"))?;
        }
        if self.machine.request_exit() == crate::SessionAction::Exit {
            self.exited = true;
        }
        Ok(())
    }

    pub(super) fn eye_targets_any(&self) -> &EyeTargets {
        self.color
            .targets()
            .or_else(|| self.color.any_targets())
            .expect("checked at creation: the colour swapchain has images")
    }
}

impl Drop for OpenXrHeadset {
    fn drop(&mut self) {
        // The GPU may still read or write the swapchain images: wait, then drop the wgpu
        // textures before the swapchains that own their images (the fields that follow).
        if let Err(e) = self.gpu.wait_idle() {
            tracing::warn!("OpenXR teardown: waiting for the GPU failed: {e}");
        }
        self.color.drop_textures();
        if let Some(d) = &mut self.depth {
            d.drop_textures();
        }
        tracing::debug!("OpenXR session torn down after {} frames", self.next_frame);
    }
}

/// The swapchain size: the requested size (at most the runtime's maximum) or the
/// recommended one.
fn eye_size(
    want: Option<(u32, u32)>,
    recommended: (u32, u32),
    max: (u32, u32),
) -> Result<(u32, u32), XrError> {
    let (w, h) = want.unwrap_or(recommended);
    if w == 0 || h == 0 || w > max.0 || h > max.1 {
        return Err(XrError::InvalidConfig(format!(
            "eye size {w}x{h} is outside 1x1..={}x{} (the runtime's maximum)",
            max.0, max.1
        )));
    }
    Ok((w, h))
}

/// The world's reference space: `STAGE` (floor at y = 0) where the runtime has it, else
/// `LOCAL` lowered by the default eye height, so that a scene built for a standing user
/// (floor at 0, eyes at about 1.6 m) looks the same.
fn world_space(
    session: &xr::Session<xr::Vulkan>,
) -> Result<(xr::Space, xr::ReferenceSpaceType), XrError> {
    let spaces = session
        .enumerate_reference_spaces()
        .map_err(xr_err("xrEnumerateReferenceSpaces"))?;
    let (ty, pose) = if spaces.contains(&xr::ReferenceSpaceType::STAGE) {
        (xr::ReferenceSpaceType::STAGE, xr::Posef::IDENTITY)
    } else {
        tracing::info!("OpenXR: no STAGE space, using LOCAL with the floor 1.6 m below");
        let mut pose = xr::Posef::IDENTITY;
        pose.position.y = -(crate::DEFAULT_EYE_HEIGHT as f32);
        (xr::ReferenceSpaceType::LOCAL, pose)
    };
    let space = session
        .create_reference_space(ty, pose)
        .map_err(xr_err("xrCreateReferenceSpace"))?;
    Ok((space, ty))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eye_size_defaults_to_recommended_and_refuses_out_of_range() {
        assert_eq!(
            eye_size(None, (320, 240), (1920, 1080)).unwrap(),
            (320, 240)
        );
        assert_eq!(
            eye_size(Some((640, 480)), (320, 240), (1920, 1080)).unwrap(),
            (640, 480)
        );
        assert!(eye_size(Some((4000, 480)), (320, 240), (1920, 1080)).is_err());
        assert!(eye_size(Some((0, 480)), (320, 240), (1920, 1080)).is_err());
    }
}
