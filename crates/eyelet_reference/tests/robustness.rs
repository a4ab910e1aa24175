//! Hostile input: no NaN or Inf reaches a pixel, malformed frames are refused with a typed
//! error instead of a panic, and the render is fast enough to be a test oracle.

mod common;

use common::*;
use eyelet_reference::{ReferenceError, RenderSettings, SceneAssets, render};
use eyelet_scene::*;
use glam::{DQuat, DVec3, DVec4, Vec3};

#[test]
fn hostile_materials_normals_and_lights_give_no_nan_or_inf() {
    let mut s = Scene::new(0.064);
    s.ambient(1e30).exposure(1e30);
    // ns = 0 under both specular models, zero normals, a zero scale (zero normal matrix).
    for (model, x) in [(ShadingModel::BlinnPhong, -0.6), (ShadingModel::Phong, 0.0)] {
        let m = Material {
            ns: 0.0,
            double_sided: true,
            ..Material::new(model, Vec3::splat(0.5))
        };
        let quad = Mesh::quad(0.5, 0.5);
        let zero_normals = Mesh::new(
            quad.positions().to_vec(),
            vec![Vec3::ZERO; 4],
            quad.indices().to_vec(),
        )
        .expect("valid mesh");
        s.spawn(zero_normals, m.clone(), Transform::from_xyz(x, 0.0, -2.0));
        let flat = Transform::from_xyz(x, 0.5, -2.0).with_scale(DVec3::new(1.0, 1.0, 0.0));
        s.spawn(quad, m, flat);
    }
    // A blended, textured item whose alpha is zero.
    let tex = s.texture(
        Texture::new(1, 1, vec![255, 0, 0, 0], Sampler::default()).expect("valid texture"),
    );
    let glass = Material {
        alpha_mode: AlphaMode::Blend,
        base_color_texture: Some(tex),
        ..Material::default()
    };
    s.spawn(
        Mesh::quad(0.5, 0.5),
        glass,
        Transform::from_xyz(0.6, 0.0, -2.0),
    );
    // A point light and a spot light with equal cones, both exactly on a surface.
    s.spawn_light((
        PointLight {
            color: Vec3::ONE,
            intensity: 1e30,
            range: Some(0.0),
        },
        Transform::from_xyz(-0.6, 0.0, -2.0),
    ));
    s.spawn_light((
        SpotLight {
            color: Vec3::ONE,
            intensity: 1e30,
            range: None,
            inner_cone_angle: 0.3,
            outer_cone_angle: 0.3,
        },
        Transform::from_xyz(0.0, 0.0, -2.0).with_rotation(DQuat::from_rotation_y(1.0)),
    ));
    // A surface through the eye: a vertex at w = 0.
    let through = Mesh::new(
        vec![
            Vec3::new(0.0, -0.3, 0.0),
            Vec3::new(1.0, -0.3, -2.0),
            Vec3::new(-1.0, -0.3, -2.0),
        ],
        vec![Vec3::Y; 3],
        vec![0, 1, 2],
    )
    .expect("valid mesh");
    s.spawn(
        through,
        Material {
            ns: 0.0,
            double_sided: true,
            ..Material::default()
        },
        Transform::IDENTITY,
    );

    let [left, right] = s.render(64);
    for (eye, img) in [("left", &left), ("right", &right)] {
        assert!(
            covered_count(img) > 500,
            "{eye}: the hostile items should be drawn"
        );
        for (x, y, i) in pixels(img) {
            let p = img.linear[i];
            let in_range = p.is_finite() && p.min_element() >= 0.0 && p.max_element() <= 1.0;
            assert!(in_range, "{eye} pixel ({x}, {y}) is {p}");
        }
    }
}

fn simple_scene() -> Scene {
    let mut s = Scene::new(0.064);
    s.spawn(
        Mesh::cube(1.0),
        Material::default(),
        Transform::from_xyz(0.0, 0.0, -3.0),
    );
    s
}

#[test]
fn malformed_frames_and_settings_are_refused_with_typed_errors() {
    let mut s = simple_scene();
    let frame = s.frame();
    let assets = SceneAssets::from_world(&s.world).expect("asset stores");
    let ok = RenderSettings::new(8, 8);
    assert!(render(&frame, &assets, &ok).is_ok());

    let no_views = GatheredFrame {
        views: vec![],
        ..frame.clone()
    };
    assert_eq!(
        render(&no_views, &assets, &ok).unwrap_err(),
        ReferenceError::ViewCount(0)
    );

    for (w, h) in [(0, 8), (8, 0), (9000, 8)] {
        let got = render(&frame, &assets, &RenderSettings::new(w, h)).unwrap_err();
        assert_eq!(
            got,
            ReferenceError::InvalidSize {
                width: w,
                height: h
            }
        );
    }

    let nan_clear = RenderSettings {
        clear_color: DVec4::new(f64::NAN, 0.0, 0.0, 1.0),
        ..ok
    };
    assert!(matches!(
        render(&frame, &assets, &nan_clear),
        Err(ReferenceError::NonFiniteClearColor(_))
    ));

    let mut bad_lights = frame.clone();
    bad_lights.items[0].lights = 0..3;
    let got = render(&bad_lights, &assets, &ok).unwrap_err();
    assert!(
        matches!(got, ReferenceError::LightRange { item: 0, .. }),
        "got {got:?}"
    );

    let mut bad_index = frame.clone();
    bad_index.light_indices = vec![7];
    bad_index.items[0].lights = 0..1;
    let got = render(&bad_index, &assets, &ok).unwrap_err();
    assert_eq!(
        got,
        ReferenceError::LightIndex {
            item: 0,
            index: 7,
            len: 0
        }
    );
}

#[test]
fn assets_missing_from_the_stores_are_refused() {
    let mut s = simple_scene();
    let frame = s.frame();
    let (mesh, material) = (frame.items[0].mesh, frame.items[0].material);
    s.world.resource_mut::<Assets<Mesh>>().remove(mesh);
    let assets = SceneAssets::from_world(&s.world).expect("asset stores");
    let got = render(&frame, &assets, &RenderSettings::new(8, 8)).unwrap_err();
    assert_eq!(got, ReferenceError::MissingMesh { item: 0 });

    let mut s = simple_scene();
    s.world.resource_mut::<Assets<Material>>().remove(material);
    let assets = SceneAssets::from_world(&s.world).expect("asset stores");
    let got = render(&frame, &assets, &RenderSettings::new(8, 8)).unwrap_err();
    assert_eq!(got, ReferenceError::MissingMaterial { item: 0 });

    assert!(
        SceneAssets::from_world(&bevy_ecs::world::World::new()).is_none(),
        "no stores, no assets"
    );
}
