//! The glass_garden example through its own code: its scripted 60 frames teleport twice with
//! the stick and match the reference; from three head positions (each seeing panes overlap)
//! the blended panes are composited in the reference's back-to-front order.

#[allow(dead_code)]
#[path = "../examples/glass_garden.rs"]
mod glass_garden;

mod common;

use eyelet::prelude::*;
use eyelet_testkit::compare::Thresholds;

const SIZE: u32 = 96;

fn bar() -> Thresholds {
    // Leaf cut-outs and pane edges leave fewer pixels away from coverage edges.
    Thresholds {
        min_share: 0.7,
        ..Thresholds::default()
    }
}

#[test]
fn the_scripted_visit_teleports_twice_and_matches_the_reference() {
    let mut app = glass_garden::build().unwrap();
    let dir = std::env::temp_dir().join(format!("eyelet_garden_{}", std::process::id()));
    let stats = app
        .run_headless_on(common::gpu(), 60, (SIZE, SIZE), &dir)
        .unwrap();
    assert_eq!(stats.len(), 60);
    let moved = app.world().resource::<TrackingOrigin>().0.position;
    // Two 1 m steps along the ground, each the way the head faced then (nearly ahead).
    let most = glass_garden::TELEPORT * glass_garden::PUSHES.len() as f64;
    assert!(
        moved.length() <= most + 1e-9
            && moved.length() > 0.95 * most
            && moved.y == 0.0
            && moved.z < 0.0,
        "expected the origin about {most} m ahead along the ground after two pushes, got {moved}"
    );
    let images = common::written(&dir, 59);
    common::check_against_reference(&app, &images, SIZE, &bar());
    assert!(images[0] != images[1], "no stereo disparity");
    common::assert_finite(&app, SIZE);
    let last = stats.last().unwrap();
    assert!(last.batches <= 8, "{} batches for 3 meshes", last.batches);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn blended_panes_match_the_reference_from_three_head_positions() {
    let places = [
        Pose::from_yaw(DVec3::new(0.0, 1.4, 1.0), 0.0),
        Pose::from_yaw(DVec3::new(-2.0, 1.2, -1.0), -0.6),
        Pose::from_yaw(DVec3::new(2.0, 1.7, -8.5), 2.6),
    ];
    for (i, head) in places.into_iter().enumerate() {
        let mut app = glass_garden::build().unwrap();
        app.head_path(Path::still(head));
        let dir = std::env::temp_dir().join(format!("eyelet_garden_{}_{i}", std::process::id()));
        app.run_headless_on(common::gpu(), 1, (SIZE, SIZE), &dir)
            .unwrap();
        let frame = app.world().resource::<GatheredFrame>();
        let blended = frame
            .items
            .iter()
            .filter(|it| it.features.pass == DrawPass::Blend)
            .count();
        assert!(blended >= 3, "place {i}: only {blended} panes in view");
        let images = common::written(&dir, 0);
        let c = common::check_against_reference(&app, &images, SIZE, &bar());
        eprintln!("place {i}: {} / {}", c[0], c[1]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
