//! Per-vertex (Gouraud) lighting's split: at a vertex, `vertex_lit(vertex_light(…), base,
//! emissive)` is the per-pixel `shade` with the base colour applied, for every lit model.

use super::*;

fn lights() -> Vec<l64::Light> {
    vec![
        l64::Light {
            kind: LightKind::Point,
            radiance: DVec3::new(2.0, 1.5, 1.0),
            position: DVec3::new(0.5, 1.0, 1.0),
            direction: DVec3::NEG_Z,
            range: 10.0,
            cos_inner: 1.0,
            cos_outer: 1.0,
        },
        l64::Light {
            kind: LightKind::Directional,
            radiance: DVec3::splat(0.4),
            position: DVec3::ZERO,
            direction: DVec3::new(-0.3, -1.0, -0.2).normalize(),
            range: f64::INFINITY,
            cos_inner: 1.0,
            cos_outer: 1.0,
        },
    ]
}

#[test]
fn vertex_light_recombined_with_the_base_colour_equals_per_pixel_shade() {
    let material = l64::Surface {
        ka: DVec3::new(0.3, 0.2, 0.1),
        kd: DVec3::new(0.8, 0.6, 0.4),
        ks: DVec3::splat(0.5),
        ns: 32.0,
        emissive: DVec3::new(0.01, 0.02, 0.03),
    };
    let base = DVec3::new(0.5, 0.9, 0.25);
    let textured = l64::Surface {
        ka: material.ka * base,
        kd: material.kd * base,
        ..material
    };
    let (n, v, p) = (
        DVec3::new(0.1, 1.0, 0.3),
        DVec3::new(0.0, 0.5, 1.0),
        DVec3::ZERO,
    );
    let ambient = DVec3::splat(0.2);
    for model in LIT_MODELS {
        let per_pixel = l64::shade(model, &textured, n, v, p, ambient, &lights());
        let vl = l64::vertex_light(model, &material, n, v, p, ambient, &lights());
        let per_vertex = l64::vertex_lit(&vl, base, material.emissive);
        assert!(
            (per_pixel - per_vertex).abs().max_element() < 1e-14,
            "{model:?}: per pixel {per_pixel}, per vertex {per_vertex}"
        );
        if model != ShadingModel::Lambert {
            assert!(vl.specular.max_element() > 0.0, "{model:?} has a highlight");
        }
    }
    let unlit = l64::vertex_light(ShadingModel::Unlit, &material, n, v, p, ambient, &lights());
    assert_eq!((unlit.diffuse, unlit.specular), (DVec3::ZERO, DVec3::ZERO));
}
