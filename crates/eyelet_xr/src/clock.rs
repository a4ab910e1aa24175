//! Frame timing for the mock headset: a fixed refresh rate and a start time, so the predicted
//! display time of frame `n` is `t0 + n · period` on every run, with no wall clock involved.

use crate::XrError;

/// A display that refreshes every `period` seconds from `t0`, as a headset compositor does;
/// the mock predicts each frame's display time from it exactly.
///
/// ```
/// use eyelet_xr::FrameClock;
/// let clock = FrameClock::hz(90.0).unwrap();
/// assert_eq!(clock.display_time(90), 1.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameClock {
    /// The predicted display time of frame 0, seconds.
    pub t0: f64,
    /// Seconds between frames.
    pub period: f64,
}

impl Default for FrameClock {
    /// 90 Hz from time 0, the rate of most headsets.
    fn default() -> Self {
        Self {
            t0: 0.0,
            period: 1.0 / 90.0,
        }
    }
}

impl FrameClock {
    /// A clock at `rate` frames per second from time 0. Refused unless `rate` is finite and
    /// positive.
    pub fn hz(rate: f64) -> Result<Self, XrError> {
        if !rate.is_finite() || rate <= 0.0 {
            return Err(XrError::InvalidConfig(format!(
                "frame rate must be finite and positive, got {rate}"
            )));
        }
        Ok(Self {
            t0: 0.0,
            period: 1.0 / rate,
        })
    }

    /// The predicted display time of frame `n`, seconds: `t0 + n · period`, computed from
    /// `n` (not by summing periods), so it does not drift over long runs.
    #[must_use]
    pub fn display_time(&self, n: u64) -> f64 {
        self.t0 + n as f64 * self.period
    }
}
