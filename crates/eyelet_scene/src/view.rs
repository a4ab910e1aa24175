//! The two eye views a headset predicts for a frame, and the render origin near the head.

use bevy_ecs::resource::Resource;
use eyelet_shading::Fov;
use glam::{DAffine3, DQuat, DVec3};

/// Which eye: the index of its layer in the eye targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Eye {
    /// Layer 0.
    Left = 0,
    /// Layer 1.
    Right = 1,
}

/// One eye's predicted pose in world space (metres) and its field of view, as OpenXR's
/// `XrView` gives them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeView {
    /// Where the eye is.
    pub position: DVec3,
    /// Which way it looks: the view looks down its local −Z with +Y up.
    pub orientation: DQuat,
    /// Its four field-of-view angles.
    pub fov: Fov,
}

impl EyeView {
    /// The world-from-view placement of the eye.
    #[must_use]
    pub fn world_from_view(&self) -> DAffine3 {
        DAffine3::from_rotation_translation(self.orientation, self.position)
    }
}

/// Both eyes' views for the frame being rendered, written by the headset each frame.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct StereoView {
    /// Left and right eye, in that order.
    pub eyes: [EyeView; 2],
    /// Near plane distance in metres (the far plane is at infinity).
    pub near: f64,
}

impl StereoView {
    /// Two eyes `ipd` metres apart around `head`, looking along the head's −Z with the same
    /// symmetric field of view.
    #[must_use]
    pub fn from_head(head: DVec3, orientation: DQuat, ipd: f64, fov: Fov) -> Self {
        let half = orientation * DVec3::new(ipd / 2.0, 0.0, 0.0);
        let eye = |position| EyeView {
            position,
            orientation,
            fov,
        };
        Self {
            eyes: [eye(head - half), eye(head + half)],
            near: 0.05,
        }
    }

    /// The midpoint between the eyes.
    #[must_use]
    pub fn head_position(&self) -> DVec3 {
        (self.eyes[0].position + self.eyes[1].position) * 0.5
    }

    /// The mean viewing direction of the two eyes (unit length).
    #[must_use]
    pub fn head_forward(&self) -> DVec3 {
        let f = self.eyes[0].orientation * DVec3::NEG_Z + self.eyes[1].orientation * DVec3::NEG_Z;
        f.try_normalize().unwrap_or(DVec3::NEG_Z)
    }
}

impl Default for StereoView {
    fn default() -> Self {
        Self::from_head(
            DVec3::new(0.0, 1.6, 0.0),
            DQuat::IDENTITY,
            0.063,
            Fov::symmetric(90f64.to_radians(), 90f64.to_radians()),
        )
    }
}

/// The world point that GPU coordinates are relative to, kept near the head so f32 keeps its
/// precision in a large world. It moves only when the head has moved more than
/// `recenter_distance` from it, so static instance data is not re-uploaded every frame.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct RenderOrigin {
    /// The origin in world space, metres.
    pub origin: DVec3,
    /// How far (metres) the head may move before the origin jumps to it.
    pub recenter_distance: f64,
}

impl Default for RenderOrigin {
    fn default() -> Self {
        Self {
            origin: DVec3::ZERO,
            recenter_distance: 256.0,
        }
    }
}

/// Moves the [`RenderOrigin`] to the head when the head is farther than
/// `recenter_distance` from it; otherwise leaves it (and its change tick) alone.
pub fn recenter_render_origin(
    view: bevy_ecs::system::Res<StereoView>,
    mut origin: bevy_ecs::system::ResMut<RenderOrigin>,
) {
    let head = view.head_position();
    if head.distance(origin.origin) > origin.recenter_distance {
        origin.origin = head;
    }
}
