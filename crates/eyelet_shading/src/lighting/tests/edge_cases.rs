//! Edge values of the lighting model, each finite and with its expected value.

use super::*;

in_both_precisions! {
    // ---- Edge values ----------------------------------------------------------

    #[test]
    fn light_from_behind_or_grazing_gives_neither_diffuse_nor_specular() {
        let n = V::Y;
        for towards in [at(120.0), V::X] {
            let mirror = 2.0 * n * n.dot(towards) - towards;
            // Ungated, the mirror view would see Phong's full highlight and +Y
            // Blinn-Phong's half one: the gate on N·L is what removes them.
            assert!(l::specular_power(mirror.dot(mirror), 10.0) > 0.99);
            assert!(l::specular_power(n.dot((towards + V::Y).normalize()), 1.0) > 0.49);
            for v in [mirror, V::Y, at(-60.0)] {
                for ns in [0.0, 1.0, 10.0] {
                    let what = format!("N·L = {}, V = {v}, ns = {ns}", n.dot(towards));
                    let s = surface(KD, KS, ns);
                    let light = directional(towards, V::splat(3.0));
                    for model in LIT_MODELS {
                        let got = shade(model, &s, n, v, V::ZERO, &[light]);
                        assert_exact(got, base(), &format!("{model:?}, {what}"));
                    }
                    let phong = l::phong_specular(n, towards, v, ns);
                    assert!(phong == 0.0, "Phong specular, {what}: expected 0, got {phong}");
                    let blinn = l::blinn_phong_specular(n, towards, v, ns);
                    assert!(blinn == 0.0, "Blinn-Phong specular, {what}: expected 0, got {blinn}");
                }
            }
        }
    }

    #[test]
    fn light_opposite_the_view_gives_zero_blinn_phong_specular_and_a_finite_phong_value() {
        let n = V::Y;
        let towards = at(60.0); // N·L = 0.5
        let v = -towards;
        let light = directional(towards, V::ONE);
        for ns in [0.0, 2.0, 100.0] {
            let s = surface(KD, KS, ns);
            // No halfway direction: only the diffuse term, even for ns = 0.
            let blinn = shade(ShadingModel::BlinnPhong, &s, n, v, V::ZERO, &[light]);
            assert_close(blinn, base() + KD * 0.5, TOL, &format!("Blinn-Phong, L = −V, ns = {ns}"));
            let spec = l::blinn_phong_specular(n, towards, v, ns);
            assert!(spec == 0.0, "Blinn-Phong specular at L = −V, ns = {ns}: expected 0, got {spec}");
            // Phong is defined there: R·V = −R·L = 1 − 2(N·L)² = 0.5.
            let phong = shade(ShadingModel::Phong, &s, n, v, V::ZERO, &[light]);
            let half: T = 0.5;
            let expected = base() + KD * 0.5 + KS * half.powf(ns);
            assert_close(phong, expected, TOL * (1.0 + ns), &format!("Phong, L = −V, ns = {ns}"));
        }
        // Within HALFWAY_EPSILON of opposite there is still no halfway direction.
        let v_near = -towards + at(150.0) * (HALFWAY_EPS * 0.25);
        let spec = l::blinn_phong_specular(n, towards, v_near, 0.0);
        assert!(spec == 0.0, "Blinn-Phong specular at |L + V| = ε/4: expected 0, got {spec}");
    }

    /// Views 5° off the highlight under a light at 30°: R·V = cos 5° for Phong and
    /// N·H = cos 5° for Blinn-Phong (H halfway between 30° and −20°).
    fn off_highlight_view(model: ShadingModel) -> V {
        if model == ShadingModel::Phong { at(-35.0) } else { at(-20.0) }
    }

    #[test]
    fn specular_is_finite_for_every_tabled_shininess_and_ns_zero_gives_exactly_ks() {
        let light = directional(at(30.0), V::ONE);
        for model in SPECULAR_MODELS {
            let v = off_highlight_view(model);
            for ns in TABLE {
                let got = shade(model, &specular_only(ns), V::Y, v, V::ZERO, &[light]);
                let what = format!("{model:?}, 5° off the highlight, ns = {ns}");
                if ns == 0.0 {
                    assert_exact(got, KS, &what);
                } else {
                    let expected = KS * cos_deg(5.0).powf(ns);
                    assert_close(got, expected, TOL * (1.0 + ns), &what);
                }
            }
        }
    }

    #[test]
    fn specular_falls_strictly_as_shininess_rises_at_a_fixed_off_highlight_angle() {
        let light = directional(at(30.0), V::ONE);
        for model in SPECULAR_MODELS {
            let v = off_highlight_view(model);
            let mut previous: Option<(T, T)> = None;
            for ns in TABLE {
                let got = shade(model, &specular_only(ns), V::Y, v, V::ZERO, &[light]).x;
                assert!(got.is_finite() && got > 0.0, "{model:?}, ns = {ns}: expected a positive specular, got {got}");
                if let Some((prev_ns, prev)) = previous {
                    assert!(
                        got < prev,
                        "{model:?}: expected the specular at ns = {ns} below {prev} (ns = {prev_ns}), got {got}"
                    );
                }
                previous = Some((ns, got));
            }
        }
    }

    #[test]
    fn negative_shininess_is_treated_as_zero() {
        let light = directional(at(30.0), V::ONE);
        for model in SPECULAR_MODELS {
            for v in [off_highlight_view(model), at(170.0)] {
                let zero = shade(model, &surface(KD, KS, 0.0), V::Y, v, V::ZERO, &[light]);
                for ns in [-0.5, -1.0, -200.0, -10000.0] {
                    let got = shade(model, &surface(KD, KS, ns), V::Y, v, V::ZERO, &[light]);
                    assert_exact(got, zero, &format!("{model:?}, V = {v}, ns = {ns} against ns = 0"));
                }
            }
        }
        for (c, ns) in [(0.5, -1.0), (-0.5, -3.0), (0.0, -0.25)] {
            let got = l::specular_power(c, ns);
            assert!(got == 1.0, "specular_power({c}, {ns}): expected 1, got {got}");
        }
    }

    #[test]
    fn shininess_zero_gives_full_ks_on_the_lit_side_even_where_the_cosine_is_negative() {
        let light = directional(at(30.0), V::ONE);
        // V at 170°: R·V = cos 200° < 0 and N·H = cos 100° < 0, yet N·L > 0.
        let v = at(170.0);
        for model in SPECULAR_MODELS {
            let got = shade(model, &specular_only(0.0), V::Y, v, V::ZERO, &[light]);
            assert_exact(got, KS, &format!("{model:?}, negative cosine, ns = 0"));
            let got = shade(model, &specular_only(1.0), V::Y, v, V::ZERO, &[light]);
            assert_exact(got, V::ZERO, &format!("{model:?}, negative cosine, ns = 1"));
        }
    }

    #[test]
    fn zero_length_normal_gives_only_emissive_plus_ambient() {
        let p = V::new(0.5, 0.0, -0.25);
        let above = p + V::new(0.0, 2.0, 0.0);
        let lights = [
            directional(V::Y, V::splat(3.0)),
            point(above, V::splat(10.0), T::INFINITY),
            spot(above, -V::Y, V::splat(10.0), cos_deg(20.0), cos_deg(40.0)),
        ];
        for model in LIT_MODELS {
            for ns in [0.0, 10.0] {
                let s = surface(KD, KS, ns);
                let lit = shade(model, &s, V::Y, V::Y, p, &lights);
                assert!(lit.cmpgt(base()).all(), "{model:?}: with N = +Y the lights should add to {}, got {lit}", base());
                let got = shade(model, &s, V::ZERO, V::Y, p, &lights);
                assert_exact(got, base(), &format!("{model:?}, N = 0, ns = {ns}"));
            }
        }
    }

    #[test]
    fn light_exactly_at_the_shaded_point_is_finite_and_adds_nothing() {
        let p = V::new(1.0, 2.0, 3.0);
        let other = directional(at(30.0), V::ONE);
        let at_point = [
            point(p, V::splat(5.0), T::INFINITY),
            point(p, V::splat(5.0), 1.0),
            spot(p, -V::Y, V::splat(5.0), cos_deg(20.0), cos_deg(40.0)),
        ];
        for light in at_point {
            let inc = l::incident(&light, p);
            assert!(
                inc.l == V::ZERO && inc.scale.is_finite(),
                "{:?} at the point: expected no direction and a finite scale, got l = {}, scale = {}",
                light.kind, inc.l, inc.scale
            );
            for model in LIT_MODELS {
                for ns in [0.0, 10.0] {
                    let s = surface(KD, KS, ns);
                    let what = format!("{model:?}, {:?} light at the point, ns = {ns}", light.kind);
                    let alone = shade(model, &s, V::Y, V::Y, p, &[light]);
                    assert_exact(alone, base(), &what);
                    let with_other = shade(model, &s, V::Y, V::Y, p, &[light, other]);
                    let other_only = shade(model, &s, V::Y, V::Y, p, &[other]);
                    assert_exact(with_other, other_only, &format!("{what}, beside a directional light"));
                }
            }
        }
    }

    #[test]
    fn non_unit_normal_and_view_are_renormalized() {
        let p = V::new(0.25, -0.5, 1.0);
        let n = V::new(0.2, 1.0, 0.1);
        let v = V::new(0.3, 0.8, 0.5);
        let lights = [
            directional(at(30.0), V::ONE),
            point(p + V::new(0.5, 2.0, 0.0), V::splat(4.0), T::INFINITY),
        ];
        let ns = 32.0;
        let s = surface(KD, KS, ns);
        for model in LIT_MODELS {
            let expected = shade(model, &s, n.normalize(), v.normalize(), p, &lights);
            for (n_scale, v_scale) in [(3.7, 0.2), (0.05, 12.0)] {
                let got = shade(model, &s, n * n_scale, v * v_scale, p, &lights);
                let what = format!("{model:?}, |N| = {}, |V| = {}", (n * n_scale).length(), (v * v_scale).length());
                assert_close(got, expected, TOL * (1.0 + ns), &what);
            }
        }
    }

    #[test]
    fn no_lights_gives_emissive_plus_ambient() {
        for model in LIT_MODELS {
            for n in [V::Y, V::ZERO, V::new(3.0, 4.0, 0.0)] {
                let got = shade(model, &surface(KD, KS, 10.0), n, V::Y, V::ZERO, &[]);
                assert_exact(got, base(), &format!("{model:?}, N = {n}, no lights"));
            }
        }
    }

    #[test]
    fn sixty_four_lights_sum_to_the_sum_of_their_single_light_results() {
        let p = V::new(0.25, -0.5, 1.0);
        let n = V::new(0.2, 1.0, 0.1).normalize();
        let v = V::new(0.3, 0.8, 0.5).normalize();
        let lights = sixty_four_lights(p);
        assert_eq!(lights.len(), 64);
        for model in LIT_MODELS {
            let s = surface(KD, KS, 32.0);
            let all = shade(model, &s, n, v, p, &lights);
            let mut sum = base();
            let mut reaching = 0;
            for light in &lights {
                let single = shade(model, &s, n, v, p, std::slice::from_ref(light));
                if single != base() {
                    reaching += 1;
                }
                sum += single - base();
            }
            assert!(reaching >= 32, "{model:?}: only {reaching} of 64 lights reach the point");
            assert_close(all, sum, SUM_TOL, &format!("{model:?}, 64 lights against 64 single-light results"));
        }
    }

    #[test]
    fn unlit_returns_kd_plus_emissive_regardless_of_lights() {
        let p = V::new(0.25, -0.5, 1.0);
        let s = l::Surface {
            ka: KA,
            kd: KD,
            ks: KS,
            ns: -3.0,
            emissive: EMISSIVE,
        };
        let many = sixty_four_lights(p);
        let sets: [&[l::Light]; 4] = [
            &[],
            &[directional(V::Y, V::splat(3.0))],
            &many,
            &[point(p, V::ONE, T::INFINITY)],
        ];
        for lights in sets {
            for n in [V::Y, V::ZERO] {
                for v in [V::Y, V::ZERO] {
                    let got = shade(ShadingModel::Unlit, &s, n, v, p, lights);
                    assert_exact(got, KD + EMISSIVE, &format!("Unlit, {} lights, N = {n}, V = {v}", lights.len()));
                }
            }
            for light in lights {
                let got = l::shade_light(ShadingModel::Unlit, &s, V::Y, V::Y, p, light);
                assert_exact(got, V::ZERO, "Unlit, one light's contribution");
            }
        }
    }

    #[test]
    fn expose_clamps_to_the_unit_interval_and_maps_nan_to_zero() {
        let cases = [
            (V::new(-1.0, 0.25, 3.0), 1.0, V::new(0.0, 0.25, 1.0)),
            (V::new(T::NAN, T::INFINITY, T::NEG_INFINITY), 1.0, V::new(0.0, 1.0, 0.0)),
            (V::new(0.25, 0.5, 1.0), 2.0, V::new(0.5, 1.0, 1.0)),
            (V::new(0.25, 0.5, 1.0), 0.5, V::new(0.125, 0.25, 0.5)),
            (V::new(0.25, -0.5, 1.0), T::NAN, V::ZERO),
            (V::new(0.0, 1.0, -1.0), T::INFINITY, V::new(0.0, 1.0, 0.0)),
            (V::new(-0.0, 1.0, 0.5), 0.0, V::ZERO),
        ];
        for (radiance, exposure, expected) in cases {
            let got = l::expose(radiance, exposure);
            assert_exact(got, expected, &format!("expose({radiance}, {exposure})"));
        }
    }
}
