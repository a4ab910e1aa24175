//! The generators of [`Case`]s: unit vectors, colours, positions, shininess, ranges,
//! lights near a point, materials, views, and the two kinds of case built from them.

use super::*;

fn unit_vector() -> impl Strategy<Value = DVec3> {
    (-1.0f64..=1.0, 0.0f64..std::f64::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

fn colour(max: f64) -> impl Strategy<Value = DVec3> {
    (0.0..=max, 0.0..=max, 0.0..=max).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn position(extent: f64) -> impl Strategy<Value = DVec3> {
    (-extent..=extent, -extent..=extent, -extent..=extent).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// Shininess in [0, 10000]: 0 itself, uniform, and log-uniform from 1e-4 up.
fn shininess() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        0.0f64..=10000.0,
        (-4.0f64..=4.0).prop_map(|e| 10f64.powf(e)),
    ]
}

/// A range: none (∞, 0, −1) or a factor of the light's distance (applied by the caller).
fn range_factor() -> impl Strategy<Value = f64> {
    prop_oneof![Just(f64::INFINITY), Just(0.0), Just(-1.0), 0.3f64..=4.0]
}

fn scaled_range(factor: f64, d: f64) -> f64 {
    if factor.is_finite() && factor > 0.0 {
        factor * d
    } else {
        factor
    }
}

/// A directional, point or spot light; point and spot lights 1 cm to 10 m from `p`, spots
/// aimed roughly at `p` with cones from 1° to 86° (some as narrow as MIN_CONE_COS_DELTA).
fn light_near(p: DVec3) -> impl Strategy<Value = l64::Light> {
    let directional = (unit_vector(), colour(10.0)).prop_map(|(direction, radiance)| l64::Light {
        kind: LightKind::Directional,
        radiance,
        position: DVec3::ZERO,
        direction,
        range: f64::INFINITY,
        cos_inner: 1.0,
        cos_outer: 0.0,
    });
    let point = (unit_vector(), -2.0f64..=1.0, range_factor(), colour(100.0)).prop_map(
        move |(u, log_d, range, radiance)| {
            let d = 10f64.powf(log_d);
            l64::Light {
                kind: LightKind::Point,
                radiance,
                position: p + u * d,
                direction: DVec3::ZERO,
                range: scaled_range(range, d),
                cos_inner: 1.0,
                cos_outer: 0.0,
            }
        },
    );
    let spot = (
        (unit_vector(), -2.0f64..=1.0, range_factor(), colour(100.0)),
        (unit_vector(), 0.0f64..=1.0, 0.02f64..=1.5, 0.0f64..=1.0),
    )
        .prop_map(
            move |((u, log_d, range, radiance), (w, spread, outer, inner_fraction))| {
                let d = 10f64.powf(log_d);
                l64::Light {
                    kind: LightKind::Spot,
                    radiance,
                    position: p + u * d,
                    direction: (-u + w * spread).try_normalize().unwrap_or(-u),
                    range: scaled_range(range, d),
                    cos_inner: (outer * inner_fraction).cos(),
                    cos_outer: outer.cos(),
                }
            },
        );
    prop_oneof![directional, point, spot]
}

fn model() -> impl Strategy<Value = ShadingModel> {
    prop_oneof![
        Just(ShadingModel::Lambert),
        Just(ShadingModel::Phong),
        Just(ShadingModel::BlinnPhong),
        Just(ShadingModel::Unlit),
    ]
}

fn material() -> impl Strategy<Value = l64::Surface> {
    (
        colour(1.0),
        colour(1.0),
        colour(1.0),
        shininess(),
        colour(1.0),
    )
        .prop_map(|(ka, kd, ks, ns, emissive)| l64::Surface {
            ka,
            kd,
            ks,
            ns,
            emissive,
        })
}

/// How the view is chosen: anywhere, or near the mirror direction of the first light
/// (random views almost never see a highlight of ns = 10000).
#[derive(Clone, Debug)]
enum View {
    Random(DVec3),
    NearMirror { offset: DVec3, log_spread: f64 },
}

fn view() -> impl Strategy<Value = View> {
    prop_oneof![
        unit_vector().prop_map(View::Random),
        (unit_vector(), -4.0f64..=0.0)
            .prop_map(|(offset, log_spread)| View::NearMirror { offset, log_spread }),
    ]
}

/// Random unit N and V, random lights (up to 8) and materials, rounded to f32, clear of
/// the gates (see [`Case::clear_of_gates`]); in half the cases the first light grazes the
/// surface, its `N·L` within two [`SPECULAR_GATE_WIDTH`]s of 0.
pub(super) fn accuracy_case() -> impl Strategy<Value = Case> {
    (
        model(),
        material(),
        unit_vector(),
        view(),
        colour(1.0),
        position(3.0).prop_flat_map(|p| (Just(p), proptest::collection::vec(light_near(p), 0..=8))),
        prop_oneof![Just(None), (-2.0f64..=2.0).prop_map(Some)],
    )
        .prop_map(|(model, surface, n, view, ambient, (p, lights), graze)| {
            // Grazing: N turned so that the first light's N·L is `graze` gate widths.
            let n = match (graze, lights.first()) {
                (Some(g), Some(first)) => {
                    let l = l64::incident(first, p).l;
                    let across = (n - l * n.dot(l))
                        .try_normalize()
                        .unwrap_or_else(|| l.any_orthonormal_vector());
                    let n_dot_l = g * SPECULAR_GATE_WIDTH;
                    across * (1.0 - n_dot_l * n_dot_l).sqrt() + l * n_dot_l
                }
                _ => n,
            };
            let v = match (view, lights.first()) {
                (View::NearMirror { offset, log_spread }, Some(first)) => {
                    let l = l64::incident(first, p).l;
                    let mirror = 2.0 * n * n.dot(l) - l;
                    (mirror + offset * 10f64.powf(log_spread))
                        .try_normalize()
                        .unwrap_or(n)
                }
                (View::NearMirror { offset, .. }, None) | (View::Random(offset), _) => offset,
            };
            Case {
                model,
                surface,
                n,
                v,
                p,
                ambient,
                lights,
            }
            .rounded_to_f32()
        })
        .prop_filter("clear of the halfway and clamp gates", Case::clear_of_gates)
}

/// Any finite, non-negative colours and any finite geometry: zero, tiny, huge and non-unit
/// normals and views, lights exactly at (or a hair from) the point, zero and non-unit light
/// directions, negative, zero and infinite ranges, inverted and degenerate cones, negative
/// and huge shininess. All of it fits f32 too.
pub(super) fn wild_case() -> impl Strategy<Value = Case> {
    let vector = || {
        prop_oneof![
            unit_vector(),
            Just(DVec3::ZERO),
            position(1e3),
            (unit_vector(), -30.0f64..=30.0).prop_map(|(u, e)| u * 10f64.powf(e)),
        ]
    };
    let offset = prop_oneof![
        Just(DVec3::ZERO),
        (unit_vector(), -12.0f64..=-3.0).prop_map(|(u, e)| u * 10f64.powf(e)),
        position(1e3),
    ];
    let light = (
        (0usize..3, colour(1e3), offset, vector()),
        (
            prop_oneof![Just(f64::INFINITY), Just(0.0), -10.0f64..=1e3],
            -2.0f64..=2.0,
            -2.0f64..=2.0,
        ),
    );
    let ns = prop_oneof![
        -1e4f64..=1e4,
        Just(0.0),
        (-30.0f64..=30.0).prop_map(|e| 10f64.powf(e)),
    ];
    (
        model(),
        (colour(1.0), colour(1.0), colour(1.0), ns, colour(1.0)),
        vector(),
        vector(),
        position(1e3),
        colour(1e3),
        proptest::collection::vec(light, 0..=8),
    )
        .prop_map(
            |(model, (ka, kd, ks, ns, emissive), n, v, p, ambient, lights)| Case {
                model,
                surface: l64::Surface {
                    ka,
                    kd,
                    ks,
                    ns,
                    emissive,
                },
                n,
                v,
                p,
                ambient,
                lights: lights
                    .into_iter()
                    .map(
                        |((kind, radiance, offset, direction), (range, cos_inner, cos_outer))| {
                            l64::Light {
                                kind: [LightKind::Directional, LightKind::Point, LightKind::Spot]
                                    [kind],
                                radiance,
                                position: p + offset,
                                direction,
                                range,
                                cos_inner,
                                cos_outer,
                            }
                        },
                    )
                    .collect(),
            },
        )
}
