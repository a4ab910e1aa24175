//! Where the headset's tracking space sits in the world: the [`TrackingOrigin`] resource.
//! A headset reports the head, eyes and hands in its own space (OpenXR's STAGE, the mock's
//! script); the frame loop places them in the world through this pose before the systems
//! run, so moving the origin moves the player: teleporting, riding, turning with a stick.
//!
//! ```
//! use eyelet_xr::{Pose, TrackingOrigin};
//! use glam::DVec3;
//! let mut origin = TrackingOrigin::default();
//! origin.0.position += DVec3::new(0.0, 0.0, -1.5); // a step ahead
//! let head = origin.place(&Pose::new(DVec3::new(0.0, 1.6, 0.0), Default::default()));
//! assert_eq!(head.position, DVec3::new(0.0, 1.6, -1.5));
//! ```

use bevy_ecs::resource::Resource;

use crate::{FrameViews, Pose};

/// The world pose of the tracking space (identity by default: tracking space is the world).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingOrigin(pub Pose);

impl TrackingOrigin {
    /// `pose` (in tracking space) in the world.
    #[must_use]
    pub fn place(&self, pose: &Pose) -> Pose {
        Pose::new(
            self.0.transform_point(pose.position),
            (self.0.orientation * pose.orientation).normalize(),
        )
    }

    /// `views` (eyes, head and hands in tracking space) in the world. Fields of view, the
    /// near plane, controls and the time are unchanged.
    #[must_use]
    pub fn place_views(&self, views: &FrameViews) -> FrameViews {
        let mut out = *views;
        if self.0 == Pose::IDENTITY {
            return out;
        }
        for eye in &mut out.view.eyes {
            let p = self.place(&Pose::new(eye.position, eye.orientation));
            eye.position = p.position;
            eye.orientation = p.orientation;
        }
        out.input.head = self.place(&views.input.head);
        for hand in &mut out.input.hands {
            hand.grip = self.place(&hand.grip);
            hand.aim = self.place(&hand.aim);
        }
        out
    }
}
