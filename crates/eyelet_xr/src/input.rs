//! The one input model: where the head and hands are and what the controls read, written by
//! the headset into the world each frame, so scene code reads input the same way whether it
//! came from OpenXR actions, a keyboard and mouse, the mock's script or a recording.
//!
//! ```
//! use bevy_ecs::prelude::*;
//! use eyelet_xr::{Hand, HapticPulse, Haptics, Input};
//!
//! // A system that buzzes the right hand while its trigger is pulled.
//! fn buzz(input: Res<Input>, mut haptics: ResMut<Haptics>) {
//!     if input.hand(Hand::Right).trigger > 0.5 {
//!         haptics.pulse(HapticPulse::short(Hand::Right));
//!     }
//! }
//! # let mut world = World::new();
//! # world.init_resource::<Input>();
//! # world.init_resource::<Haptics>();
//! # world.run_system_once(buzz).unwrap();
//! # use bevy_ecs::system::RunSystemOnce;
//! ```

use bevy_ecs::resource::Resource;
use glam::Vec2;

use crate::Pose;

/// Which hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Hand {
    /// The left hand (index 0).
    Left = 0,
    /// The right hand (index 1).
    Right = 1,
}

impl Hand {
    /// Both hands, left first.
    pub const BOTH: [Self; 2] = [Self::Left, Self::Right];

    /// 0 for the left hand, 1 for the right.
    #[must_use]
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// One hand's controller this frame. When `tracked` is false the poses are those of the last
/// tracked frame (or the identity) and should not be drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HandInput {
    /// Whether the runtime knows where the controller is.
    pub tracked: bool,
    /// Where the hand holds the controller, world space (a held object goes here).
    pub grip: Pose,
    /// The pointing ray's origin and direction (−Z), world space.
    pub aim: Pose,
    /// The trigger, 0 (released) to 1 (pulled).
    pub trigger: f32,
    /// The grip button, 0 to 1.
    pub squeeze: f32,
    /// The thumbstick, each axis −1 to 1: +x right, +y forward.
    pub thumbstick: Vec2,
    /// The face buttons: `[primary, secondary]` (A/B on the right hand, X/Y on the left).
    pub buttons: [bool; 2],
}

/// The head and both hands this frame, written before the user's systems run.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct Input {
    /// The head (the point between the eyes), world space.
    pub head: Pose,
    /// Left and right hand.
    pub hands: [HandInput; 2],
}

impl Input {
    /// The input of `hand`.
    #[must_use]
    pub fn hand(&self, hand: Hand) -> &HandInput {
        &self.hands[hand.index()]
    }

    /// The input of `hand`, to change.
    pub fn hand_mut(&mut self, hand: Hand) -> &mut HandInput {
        &mut self.hands[hand.index()]
    }
}

/// A vibration of one controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HapticPulse {
    /// Which controller.
    pub hand: Hand,
    /// Strength, 0 to 1.
    pub amplitude: f32,
    /// How long, seconds.
    pub duration: f64,
    /// Frequency in Hz; 0 lets the runtime choose.
    pub frequency: f32,
}

impl HapticPulse {
    /// A 50 ms pulse at half strength: a tap.
    #[must_use]
    pub const fn short(hand: Hand) -> Self {
        Self {
            hand,
            amplitude: 0.5,
            duration: 0.05,
            frequency: 0.0,
        }
    }
}

/// Haptic pulses systems asked for this frame: the frame loop hands them to the headset
/// after the schedule ran (the OpenXR headset applies them, the mock records them, the
/// flatscreen window has no motors and drops them).
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct Haptics {
    pending: Vec<HapticPulse>,
}

impl Haptics {
    /// Asks for `pulse` this frame.
    pub fn pulse(&mut self, pulse: HapticPulse) {
        self.pending.push(pulse);
    }

    /// The pulses asked for since the last drain, oldest first.
    #[must_use]
    pub fn pending(&self) -> &[HapticPulse] {
        &self.pending
    }

    /// Takes the pulses asked for since the last drain.
    pub fn drain(&mut self) -> Vec<HapticPulse> {
        std::mem::take(&mut self.pending)
    }
}
