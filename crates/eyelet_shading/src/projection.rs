//! Per-eye projections: OpenXR's four asymmetric field-of-view angles, reversed-Z and an
//! infinite far plane, in wgpu's clip space (x right and y up in [−1, 1], z in [0, 1]).
//!
//! The view space is right-handed and looks down −Z. A point at distance `near` maps to
//! depth 1 and a point at infinity to depth 0, so the depth buffer is cleared to 0 and
//! tested with `Greater`: reversed-Z spends the float's precision where perspective needs it.

use glam::{DMat4, DVec4, Mat4};

/// A view's field of view as OpenXR gives it: four angles in radians from the view axis.
/// `angle_left` and `angle_down` are negative for a view that spans the axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fov {
    /// Angle of the left edge (negative to the left).
    pub angle_left: f64,
    /// Angle of the right edge.
    pub angle_right: f64,
    /// Angle of the top edge.
    pub angle_up: f64,
    /// Angle of the bottom edge (negative below).
    pub angle_down: f64,
}

impl Fov {
    /// A symmetric field of view with the given full horizontal and vertical angles.
    #[must_use]
    pub fn symmetric(horizontal: f64, vertical: f64) -> Self {
        Self {
            angle_left: -horizontal / 2.0,
            angle_right: horizontal / 2.0,
            angle_up: vertical / 2.0,
            angle_down: -vertical / 2.0,
        }
    }

    /// Whether every angle is finite, inside (−90°, 90°), and each pair spans a positive
    /// width. A projection built from anything else is degenerate.
    #[must_use]
    pub fn is_valid(&self) -> bool {
        let lim = std::f64::consts::FRAC_PI_2;
        let ok = |a: f64| a.is_finite() && a.abs() < lim;
        ok(self.angle_left)
            && ok(self.angle_right)
            && ok(self.angle_up)
            && ok(self.angle_down)
            && self.angle_right > self.angle_left
            && self.angle_up > self.angle_down
    }

    /// The tangents `(left, right, up, down)` of the four angles.
    #[must_use]
    pub fn tangents(&self) -> (f64, f64, f64, f64) {
        (
            self.angle_left.tan(),
            self.angle_right.tan(),
            self.angle_up.tan(),
            self.angle_down.tan(),
        )
    }
}

/// The clip-from-view matrix for `fov` with reversed-Z, an infinite far plane and the given
/// near distance (metres, > 0), in f64.
///
/// `clip = (2x/(r−l) + z(r+l)/(r−l), 2y/(u−d) + z(u+d)/(u−d), near, −z)` where `l, r, u, d`
/// are the tangents of the four angles.
#[must_use]
pub fn reverse_z_infinite(fov: &Fov, near: f64) -> DMat4 {
    let (l, r, u, d) = fov.tangents();
    let w = r - l;
    let h = u - d;
    DMat4::from_cols(
        DVec4::new(2.0 / w, 0.0, 0.0, 0.0),
        DVec4::new(0.0, 2.0 / h, 0.0, 0.0),
        DVec4::new((r + l) / w, (u + d) / h, 0.0, -1.0),
        DVec4::new(0.0, 0.0, near, 0.0),
    )
}

/// [`reverse_z_infinite`] in f32, for the GPU's view uniforms.
#[must_use]
pub fn reverse_z_infinite_f32(fov: &Fov, near: f64) -> Mat4 {
    reverse_z_infinite(fov, near).as_mat4()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn project(m: &DMat4, p: DVec3) -> DVec3 {
        let c = *m * p.extend(1.0);
        c.truncate() / c.w
    }

    #[test]
    fn asymmetric_fov_edges_map_to_clip_edges() {
        let fov = Fov {
            angle_left: -0.9,
            angle_right: 0.6,
            angle_up: 0.7,
            angle_down: -0.8,
        };
        let m = reverse_z_infinite(&fov, 0.1);
        let z = -5.0;
        let right = project(&m, DVec3::new(fov.angle_right.tan() * 5.0, 0.0, z));
        let left = project(&m, DVec3::new(fov.angle_left.tan() * 5.0, 0.0, z));
        let up = project(&m, DVec3::new(0.0, fov.angle_up.tan() * 5.0, z));
        let down = project(&m, DVec3::new(0.0, fov.angle_down.tan() * 5.0, z));
        for (got, want) in [(right.x, 1.0), (left.x, -1.0), (up.y, 1.0), (down.y, -1.0)] {
            assert!(
                (got - want).abs() < 1e-12,
                "edge maps to {got}, expected {want}"
            );
        }
    }

    #[test]
    fn reverse_z_maps_near_to_one_and_infinity_towards_zero() {
        let m = reverse_z_infinite(&Fov::symmetric(1.5, 1.5), 0.05);
        assert!((project(&m, DVec3::new(0.0, 0.0, -0.05)).z - 1.0).abs() < 1e-15);
        let far = project(&m, DVec3::new(0.0, 0.0, -1e12)).z;
        assert!(far > 0.0 && far < 1e-12, "depth at 1e12 m is {far}");
        // Nearer is greater: the depth test is Greater.
        let a = project(&m, DVec3::new(0.0, 0.0, -1.0)).z;
        let b = project(&m, DVec3::new(0.0, 0.0, -2.0)).z;
        assert!(a > b, "depth at 1 m ({a}) should exceed depth at 2 m ({b})");
    }

    #[test]
    fn point_behind_the_eye_has_negative_w() {
        let m = reverse_z_infinite(&Fov::symmetric(1.5, 1.5), 0.1);
        let c = m * DVec3::new(0.0, 0.0, 1.0).extend(1.0);
        assert!(c.w < 0.0, "w = {}", c.w);
    }

    #[test]
    fn invalid_fov_is_reported() {
        assert!(Fov::symmetric(1.0, 1.0).is_valid());
        assert!(!Fov::symmetric(0.0, 1.0).is_valid());
        assert!(!Fov::symmetric(4.0, 1.0).is_valid());
        assert!(
            !Fov {
                angle_left: f64::NAN,
                ..Fov::symmetric(1.0, 1.0)
            }
            .is_valid()
        );
    }
}
