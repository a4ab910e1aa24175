//! Hostile values refused where they enter the frame, never rendered silently black: an
//! invalid light is left out (the image is the image without it), a NaN exposure, ambient
//! or eye pose fails with the field named.

mod common;

use common::*;
use eyelet_reference::{ReferenceError, RenderSettings, SceneAssets, render, render_view};
use eyelet_scene::*;
use glam::Vec3;

/// A Phong cube lit by a white point light, with some ambient.
fn lit_scene() -> Scene {
    let mut s = Scene::new(0.064);
    s.ambient(0.1);
    s.spawn(
        Mesh::cube(1.0),
        Material::new(ShadingModel::Phong, Vec3::new(0.7, 0.5, 0.3)),
        Transform::from_xyz(0.0, 0.0, -3.0),
    );
    s.spawn_light((
        PointLight {
            color: Vec3::ONE,
            intensity: 4.0,
            range: None,
        },
        Transform::from_xyz(1.0, 1.5, -1.0),
    ));
    s
}

#[test]
fn a_nan_intensity_light_renders_as_the_scene_without_it_not_black() {
    let mut s = lit_scene();
    let without = s.render(32);
    let lit = without[0].linear.iter().filter(|p| p.x > 0.2).count();
    assert!(lit > 20, "expected the cube lit, got {lit} lit pixels");

    s.spawn_light((
        PointLight {
            color: Vec3::ONE,
            intensity: f32::NAN,
            range: None,
        },
        Transform::from_xyz(-1.0, 1.0, -1.0),
    ));
    let with = s.render(32);
    for eye in 0..2 {
        assert_eq!(
            with[eye].srgb8, without[eye].srgb8,
            "eye {eye}: expected the image without the NaN light, got a different one"
        );
    }
}

#[test]
fn a_nan_exposure_ambient_or_eye_pose_is_refused_naming_the_field() {
    let mut s = lit_scene();
    let frame = s.frame();
    let assets = SceneAssets::from_world(&s.world).expect("asset stores");
    let settings = RenderSettings::new(8, 8);
    assert!(render(&frame, &assets, &settings).is_ok());

    let mut cases: Vec<(&str, GatheredFrame)> = Vec::new();
    let mut f = frame.clone();
    f.exposure = f64::NAN;
    cases.push(("exposure", f));
    let mut f = frame.clone();
    f.ambient.y = f64::NAN;
    cases.push(("ambient", f));
    let mut f = frame.clone();
    f.views[1].position.z = f64::NAN;
    cases.push(("views[1].position", f));
    let mut f = frame.clone();
    f.views[0].fov.angle_left = f64::NAN;
    cases.push(("views[0].fov", f));
    for (field, f) in cases {
        match render(&f, &assets, &settings) {
            Err(ReferenceError::Frame(e)) => assert_eq!(e.field(), field, "{e}"),
            other => panic!("{field}: expected ReferenceError::Frame, got {other:?}"),
        }
    }

    let mut view = frame.views[0].clone();
    view.near = 0.0;
    match render_view(&frame, &assets, &settings, &view) {
        Err(ReferenceError::View(e)) => assert_eq!(e.field, "near", "{e}"),
        other => panic!("expected ReferenceError::View naming `near`, got {other:?}"),
    }
}
