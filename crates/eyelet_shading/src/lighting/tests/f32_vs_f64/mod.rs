//! `f32::shade` against `f64::shade` on the same inputs, and shading never NaN, infinite or
//! negative.

mod cases;

use super::*;
use cases::{accuracy_case, wild_case};

fn surface_to_f32(s: &l64::Surface) -> l32::Surface {
    l32::Surface {
        ka: s.ka.as_vec3(),
        kd: s.kd.as_vec3(),
        ks: s.ks.as_vec3(),
        ns: s.ns as f32,
        emissive: s.emissive.as_vec3(),
    }
}

fn light_to_f32(l: &l64::Light) -> l32::Light {
    l32::Light {
        kind: l.kind,
        radiance: l.radiance.as_vec3(),
        position: l.position.as_vec3(),
        direction: l.direction.as_vec3(),
        range: l.range as f32,
        cos_inner: l.cos_inner as f32,
        cos_outer: l.cos_outer as f32,
    }
}

fn surface_to_f64(s: &l32::Surface) -> l64::Surface {
    l64::Surface {
        ka: s.ka.as_dvec3(),
        kd: s.kd.as_dvec3(),
        ks: s.ks.as_dvec3(),
        ns: f64::from(s.ns),
        emissive: s.emissive.as_dvec3(),
    }
}

fn light_to_f64(l: &l32::Light) -> l64::Light {
    l64::Light {
        kind: l.kind,
        radiance: l.radiance.as_dvec3(),
        position: l.position.as_dvec3(),
        direction: l.direction.as_dvec3(),
        range: f64::from(l.range),
        cos_inner: f64::from(l.cos_inner),
        cos_outer: f64::from(l.cos_outer),
    }
}

/// One shading problem, in f64.
#[derive(Clone, Debug)]
struct Case {
    model: ShadingModel,
    surface: l64::Surface,
    n: DVec3,
    v: DVec3,
    p: DVec3,
    ambient: DVec3,
    lights: Vec<l64::Light>,
}

impl Case {
    /// The same case with every number rounded to f32, so both precisions shade the very
    /// same inputs and a comparison measures the f32 arithmetic alone.
    fn rounded_to_f32(self) -> Self {
        let round = |v: DVec3| v.as_vec3().as_dvec3();
        Case {
            model: self.model,
            surface: surface_to_f64(&surface_to_f32(&self.surface)),
            n: round(self.n),
            v: round(self.v),
            p: round(self.p),
            ambient: round(self.ambient),
            lights: self
                .lights
                .iter()
                .map(|l| light_to_f64(&light_to_f32(l)))
                .collect(),
        }
    }

    fn shade_f64(&self) -> DVec3 {
        l64::shade(
            self.model,
            &self.surface,
            self.n,
            self.v,
            self.p,
            self.ambient,
            &self.lights,
        )
    }

    fn shade_f32(&self) -> Vec3 {
        let lights: Vec<l32::Light> = self.lights.iter().map(light_to_f32).collect();
        l32::shade(
            self.model,
            &surface_to_f32(&self.surface),
            self.n.as_vec3(),
            self.v.as_vec3(),
            self.p.as_vec3(),
            self.ambient.as_vec3(),
            &lights,
        )
    }

    /// The unit direction towards `light` and the unit view direction, in f64.
    fn directions(&self, light: &l64::Light) -> (DVec3, DVec3, DVec3) {
        let n = self.n.normalize_or_zero();
        let v = self.v.normalize_or_zero();
        (n, l64::incident(light, self.p).l, v)
    }

    /// The specular cosine `c` of `light` (`R·V` or `N·H`), or `None` where no specular
    /// term applies (Lambert, Unlit, the unlit side, no halfway direction).
    fn specular_cosine(&self, light: &l64::Light) -> Option<f64> {
        let (n, l, v) = self.directions(light);
        let nl = n.dot(l);
        if nl.is_nan() || nl <= 0.0 {
            return None;
        }
        match self.model {
            ShadingModel::Phong => Some((2.0 * n * n.dot(l) - l).dot(v)),
            ShadingModel::BlinnPhong => {
                let h = (l + v).normalize_or_zero();
                (h != DVec3::ZERO).then(|| n.dot(h))
            }
            ShadingModel::Lambert | ShadingModel::Unlit => None,
        }
    }

    /// Whether the case keeps clear of the model's discontinuities, where a jump between
    /// f32 and f64 is legitimate: the halfway gate `|L + V| ≥ HALFWAY_EPSILON` (Blinn-Phong),
    /// and the clamp `max(c, 0)` for `0 < ns < 1`, where `c^ns` climbs from 0 to nearly 1
    /// within a rounding of `c`. The specular gate on `N·L` is continuous: no filter.
    fn clear_of_gates(&self) -> bool {
        let ns = self.surface.ns;
        self.lights.iter().all(|light| {
            let (n, l, v) = self.directions(light);
            let lit = n.dot(l) > 0.0;
            let halfway_ok =
                !(lit && self.model == ShadingModel::BlinnPhong) || (l + v).length() > 1e-4;
            let clamp_ok = !(ns > 0.0 && ns < 1.0)
                || self.specular_cosine(light).is_none_or(|c| c.abs() > 1e-2);
            halfway_ok && clamp_ok
        })
    }

    /// The per-channel scale the f32 error is measured against (see [`F32_ERROR_FACTOR`]):
    /// `emissive + kA·La + Σ_i Li·a_i·(kD + kS)·κ_i`, with `a_i = 1/max(d, MIN)²` for point
    /// and spot lights (1 for directional), and the condition number
    /// `κ_i = 1 + ns/min(|L + V|, 1) + 1/max(cos_inner − cos_outer, MIN_CONE_COS_DELTA)
    /// + 1.5/SPECULAR_GATE_WIDTH`, the `|L + V|` term only for Blinn-Phong, the `ns` term
    /// (and `kS`) only for models with a specular term, the cone term only for spot lights,
    /// the gate's slope only where `0 < N·L < SPECULAR_GATE_WIDTH`. Unlit: `kD + emissive`.
    fn error_scale(&self) -> DVec3 {
        let s = &self.surface;
        if self.model == ShadingModel::Unlit {
            return s.kd + s.emissive;
        }
        let specular = self.model != ShadingModel::Lambert;
        let k = if specular { s.kd + s.ks } else { s.kd };
        let ns = if specular { s.ns.max(0.0) } else { 0.0 };
        let mut scale = s.emissive + s.ka * self.ambient;
        for light in &self.lights {
            let (n, l, v) = self.directions(light);
            let n_dot_l = n.dot(l);
            let gate = if specular && n_dot_l > 0.0 && n_dot_l < SPECULAR_GATE_WIDTH {
                1.5 / SPECULAR_GATE_WIDTH
            } else {
                0.0
            };
            let halfway = if self.model == ShadingModel::BlinnPhong {
                (l + v).length().clamp(HALFWAY_EPSILON, 1.0)
            } else {
                1.0
            };
            let (a, cone) = match light.kind {
                LightKind::Directional => (1.0, 0.0),
                LightKind::Point | LightKind::Spot => {
                    let d = (light.position - self.p).length().max(MIN_LIGHT_DISTANCE);
                    let cone = if light.kind == LightKind::Spot {
                        1.0 / (light.cos_inner - light.cos_outer).max(MIN_CONE_COS_DELTA)
                    } else {
                        0.0
                    };
                    (1.0 / (d * d), cone)
                }
            };
            scale += light.radiance * a * k * (1.0 + ns / halfway + cone + gate);
        }
        scale
    }
}

/// The bound of `f32::shade` against `f64::shade` on the same (f32-representable) inputs,
/// per channel: `|f32 − f64| ≤ F32_ERROR_FACTOR · f32::EPSILON · error_scale`, where
/// [`Case::error_scale`] weighs each light by its condition number
/// `1 + ns/min(|L + V|, 1) + cone term`.
///
/// For an ordinary light that is an error, relative to the most the light could give, of
/// `(1 + ns)·1.9e-6` (16·ε32). Found by experiment with this file's generators: over
/// 1.5·10⁷ cases the worst was 4.9·ε·scale (Phong, ns ≈ 2900, looking into the highlight:
/// the error does grow with `ns`); 10⁶ grazing Blinn-Phong highlights (L almost in the
/// surface, V near its mirror) gave 1.4·ε·scale with the `1/|L + V|` term and 47 without
/// it. Without the cone term a narrow spot reached 980, and without the 1e-2 limit on the
/// specular cosine for `ns < 1` (the slope of `c^ns` is `ns·c^(ns−1)`) 33 at c ≈ 1e-4,
/// and it grows without limit as c → 0. With the grazing cases (3·10⁶ of them, release
/// build): lights on the specular gate's ramp reached 3.1 with its `1.5/width` term and 69
/// without it; the worst overall was 10.3 (Blinn-Phong, ns ≈ 0.045, c ≈ 0.012, just above
/// that limit). 16 keeps a margin of 1.5 over it and more than three elsewhere.
const F32_ERROR_FACTOR: f64 = 16.0;

proptest! {
    // A fixed seed, so CI never refuses a landing for a case no change of its own made fail;
    // PROPTEST_RNG_SEED (and PROPTEST_CASES) search further.
    #![proptest_config(ProptestConfig {
        cases: 4096,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0xF32_F64),
        ..ProptestConfig::default()
    })]

    /// `f32::shade` stays within [`F32_ERROR_FACTOR`]·ε·[`Case::error_scale`] of
    /// `f64::shade` on the same inputs, away from the gates.
    #[test]
    fn f32_shade_matches_f64_shade_within_the_conditioned_bound(case in accuracy_case()) {
        let expected = case.shade_f64();
        let got = case.shade_f32().as_dvec3();
        let bound = case.error_scale() * (F32_ERROR_FACTOR * f64::from(f32::EPSILON));
        for c in 0..3 {
            let err = (got[c] - expected[c]).abs();
            prop_assert!(
                err <= bound[c],
                "channel {c}: f64 gives {}, f32 gives {} — |Δ| = {err:e} exceeds the bound {:e} \
                 = {F32_ERROR_FACTOR}·ε32·scale ({:.2}·ε32·scale here; the worst seen in \
                 development was 4.9)",
                expected[c],
                got[c],
                bound[c],
                err / (f64::from(f32::EPSILON) * case.error_scale()[c]),
            );
        }
    }

    /// Neither precision ever shades NaN, an infinity or a negative value from finite
    /// inputs with non-negative colours.
    #[test]
    fn shade_is_finite_and_non_negative_for_finite_inputs(case in wild_case()) {
        let got = case.shade_f64();
        prop_assert!(
            got.is_finite() && got.cmpge(DVec3::ZERO).all(),
            "f64: expected a finite, non-negative radiance, got {got}"
        );
        let got = case.shade_f32();
        prop_assert!(
            got.is_finite() && got.cmpge(Vec3::ZERO).all(),
            "f32: expected a finite, non-negative radiance, got {got}"
        );
    }
}
