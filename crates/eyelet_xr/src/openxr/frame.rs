//! The session's events and its frames, as OpenXR 1.0 orders them:
//!
//! 1. poll events: state changes go through the [`SessionMachine`](crate::SessionMachine)
//!    (READY → `xrBeginSession`, STOPPING → `xrEndSession`, EXITING / LOSS_PENDING → leave;
//!    the others are waited through), the visibility mask is re-read on its change event,
//!    and a pending reference-space change (recentring) is counted and logged;
//! 2. `xrWaitFrame`, `xrBeginFrame`; with `shouldRender` false the frame is ended with no
//!    layers and nothing is drawn ([`FrameBegin::Skip`]);
//! 3. `xrLocateViews` at the predicted display time in the world space, the head and the
//!    controllers located at the same time;
//! 4. `xrAcquireSwapchainImage`, `xrWaitSwapchainImage`; the renderer draws;
//! 5. the image is put back in its attachment layout, `xrReleaseSwapchainImage`, and
//!    `xrEndFrame` with one projection layer (and its depth, where submitted).

use std::time::{Duration, Instant};

use eyelet_render::EyeTargets;
use eyelet_scene::{HiddenArea, StereoView};
use openxr as xr;

use super::convert;
use super::headset::{InFrame, OpenXrHeadset};
use super::instance::VIEW_TYPE;
use super::loader::xr_err;
use super::swapchain::reversed_z_depth_range;
use crate::{
    FrameBegin, FrameTime, FrameViews, HapticPulse, Headset, SessionAction, SessionState, XrError,
};

/// How long to wait for EXITING after the session went IDLE following an exit request,
/// before leaving anyway (the spec has the runtime send it; a runtime that does not must not
/// hang the app).
const EXITING_GRACE: Duration = Duration::from_secs(2);

/// How long to sleep between event polls while the session is not running.
const IDLE_POLL: Duration = Duration::from_millis(5);

/// An event copied out of the runtime's buffer.
enum Event {
    State(SessionState),
    MaskChanged,
    SpaceChangePending(xr::ReferenceSpaceType),
    InstanceLost,
    Lost(u32),
}

fn session_state(s: xr::SessionState) -> Option<SessionState> {
    use xr::SessionState as X;
    Some(match s {
        X::IDLE => SessionState::Idle,
        X::READY => SessionState::Ready,
        X::SYNCHRONIZED => SessionState::Synchronized,
        X::VISIBLE => SessionState::Visible,
        X::FOCUSED => SessionState::Focused,
        X::STOPPING => SessionState::Stopping,
        X::LOSS_PENDING => SessionState::LossPending,
        X::EXITING => SessionState::Exiting,
        _ => return None,
    })
}

impl OpenXrHeadset {
    /// Handles every queued event.
    fn poll_events(&mut self) -> Result<(), XrError> {
        loop {
            let event = {
                let Some(e) = self
                    .system
                    .instance
                    .poll_event(&mut self.events)
                    .map_err(xr_err("xrPollEvent"))?
                else {
                    return Ok(());
                };
                match e {
                    xr::Event::SessionStateChanged(s) => match session_state(s.state()) {
                        Some(state) => Event::State(state),
                        None => continue,
                    },
                    xr::Event::VisibilityMaskChangedKHR(m) => {
                        if !super::visibility::concerns_us(&m) {
                            continue;
                        }
                        Event::MaskChanged
                    }
                    xr::Event::ReferenceSpaceChangePending(c) => {
                        Event::SpaceChangePending(c.reference_space_type())
                    }
                    xr::Event::InstanceLossPending(_) => Event::InstanceLost,
                    xr::Event::EventsLost(l) => Event::Lost(l.lost_event_count()),
                    _ => continue,
                }
            };
            self.handle(event)?;
        }
    }

    fn handle(&mut self, event: Event) -> Result<(), XrError> {
        match event {
            Event::State(state) => {
                tracing::info!("OpenXR session state: {state:?}");
                self.states.push(state);
                match self.machine.on_state_changed(state) {
                    SessionAction::Begin => {
                        self.session
                            .begin(VIEW_TYPE)
                            .map_err(xr_err("xrBeginSession"))?;
                    }
                    SessionAction::End => {
                        self.session.end().map_err(xr_err("xrEndSession"))?;
                    }
                    // After an exit request the machine leaves at IDLE; the spec's runtime
                    // still sends EXITING: wait for it a little, so the session ends cleanly.
                    SessionAction::Exit if state == SessionState::Idle => {
                        self.exit_deadline = Some(Instant::now() + EXITING_GRACE);
                    }
                    SessionAction::Exit => self.exited = true,
                    SessionAction::None => {}
                }
            }
            Event::MaskChanged if self.system.visibility_mask => {
                tracing::info!("OpenXR: the visibility mask changed");
                self.hidden_area = Some(super::visibility::read(&self.session)?);
            }
            Event::MaskChanged => {}
            Event::SpaceChangePending(ty) if ty == self.world_space_type => {
                // The runtime moves the space's origin itself (at the event's change time):
                // poses located from then on are in the recentred space, so the world
                // follows the user's new centre without recreating anything.
                self.recentred += 1;
                tracing::info!("OpenXR: the {ty:?} space is being recentred");
            }
            Event::SpaceChangePending(_) => {}
            Event::InstanceLost => {
                tracing::warn!("OpenXR: the instance is about to be lost");
                self.exited = true;
            }
            Event::Lost(n) => tracing::warn!("OpenXR: {n} events were lost"),
        }
        Ok(())
    }

    /// Polls events until the session runs (or is over).
    fn wait_until_running(&mut self) -> Result<bool, XrError> {
        loop {
            self.poll_events()?;
            if self.exited || self.exit_deadline.is_some_and(|d| Instant::now() >= d) {
                self.exited = true;
                return Ok(false);
            }
            if self.machine.is_running() && self.exit_deadline.is_none() {
                return Ok(true);
            }
            std::thread::sleep(IDLE_POLL);
        }
    }

    fn frame_time(&mut self, time: xr::Time) -> FrameTime {
        let first = *self.first_time.get_or_insert(time.as_nanos());
        let display_time = (time.as_nanos() - first) as f64 * 1e-9;
        let delta = if self.next_frame == 0 {
            0.0
        } else {
            display_time - self.last_display_time
        };
        self.last_display_time = display_time;
        let t = FrameTime {
            frame: self.next_frame,
            display_time,
            delta,
        };
        self.next_frame += 1;
        t
    }

    /// Recreates the world space recentred on the last located head (between frames: the
    /// old space is in no pending layer).
    fn apply_recentre(&mut self) -> Result<(), XrError> {
        let offset = super::headset::recentred_offset(&self.world_offset, &self.input.head);
        self.world_space =
            super::headset::reference_space(&self.session, self.world_space_type, &offset)?;
        self.world_offset = offset;
        self.recentred += 1;
        tracing::info!(
            "OpenXR: world recentred on the head ({:?})",
            offset.position
        );
        Ok(())
    }

    /// Both eyes located at `time`; `None` when the runtime cannot track the head.
    fn locate(&self, time: xr::Time) -> Result<Option<([xr::View; 2], StereoView)>, XrError> {
        let (flags, views) = self
            .session
            .locate_views(VIEW_TYPE, time, &self.world_space)
            .map_err(xr_err("xrLocateViews"))?;
        let valid = xr::ViewStateFlags::POSITION_VALID | xr::ViewStateFlags::ORIENTATION_VALID;
        if !flags.contains(valid) || views.len() != 2 {
            return Ok(None);
        }
        let raw = [views[0], views[1]];
        let (Some(l), Some(r)) = (convert::eye_view(&raw[0]), convert::eye_view(&raw[1])) else {
            return Ok(None);
        };
        Ok(Some((
            raw,
            StereoView {
                eyes: [l, r],
                near: self.near,
            },
        )))
    }

    /// The head and both hands at `time`.
    fn read_input(&mut self, time: xr::Time) -> Result<(), XrError> {
        let head = self
            .view_space
            .locate(&self.world_space, time)
            .map_err(xr_err("xrLocateSpace"))?;
        if let Some(p) = convert::pose(&head.pose) {
            self.input.head = p;
        }
        if let Some(actions) = &self.actions {
            actions.read(&self.session, &self.world_space, time, &mut self.input)?;
        }
        Ok(())
    }

    /// Ends a rendered frame: layouts restored, images released, one projection layer.
    fn end_rendered(&mut self, time: xr::Time, views: [xr::View; 2]) -> Result<(), XrError> {
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("openxr release"),
            });
        self.frame_targets = None;
        self.color.restore_layout(&mut encoder);
        if let Some(d) = &self.depth {
            d.restore_layout(&mut encoder);
        }
        self.gpu.queue.submit([encoder.finish()]);
        self.color.release()?;
        if let Some(d) = &mut self.depth {
            d.release()?;
        }
        let rect = self.color.rect();
        let (min_depth, max_depth, near_z, far_z) = reversed_z_depth_range(self.near as f32);
        let depth_infos = self.depth.as_ref().map(|d| {
            [0u32, 1].map(|layer| xr::sys::CompositionLayerDepthInfoKHR {
                ty: xr::sys::CompositionLayerDepthInfoKHR::TYPE,
                next: std::ptr::null(),
                sub_image: xr::SwapchainSubImage::new()
                    .swapchain(d.handle())
                    .image_array_index(layer)
                    .image_rect(rect)
                    .into_raw(),
                min_depth,
                max_depth,
                near_z,
                far_z,
            })
        });
        let proj_views: [xr::CompositionLayerProjectionView<'_, xr::Vulkan>; 2] =
            std::array::from_fn(|i| {
                let v = xr::CompositionLayerProjectionView::new()
                    .pose(views[i].pose)
                    .fov(views[i].fov)
                    .sub_image(
                        xr::SwapchainSubImage::new()
                            .swapchain(self.color.handle())
                            .image_array_index(i as u32)
                            .image_rect(rect),
                    );
                match &depth_infos {
                    Some(infos) => {
                        let mut raw = v.into_raw();
                        raw.next = std::ptr::from_ref(&infos[i]).cast();
                        // SAFETY: the chained depth info lives in `depth_infos` until after
                        // `xrEndFrame` below, names a live swapchain of this session, and
                        // the rest of the struct is what the builder made.
                        unsafe { xr::CompositionLayerProjectionView::from_raw(raw) }
                    }
                    None => v,
                }
            });
        let layer = xr::CompositionLayerProjection::new()
            .space(&self.world_space)
            .views(&proj_views);
        self.frame_stream
            .end(time, self.system.blend_mode, &[&layer])
            .map_err(xr_err("xrEndFrame"))
    }
}

impl Headset for OpenXrHeadset {
    /// Polls events (beginning and ending the session as the runtime asks), then waits for
    /// the next frame. [`FrameBegin::Exit`] once the session is over.
    fn begin_frame(&mut self) -> Result<FrameBegin, XrError> {
        if self.frame.is_some() {
            return Err(XrError::FrameOrder(
                "begin_frame called twice without end_frame",
            ));
        }
        if self.exited || !self.wait_until_running()? {
            return Ok(FrameBegin::Exit);
        }
        if std::mem::take(&mut self.recentre_pending) {
            self.apply_recentre()?;
        }
        let state = self.frame_waiter.wait().map_err(xr_err("xrWaitFrame"))?;
        self.frame_stream.begin().map_err(xr_err("xrBeginFrame"))?;
        let t = state.predicted_display_time;
        let time = self.frame_time(t);
        let located = if state.should_render {
            self.locate(t)?
        } else {
            None
        };
        let Some((raw, view)) = located else {
            self.frame = Some(InFrame::Skip(t));
            return Ok(FrameBegin::Skip(time));
        };
        self.read_input(t)?;
        // From here the frame is begun: record it first, so an error still lets
        // `end_frame` close it.
        self.frame = Some(InFrame::Render {
            time: t,
            views: raw,
        });
        self.color.acquire()?;
        if let Some(d) = &mut self.depth {
            d.acquire()?;
        }
        self.frame_targets = match (
            self.color.targets(),
            self.depth.as_ref().and_then(|d| d.texture()),
        ) {
            (Some(colour), Some(depth)) => Some(colour.clone().with_depth(depth)?),
            _ => None,
        };
        Ok(FrameBegin::Render(FrameViews {
            time,
            view,
            input: self.input,
        }))
    }

    /// The acquired swapchain image's views during a rendered frame (outside one, the first
    /// image's: drawing into it then is not shown).
    fn eye_targets(&self) -> &EyeTargets {
        self.eye_targets_any()
    }

    fn end_frame(&mut self) -> Result<(), XrError> {
        match self.frame.take() {
            None => Err(XrError::FrameOrder("end_frame called without begin_frame")),
            Some(InFrame::Skip(t)) => self
                .frame_stream
                .end(t, self.system.blend_mode, &[])
                .map_err(xr_err("xrEndFrame")),
            Some(InFrame::Render { time, views }) => self.end_rendered(time, views),
        }
    }

    fn hidden_area_update(&mut self) -> Option<HiddenArea> {
        self.hidden_area.take()
    }

    /// Sends the pulses while the session has input focus (the runtime ignores them
    /// otherwise).
    fn haptics(&mut self, pulses: &[HapticPulse]) -> Result<(), XrError> {
        match &self.actions {
            Some(a) if !pulses.is_empty() && self.machine.is_focused() => {
                a.pulse(&self.session, pulses)
            }
            _ => Ok(()),
        }
    }

    fn name(&self) -> String {
        format!("openxr: {}", self.system.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_spec_state_maps_and_unknown_ones_are_ignored() {
        use xr::SessionState as X;
        let all = [
            (X::IDLE, SessionState::Idle),
            (X::READY, SessionState::Ready),
            (X::SYNCHRONIZED, SessionState::Synchronized),
            (X::VISIBLE, SessionState::Visible),
            (X::FOCUSED, SessionState::Focused),
            (X::STOPPING, SessionState::Stopping),
            (X::LOSS_PENDING, SessionState::LossPending),
            (X::EXITING, SessionState::Exiting),
        ];
        for (x, s) in all {
            assert_eq!(session_state(x), Some(s));
        }
        assert_eq!(session_state(X::UNKNOWN), None);
    }
}
