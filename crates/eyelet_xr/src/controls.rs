//! Scripted buttons, triggers and sticks for the mock headset: each control holds the value
//! of its latest key at or before the sampled time (a step function, as a finger presses
//! and releases), so a script reads like "at 1.0 s pull the right trigger".
//!
//! ```
//! use eyelet_xr::{Control, ControlKey, Hand, sample_controls};
//! let keys = [ControlKey::new(1.0, Hand::Right, Control::Trigger, 1.0),
//!             ControlKey::new(2.0, Hand::Right, Control::Trigger, 0.0)];
//! let mut hands = [Default::default(); 2];
//! sample_controls(&keys, 1.5, &mut hands);
//! assert_eq!(hands[1].trigger, 1.0);
//! ```

use crate::{Hand, HandInput, XrError};

/// A control of one hand's controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Control {
    /// The trigger, 0 to 1.
    Trigger,
    /// The grip button, 0 to 1.
    Squeeze,
    /// The thumbstick's x axis, −1 to 1.
    StickX,
    /// The thumbstick's y axis, −1 to 1.
    StickY,
    /// The primary face button (A/X): pressed when the value is > 0.5.
    Primary,
    /// The secondary face button (B/Y): pressed when the value is > 0.5.
    Secondary,
}

/// From `time` seconds on, `hand`'s `control` reads `value` (until a later key).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlKey {
    /// Seconds since the script's start.
    pub time: f64,
    /// Which controller.
    pub hand: Hand,
    /// Which control.
    pub control: Control,
    /// Its value from then on.
    pub value: f32,
}

impl ControlKey {
    /// A key; see the fields.
    #[must_use]
    pub const fn new(time: f64, hand: Hand, control: Control, value: f32) -> Self {
        Self {
            time,
            hand,
            control,
            value,
        }
    }

    /// Refuses a non-finite time or a value outside the control's range.
    pub fn validate(&self) -> Result<(), XrError> {
        let range = match self.control {
            Control::StickX | Control::StickY => -1.0..=1.0,
            _ => 0.0..=1.0,
        };
        if !self.time.is_finite() || !range.contains(&self.value) {
            return Err(XrError::InvalidConfig(format!(
                "control key {:?} {:?} at {} s: the time must be finite and the value in {range:?}, got {}",
                self.hand, self.control, self.time, self.value
            )));
        }
        Ok(())
    }
}

/// Sets each control of `hands` to its latest key at or before `time` (keys in any order;
/// of two keys at the same time, the later in the list wins). Controls with no such key keep
/// the value they had.
pub fn sample_controls(keys: &[ControlKey], time: f64, hands: &mut [HandInput; 2]) {
    let mut latest: Vec<&ControlKey> = Vec::new();
    for key in keys.iter().filter(|k| k.time <= time) {
        match latest
            .iter_mut()
            .find(|k| k.hand == key.hand && k.control == key.control)
        {
            Some(k) if k.time <= key.time => *k = key,
            Some(_) => {}
            None => latest.push(key),
        }
    }
    for key in latest {
        let hand = &mut hands[key.hand.index()];
        match key.control {
            Control::Trigger => hand.trigger = key.value,
            Control::Squeeze => hand.squeeze = key.value,
            Control::StickX => hand.thumbstick.x = key.value,
            Control::StickY => hand.thumbstick.y = key.value,
            Control::Primary => hand.buttons[0] = key.value > 0.5,
            Control::Secondary => hand.buttons[1] = key.value > 0.5,
        }
    }
}
