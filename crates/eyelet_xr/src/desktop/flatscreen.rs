//! The flatscreen headset: no hardware, the desktop window is the view. Keyboard and mouse
//! ([`KeyboardMouse`]) move the head; both eyes still render in stereo into a 2-layer sRGB
//! texture the headset owns, which the [`Mirror`](super::Mirror) shows.

use std::time::Instant;

use eyelet_render::{EyeImage, EyeTargets, EyeTextures, GpuContext};
use eyelet_scene::{EyeView, Fov, StereoView};
use glam::{DQuat, DVec3};

use super::controls::{ControlSettings, KeyboardMouse};
use crate::{
    DEFAULT_EYE_HEIGHT, DEFAULT_IPD, FrameBegin, FrameTime, FrameViews, Hand, HandInput, Headset,
    Input, Pose, XrError,
};

/// Where the right hand is held relative to the head, metres (head frame: +X right, +Y up,
/// −Z forward): low, right and in front, as a controller in a relaxed hand.
pub const RIGHT_HAND_OFFSET: DVec3 = DVec3::new(0.15, -0.25, -0.4);

/// The frame period assumed before any frame was measured, seconds (a 60 Hz monitor).
const FIRST_PERIOD: f64 = 1.0 / 60.0;

/// How the flatscreen headset is set up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlatscreenSettings {
    /// Pixels per eye, width.
    pub width: u32,
    /// Pixels per eye, height.
    pub height: u32,
    /// Where the head starts (yaw and pitch are kept, roll dropped).
    pub start: Pose,
    /// Distance between the eyes, metres.
    pub ipd: f64,
    /// The full vertical field of view, radians; the horizontal one follows from the
    /// eye's aspect ratio.
    pub vertical_fov: f64,
    /// Near plane, metres.
    pub near: f64,
    /// Walking speed and mouse sensitivity.
    pub controls: ControlSettings,
}

impl Default for FlatscreenSettings {
    /// 256 × 256 per eye, standing at eye height looking down −Z, the default IPD, 70°
    /// vertical field of view, near plane 5 cm.
    fn default() -> Self {
        Self {
            width: 256,
            height: 256,
            start: Pose::new(DVec3::new(0.0, DEFAULT_EYE_HEIGHT, 0.0), DQuat::IDENTITY),
            ipd: DEFAULT_IPD,
            vertical_fov: 70f64.to_radians(),
            near: 0.05,
            controls: ControlSettings::default(),
        }
    }
}

impl FlatscreenSettings {
    /// The symmetric field of view of each eye: the vertical angle as set, the horizontal
    /// one with the same tangent scaled by width / height.
    #[must_use]
    pub fn fov(&self) -> Fov {
        let tan_v = (self.vertical_fov / 2.0).tan();
        let aspect = f64::from(self.width) / f64::from(self.height.max(1));
        Fov::symmetric(2.0 * (tan_v * aspect).atan(), self.vertical_fov)
    }
}

/// A headset driven by keyboard and mouse on a real-time clock: the window is the view.
///
/// Each frame's display time is predicted as now plus the measured frame period (vsync paces
/// the window), the head advances by the keys held over the time since the last frame, and
/// the right hand is tracked, held in front of the head, its trigger and squeeze the mouse
/// buttons; the left hand is not tracked. There are no motors: haptics are dropped.
#[derive(Debug)]
pub struct FlatscreenHeadset {
    gpu: GpuContext,
    settings: FlatscreenSettings,
    fov: Fov,
    textures: EyeTextures,
    controls: KeyboardMouse,
    clock: Instant,
    /// The wall time (seconds since `clock`) and predicted display time of the last frame.
    last: Option<(f64, f64)>,
    period: f64,
    next_frame: u64,
    in_frame: bool,
    read_back: bool,
    images: Option<[EyeImage; 2]>,
    views: Option<FrameViews>,
}

impl FlatscreenHeadset {
    /// A flatscreen headset with its eye texture (`Rgba8UnormSrgb`, 2 layers, bindable for the
    /// mirror). Refused when the size is 0 or beyond the device's limit, or the field of view
    /// or near plane is unusable.
    pub fn new(gpu: &GpuContext, settings: FlatscreenSettings) -> Result<Self, XrError> {
        let fov = settings.fov();
        if !fov.is_valid() {
            return Err(XrError::InvalidConfig(format!(
                "flatscreen vertical field of view {} rad gives no usable projection",
                settings.vertical_fov
            )));
        }
        if !settings.near.is_finite() || settings.near <= 0.0 {
            return Err(XrError::InvalidConfig("near must be finite and > 0".into()));
        }
        if !settings.ipd.is_finite() || settings.ipd < 0.0 {
            return Err(XrError::InvalidConfig("ipd must be finite and >= 0".into()));
        }
        let textures = EyeTextures::new(
            gpu,
            settings.width,
            settings.height,
            wgpu::TextureFormat::Rgba8UnormSrgb,
        )?;
        Ok(Self {
            gpu: gpu.clone(),
            controls: KeyboardMouse::new(settings.start, settings.controls),
            settings,
            fov,
            textures,
            clock: Instant::now(),
            last: None,
            period: FIRST_PERIOD,
            next_frame: 0,
            in_frame: false,
            read_back: false,
            images: None,
            views: None,
        })
    }

    /// The keyboard and mouse state: window events go here.
    pub fn controls_mut(&mut self) -> &mut KeyboardMouse {
        &mut self.controls
    }

    /// The keyboard and mouse state.
    #[must_use]
    pub fn controls(&self) -> &KeyboardMouse {
        &self.controls
    }

    /// The settings it was made with.
    #[must_use]
    pub fn settings(&self) -> &FlatscreenSettings {
        &self.settings
    }

    /// Also reads both eye images back at the end of each rendered frame (as the mock
    /// does), for [`images`](Self::images). Off by default: it waits for the GPU.
    pub fn set_read_back(&mut self, on: bool) {
        self.read_back = on;
    }

    /// Both eyes of the last ended frame when reading back, left then right.
    #[must_use]
    pub fn images(&self) -> Option<&[EyeImage; 2]> {
        self.images.as_ref()
    }

    /// What the last [`begin_frame`](Headset::begin_frame) predicted.
    #[must_use]
    pub fn last_views(&self) -> Option<&FrameViews> {
        self.views.as_ref()
    }

    /// Both eyes around `head`, and the input of this frame.
    fn views(&self, head: Pose, time: FrameTime) -> FrameViews {
        let half = head.right() * (self.settings.ipd / 2.0);
        let eye = |position| EyeView {
            position,
            orientation: head.orientation,
            fov: self.fov,
        };
        let hand = Pose::new(head.transform_point(RIGHT_HAND_OFFSET), head.orientation);
        let mut input = Input {
            head,
            ..Input::default()
        };
        *input.hand_mut(Hand::Right) = HandInput {
            tracked: true,
            grip: hand,
            aim: hand,
            trigger: self.controls.trigger(),
            squeeze: self.controls.squeeze(),
            ..HandInput::default()
        };
        FrameViews {
            time,
            view: StereoView {
                eyes: [eye(head.position - half), eye(head.position + half)],
                near: self.settings.near,
            },
            input,
        }
    }
}

impl Headset for FlatscreenHeadset {
    /// Predicts the next frame from the wall clock and the controls; never skips and never
    /// exits (closing the window ends the run). Beginning twice without ending is refused.
    fn begin_frame(&mut self) -> Result<FrameBegin, XrError> {
        if self.in_frame {
            return Err(XrError::FrameOrder(
                "begin_frame called twice without end_frame",
            ));
        }
        let now = self.clock.elapsed().as_secs_f64();
        let (dt, delta, display_time) = match self.last {
            None => (0.0, 0.0, now + self.period),
            Some((then, shown)) => {
                let dt = now - then;
                // A smoothed frame period: vsync's interval once the window is presenting.
                self.period += (dt.clamp(0.0, 0.25) - self.period) * 0.1;
                let display = (now + self.period).max(shown + 1e-6);
                (dt, display - shown, display)
            }
        };
        self.last = Some((now, display_time));
        let head = self.controls.advance(dt);
        let time = FrameTime {
            frame: self.next_frame,
            display_time,
            delta,
        };
        let views = self.views(head, time);
        self.views = Some(views);
        self.in_frame = true;
        Ok(FrameBegin::Render(views))
    }

    fn eye_targets(&self) -> &EyeTargets {
        self.textures.targets()
    }

    fn end_frame(&mut self) -> Result<(), XrError> {
        if !self.in_frame {
            return Err(XrError::FrameOrder("end_frame called without begin_frame"));
        }
        if self.read_back {
            self.images = Some(eyelet_render::read_eyes(&self.gpu, &self.textures.texture)?);
        }
        self.in_frame = false;
        self.next_frame += 1;
        Ok(())
    }

    fn name(&self) -> String {
        "flatscreen".into()
    }
}
