//! Shading: exact Lambert values, the flipped normal on a double-sided back face, and a
//! mirrored (negative scale) item still seen and lit from the front.

mod common;

use common::*;
use eyelet_reference::{Coverage, EyeImage};
use eyelet_scene::*;
use glam::{DQuat, DVec3, DVec4, Vec3};
use std::f64::consts::PI;

const SIZE: u32 = 64;
/// The light's angle to the quad's normal.
const ANGLE: f64 = PI / 3.0;
const ILLUMINANCE: f32 = 2.0;
const AMBIENT: f32 = 0.25;
const EXPOSURE: f32 = 1.5;

fn lambert() -> Material {
    Material {
        ka: Vec3::splat(0.5),
        ..Material::new(ShadingModel::Lambert, Vec3::new(0.75, 0.5, 0.25))
    }
}

/// `exposure · (kA·La + kD·E·cos θ)` clamped to [0, 1], alpha 1, from the numbers above.
fn expected_lambert(cos: f64) -> DVec4 {
    let m = lambert();
    let ka = m.ka.as_dvec3();
    let kd = m.base_color.truncate().as_dvec3();
    let radiance = ka * AMBIENT as f64 + kd * ILLUMINANCE as f64 * cos.max(0.0);
    (radiance * EXPOSURE as f64)
        .clamp(DVec3::ZERO, DVec3::ONE)
        .extend(1.0)
}

/// A scene lit by a directional light at `ANGLE` from −Z (so at `ANGLE` from a quad facing +Z).
fn lit_scene() -> Scene {
    let mut s = Scene::new(0.0);
    s.ambient(AMBIENT).exposure(EXPOSURE);
    s.spawn_light((
        DirectionalLight {
            color: Vec3::ONE,
            illuminance: ILLUMINANCE,
        },
        Transform::IDENTITY.with_rotation(DQuat::from_rotation_x(ANGLE)),
    ));
    s
}

/// Every covered pixel is `want`; returns the number of them.
#[track_caller]
fn assert_all_covered_are(img: &EyeImage, want: DVec4) -> usize {
    let mut n = 0;
    for (x, y, i) in pixels(img) {
        if img.coverage[i].is_covered() {
            assert_close(img.linear[i], want, 1e-9, &format!("pixel ({x}, {y})"));
            n += 1;
        }
    }
    n
}

#[test]
fn quad_facing_a_directional_light_has_the_exact_lambert_value_everywhere() {
    let mut s = lit_scene();
    s.spawn(
        Mesh::quad(1.0, 1.0),
        lambert(),
        Transform::from_xyz(0.0, 0.0, -2.0),
    );
    let [left, right] = s.render(SIZE);
    let want = expected_lambert(ANGLE.cos());
    // Red clamps, green and blue do not: the test covers exposure and the clamp.
    assert_eq!(
        want.x, 1.0,
        "red should clamp for this test to mean anything"
    );
    assert!(want.y < 1.0 && want.z < 1.0);
    for img in [&left, &right] {
        let n = assert_all_covered_are(img, want);
        // 1 m at 2 m in a 90° view: 0.5 tangent units of 32 px each, 16 × 16 px, with its
        // edges on pixel boundaries.
        assert_eq!(n, 256, "covered pixels: expected 256, got {n}");
        // Lower-right half is triangle 0 (vertices 0, 1, 2), upper-left is triangle 1.
        let lower_right = img.coverage_at(37, 37).unwrap();
        let upper_left = img.coverage_at(26, 26).unwrap();
        assert_eq!(
            lower_right,
            Coverage {
                item: 0,
                triangle: 0
            }
        );
        assert_eq!(
            upper_left,
            Coverage {
                item: 0,
                triangle: 1
            }
        );
        let background = img.linear_at(2, 2).unwrap();
        assert_eq!(background, DVec4::new(0.0, 0.0, 0.0, 1.0), "clear colour");
        assert_eq!(img.coverage_at(2, 2), Some(Coverage::NONE));
    }
}

#[test]
fn single_sided_back_face_is_culled() {
    let mut s = lit_scene();
    let away = Transform::from_xyz(0.0, 0.0, -2.0).with_rotation(DQuat::from_rotation_y(PI));
    s.spawn(Mesh::quad(1.0, 1.0), lambert(), away);
    let [left, _] = s.render(SIZE);
    let n = covered_count(&left);
    assert_eq!(
        n, 0,
        "a quad facing away should be culled, but {n} pixels were drawn"
    );
}

#[test]
fn double_sided_back_face_is_lit_with_the_flipped_normal() {
    let mut s = lit_scene();
    let away = Transform::from_xyz(0.0, 0.0, -2.0).with_rotation(DQuat::from_rotation_y(PI));
    let material = Material {
        double_sided: true,
        ..lambert()
    };
    s.spawn(Mesh::quad(1.0, 1.0), material, away);
    let [left, _] = s.render(SIZE);
    // The mesh normal points away from the camera and the light; flipped it faces both, so
    // the back is lit exactly like a front face. Unflipped it would get ambient only.
    let want = expected_lambert(ANGLE.cos());
    let unflipped = expected_lambert(-ANGLE.cos());
    assert!(
        (want - unflipped).abs().max_element() > 0.1,
        "the test must tell them apart"
    );
    let n = assert_all_covered_are(&left, want);
    assert_eq!(
        n, 256,
        "the back face should cover the quad: expected 256, got {n}"
    );
}

#[test]
fn mirrored_item_is_visible_from_the_front_and_lit_the_same() {
    let mut plain = lit_scene();
    plain.spawn(
        Mesh::quad(1.0, 1.0),
        lambert(),
        Transform::from_xyz(0.0, 0.0, -2.0),
    );
    let mut mirrored = lit_scene();
    let flip = Transform::from_xyz(0.0, 0.0, -2.0).with_scale(DVec3::new(-1.0, 1.0, 1.0));
    mirrored.spawn(Mesh::quad(1.0, 1.0), lambert(), flip);
    let frame = mirrored.frame();
    assert!(
        frame.items[0].features.mirrored,
        "gather should flag the negative scale"
    );

    let [a, _] = plain.render(SIZE);
    let [b, _] = mirrored.render(SIZE);
    let n = assert_all_covered_are(&b, expected_lambert(ANGLE.cos()));
    assert_eq!(
        n, 256,
        "mirrored quad: expected 256 covered pixels, got {n}"
    );
    assert_eq!(
        a.srgb8, b.srgb8,
        "an x-mirrored symmetric quad looks the same"
    );
}
