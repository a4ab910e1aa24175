//! Large worlds: a scene 10,000 km from the world origin renders as it does at the origin,
//! because what reaches the GPU is f32 relative to a render origin near the head.

mod common;

use bevy_ecs::prelude::*;
use common::*;
use eyelet_render::RendererSettings;
use eyelet_scene::*;
use eyelet_testkit::compare::max_difference;
use eyelet_testkit::scenes::{self as test_scenes, TestScene};
use glam::DVec3;

/// Moves every root entity and both eyes by `offset` metres.
fn shift(scene: &mut TestScene, offset: DVec3) {
    let world = &mut scene.world;
    let mut roots = world.query_filtered::<&mut Transform, Without<ChildOf>>();
    for mut t in roots.iter_mut(world) {
        t.translation += offset;
    }
    let mut view = world.resource_mut::<StereoView>();
    for eye in &mut view.eyes {
        eye.position += offset;
    }
}

#[test]
fn scene_10000_km_from_the_origin_renders_as_at_the_origin() {
    let offset = DVec3::new(6.0e6, -4.0e6, 6.5e6); // |offset| ≈ 9,700 km
    for make in [
        || test_scenes::shading(ShadingModel::BlinnPhong),
        test_scenes::textured_quad,
        test_scenes::spot_cone,
        || test_scenes::many_lights(40),
    ] {
        let near = make();
        let (at_origin, _) = render_srgb(&near, RendererSettings::default());
        let mut far = make();
        shift(&mut far, offset);
        far.update();
        let origin = far.frame().render_origin;
        assert!(
            origin.distance(offset) < 10.0,
            "{}: the render origin {origin} did not follow the head to {offset}",
            far.name
        );
        let (shifted, _) = render_srgb(&far, RendererSettings::default());
        for eye in 0..2 {
            let d = max_difference(&at_origin[eye].rgba8, &shifted[eye].rgba8);
            assert!(
                d <= 1,
                "{} eye {eye}: 10,000 km away differs from the origin by {d}/255 (expected <= 1)",
                far.name
            );
        }
    }
}
