//! Scripted motion for the mock headset: a [`Pose`] is a place and an orientation, a [`Path`]
//! is poses at keyframe times, sampled with linear position and slerped orientation.
//!
//! A path is a pure function of time, so a mock run is the same on every machine and every
//! run: no wall clock, no accumulated deltas (orientation deltas chained in f32 drift).

use glam::{DQuat, DVec3};

use crate::XrError;

/// A rigid placement in world space: position in metres, orientation as a unit quaternion
/// (the local −Z is forward, +Y up, +X right, as for an OpenXR view).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Where, metres.
    pub position: DVec3,
    /// Which way; unit length.
    pub orientation: DQuat,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// At the origin, looking down −Z.
    pub const IDENTITY: Self = Self {
        position: DVec3::ZERO,
        orientation: DQuat::IDENTITY,
    };

    /// A pose at `position` with `orientation`.
    #[must_use]
    pub fn new(position: DVec3, orientation: DQuat) -> Self {
        Self {
            position,
            orientation,
        }
    }

    /// A pose at `position` turned `yaw` radians about +Y (positive turns left, towards −X).
    #[must_use]
    pub fn from_yaw(position: DVec3, yaw: f64) -> Self {
        Self::new(position, DQuat::from_rotation_y(yaw))
    }

    /// The local −Z axis in world space.
    #[must_use]
    pub fn forward(&self) -> DVec3 {
        self.orientation * DVec3::NEG_Z
    }

    /// The local +X axis in world space.
    #[must_use]
    pub fn right(&self) -> DVec3 {
        self.orientation * DVec3::X
    }

    /// The point `local` (in this pose's frame) in world space.
    #[must_use]
    pub fn transform_point(&self, local: DVec3) -> DVec3 {
        self.position + self.orientation * local
    }

    /// The pose between `self` (`s = 0`) and `other` (`s = 1`): positions linearly,
    /// orientations by slerp along the shorter arc, renormalized. The position is
    /// `a + (b − a)·s`, which is exactly `a` where the two positions are equal (a head
    /// turning in place does not wobble by an ulp).
    #[must_use]
    pub fn interpolate(&self, other: &Self, s: f64) -> Self {
        Self {
            position: self.position + (other.position - self.position) * s,
            orientation: self.orientation.slerp(other.orientation, s).normalize(),
        }
    }
}

/// A pose at a time (seconds since the script's start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keyframe {
    /// Seconds.
    pub time: f64,
    /// The pose at that time.
    pub pose: Pose,
}

/// Poses over time: keyframes sorted by time, linear in position and slerped in orientation
/// between them, held constant before the first and after the last.
///
/// One segment turns along the shorter arc, so a turn of more than half a circle needs
/// keyframes less than 180° apart ([`Path::turn_in_place`] places them).
///
/// ```
/// use eyelet_xr::{Keyframe, Path, Pose};
/// use glam::DVec3;
/// let path = Path::new(vec![
///     Keyframe { time: 0.0, pose: Pose::new(DVec3::ZERO, Default::default()) },
///     Keyframe { time: 2.0, pose: Pose::new(DVec3::new(0.0, 0.0, -2.0), Default::default()) },
/// ])
/// .unwrap();
/// assert_eq!(path.sample(1.0).position, DVec3::new(0.0, 0.0, -1.0));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    keys: Vec<Keyframe>,
}

impl Path {
    /// A path through `keys`. Refused when there is no keyframe, a time or position is not
    /// finite, the times do not strictly increase, or an orientation is not finite and
    /// non-zero (orientations are normalized here, so a sloppy unit quaternion is fine).
    pub fn new(mut keys: Vec<Keyframe>) -> Result<Self, XrError> {
        let bad = |why: String| Err(XrError::InvalidPath(why));
        if keys.is_empty() {
            return bad("a path needs at least one keyframe".into());
        }
        for (i, k) in keys.iter_mut().enumerate() {
            if !k.time.is_finite() || !k.pose.position.is_finite() {
                return bad(format!("keyframe {i}: time and position must be finite"));
            }
            let len = k.pose.orientation.length();
            if !len.is_finite() || len < 1e-9 {
                return bad(format!(
                    "keyframe {i}: orientation must be finite and non-zero"
                ));
            }
            k.pose.orientation = k.pose.orientation.normalize();
        }
        if let Some(i) = keys.windows(2).position(|w| w[1].time <= w[0].time) {
            return bad(format!("keyframe {}: times must strictly increase", i + 1));
        }
        Ok(Self { keys })
    }

    /// Standing at `pose` forever.
    #[must_use]
    pub fn still(pose: Pose) -> Self {
        Self {
            keys: vec![Keyframe { time: 0.0, pose }],
        }
    }

    /// Standing at `position` and turning left about +Y by `angle` radians (negative: right)
    /// at a constant rate over `duration` seconds, starting from looking down −Z. Keyframes
    /// are at most a quarter turn apart so every segment slerps the intended way.
    /// `duration` is clamped to at least a millisecond.
    #[must_use]
    pub fn turn_in_place(position: DVec3, angle: f64, duration: f64) -> Self {
        let duration = if duration.is_finite() {
            duration.max(1e-3)
        } else {
            1e-3
        };
        let angle = if angle.is_finite() { angle } else { 0.0 };
        let steps = ((angle.abs() / std::f64::consts::FRAC_PI_2).ceil() as usize).max(1);
        let keys = (0..=steps)
            .map(|i| {
                let s = i as f64 / steps as f64;
                Keyframe {
                    time: s * duration,
                    pose: Pose::from_yaw(position, s * angle),
                }
            })
            .collect();
        Self { keys }
    }

    /// Walking from `start` along its forward direction, levelled to the horizontal plane,
    /// at `speed` metres per second for `duration` seconds, then standing.
    /// `duration` is clamped to at least a millisecond.
    #[must_use]
    pub fn walk_forward(start: Pose, speed: f64, duration: f64) -> Self {
        let duration = if duration.is_finite() {
            duration.max(1e-3)
        } else {
            1e-3
        };
        let speed = if speed.is_finite() { speed } else { 0.0 };
        let f = start.forward();
        let level = DVec3::new(f.x, 0.0, f.z)
            .try_normalize()
            .unwrap_or(DVec3::NEG_Z);
        let end = Pose::new(start.position + level * speed * duration, start.orientation);
        Self {
            keys: vec![
                Keyframe {
                    time: 0.0,
                    pose: start,
                },
                Keyframe {
                    time: duration,
                    pose: end,
                },
            ],
        }
    }

    /// The keyframes, sorted by time.
    #[must_use]
    pub fn keyframes(&self) -> &[Keyframe] {
        &self.keys
    }

    /// The pose at `time` seconds: exactly a keyframe's pose at its time, interpolated
    /// between keyframes, the first before the start and the last after the end. A
    /// non-finite time gives the first keyframe.
    #[must_use]
    pub fn sample(&self, time: f64) -> Pose {
        let first = self.keys[0];
        let last = self.keys[self.keys.len() - 1];
        if !time.is_finite() || time <= first.time {
            return first.pose;
        }
        if time >= last.time {
            return last.pose;
        }
        // The first keyframe after `time`; one exists and it is not the first.
        let next = self.keys.partition_point(|k| k.time <= time);
        let (a, b) = (self.keys[next - 1], self.keys[next]);
        if time == a.time {
            return a.pose;
        }
        let s = (time - a.time) / (b.time - a.time);
        a.pose.interpolate(&b.pose, s)
    }
}
