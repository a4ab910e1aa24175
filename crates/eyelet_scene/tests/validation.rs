//! Hostile input where it enters the frame: lights with values the model has no meaning for
//! are skipped (the frame is the frame without them) and logged once; an invalid ambient,
//! exposure or eye view makes `GatheredFrame::validate` fail naming the field.

mod common;

use bevy_ecs::prelude::*;
use common::warnings::warnings_during;
use common::*;
use eyelet_scene::*;
use glam::{DQuat, DVec3, Vec3};

/// Spawns a light into a world and returns it.
type Spawn = Box<dyn Fn(&mut World) -> Entity>;

/// Puts one invalid value into a `T`.
type Break<T> = fn(&mut T);

fn spot(inner: f32, outer: f32) -> SpotLight {
    SpotLight {
        color: Vec3::ONE,
        intensity: 5.0,
        range: None,
        inner_cone_angle: inner,
        outer_cone_angle: outer,
    }
}

/// What the renderers see of a frame's lights: everything but the entities.
fn light_data(f: &GatheredFrame) -> (Vec<eyelet_shading::lighting::f64::Light>, Vec<u32>) {
    (
        f.lights.iter().map(|l| l.world).collect(),
        f.light_indices.clone(),
    )
}

#[test]
fn a_nan_intensity_light_is_skipped_so_the_frame_equals_the_frame_without_it() {
    let mut s = Scene::new();
    let without = s.frame();
    assert_eq!(without.lights.len(), 1, "the white light is gathered");
    let nan = PointLight {
        intensity: f32::NAN,
        ..white_point()
    };
    let bad = s
        .world
        .spawn((nan, Transform::from_xyz(0.0, 2.0, -1.0)))
        .id();
    let with = s.frame();
    assert_eq!(
        light_data(&with),
        light_data(&without),
        "expected the frame without the NaN light, got lights {:?}",
        with.lights
    );
    assert!(with.lights.iter().all(|l| l.entity != bad));
    assert!(with.validate().is_ok(), "{:?}", with.validate());
}

#[test]
fn an_invalid_light_is_logged_once_and_again_only_after_it_was_valid() {
    let mut s = Scene::new();
    let bad = s
        .world
        .spawn((
            PointLight {
                intensity: f32::NAN,
                ..white_point()
            },
            Transform::from_xyz(0.0, 2.0, -1.0),
        ))
        .id();
    let ((), logged) = warnings_during(|| {
        for _ in 0..5 {
            s.frame();
        }
    });
    assert_eq!(
        logged.len(),
        1,
        "expected one warning over 5 frames, got {logged:?}"
    );
    assert!(
        logged[0].contains(&bad.to_string()) && logged[0].contains("intensity"),
        "expected the warning to name entity {bad} and `intensity`, got {:?}",
        logged[0]
    );

    let ((), logged) = warnings_during(|| {
        s.world.get_mut::<PointLight>(bad).unwrap().intensity = 2.0;
        assert_eq!(s.frame().lights.len(), 2, "the repaired light is gathered");
        s.world.get_mut::<PointLight>(bad).unwrap().intensity = f32::INFINITY;
        s.frame();
        s.frame();
    });
    assert_eq!(
        logged.len(),
        1,
        "expected one new warning after valid → invalid, got {logged:?}"
    );
}

#[test]
fn lights_with_meaningless_values_are_skipped() {
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    let point = |f: fn(&mut PointLight)| {
        let mut l = white_point();
        f(&mut l);
        l
    };
    let points = [
        ("NaN intensity", point(|l| l.intensity = f32::NAN)),
        ("infinite intensity", point(|l| l.intensity = f32::INFINITY)),
        ("negative intensity", point(|l| l.intensity = -1.0)),
        ("NaN colour", point(|l| l.color.y = f32::NAN)),
        ("negative colour", point(|l| l.color.x = -0.5)),
        ("NaN range", point(|l| l.range = Some(f32::NAN))),
    ];
    let spots = [
        ("NaN inner cone", spot(nan, 0.5)),
        ("NaN outer cone", spot(0.2, nan)),
        ("negative inner cone", spot(-0.1, 0.5)),
        ("inner above outer", spot(0.6, 0.5)),
        ("outer beyond π/2", spot(0.2, 2.0)),
        ("infinite outer", spot(0.2, inf)),
    ];
    let mut cases: Vec<(&str, Spawn)> = Vec::new();
    for (name, l) in points {
        cases.push((
            name,
            Box::new(move |w| w.spawn((l, Transform::default())).id()),
        ));
    }
    for (name, l) in spots {
        cases.push((
            name,
            Box::new(move |w| w.spawn((l, Transform::default())).id()),
        ));
    }
    cases.push((
        "NaN illuminance",
        Box::new(|w| {
            w.spawn(DirectionalLight {
                color: Vec3::ONE,
                illuminance: f32::NAN,
            })
            .id()
        }),
    ));
    cases.push((
        "NaN transform",
        Box::new(|w| {
            w.spawn((white_point(), Transform::from_xyz(0.0, f64::NAN, 0.0)))
                .id()
        }),
    ));
    for (name, spawn) in &cases {
        let mut s = Scene::new();
        let without = s.frame();
        let e = spawn(&mut s.world);
        let with = s.frame();
        assert!(
            with.lights.iter().all(|l| l.entity != e),
            "{name}: expected the light skipped, got it gathered: {:?}",
            with.lights
        );
        assert_eq!(light_data(&with), light_data(&without), "{name}");
    }
}

#[test]
fn edge_values_the_model_defines_are_kept() {
    let kept = [
        (
            "zero intensity",
            PointLight {
                intensity: 0.0,
                ..white_point()
            },
        ),
        (
            "zero range: unlimited",
            PointLight {
                range: Some(0.0),
                ..white_point()
            },
        ),
        (
            "infinite range: unlimited",
            PointLight {
                range: Some(f32::INFINITY),
                ..white_point()
            },
        ),
    ];
    for (name, l) in kept {
        let mut s = Scene::new();
        s.world.spawn((l, Transform::default()));
        assert_eq!(s.frame().lights.len(), 2, "{name}: expected it gathered");
    }
    for (inner, outer) in [(0.3, 0.3), (0.0, std::f32::consts::FRAC_PI_2)] {
        let mut s = Scene::new();
        s.world.spawn((spot(inner, outer), Transform::default()));
        assert_eq!(
            s.frame().lights.len(),
            2,
            "cones {inner}..{outer}: expected the spot gathered"
        );
    }
}

#[test]
fn invalid_ambient_and_exposure_fail_validation_naming_the_field() {
    let cases: [(&str, Break<World>); 5] = [
        ("ambient", |w| {
            w.resource_mut::<AmbientLight>().intensity = f32::NAN
        }),
        ("ambient", |w| {
            w.resource_mut::<AmbientLight>().color.z = -1.0
        }),
        ("exposure", |w| w.resource_mut::<Exposure>().0 = f32::NAN),
        ("exposure", |w| {
            w.resource_mut::<Exposure>().0 = f32::INFINITY
        }),
        ("exposure", |w| w.resource_mut::<Exposure>().0 = -1.0),
    ];
    for (field, break_it) in cases {
        let mut s = Scene::new();
        break_it(&mut s.world);
        let err = s.frame().validate().expect_err(field);
        assert_eq!(err.field(), field, "expected `{field}` named, got: {err}");
        assert!(err.to_string().contains(field), "{err}");
    }
    let mut s = Scene::new();
    s.world.resource_mut::<Exposure>().0 = 0.0;
    assert_eq!(
        s.frame().validate(),
        Ok(()),
        "exposure 0 is a fade to black"
    );
}

#[test]
fn invalid_eye_views_fail_validation_naming_the_eye_and_field() {
    let good = StereoView::default();
    let cases: [(&str, Break<StereoView>); 10] = [
        ("views[0].position", |v| v.eyes[0].position.x = f64::NAN),
        ("views[1].orientation", |v| {
            v.eyes[1].orientation = DQuat::from_xyzw(f64::NAN, 0.0, 0.0, 1.0);
        }),
        ("views[1].orientation", |v| {
            v.eyes[1].orientation = DQuat::from_xyzw(0.5, 0.0, 0.0, 1.0);
        }),
        ("views[0].fov", |v| v.eyes[0].fov.angle_up = f64::NAN),
        ("views[1].fov", |v| {
            let f = &mut v.eyes[1].fov;
            (f.angle_left, f.angle_right) = (f.angle_right, f.angle_left);
        }),
        ("views[0].fov", |v| {
            let f = &mut v.eyes[0].fov;
            (f.angle_down, f.angle_up) = (f.angle_up, f.angle_down);
        }),
        ("views[0].fov", |v| {
            v.eyes[0].fov.angle_right = std::f64::consts::FRAC_PI_2
        }),
        ("views[0].near", |v| v.near = 0.0),
        ("views[0].near", |v| v.near = f64::NAN),
        ("views[0].near", |v| v.near = f64::INFINITY),
    ];
    for (field, break_it) in cases {
        let mut s = Scene::new();
        let mut view = good;
        break_it(&mut view);
        s.world.insert_resource(view);
        let err = s.frame().validate().expect_err(field);
        assert_eq!(err.field(), field, "expected `{field}` named, got: {err}");
    }
    let mut s = Scene::new();
    s.world.insert_resource(StereoView::from_head(
        DVec3::new(3.0, 1.6, 2.0),
        DQuat::from_rotation_y(0.7),
        0.063,
        Fov::symmetric(2.0, 1.8),
    ));
    assert_eq!(s.frame().validate(), Ok(()), "a turned head is valid");
}

#[test]
fn a_hand_built_frame_with_a_nan_light_fails_validation() {
    let mut s = Scene::new();
    let mut frame = s.frame();
    frame.lights[0].world.radiance.x = f64::NAN;
    let err = frame.validate().expect_err("NaN radiance");
    assert_eq!(err.field(), "lights[0].radiance", "{err}");
}

#[test]
fn a_light_cut_from_a_crowded_item_is_logged_once_naming_it() {
    let mut s = Scene::new();
    s.world.insert_resource(MaxLightsPerItem(1));
    // A second, fainter light reaches the cube too: the cap of 1 cuts it.
    let faint = s
        .world
        .spawn((
            PointLight {
                intensity: 0.5,
                ..white_point()
            },
            Transform::from_xyz(-3.0, 2.0, -1.0),
        ))
        .id();
    let ((), logged) = warnings_during(|| {
        for _ in 0..5 {
            let f = s.frame();
            assert_eq!(f.lights_cut, 1, "one light-list entry cut each frame");
            assert_eq!(f.lights_of(&f.items[0]).len(), 1);
        }
    });
    assert_eq!(
        logged.len(),
        1,
        "expected one warning over 5 frames, got {logged:?}"
    );
    assert!(
        logged[0].contains(&format!("{faint:?}")) && logged[0].contains("MaxLightsPerItem"),
        "the warning names the cut light {faint:?} and the cap: {}",
        logged[0]
    );
    let kept = s.frame();
    let kept_light = kept.lights[kept.lights_of(&kept.items[0])[0] as usize].entity;
    assert_ne!(kept_light, faint, "the brighter light is the one kept");
}

#[test]
fn a_cut_light_despawned_is_forgotten_so_the_next_cut_light_warns_again() {
    let mut s = Scene::new();
    s.world.insert_resource(MaxLightsPerItem(1));
    let faint = |s: &mut Scene| {
        s.world
            .spawn((
                PointLight {
                    intensity: 0.5,
                    ..white_point()
                },
                Transform::from_xyz(-3.0, 2.0, -1.0),
            ))
            .id()
    };
    let first = faint(&mut s);
    let ((), logged) = warnings_during(|| {
        s.frame();
    });
    assert_eq!(logged.len(), 1, "the first cut light warns: {logged:?}");
    s.world.despawn(first);
    let ((), logged) = warnings_during(|| {
        assert_eq!(s.frame().lights_cut, 0, "nothing is cut without it");
    });
    assert!(logged.is_empty(), "{logged:?}");
    // Were the despawned light still remembered, this one would be the second cut light
    // ever reported, logged at debug level only.
    let second = faint(&mut s);
    let ((), logged) = warnings_during(|| {
        s.frame();
    });
    assert!(
        logged.len() == 1 && logged[0].contains(&format!("{second:?}")),
        "the next cut light, {second:?}, warns as the first: {logged:?}"
    );
}

#[test]
fn a_crowd_of_cut_lights_gives_one_warning_not_one_per_light() {
    let mut s = Scene::new();
    s.world.insert_resource(MaxLightsPerItem(1));
    // Four fainter lights reach the cube too: the cap of 1 cuts all four.
    for i in 0..4 {
        s.world.spawn((
            PointLight {
                intensity: 0.1 + 0.1 * i as f32,
                ..white_point()
            },
            Transform::from_xyz(-3.0 + i as f64, 2.0, -1.0),
        ));
    }
    let ((), logged) = warnings_during(|| {
        for _ in 0..3 {
            let f = s.frame();
            assert_eq!(f.lights_cut, 4, "four light-list entries cut each frame");
        }
    });
    assert_eq!(
        logged.len(),
        1,
        "expected one warning for the four cut lights (the others at debug level), got \
         {logged:?}"
    );
    assert!(
        logged[0].contains("lights_cut"),
        "the warning points to FrameStats::lights_cut: {}",
        logged[0]
    );
}

#[test]
fn light_components_have_defaults_so_struct_update_syntax_works() {
    let p = PointLight {
        intensity: 3.0,
        ..Default::default()
    };
    assert_eq!((p.color, p.range), (Vec3::ONE, None));
    let s = SpotLight::default();
    assert!(s.validate().is_ok() && s.inner_cone_angle < s.outer_cone_angle);
    assert!(DirectionalLight::default().validate().is_ok());
}
