//! The texture maps that change a surface before it is lit: the tangent-space normal map,
//! the occlusion map and the emissive texture (glTF's rules), in both precisions.
//!
//! ```text
//! m  = (2·texel.rgb − 1) · (scale, scale, 1)          the map's normal, tangent space
//! t  = normalize(T − N(N·T))                          Gram-Schmidt against the normal
//! B  = sign(w) · (N × t)                              w: the tangent's handedness
//! N' = normalize(t·m.x + B·m.y + N·m.z)               the shading normal
//! kA' = kA · (1 + strength · (ao − 1))                occlusion: the ambient term only
//! emissive' = emissive · texel.rgb                    emissive texture (sRGB, decoded)
//! ```
//!
//! Degenerate input keeps the geometric normal `N`: a zero `N`, a tangent that is zero or
//! parallel to `N`, and a zero-length map normal (`m = 0`; t, B and N are orthonormal, so nothing
//! else cancels) give `N` back, so shading stays finite. A mirroring placement flips the bitangent
//! (the cross product of transformed vectors changes sign with the determinant); the caller
//! folds that into `w`.

macro_rules! surface_maps {
    ($t:ty, $v:ty, $v4:ty) => {
        /// The map's tangent-space normal from a linear texel: `(2·rgb − 1)·(scale, scale, 1)`.
        #[must_use]
        #[inline]
        pub fn map_normal(texel: $v, scale: $t) -> $v {
            (texel * 2.0 - 1.0) * <$v>::new(scale, scale, 1.0)
        }

        /// The shading normal for unit (or zero) geometric normal `n`, interpolated tangent
        /// `tangent` (xyz; w's sign is the handedness, 0 counts as +1) and map normal `m`
        /// ([`map_normal`]): unit length, or `n` where the input is degenerate (see the
        /// module docs).
        #[must_use]
        #[inline]
        pub fn perturb_normal(n: $v, tangent: $v4, m: $v) -> $v {
            if n == <$v>::ZERO {
                return n;
            }
            let t3 = tangent.truncate();
            let t = (t3 - n * n.dot(t3)).normalize_or_zero();
            if t == <$v>::ZERO {
                return n;
            }
            let sign = if tangent.w < 0.0 { -1.0 } else { 1.0 };
            let b = n.cross(t) * sign;
            let p = (t * m.x + b * m.y + n * m.z).normalize_or_zero();
            if p == <$v>::ZERO { n } else { p }
        }

        /// The factor occlusion puts on the ambient term: `1 + strength·(ao − 1)`.
        #[must_use]
        #[inline]
        pub fn occlusion_factor(ao: $t, strength: $t) -> $t {
            1.0 + strength * (ao - 1.0)
        }
    };
}

/// The maps in `f64`, for the reference renderer.
pub mod f64 {
    use glam::{DVec3, DVec4};
    surface_maps!(f64, DVec3, DVec4);
}

/// The maps in `f32`, as `shaders/fragment.wgsl` evaluates them.
pub mod f32 {
    use glam::{Vec3, Vec4};
    surface_maps!(f32, Vec3, Vec4);
}

#[cfg(test)]
mod tests {
    use super::f64::*;
    use glam::{DVec3, DVec4};

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).abs().max_element() < 1e-12
    }

    #[test]
    fn a_flat_map_texel_leaves_the_normal_as_it_is() {
        // (0.5, 0.5, 1) is the map's "straight up" (128/255 is not exactly 0.5).
        let m = map_normal(DVec3::new(0.5, 0.5, 1.0), 1.0);
        let n = perturb_normal(DVec3::Z, DVec4::new(1.0, 0.0, 0.0, 1.0), m);
        assert!(close(n, DVec3::Z), "expected +Z, got {n}");
    }

    #[test]
    fn map_x_tilts_towards_the_tangent_and_y_towards_the_bitangent() {
        let t = DVec4::new(1.0, 0.0, 0.0, 1.0);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let x = perturb_normal(DVec3::Z, t, DVec3::new(1.0, 0.0, 1.0));
        assert!(close(x, DVec3::new(s, 0.0, s)), "x: got {x}");
        // B = N × T = Z × X = +Y; with w = −1 it is −Y.
        let y = perturb_normal(DVec3::Z, t, DVec3::new(0.0, 1.0, 1.0));
        assert!(close(y, DVec3::new(0.0, s, s)), "y: got {y}");
        let left = perturb_normal(
            DVec3::Z,
            DVec4::new(1.0, 0.0, 0.0, -1.0),
            DVec3::new(0.0, 1.0, 1.0),
        );
        assert!(close(left, DVec3::new(0.0, -s, s)), "w = −1: got {left}");
    }

    #[test]
    fn scale_multiplies_the_maps_x_and_y_only() {
        let m = map_normal(DVec3::new(1.0, 0.0, 0.75), 0.5);
        assert!(close(m, DVec3::new(0.5, -0.5, 0.5)), "got {m}");
        let flat = map_normal(DVec3::new(1.0, 1.0, 1.0), 0.0);
        assert!(
            close(flat, DVec3::new(0.0, 0.0, 1.0)),
            "scale 0: got {flat}"
        );
    }

    #[test]
    fn the_tangent_is_orthogonalised_against_the_normal() {
        // A tangent leaning into the normal acts as its perpendicular part.
        let lean = perturb_normal(
            DVec3::Z,
            DVec4::new(1.0, 0.0, 5.0, 1.0),
            DVec3::new(1.0, 0.0, 0.0),
        );
        assert!(close(lean, DVec3::X), "got {lean}");
    }

    #[test]
    fn degenerate_input_falls_back_to_the_geometric_normal() {
        let n = DVec3::new(0.0, 0.6, 0.8);
        let cases = [
            ("zero tangent", DVec4::ZERO, DVec3::new(1.0, 0.0, 1.0)),
            (
                "tangent along the normal",
                n.extend(1.0),
                DVec3::new(1.0, 0.0, 1.0),
            ),
            (
                "zero map normal",
                DVec4::new(1.0, 0.0, 0.0, 1.0),
                DVec3::ZERO,
            ),
        ];
        for (what, t, m) in cases {
            let got = perturb_normal(n, t, m);
            assert!(close(got, n), "{what}: expected {n}, got {got}");
        }
        assert_eq!(perturb_normal(DVec3::ZERO, DVec4::X, DVec3::Z), DVec3::ZERO);
        let nan = perturb_normal(n, DVec4::new(f64::NAN, 0.0, 0.0, 1.0), DVec3::Z);
        assert!(nan.is_finite(), "NaN tangent: got {nan}");
    }

    #[test]
    fn occlusion_scales_with_strength() {
        assert_eq!(occlusion_factor(0.25, 1.0), 0.25);
        assert_eq!(occlusion_factor(0.25, 0.0), 1.0);
        assert_eq!(occlusion_factor(0.25, 0.5), 0.625);
    }

    #[test]
    fn f32_follows_f64() {
        let n = DVec3::new(0.3, 0.4, 0.866).normalize();
        let t = DVec4::new(0.9, -0.2, 0.1, -1.0);
        let m = map_normal(DVec3::new(0.7, 0.2, 0.9), 1.3);
        let want = perturb_normal(n, t, m);
        let got = super::f32::perturb_normal(
            n.as_vec3(),
            t.as_vec4(),
            super::f32::map_normal(glam::Vec3::new(0.7, 0.2, 0.9), 1.3),
        );
        assert!(
            (got.as_dvec3() - want).abs().max_element() < 1e-6,
            "f64 {want}, f32 {got}"
        );
    }
}
