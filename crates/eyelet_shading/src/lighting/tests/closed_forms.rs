//! Closed forms of the lighting model: Lambert, KHR falloff and cone, mirror highlights.

use super::*;

in_both_precisions! {
    // ---- Closed forms ---------------------------------------------------------

    #[test]
    fn lambert_directional_light_gives_kd_times_radiance_times_cos_theta() {
        let radiance = V::new(2.0, 3.0, 4.0);
        for deg in [0.0, 37.0, 60.0, 89.0] {
            let cos = cos_deg(deg);
            let light = directional(at(deg), radiance);
            let diffuse = l::diffuse_term(V::Y, at(deg));
            assert_close_scalar(diffuse, cos, TOL, &format!("max(N·L, 0) at {deg}°"));
            // Seen from the mirror direction: Lambert still has no highlight.
            let got = shade(ShadingModel::Lambert, &surface(KD, KS, 10.0), V::Y, at(-deg), V::ZERO, &[light]);
            assert_close(got, base() + KD * radiance * cos, TOL, &format!("Lambert at {deg}°"));
        }
    }

    #[test]
    fn range_attenuation_is_15_16_over_d_squared_at_half_range_and_zero_at_and_beyond_range() {
        for d in [0.5, 1.0, 3.0] {
            let got = l::range_attenuation(d, 2.0 * d);
            let expected = (1.0 - 1.0 / 16.0) / (d * d);
            assert_close_scalar(got, expected, TOL, &format!("range_attenuation({d}, {})", 2.0 * d));
            for beyond in [1.0, 1.5, 10.0] {
                let got = l::range_attenuation(d * beyond, d);
                assert!(got == 0.0, "range_attenuation({}, {d}): expected 0, got {got}", d * beyond);
            }
            // No window for an infinite or non-positive range: plain inverse square.
            for range in [T::INFINITY, 0.0, -1.0] {
                let got = l::range_attenuation(d, range);
                assert_close_scalar(got, 1.0 / (d * d), TOL, &format!("range_attenuation({d}, {range})"));
            }
        }
        // Through shade: a point light straight above at d = 1.5.
        let d = 1.5;
        let radiance = V::new(2.0, 3.0, 4.0);
        let s = surface(KD, KS, 10.0);
        let half = point(V::Y * d, radiance, 2.0 * d);
        let got = shade(ShadingModel::Lambert, &s, V::Y, V::Y, V::ZERO, &[half]);
        let expected = base() + KD * radiance * ((1.0 - 1.0 / 16.0) / (d * d));
        assert_close(got, expected, TOL, "point light at half its range");
        for range in [d, 0.5 * d] {
            let got = shade(ShadingModel::Lambert, &s, V::Y, V::Y, V::ZERO, &[point(V::Y * d, radiance, range)]);
            assert_exact(got, base(), &format!("point light at {d} with range {range}"));
        }
    }

    #[test]
    fn light_distance_is_clamped_to_min_light_distance() {
        let clamped = 1.0 / (MIN_DISTANCE * MIN_DISTANCE);
        for d in [0.0, MIN_DISTANCE * 1e-3, MIN_DISTANCE * 0.5, MIN_DISTANCE] {
            let got = l::range_attenuation(d, T::INFINITY);
            assert!(got == clamped, "range_attenuation({d}, ∞): expected 1/MIN² = {clamped}, got {got}");
        }
        let got = l::range_attenuation(2.0 * MIN_DISTANCE, T::INFINITY);
        assert_close_scalar(got, clamped / 4.0, TOL, "range_attenuation(2·MIN, ∞)");
        // Through shade: a point light half the minimum distance above the point.
        let light = point(V::Y * (MIN_DISTANCE * 0.5), V::ONE, T::INFINITY);
        let got = shade(ShadingModel::Lambert, &surface(KD, KS, 10.0), V::Y, V::Y, V::ZERO, &[light]);
        assert_close(got, base() + KD * clamped, TOL, "point light at MIN/2");
    }

    #[test]
    fn spot_factor_is_one_inside_the_inner_cone_zero_outside_the_outer_and_a_quarter_at_the_mid_cosine() {
        let (ci, co) = (cos_deg(20.0), cos_deg(40.0));
        // The ramp divides by cos(inner) − cos(outer): rounding grows by its inverse.
        let ramp_tol = TOL / (ci - co);
        for deg in [0.0, 10.0, 19.9] {
            let got = l::spot_factor(cos_deg(deg), ci, co);
            assert!(got == 1.0, "spot_factor at {deg}° (inner 20°): expected 1, got {got}");
        }
        for deg in [40.1, 45.0, 90.0, 180.0] {
            let got = l::spot_factor(cos_deg(deg), ci, co);
            assert!(got == 0.0, "spot_factor at {deg}° (outer 40°): expected 0, got {got}");
        }
        let got = l::spot_factor(0.5 * (ci + co), ci, co);
        assert_close_scalar(got, 0.25, ramp_tol, "spot_factor at the mid cosine");
        let got = l::spot_factor(co + 0.25 * (ci - co), ci, co);
        assert_close_scalar(got, 1.0 / 16.0, ramp_tol, "spot_factor a quarter up the ramp");

        // Through shade: a spot 2 m above the origin shining down, the point `φ` off
        // its axis on the floor, the normal facing the light (N·L = 1).
        let radiance = V::new(2.0, 3.0, 4.0);
        let position = V::new(0.0, 2.0, 0.0);
        let light = spot(position, -V::Y, radiance, ci, co);
        let mid_deg = (0.5 * (ci + co)).acos().to_degrees();
        for (deg, factor) in [(10.0, 1.0), (45.0, 0.0), (mid_deg, 0.25)] {
            let p = V::new(2.0 * deg.to_radians().tan(), 0.0, 0.0);
            let d = (position - p).length();
            let n = (position - p) / d;
            let got = shade(ShadingModel::Lambert, &surface(KD, KS, 10.0), n, n, p, &[light]);
            let expected = base() + KD * radiance * (factor / (d * d));
            assert_close(got, expected, ramp_tol, &format!("spot light {deg}° off its axis"));
            // The same spot turned to shine away lights nothing behind it.
            let away = spot(position, V::Y, radiance, ci, co);
            let got = shade(ShadingModel::Lambert, &surface(KD, KS, 10.0), n, n, p, &[away]);
            assert_exact(got, base(), &format!("spot light shining away, point {deg}° off its back axis"));
        }
    }

    #[test]
    fn spot_with_equal_inner_and_outer_cones_is_a_finite_hard_edge() {
        let c = cos_deg(30.0);
        let inside = l::spot_factor(c + 2.0 * MIN_CONE, c, c);
        assert!(inside == 1.0, "equal cones, just inside: expected 1, got {inside}");
        let edge = l::spot_factor(c, c, c);
        assert!(edge == 0.0, "equal cones, on the edge: expected 0, got {edge}");
        let outside = l::spot_factor(c - MIN_CONE, c, c);
        assert!(outside == 0.0, "equal cones, just outside: expected 0, got {outside}");
        let ramp = l::spot_factor(c + 0.5 * MIN_CONE, c, c);
        assert_close_scalar(ramp, 0.25, TOL / MIN_CONE, "equal cones, half the minimum ramp in");
        // An inner cone wider than the outer one is no cone at all, but still finite.
        for cos_angle in [-1.0, 0.0, c, 1.0] {
            let got = l::spot_factor(cos_angle, cos_deg(50.0), cos_deg(10.0));
            assert!(got.is_finite() && (0.0..=1.0).contains(&got), "inverted cones at cos {cos_angle}: expected a value in [0, 1], got {got}");
        }
    }

    #[test]
    fn phong_specular_at_the_exact_mirror_direction_is_ks_times_radiance() {
        let radiance = V::new(2.0, 3.0, 4.0);
        for deg in [0.0, 30.0, 75.0] {
            for ns in [1.0, 10.0, 200.0, 10000.0] {
                let what = format!("Phong, L at {deg}°, V at the mirror −{deg}°, ns = {ns}");
                let spec = l::phong_specular(V::Y, at(deg), at(-deg), ns);
                assert_close_scalar(spec, 1.0, TOL * (1.0 + ns), &what);
                let light = directional(at(deg), radiance);
                let got = shade(ShadingModel::Phong, &specular_only(ns), V::Y, at(-deg), V::ZERO, &[light]);
                assert_close(got, KS * radiance, TOL * (1.0 + ns), &what);
            }
        }
    }

    #[test]
    fn blinn_phong_with_the_view_equal_to_a_normal_aligned_light_is_ks() {
        let radiance = V::new(2.0, 3.0, 4.0);
        let light = directional(V::Y, radiance);
        for ns in [0.0, 1.0, 100.0, 10000.0] {
            let got = shade(ShadingModel::BlinnPhong, &specular_only(ns), V::Y, V::Y, V::ZERO, &[light]);
            assert_exact(got, KS * radiance, &format!("Blinn-Phong, N = L = V, ns = {ns}"));
            let got = shade(ShadingModel::BlinnPhong, &surface(KD, KS, ns), V::Y, V::Y, V::ZERO, &[light]);
            assert_close(got, base() + (KD + KS) * radiance, TOL, &format!("Blinn-Phong with diffuse, N = L = V, ns = {ns}"));
        }
    }

    #[test]
    fn blinn_phong_with_the_view_equal_to_an_oblique_light_is_ks_times_cos_theta_to_the_ns() {
        // V = L gives H = L, so N·H = N·L = cos θ.
        for deg in [20.0, 60.0] {
            let light = directional(at(deg), V::ONE);
            for ns in [1.0, 10.0, 100.0] {
                let got = shade(ShadingModel::BlinnPhong, &specular_only(ns), V::Y, at(deg), V::ZERO, &[light]);
                let expected = KS * cos_deg(deg).powf(ns);
                assert_close(got, expected, TOL * (1.0 + ns), &format!("Blinn-Phong, V = L at {deg}°, ns = {ns}"));
            }
        }
    }
}
