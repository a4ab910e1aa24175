//! The mock headset: a [`MockRig`] (scripted head, hands, controls, eyes, clock, session
//! events, dropped frames and hidden area) or a [`Recording`] to replay, plus the 2-layer
//! sRGB eye texture it owns, read back to CPU images at the end of every frame, as a real
//! headset's compositor would take the image instead. It takes every path the OpenXR headset
//! takes (skipped frames, a session that starts late or ends, a visibility mask), headless.

use eyelet_render::{EyeImage, EyeTargets, EyeTextures, GpuContext};
use eyelet_scene::HiddenArea;

use crate::{
    FrameBegin, FrameViews, HapticPulse, Headset, MockRig, Recording, SessionAction,
    SessionMachine, SessionState, XrError,
};

/// Where the mock's frames come from (one per headset: the size difference is harmless).
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
enum Source {
    Script(MockRig),
    Replay(Recording),
}

/// A headset with no hardware: a [`MockRig`] says where the eyes are each frame, on a fixed
/// clock, and [`end_frame`](Headset::end_frame) reads both eye layers back, so tests and
/// batch renders see exactly what a user would have been shown.
///
/// ```no_run
/// use eyelet_xr::{FrameBegin, Headset, MockHeadset, MockRig};
/// let gpu = eyelet_render::GpuContext::headless()?;
/// let mut headset = MockHeadset::new(&gpu, MockRig::default(), 256, 256)?;
/// let FrameBegin::Render(views) = headset.begin_frame()? else { unreachable!() };
/// assert_eq!(views.time.frame, 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct MockHeadset {
    gpu: GpuContext,
    source: Source,
    textures: EyeTextures,
    eye_sizes: [(u32, u32); 2],
    session: SessionMachine,
    next_frame: u64,
    in_frame: Option<bool>,
    images: Option<[EyeImage; 2]>,
    hidden_sent: Option<usize>,
    haptics: Vec<(u64, HapticPulse)>,
}

impl MockHeadset {
    /// A mock with `width × height` pixels per eye (an `Rgba8UnormSrgb` texture of 2 layers),
    /// driven by `rig`. Refused when the rig is invalid or the size is 0 or beyond the
    /// device's limit.
    pub fn new(gpu: &GpuContext, rig: MockRig, width: u32, height: u32) -> Result<Self, XrError> {
        Self::with_eye_sizes(gpu, rig, [(width, height); 2])
    }

    /// A mock whose eyes recommend different sizes, as a runtime may: the eye texture takes
    /// the larger of each side (OpenXR's rule for one 2-layer swapchain) and both eyes render
    /// at that size.
    pub fn with_eye_sizes(
        gpu: &GpuContext,
        rig: MockRig,
        eye_sizes: [(u32, u32); 2],
    ) -> Result<Self, XrError> {
        rig.validate()?;
        Self::build(gpu, Source::Script(rig), eye_sizes)
    }

    /// A mock that replays `recording` frame by frame (its views and input, at its eye size)
    /// and then ends the session.
    pub fn replay(gpu: &GpuContext, recording: Recording) -> Result<Self, XrError> {
        let size = recording.eye_size;
        Self::build(gpu, Source::Replay(recording), [size; 2])
    }

    fn build(
        gpu: &GpuContext,
        source: Source,
        eye_sizes: [(u32, u32); 2],
    ) -> Result<Self, XrError> {
        let width = eye_sizes[0].0.max(eye_sizes[1].0);
        let height = eye_sizes[0].1.max(eye_sizes[1].1);
        let textures = EyeTextures::new(gpu, width, height, wgpu::TextureFormat::Rgba8UnormSrgb)?;
        Ok(Self {
            gpu: gpu.clone(),
            source,
            textures,
            eye_sizes,
            session: SessionMachine::new(),
            next_frame: 0,
            in_frame: None,
            images: None,
            hidden_sent: None,
            haptics: Vec::new(),
        })
    }

    /// The script this mock follows; `None` when it replays a recording.
    #[must_use]
    pub fn rig(&self) -> Option<&MockRig> {
        match &self.source {
            Source::Script(rig) => Some(rig),
            Source::Replay(_) => None,
        }
    }

    /// The eye sizes it was given (the texture is the larger of each side).
    #[must_use]
    pub fn eye_sizes(&self) -> [(u32, u32); 2] {
        self.eye_sizes
    }

    /// The session as the scripted events left it.
    #[must_use]
    pub fn session(&self) -> &SessionMachine {
        &self.session
    }

    /// The number of the frame the next [`begin_frame`](Headset::begin_frame) starts.
    #[must_use]
    pub fn next_frame(&self) -> u64 {
        self.next_frame
    }

    /// Both eyes of the last rendered frame, left then right; `None` before the first.
    #[must_use]
    pub fn images(&self) -> Option<&[EyeImage; 2]> {
        self.images.as_ref()
    }

    /// Takes both eyes of the last rendered frame, leaving `None`.
    pub fn take_images(&mut self) -> Option<[EyeImage; 2]> {
        self.images.take()
    }

    /// Every haptic pulse asked for, with the number of the frame it was asked in.
    #[must_use]
    pub fn haptics_log(&self) -> &[(u64, HapticPulse)] {
        &self.haptics
    }

    /// Feeds the session the states scripted for frame `n`; without a script the session
    /// goes straight to FOCUSED before frame 0, as a runtime that is ready at once.
    fn session_events(&mut self, n: u64) -> SessionAction {
        use SessionState as S;
        let default = [S::Idle, S::Ready, S::Synchronized, S::Visible, S::Focused];
        let scripted: Vec<SessionState> = match &self.source {
            Source::Script(rig) if !rig.session.is_empty() => rig
                .session
                .iter()
                .filter(|(at, _)| *at == n)
                .map(|(_, s)| *s)
                .collect(),
            _ if n == 0 => default.to_vec(),
            _ => Vec::new(),
        };
        let mut action = SessionAction::None;
        for state in scripted {
            match self.session.on_state_changed(state) {
                SessionAction::None => {}
                a => action = a,
            }
            if action == SessionAction::Exit {
                break;
            }
        }
        action
    }
}

impl Headset for MockHeadset {
    /// Takes the scripted session events of this frame, then predicts it from the script
    /// (or the recording). Frames outside a running, visible session and scripted dropped
    /// frames are [`FrameBegin::Skip`]; EXITING, LOSS_PENDING and the end of a recording are
    /// [`FrameBegin::Exit`]. Beginning a frame twice without ending it is refused.
    fn begin_frame(&mut self) -> Result<FrameBegin, XrError> {
        if self.in_frame.is_some() {
            return Err(XrError::FrameOrder(
                "begin_frame called twice without end_frame",
            ));
        }
        let n = self.next_frame;
        if self.session_events(n) == SessionAction::Exit {
            return Ok(FrameBegin::Exit);
        }
        let views: FrameViews = match &self.source {
            Source::Script(rig) => rig.frame(n),
            Source::Replay(rec) => match rec.frames.get(n as usize) {
                Some(f) => *f,
                None => return Ok(FrameBegin::Exit),
            },
        };
        let visible = matches!(
            self.session.state(),
            SessionState::Visible | SessionState::Focused
        );
        let dropped = self
            .rig()
            .is_some_and(|rig| rig.dropped_frames.contains(&n));
        let render = self.session.is_running() && visible && !dropped;
        self.in_frame = Some(render);
        Ok(if render {
            FrameBegin::Render(views)
        } else {
            FrameBegin::Skip(views.time)
        })
    }

    fn eye_targets(&self) -> &EyeTargets {
        self.textures.targets()
    }

    /// After a rendered frame, reads both layers back (waiting for the GPU) and keeps them
    /// as [`images`](Self::images).
    fn end_frame(&mut self) -> Result<(), XrError> {
        let Some(rendered) = self.in_frame.take() else {
            return Err(XrError::FrameOrder("end_frame called without begin_frame"));
        };
        if rendered {
            self.images = Some(eyelet_render::read_eyes(&self.gpu, &self.textures.texture)?);
        }
        self.next_frame += 1;
        Ok(())
    }

    /// The scripted hidden area in force at this frame, when it differs from the one sent.
    fn hidden_area_update(&mut self) -> Option<HiddenArea> {
        let rig = self.rig()?;
        let n = self.next_frame;
        let current = rig.hidden_area.iter().rposition(|(at, _)| *at <= n)?;
        if self.hidden_sent == Some(current) {
            return None;
        }
        let area = rig.hidden_area[current].1.clone();
        self.hidden_sent = Some(current);
        Some(area)
    }

    /// Records the pulses (see [`haptics_log`](Self::haptics_log)).
    fn haptics(&mut self, pulses: &[HapticPulse]) -> Result<(), XrError> {
        let n = self.next_frame;
        self.haptics.extend(pulses.iter().map(|p| (n, *p)));
        Ok(())
    }

    fn name(&self) -> String {
        match self.source {
            Source::Script(_) => "mock".into(),
            Source::Replay(_) => "mock (replaying a recording)".into(),
        }
    }
}
