//! The course notes' vector operations that glam does not spell the notes' way.
//!
//! Each is written for `f64` ([`DVec3`](glam::DVec3)) and `f32` ([`Vec3`](glam::Vec3)) by one
//! macro, so both precisions are the same formula.

macro_rules! vector_ops {
    ($t:ty, $v:ty) => {
        use super::*;

        /// The mirror direction of `l` about the unit normal `n`: the notes' `R = 2N(N·L) − L`.
        ///
        /// `l` points *away* from the surface, towards the light (glam's `reflect` takes an
        /// incoming direction instead and returns the negation of this).
        #[must_use]
        #[inline]
        pub fn reflect(n: $v, l: $v) -> $v {
            2.0 * n * n.dot(l) - l
        }

        /// The unit halfway vector between `l` and `v`: `normalize(L + V)`.
        ///
        /// The notes write `H = (L + V) / 2`, which is not unit length unless `L = V`; this is
        /// the intent made exact. Where `|L + V|` is below [`HALFWAY_EPSILON`] (light and view
        /// opposite, or either vector zero) there is no halfway direction and the result is
        /// zero, so `N·H` (and with it Blinn-Phong's highlight) is 0 there.
        #[must_use]
        #[inline]
        pub fn halfway(l: $v, v: $v) -> $v {
            let sum = l + v;
            let len = sum.length();
            if len < HALFWAY_EPSILON as $t || !len.is_finite() {
                <$v>::ZERO
            } else {
                sum / len
            }
        }

        /// The orthogonal projection of `u` on the line along `v`:
        /// `Proj_v u = |u| cos θ · v/|v| = (u·v / |v|²) v`.
        ///
        /// A zero `v` spans no line; the result is then zero. See also [`project_on_unit`].
        #[must_use]
        #[inline]
        pub fn project(u: $v, v: $v) -> $v {
            let vv = v.length_squared();
            if vv == 0.0 || !vv.is_finite() {
                <$v>::ZERO
            } else {
                v * (u.dot(v) / vv)
            }
        }

        /// The projection of `u` on a *unit* vector `v`: the notes' `Proj_v u = (u·v) v`.
        ///
        /// Only valid when `|v| = 1`; see [`project`] for any `v`.
        #[must_use]
        #[inline]
        pub fn project_on_unit(u: $v, v: $v) -> $v {
            v * u.dot(v)
        }

        /// The angle between `u` and `v` in radians, from the notes' `u·v = |u||v| cos θ`.
        ///
        /// The cosine is clamped to [−1, 1] so rounding cannot produce NaN; a zero vector has
        /// no direction and gives an angle of 0.
        #[must_use]
        #[inline]
        pub fn angle_between(u: $v, v: $v) -> $t {
            let denom = u.length() * v.length();
            if denom == 0.0 || !denom.is_finite() {
                return 0.0;
            }
            (u.dot(v) / denom).clamp(-1.0, 1.0).acos()
        }
    };
}

/// Below this length `L + V` has no direction: [`f64::halfway`] returns zero.
pub const HALFWAY_EPSILON: f64 = 1e-6;

/// The operations in `f64`, for the reference renderer.
pub mod f64 {
    use glam::DVec3;
    vector_ops!(f64, DVec3);
}

/// The operations in `f32`, for the GPU path.
pub mod f32 {
    use glam::Vec3;
    vector_ops!(f32, Vec3);
}

#[cfg(test)]
mod tests {
    use super::f64::*;
    use glam::DVec3;

    #[test]
    fn magnitude_of_2_1_minus2_is_3() {
        assert_eq!(DVec3::new(2.0, 1.0, -2.0).length(), 3.0);
    }

    #[test]
    fn notes_angle_example_is_116_3878_degrees_with_cos_minus_4_over_9() {
        let u = DVec3::new(-2.0, 2.0, -1.0);
        let v = DVec3::new(2.0, -1.0, -2.0);
        assert_eq!(u.dot(v), -4.0);
        let cos = u.dot(v) / (u.length() * v.length());
        assert!(
            (cos - (-4.0 / 9.0)).abs() < 1e-15,
            "cos θ = {cos}, expected -4/9"
        );
        let deg = angle_between(u, v).to_degrees();
        assert!(
            (deg - 116.3878).abs() < 1e-4,
            "θ = {deg}°, expected 116.3878°"
        );
    }

    #[test]
    fn unit_projection_agrees_with_general_projection() {
        let u = DVec3::new(-2.0, 2.0, -1.0);
        let v = DVec3::new(2.0, -1.0, -2.0);
        let vu = v.normalize();
        let general = project(u, v);
        let unit = project_on_unit(u, vu);
        assert!(
            (general - unit).length() < 1e-14,
            "general {general}, unit {unit}"
        );
        // And the notes' long form |u| cos θ v/|v|.
        let long = u.length() * angle_between(u, v).cos() * vu;
        assert!(
            (general - long).length() < 1e-14,
            "general {general}, long form {long}"
        );
    }

    #[test]
    fn project_on_zero_vector_is_zero() {
        assert_eq!(project(DVec3::ONE, DVec3::ZERO), DVec3::ZERO);
    }

    #[test]
    fn reflect_follows_notes_convention() {
        let n = DVec3::Y;
        let l = DVec3::new(1.0, 1.0, 0.0).normalize();
        let r = reflect(n, l);
        let expected = DVec3::new(-1.0, 1.0, 0.0).normalize();
        assert!(
            (r - expected).length() < 1e-15,
            "R = {r}, expected {expected}"
        );
        // glam's reflect takes the incoming direction: ours is its negation of -l.
        assert!((r - (-l).reflect(n)).length() < 1e-15);
    }

    #[test]
    fn halfway_is_unit_length_and_zero_for_opposite_vectors() {
        let h = halfway(DVec3::X, DVec3::Y);
        assert!((h.length() - 1.0).abs() < 1e-15, "|H| = {}", h.length());
        assert_eq!(halfway(DVec3::X, -DVec3::X), DVec3::ZERO);
        assert_eq!(halfway(DVec3::ZERO, DVec3::ZERO), DVec3::ZERO);
    }

    #[test]
    fn angle_with_zero_vector_is_zero_and_parallel_vectors_do_not_nan() {
        assert_eq!(angle_between(DVec3::ZERO, DVec3::X), 0.0);
        let a = DVec3::new(1e-3, 3.0, 7.0);
        assert!(angle_between(a, a * 3.0).is_finite());
        assert!(angle_between(a, -a).is_finite());
    }
}
