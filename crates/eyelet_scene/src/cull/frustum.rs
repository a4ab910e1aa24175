//! One eye's view volume as planes, and the same planes prepared for testing many boxes.

use glam::{DVec3, DVec4};

use crate::{EyeView, WorldBounds};

/// One eye's view volume as five inward-facing planes `(n, d)` with `n·p + d ≥ 0` inside:
/// near, left, right, top, bottom (the far plane is at infinity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    /// The planes, world space.
    pub planes: [DVec4; 5],
}

impl Frustum {
    /// The frustum of `eye` with the near plane at `near` metres.
    #[must_use]
    pub fn from_eye(eye: &EyeView, near: f64) -> Self {
        let f = eye.fov;
        let q = eye.orientation;
        let plane = |n_view: DVec3, through: DVec3| {
            let n = (q * n_view).normalize();
            n.extend(-n.dot(through))
        };
        let p = eye.position;
        let forward = q * DVec3::NEG_Z;
        Self {
            planes: [
                plane(DVec3::NEG_Z, p + forward * near),
                plane(DVec3::new(f.angle_left.cos(), 0.0, f.angle_left.sin()), p),
                plane(
                    DVec3::new(-f.angle_right.cos(), 0.0, -f.angle_right.sin()),
                    p,
                ),
                plane(DVec3::new(0.0, -f.angle_up.cos(), -f.angle_up.sin()), p),
                plane(DVec3::new(0.0, f.angle_down.cos(), f.angle_down.sin()), p),
            ],
        }
    }

    /// Whether the box `bounds` is at least partly inside (conservative: a box near a corner
    /// may be kept although outside).
    #[must_use]
    pub fn intersects(&self, bounds: &WorldBounds) -> bool {
        self.planes.iter().all(|pl| {
            let n = pl.truncate();
            let r = bounds.half_extents.dot(n.abs());
            n.dot(bounds.center) + pl.w >= -r
        })
    }
}

/// A [`Frustum`] prepared for testing many boxes: each plane's normal and its absolute
/// value taken once, the arithmetic of [`Frustum::intersects`] otherwise unchanged (so the
/// answers are the same, bit for bit).
#[derive(Clone, Copy)]
pub(super) struct Prepared {
    pub(super) n: [DVec3; 5],
    pub(super) abs: [DVec3; 5],
    pub(super) w: [f64; 5],
}

impl Prepared {
    pub(super) fn new(f: &Frustum) -> Self {
        let n = f.planes.map(|p| p.truncate());
        Self {
            n,
            abs: n.map(DVec3::abs),
            w: f.planes.map(|p| p.w),
        }
    }

    #[inline]
    pub(super) fn intersects(&self, bounds: &WorldBounds) -> bool {
        (0..5).all(|i| {
            let r = bounds.half_extents.dot(self.abs[i]);
            self.n[i].dot(bounds.center) + self.w[i] >= -r
        })
    }
}
