//! The shininess_gallery example through its own code: 60 headless frames of its scripted
//! walk along the gallery; the A press swaps Phong and Blinn-Phong; the plaques carry their
//! exponents; the last frame matches the reference, is finite and stereo.

#[allow(dead_code)]
#[path = "../examples/shininess_gallery.rs"]
mod shininess_gallery;

mod common;

use eyelet::prelude::*;
use eyelet_testkit::compare::Thresholds;
use shininess_gallery::{Exhibit, Toggle};

const SIZE: u32 = 128;

#[test]
fn the_gallery_walk_swaps_the_models_once_and_matches_the_reference() {
    let mut app = shininess_gallery::build().unwrap();
    let dir = std::env::temp_dir().join(format!("eyelet_gallery_{}", std::process::id()));
    let stats = app
        .run_headless_on(common::gpu(), 60, (SIZE, SIZE), &dir)
        .unwrap();
    assert_eq!(stats.len(), 60);
    assert_eq!(
        app.world().resource::<Toggle>().swaps,
        1,
        "one press, one swap"
    );
    // The stick walked the player right along the gallery (1.5 s at full stick).
    let moved = app.world().resource::<TrackingOrigin>().0.position;
    assert!(
        moved.x > 0.8 && moved.x < 1.0 && moved.y == 0.0,
        "walked {moved}"
    );

    // After the swap the top row is Blinn-Phong, the bottom row Phong.
    let world = app.world_mut();
    let mut q = world.query_filtered::<(&Material3d, &Transform), With<Exhibit>>();
    let rows: Vec<(ShadingModel, f64)> = q
        .iter(world)
        .map(|(m, t)| {
            (
                world.resource::<Assets<Material>>().get(m.0).unwrap().model,
                t.translation.y,
            )
        })
        .collect();
    assert_eq!(rows.len(), 12);
    for (model, y) in rows {
        let expected = if y > 1.6 {
            ShadingModel::BlinnPhong
        } else {
            ShadingModel::Phong
        };
        assert_eq!(model, expected, "the sphere at height {y}");
    }

    let images = common::written(&dir, 59);
    // Small spheres and plaques: their outlines are a large share of what they cover.
    let bar = Thresholds {
        min_share: 0.6,
        ..Thresholds::default()
    };
    // The spheres are smooth and seen small: nearly every pixel touches a triangle edge.
    common::check_against_reference_by_item(&app, &images, SIZE, &bar);
    assert!(images[0] != images[1], "no stereo disparity");
    common::assert_finite(&app, SIZE);
    let last = stats.last().unwrap();
    assert!(last.visible >= 12, "{} items in view", last.visible);
    // Spheres: one mesh in two pipelines; plaques: one mesh, six textures. Not 18 objects.
    assert!(
        last.batches <= 2 + 6,
        "{} batches: draws follow meshes, pipelines and textures",
        last.batches
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plaques_spell_their_exponents_in_dark_ink() {
    for ns in shininess_gallery::SHININESS {
        let t = shininess_gallery::label_texture(ns as u32);
        let ink = t.rgba8().chunks(4).filter(|p| p[0] < 100).count();
        let digits = (ns as u32).to_string().len();
        // Each digit's 3 x 5 glyph has 7 to 13 lit pixels of 4 x 4 texels.
        assert!(
            ink >= digits * 7 * 16 && ink <= digits * 13 * 16,
            "ns {ns}: {ink} ink texels for {digits} digits"
        );
    }
}
