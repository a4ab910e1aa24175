//! The specular gate: a smooth ramp of `N·L` from 0 to [`SPECULAR_GATE_WIDTH`], so that a
//! light in a surface's plane, whose `N·L` is rounding noise around 0, cannot speckle.

use super::*;

in_both_precisions! {
    const WIDTH: T = SPECULAR_GATE_WIDTH as T;

    /// The light at elevation `rad` above the +Y surface (in the XY plane, from +X):
    /// `N·L = sin(rad)`.
    fn elevated(rad: T) -> V {
        V::new(rad.cos(), rad.sin(), 0.0)
    }

    /// The view that sees `model`'s full highlight of a light from `towards`: the mirror
    /// direction, where `R·V = 1` and `H = N`.
    fn mirror_of(towards: V) -> V {
        V::new(-towards.x, towards.y, -towards.z)
    }

    fn specular(model: ShadingModel, towards: V, v: V, ns: T) -> T {
        match model {
            ShadingModel::Phong => l::phong_specular(V::Y, towards, v, ns),
            _ => l::blinn_phong_specular(V::Y, towards, v, ns),
        }
    }

    #[test]
    fn specular_gate_is_zero_up_to_n_dot_l_zero_one_from_the_width_and_smoothstep_between() {
        for x in [T::NEG_INFINITY, -1.0, -WIDTH, -T::MIN_POSITIVE, -0.0, 0.0, T::NAN] {
            let got = l::specular_gate(x);
            assert!(got == 0.0, "specular_gate({x}): expected 0, got {got}");
        }
        for x in [WIDTH, WIDTH * 1.5, 0.5, 1.0, 2.0, T::INFINITY] {
            let got = l::specular_gate(x);
            assert!(got == 1.0, "specular_gate({x}): expected 1, got {got}");
        }
        // t²(3 − 2t) at t = 1/4, 1/2, 3/4.
        for (t, expected) in [(0.25, 0.15625), (0.5, 0.5), (0.75, 0.84375)] {
            let got = l::specular_gate(t * WIDTH);
            assert_close_scalar(got, expected, TOL, &format!("specular_gate({t}·width)"));
        }
    }

    #[test]
    fn specular_gate_is_monotone_and_no_steeper_than_1_5_over_the_width() {
        // 4001 samples over [−width, 2·width], 0 and the width among them.
        let step = WIDTH / 1000.0;
        let mut previous = l::specular_gate(-WIDTH);
        for i in 1..=3000 {
            let x = -WIDTH + step * i as T;
            let got = l::specular_gate(x);
            assert!(
                got >= previous,
                "specular_gate({x}) = {got}: expected at least {previous}, the value one step below"
            );
            let bound = 1.5 * step / WIDTH * (1.0 + 1e-3) + TOL;
            assert!(
                got - previous <= bound,
                "specular_gate rises by {} over one step to {x}: expected at most {bound}",
                got - previous
            );
            previous = got;
        }
        assert!(previous == 1.0, "specular_gate(2·width): expected 1, got {previous}");
    }

    #[test]
    fn light_in_the_surface_plane_gives_no_highlight_whatever_the_rounding_of_n_dot_l() {
        // A light meant to lie in the plane has N·L of a rounding, of either sign.
        for model in SPECULAR_MODELS {
            for n_dot_l in [-1e-6, -1e-7, -1e-12, 0.0, 1e-12, 1e-7, 1e-6] {
                let towards = elevated(n_dot_l);
                for ns in [0.0, 1.0, 64.0, 200.0] {
                    let got = specular(model, towards, mirror_of(towards), ns);
                    // gate(x) ≤ 3(x/width)².
                    assert!(
                        (0.0..=1e-7).contains(&got),
                        "{model:?}, N·L = {n_dot_l:e}, ns = {ns}, viewed from the mirror \
                         direction: expected specular at most 1e-7, got {got}"
                    );
                }
            }
        }
    }

    #[test]
    fn grazing_light_moved_by_a_rounding_changes_specular_by_no_more_than_the_gate_slope_allows() {
        // Light elevations across the ramp and either side of it, each seen from its own
        // mirror direction (the full highlight), then moved by a tiny angle `delta` towards
        // the normal: the specular may change by the gate's slope times the change of N·L,
        // plus the highlight's own change (`ns·δ²`, negligible) and rounding.
        let delta: T = if T::EPSILON < 1e-10 { 1e-9 } else { 1e-6 };
        for model in SPECULAR_MODELS {
            for ns in [0.0, 1.0, 64.0, 200.0] {
                for i in -300..=300 {
                    let rad = WIDTH * i as T / 100.0;
                    let (from, to) = (elevated(rad), elevated(rad + delta));
                    let v = mirror_of(from);
                    let (a, b) = (specular(model, from, v, ns), specular(model, to, v, ns));
                    let change = (b - a).abs();
                    let bound = 1.5 * (to.y - from.y).abs() / WIDTH * (1.0 + 1e-3)
                        + ns * delta * delta
                        + 4.0 * TOL * (1.0 + ns);
                    assert!(
                        change <= bound,
                        "{model:?}, ns = {ns}: moving the light from N·L = {:e} to {:e} changes \
                         the specular from {a} to {b}; expected a change of at most {bound:e}",
                        from.y,
                        to.y
                    );
                }
            }
        }
    }

    #[test]
    fn grazing_light_at_or_above_the_gate_width_keeps_the_full_specular() {
        // At N·L = width and above, gating changes nothing: the specular is the power alone.
        for model in SPECULAR_MODELS {
            for n_dot_l in [WIDTH, 2.0 * WIDTH, 0.1, 0.5] {
                let towards = elevated(n_dot_l.asin());
                let v = mirror_of(towards) + V::new(0.0, 0.0, 0.05);
                let v = v.normalize();
                let c = if model == ShadingModel::Phong {
                    (2.0 * V::Y * towards.y - towards).dot(v)
                } else {
                    (towards + v).normalize().y
                };
                for ns in [1.0, 64.0] {
                    let got = specular(model, towards, v, ns);
                    let expected = l::specular_power(c, ns);
                    assert_close_scalar(
                        got,
                        expected,
                        TOL * (1.0 + ns),
                        &format!("{model:?}, N·L = {n_dot_l}, ns = {ns}"),
                    );
                }
            }
        }
    }
}
