//! Controller input through OpenXR actions, for both hands: grip and aim poses, trigger,
//! squeeze, thumbstick, two buttons and a haptic output, with suggested bindings for the
//! Khronos simple controller, Oculus Touch and Valve Index. Each frame [`Actions::read`]
//! syncs them and fills the engine's one input model, [`Input`].
//!
//! Bindings, per hand (`/user/hand/{left,right}`):
//!
//! | action     | simple controller | Oculus Touch          | Valve Index      |
//! |------------|-------------------|-----------------------|------------------|
//! | grip, aim  | grip/aim pose     | grip/aim pose         | grip/aim pose    |
//! | trigger    | select/click      | trigger/value         | trigger/value    |
//! | squeeze    | —                 | squeeze/value         | squeeze/value    |
//! | thumbstick | —                 | thumbstick            | thumbstick       |
//! | primary    | menu/click        | x/click (L), a/click (R) | a/click       |
//! | secondary  | —                 | y/click (L), b/click (R) | b/click       |
//! | haptic     | output/haptic     | output/haptic         | output/haptic    |

use glam::Vec2;
use openxr as xr;

use super::convert::pose;
use super::loader::xr_err;
use crate::{Hand, HandInput, HapticPulse, Input, XrError};

const HANDS: [&str; 2] = ["/user/hand/left", "/user/hand/right"];

/// The action set, its actions and the per-hand pose spaces.
pub struct Actions {
    // Spaces first: they go before the actions and the set they were made from.
    grip_spaces: [xr::Space; 2],
    aim_spaces: [xr::Space; 2],
    grip: xr::Action<xr::Posef>,
    aim: xr::Action<xr::Posef>,
    trigger: xr::Action<f32>,
    squeeze: xr::Action<f32>,
    thumbstick: xr::Action<xr::Vector2f>,
    primary: xr::Action<bool>,
    secondary: xr::Action<bool>,
    haptic: xr::Action<xr::Haptic>,
    hands: [xr::Path; 2],
    set: xr::ActionSet,
}

/// One suggested binding: (action number, as [`binding_table`] numbers them; path).
type Suggestion = (usize, String);

/// The suggested bindings of each interaction profile, as (profile, [(action, path)]) with
/// actions numbered grip 0, aim 1, trigger 2, squeeze 3, thumbstick 4, primary 5,
/// secondary 6, haptic 7.
#[must_use]
pub fn binding_table() -> Vec<(&'static str, Vec<Suggestion>)> {
    let both = |suffixes: &[(usize, &str)]| -> Vec<Suggestion> {
        HANDS
            .iter()
            .flat_map(|h| suffixes.iter().map(move |(a, s)| (*a, format!("{h}{s}"))))
            .collect()
    };
    let poses = [(0, "/input/grip/pose"), (1, "/input/aim/pose")];
    let haptic = (7, "/output/haptic");
    let mut simple = both(&poses);
    simple.extend(both(&[
        (2, "/input/select/click"),
        (5, "/input/menu/click"),
        haptic,
    ]));
    let analog = [
        (2, "/input/trigger/value"),
        (3, "/input/squeeze/value"),
        (4, "/input/thumbstick"),
        haptic,
    ];
    let mut touch = both(&poses);
    touch.extend(both(&analog));
    touch.extend([
        (5, "/user/hand/left/input/x/click".to_string()),
        (6, "/user/hand/left/input/y/click".to_string()),
        (5, "/user/hand/right/input/a/click".to_string()),
        (6, "/user/hand/right/input/b/click".to_string()),
    ]);
    let mut index = both(&poses);
    index.extend(both(&analog));
    index.extend(both(&[(5, "/input/a/click"), (6, "/input/b/click")]));
    vec![
        ("/interaction_profiles/khr/simple_controller", simple),
        ("/interaction_profiles/oculus/touch_controller", touch),
        ("/interaction_profiles/valve/index_controller", index),
    ]
}

impl Actions {
    /// Creates the actions, suggests the bindings and attaches the set to `session`.
    pub fn new(
        instance: &xr::Instance,
        session: &xr::Session<xr::Vulkan>,
    ) -> Result<Self, XrError> {
        let path = |s: &str| instance.string_to_path(s).map_err(xr_err("xrStringToPath"));
        let hands = [path(HANDS[0])?, path(HANDS[1])?];
        let set = instance
            .create_action_set("eyelet", "eyelet controls", 0)
            .map_err(xr_err("xrCreateActionSet"))?;
        let grip = create(&set, "grip_pose", "Grip pose", &hands)?;
        let aim = create(&set, "aim_pose", "Aim pose", &hands)?;
        let trigger = create(&set, "trigger", "Trigger", &hands)?;
        let squeeze = create(&set, "squeeze", "Squeeze", &hands)?;
        let thumbstick = create(&set, "thumbstick", "Thumbstick", &hands)?;
        let primary = create(&set, "primary", "Primary button", &hands)?;
        let secondary = create(&set, "secondary", "Secondary button", &hands)?;
        let haptic = create(&set, "haptic", "Haptic pulse", &hands)?;
        for (profile, suggestions) in binding_table() {
            let paths = suggestions
                .iter()
                .map(|(a, p)| Ok((*a, path(p)?)))
                .collect::<Result<Vec<_>, XrError>>()?;
            let bindings: Vec<xr::Binding<'_>> = paths
                .iter()
                .map(|&(a, p)| match a {
                    0 => xr::Binding::new(&grip, p),
                    1 => xr::Binding::new(&aim, p),
                    2 => xr::Binding::new(&trigger, p),
                    3 => xr::Binding::new(&squeeze, p),
                    4 => xr::Binding::new(&thumbstick, p),
                    5 => xr::Binding::new(&primary, p),
                    6 => xr::Binding::new(&secondary, p),
                    _ => xr::Binding::new(&haptic, p),
                })
                .collect();
            // A runtime that does not know a profile refuses it; the others still work.
            if let Err(e) = instance.suggest_interaction_profile_bindings(path(profile)?, &bindings)
            {
                tracing::warn!("OpenXR refused the bindings for {profile}: {e}");
            }
        }
        session
            .attach_action_sets(&[&set])
            .map_err(xr_err("xrAttachSessionActionSets"))?;
        let space = |action: &xr::Action<xr::Posef>, hand| {
            action
                .create_space(session, hand, xr::Posef::IDENTITY)
                .map_err(xr_err("xrCreateActionSpace"))
        };
        Ok(Self {
            grip_spaces: [space(&grip, hands[0])?, space(&grip, hands[1])?],
            aim_spaces: [space(&aim, hands[0])?, space(&aim, hands[1])?],
            grip,
            aim,
            trigger,
            squeeze,
            thumbstick,
            primary,
            secondary,
            haptic,
            hands,
            set,
        })
    }

    /// Syncs the actions and reads both hands, their poses located in `world` at `time`.
    /// Unbound or inactive controls read as released; a hand is tracked when its grip pose
    /// is active with a valid position and orientation.
    pub fn read(
        &self,
        session: &xr::Session<xr::Vulkan>,
        world: &xr::Space,
        time: xr::Time,
        input: &mut Input,
    ) -> Result<(), XrError> {
        session
            .sync_actions(&[xr::ActiveActionSet::new(&self.set)])
            .map_err(xr_err("xrSyncActions"))?;
        for hand in Hand::BOTH {
            let i = hand.index();
            let sub = self.hands[i];
            let f = |a: &xr::Action<f32>| -> Result<f32, XrError> {
                let s = a
                    .state(session, sub)
                    .map_err(xr_err("xrGetActionStateFloat"))?;
                Ok(if s.is_active {
                    s.current_state.clamp(0.0, 1.0)
                } else {
                    0.0
                })
            };
            let b = |a: &xr::Action<bool>| -> Result<bool, XrError> {
                let s = a
                    .state(session, sub)
                    .map_err(xr_err("xrGetActionStateBoolean"))?;
                Ok(s.is_active && s.current_state)
            };
            let stick = self
                .thumbstick
                .state(session, sub)
                .map_err(xr_err("xrGetActionStateVector2f"))?;
            let locate = |space: &xr::Space| -> Result<Option<crate::Pose>, XrError> {
                let loc = space.locate(world, time).map_err(xr_err("xrLocateSpace"))?;
                let valid = xr::SpaceLocationFlags::POSITION_VALID
                    | xr::SpaceLocationFlags::ORIENTATION_VALID;
                Ok(if loc.location_flags.contains(valid) {
                    pose(&loc.pose)
                } else {
                    None
                })
            };
            let active = self
                .grip
                .is_active(session, sub)
                .map_err(xr_err("xrGetActionStatePose"))?;
            let aim_active = self
                .aim
                .is_active(session, sub)
                .map_err(xr_err("xrGetActionStatePose"))?;
            let grip = if active {
                locate(&self.grip_spaces[i])?
            } else {
                None
            };
            let aim = if aim_active {
                locate(&self.aim_spaces[i])?
            } else {
                None
            };
            *input.hand_mut(hand) = HandInput {
                tracked: grip.is_some(),
                grip: grip.unwrap_or_default(),
                aim: aim.or(grip).unwrap_or_default(),
                trigger: f(&self.trigger)?,
                squeeze: f(&self.squeeze)?,
                thumbstick: if stick.is_active {
                    Vec2::new(stick.current_state.x, stick.current_state.y)
                        .clamp(Vec2::splat(-1.0), Vec2::splat(1.0))
                } else {
                    Vec2::ZERO
                },
                buttons: [b(&self.primary)?, b(&self.secondary)?],
            };
        }
        Ok(())
    }

    /// Sends each pulse to its hand's haptic output: `amplitude` clamped to 0..=1, a
    /// `duration` of 0 or less as the runtime's shortest pulse, `frequency` 0 as the
    /// runtime's default.
    pub fn pulse(
        &self,
        session: &xr::Session<xr::Vulkan>,
        pulses: &[HapticPulse],
    ) -> Result<(), XrError> {
        for p in pulses {
            let duration = if p.duration > 0.0 && p.duration.is_finite() {
                xr::Duration::from_nanos((p.duration * 1e9) as i64)
            } else {
                xr::Duration::MIN_HAPTIC
            };
            let frequency = if p.frequency > 0.0 && p.frequency.is_finite() {
                p.frequency
            } else {
                xr::FREQUENCY_UNSPECIFIED
            };
            let amplitude = if p.amplitude.is_finite() {
                p.amplitude.clamp(0.0, 1.0)
            } else {
                0.0
            };
            let event = xr::HapticVibration::new()
                .amplitude(amplitude)
                .duration(duration)
                .frequency(frequency);
            self.haptic
                .apply_feedback(session, self.hands[p.hand.index()], &event)
                .map_err(xr_err("xrApplyHapticFeedback"))?;
        }
        Ok(())
    }
}

/// One action of `T` for both hands.
fn create<T: xr::ActionTy>(
    set: &xr::ActionSet,
    name: &str,
    localized: &str,
    hands: &[xr::Path; 2],
) -> Result<xr::Action<T>, XrError> {
    set.create_action(name, localized, hands)
        .map_err(xr_err("xrCreateAction"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_profile_binds_both_hands_poses_and_haptics() {
        let table = binding_table();
        assert_eq!(table.len(), 3);
        for (profile, bindings) in &table {
            for hand in HANDS {
                for (action, suffix) in [
                    (0, "/input/grip/pose"),
                    (1, "/input/aim/pose"),
                    (7, "/output/haptic"),
                ] {
                    let want = (action, format!("{hand}{suffix}"));
                    assert!(bindings.contains(&want), "{profile} lacks {want:?}");
                }
                let trigger = bindings.iter().any(|(a, p)| *a == 2 && p.starts_with(hand));
                assert!(trigger, "{profile}: no trigger for {hand}");
            }
        }
        let touch = &table[1].1;
        assert!(touch.contains(&(5, "/user/hand/left/input/x/click".into())));
        assert!(touch.contains(&(6, "/user/hand/right/input/b/click".into())));
        // Index and Touch: two buttons, squeeze and stick on each hand.
        for (_, bindings) in &table[1..] {
            for a in [3, 4, 5, 6] {
                assert_eq!(bindings.iter().filter(|(x, _)| *x == a).count(), 2);
            }
        }
    }
}
