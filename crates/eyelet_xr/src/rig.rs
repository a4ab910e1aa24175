//! The mock headset's body: a scripted head and two hands, the eyes' spacing and fields of
//! view, and the clock. Everything here is a pure function of the frame number, so it is
//! tested without a GPU; [`MockHeadset`](crate::MockHeadset) adds the eye targets.

use bevy_ecs::resource::Resource;
use eyelet_scene::{EyeView, Fov, HiddenArea, StereoView};
use glam::{DQuat, DVec3};

use crate::{
    ControlKey, FrameClock, HandInput, Input, Path, Pose, SessionState, XrError, sample_controls,
};

/// The default interpupillary distance, metres (the adult median).
pub const DEFAULT_IPD: f64 = 0.063;

/// The default standing eye height, metres.
pub const DEFAULT_EYE_HEIGHT: f64 = 1.6;

/// The left eye's field of view of a typical OpenXR headset, radians: it reaches farther
/// towards the temple than towards the nose, so `|angle_left| > angle_right`.
pub const LEFT_EYE_FOV: Fov = Fov {
    angle_left: -0.82,
    angle_right: 0.75,
    angle_up: 0.78,
    angle_down: -0.80,
};

/// [`LEFT_EYE_FOV`] mirrored left to right, for the right eye.
pub const RIGHT_EYE_FOV: Fov = mirrored(LEFT_EYE_FOV);

/// `fov` mirrored left to right: what the other eye of a symmetric headset sees.
#[must_use]
pub const fn mirrored(fov: Fov) -> Fov {
    Fov {
        angle_left: -fov.angle_right,
        angle_right: -fov.angle_left,
        angle_up: fov.angle_up,
        angle_down: fov.angle_down,
    }
}

/// Which frame is being rendered and when it will be shown, written by the headset each
/// frame: user systems animate from `display_time`, not from a wall clock, so the mock's
/// runs are reproducible.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameTime {
    /// Frame number, from 0.
    pub frame: u64,
    /// The predicted display time, seconds.
    pub display_time: f64,
    /// Seconds since the previous frame's display time (0 for the first frame).
    pub delta: f64,
}

/// What [`Headset::begin_frame`](crate::Headset::begin_frame) predicts for a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameViews {
    /// Frame number and display time.
    pub time: FrameTime,
    /// Both eyes' poses and fields of view.
    pub view: StereoView,
    /// The head, the hands and their controls.
    pub input: Input,
}

/// The scripted head, hands, eyes and timing of the mock headset.
///
/// The head path is in world space; the eyes sit `ipd` apart along the head's local X axis,
/// half on each side, with the head's orientation. The hand paths are relative to the head
/// (controllers held in front of the body follow it when it turns or walks); `None` means
/// the hand is not tracked.
#[derive(Clone, Debug, PartialEq)]
pub struct MockRig {
    /// The head (the point between the eyes), world space.
    pub head: Path,
    /// Left and right hand, relative to the head.
    pub hands: [Option<Path>; 2],
    /// The hands' triggers, grips, sticks and buttons over time.
    pub controls: Vec<ControlKey>,
    /// Distance between the eyes, metres.
    pub ipd: f64,
    /// Left and right eye fields of view.
    pub fov: [Fov; 2],
    /// Near plane, metres.
    pub near: f64,
    /// When frames are displayed.
    pub clock: FrameClock,
    /// Session states the runtime reports before frame `n`, in order. Empty: the session
    /// goes IDLE, READY, SYNCHRONIZED, VISIBLE, FOCUSED before frame 0.
    pub session: Vec<(u64, SessionState)>,
    /// Frames the runtime says not to render (`shouldRender` false).
    pub dropped_frames: Vec<u64>,
    /// Hidden areas from frame `n` on (a runtime's visibility-mask change event); empty: no
    /// hidden area.
    pub hidden_area: Vec<(u64, HiddenArea)>,
}

impl Default for MockRig {
    /// Standing still at eye height 1.6 m, looking down −Z, hands in front at waist height,
    /// the default IPD, OpenXR-like asymmetric fields of view, 90 Hz.
    fn default() -> Self {
        Self::new(Path::still(Pose::new(
            DVec3::new(0.0, DEFAULT_EYE_HEIGHT, 0.0),
            DQuat::IDENTITY,
        )))
    }
}

impl MockRig {
    /// The default rig with `head` as its head path.
    #[must_use]
    pub fn new(head: Path) -> Self {
        let hand = |x| {
            Some(Path::still(Pose::new(
                DVec3::new(x, -0.4, -0.35),
                DQuat::IDENTITY,
            )))
        };
        Self {
            head,
            hands: [hand(-0.2), hand(0.2)],
            controls: Vec::new(),
            ipd: DEFAULT_IPD,
            fov: [LEFT_EYE_FOV, RIGHT_EYE_FOV],
            near: 0.05,
            clock: FrameClock::default(),
            session: Vec::new(),
            dropped_frames: Vec::new(),
            hidden_area: Vec::new(),
        }
    }

    /// Checks what [`Path::new`] and [`FrameClock::hz`] cannot: a finite, non-negative IPD,
    /// valid fields of view, a finite positive near plane and a positive period.
    pub fn validate(&self) -> Result<(), XrError> {
        let bad = |why: &str| Err(XrError::InvalidConfig(why.to_string()));
        if !self.ipd.is_finite() || self.ipd < 0.0 {
            return bad("ipd must be finite and >= 0");
        }
        if !self.fov.iter().all(Fov::is_valid) {
            return bad("each eye's field of view must span a positive angle inside (-90°, 90°)");
        }
        if !self.near.is_finite() || self.near <= 0.0 {
            return bad("near must be finite and > 0");
        }
        if !self.clock.t0.is_finite() || !self.clock.period.is_finite() || self.clock.period <= 0.0
        {
            return bad("the clock needs a finite t0 and a finite positive period");
        }
        self.controls.iter().try_for_each(ControlKey::validate)
    }

    /// Both eyes at `time` seconds: `ipd` apart along the head's right axis, centred on the
    /// head, oriented as the head.
    #[must_use]
    pub fn view_at(&self, time: f64) -> StereoView {
        let head = self.head.sample(time);
        let half = head.right() * (self.ipd / 2.0);
        let eye = |position, fov| EyeView {
            position,
            orientation: head.orientation,
            fov,
        };
        StereoView {
            eyes: [
                eye(head.position - half, self.fov[0]),
                eye(head.position + half, self.fov[1]),
            ],
            near: self.near,
        }
    }

    /// The head, the hands (world space; the grip and aim poses are the same) and their
    /// controls at `time` seconds. An untracked hand reads all zero.
    #[must_use]
    pub fn input_at(&self, time: f64) -> Input {
        let head = self.head.sample(time);
        let hand = |path: &Option<Path>| {
            path.as_ref().map_or(HandInput::default(), |p| {
                let local = p.sample(time);
                let pose = Pose::new(
                    head.transform_point(local.position),
                    (head.orientation * local.orientation).normalize(),
                );
                HandInput {
                    tracked: true,
                    grip: pose,
                    aim: pose,
                    ..HandInput::default()
                }
            })
        };
        let mut hands = [hand(&self.hands[0]), hand(&self.hands[1])];
        sample_controls(&self.controls, time, &mut hands);
        Input { head, hands }
    }

    /// Everything predicted for frame `n`.
    #[must_use]
    pub fn frame(&self, n: u64) -> FrameViews {
        let t = self.clock.display_time(n);
        let delta = if n == 0 {
            0.0
        } else {
            t - self.clock.display_time(n - 1)
        };
        FrameViews {
            time: FrameTime {
                frame: n,
                display_time: t,
                delta,
            },
            view: self.view_at(t),
            input: self.input_at(t),
        }
    }
}
