//! [`OpenXrHeadset`]: a session on the runtime's HMD with its swapchains, reference spaces and
//! actions, and the order it is all torn down in.

use std::sync::Arc;

use eyelet_render::{EyeTargets, GpuContext};
use eyelet_scene::HiddenArea;
use openxr as xr;

use glam::{DQuat, DVec3};

use super::actions::Actions;
use super::convert;
use super::instance::XrSystem;
use super::loader::xr_err;
use super::swapchain::{self, Kind, XrSwapchain};
use super::vulkan::{self, DeviceGuard};
use crate::{Pose, SessionMachine, SessionState, XrError};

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
    /// `XR_KHR_composition_layer_depth`: the renderer keeps the frame's reversed-Z depth in
    /// it (one sample per pixel; with MSAA the image stays cleared, at infinity), so the
    /// compositor can reproject with it.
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
            submit_depth: true,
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
    /// This frame's colour views with the acquired depth image (when depth is submitted):
    /// declared before the swapchains, since its views hold their images' textures.
    pub(super) frame_targets: Option<EyeTargets>,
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
    /// The world's origin in the reference space (`xrCreateReferenceSpace`'s
    /// `poseInReferenceSpace`).
    pub(super) world_offset: Pose,
    pub(super) recentre_pending: bool,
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
        let (world_space_type, world_offset) = world_space_type(&session)?;
        let world_space = reference_space(&session, world_space_type, &world_offset)?;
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
            world_offset,
            recentre_pending: false,
            near: settings.near,
            frame: None,
            frame_targets: None,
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

    /// How many times the world was recentred: by [`recentre`](Self::recentre), or by the
    /// runtime (`XrEventDataReferenceSpaceChangePending` for the world's space: the user
    /// recentred from the runtime's menu, or the play area changed).
    #[must_use]
    pub fn recentre_count(&self) -> u32 {
        self.recentred
    }

    /// Recentres the world on the user: from the next frame the world's origin is on the
    /// floor below the head as it was at the last located frame, and the world's −Z is where
    /// the head looked, turned level. (A recentring the runtime does itself, from its own
    /// menu, arrives as `XrEventDataReferenceSpaceChangePending` and is followed without
    /// this; see [`recentre_count`](Self::recentre_count).)
    pub fn recentre(&mut self) {
        self.recentre_pending = true;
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
        self.frame_targets
            .as_ref()
            .or_else(|| self.color.targets())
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
/// (floor at 0, eyes at about 1.6 m) looks the same; and the world's origin in it.
fn world_space_type(
    session: &xr::Session<xr::Vulkan>,
) -> Result<(xr::ReferenceSpaceType, Pose), XrError> {
    let spaces = session
        .enumerate_reference_spaces()
        .map_err(xr_err("xrEnumerateReferenceSpaces"))?;
    Ok(if spaces.contains(&xr::ReferenceSpaceType::STAGE) {
        (xr::ReferenceSpaceType::STAGE, Pose::IDENTITY)
    } else {
        tracing::info!("OpenXR: no STAGE space, using LOCAL with the floor 1.6 m below");
        let floor = DVec3::new(0.0, -crate::DEFAULT_EYE_HEIGHT, 0.0);
        (
            xr::ReferenceSpaceType::LOCAL,
            Pose::new(floor, DQuat::IDENTITY),
        )
    })
}

/// A reference space of `ty` whose origin sits at `offset` in it.
pub(super) fn reference_space(
    session: &xr::Session<xr::Vulkan>,
    ty: xr::ReferenceSpaceType,
    offset: &Pose,
) -> Result<xr::Space, XrError> {
    session
        .create_reference_space(ty, convert::to_posef(offset))
        .map_err(xr_err("xrCreateReferenceSpace"))
}

/// The world origin after recentring on `head` (a pose in the world of `offset`): on the
/// floor below the head, its −Z the head's forward direction turned level (yaw only, so the
/// floor stays level). A head looking straight up or down keeps the current heading.
#[must_use]
pub fn recentred_offset(offset: &Pose, head: &Pose) -> Pose {
    let forward = head.orientation * DVec3::NEG_Z;
    let level = DVec3::new(forward.x, 0.0, forward.z);
    let yaw = if level.length_squared() > 1e-8 {
        (-level.x).atan2(-level.z)
    } else {
        0.0
    };
    let local = Pose::new(
        DVec3::new(head.position.x, 0.0, head.position.z),
        DQuat::from_rotation_y(yaw),
    );
    Pose::new(
        offset.transform_point(local.position),
        (offset.orientation * local.orientation).normalize(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recentring_puts_the_origin_under_the_head_facing_its_level_forward() {
        let head = Pose::new(
            DVec3::new(0.7, 1.62, -0.4),
            DQuat::from_rotation_y(0.9) * DQuat::from_rotation_x(-0.3),
        );
        let offset = recentred_offset(&Pose::IDENTITY, &head);
        assert!(
            offset
                .position
                .abs_diff_eq(DVec3::new(0.7, 0.0, -0.4), 1e-12)
        );
        assert!(
            offset
                .orientation
                .abs_diff_eq(DQuat::from_rotation_y(0.9), 1e-12)
        );
        // The head in the new world: above its origin, looking down the new −Z (level).
        let world = |p: DVec3| offset.orientation.inverse() * (p - offset.position);
        let at = world(head.position);
        assert!(at.abs_diff_eq(DVec3::new(0.0, 1.62, 0.0), 1e-12), "{at}");
        let f = offset.orientation.inverse() * (head.orientation * DVec3::NEG_Z);
        assert!(f.x.abs() < 1e-12 && f.z < 0.0, "{f}");
        // Composes with a previous offset (LOCAL lowered to the floor, or a recentring).
        let lowered = Pose::new(DVec3::new(0.0, -1.6, 0.0), DQuat::IDENTITY);
        let again = recentred_offset(&lowered, &head);
        assert!(
            again
                .position
                .abs_diff_eq(DVec3::new(0.7, -1.6, -0.4), 1e-12)
        );
        // Looking straight down keeps the heading.
        let down = Pose::new(
            DVec3::ZERO,
            DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2),
        );
        assert!(
            recentred_offset(&Pose::IDENTITY, &down)
                .orientation
                .abs_diff_eq(DQuat::IDENTITY, 1e-9)
        );
    }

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
