//! The lantern_cave example through its own code, 62 headless frames of its scripted walk:
//! the lantern follows the left hand, the crystal on the ledge is picked up, follows the
//! right hand and stays where it was put down; the last frame matches the f64 reference, has
//! no NaN in a float target, and its eyes differ by stereo disparity; draws are bounded by
//! meshes and pipelines, and a still frame uploads nothing.

#[allow(dead_code)]
#[path = "../examples/lantern_cave.rs"]
mod lantern_cave;

mod common;

use eyelet::prelude::*;
use eyelet_testkit::compare::Thresholds;
use lantern_cave::{Crystal, Grip, Lantern};

const SIZE: u32 = 96;
/// 60 frames of the walk, then two with the head still.
const FRAMES: u64 = 62;

/// Per frame: the lantern's place, the left and right grips, the held crystal's place.
#[derive(Resource, Default)]
struct Trace(Vec<(DVec3, DVec3, DVec3, Option<DVec3>)>);

#[test]
fn the_cave_walk_carries_the_lantern_moves_a_crystal_and_matches_the_reference() {
    let gpu = common::gpu();
    let mut app = lantern_cave::build().unwrap();
    app.world_mut().init_resource::<Trace>();
    app.add_systems(
        (|input: Res<Input>,
          grip: Res<Grip>,
          lantern: Query<&Transform, With<Lantern>>,
          crystals: Query<&Transform, With<Crystal>>,
          mut trace: ResMut<Trace>| {
            let held = grip
                .held
                .and_then(|e| crystals.get(e).ok())
                .map(|t| t.translation);
            trace.0.push((
                lantern.single().unwrap().translation,
                input.hand(Hand::Left).grip.position,
                input.hand(Hand::Right).grip.position,
                held,
            ));
        })
        .after(lantern_cave::carry_lantern)
        .after(lantern_cave::pick_and_drop),
    );
    let ledge = lantern_cave::script()
        .input_at(lantern_cave::PICK_AT)
        .hand(Hand::Right)
        .grip
        .position;
    let dir = std::env::temp_dir().join(format!("eyelet_cave_{}", std::process::id()));
    let stats = app
        .run_headless_on(gpu, FRAMES, (SIZE, SIZE), &dir)
        .unwrap();
    assert_eq!(stats.len() as u64, FRAMES);

    let t = &app.world().resource::<Trace>().0;
    // The lantern hangs 0.1 m below the left grip every frame, and the grip moved.
    for (n, (lantern, left, _, _)) in t.iter().enumerate() {
        let expected = *left - DVec3::Y * 0.1;
        assert!(
            lantern.distance(expected) < 1e-9,
            "frame {n}: lantern at {lantern}, hand {left}"
        );
    }
    assert!(
        t[0].0.distance(t[59].0) > 1.0,
        "the lantern walked with the player"
    );

    // Held from the pull (frame 27 at 30 Hz) to the release (frame 48), in the hand.
    let pick = (lantern_cave::PICK_AT * lantern_cave::SCRIPT_HZ).round() as usize;
    let drop = (lantern_cave::DROP_AT * lantern_cave::SCRIPT_HZ).round() as usize;
    assert!(t[pick - 1].3.is_none(), "nothing held before the pull");
    for (n, (_, _, right, held)) in t.iter().enumerate().take(drop).skip(pick) {
        let held = held.unwrap_or_else(|| panic!("frame {n}: expected the crystal in the hand"));
        assert!(
            held.distance(*right) < 1e-9,
            "frame {n}: crystal {held}, hand {right}"
        );
    }
    assert!(t[drop].3.is_none(), "released at frame {drop}");
    // It stays where it was put: at the hand of the last held frame, away from the ledge.
    let put = t[drop - 1].2;
    let world = app.world_mut();
    let mut crystals = world.query_filtered::<&Transform, With<Crystal>>();
    let moved: Vec<DVec3> = crystals
        .iter(world)
        .map(|t| t.translation)
        .filter(|p| p.distance(ledge) > 0.05 && p.distance(put) < 1e-9)
        .collect();
    assert_eq!(
        moved.len(),
        1,
        "expected one crystal at {put} (off the ledge at {ledge})"
    );

    // 32 lights; draws bounded by meshes and pipelines, not by the 37 objects.
    let last = stats.last().unwrap();
    assert_eq!(last.lights, 32);
    assert!(last.batches <= 6, "{} batches for 5 meshes", last.batches);
    assert!(last.draw_calls <= 2 * 6, "{} draw calls", last.draw_calls);
    // The head stands still after the walk: the last frame uploads nothing but the views.
    assert_eq!(
        last.bytes_uploaded, 0,
        "a still frame uploaded {} bytes",
        last.bytes_uploaded
    );

    // The last frame: GPU (as written) against the f64 reference; stereo; finite.
    let images = common::written(&dir, FRAMES - 1);
    let bar = Thresholds {
        min_share: 0.8,
        ..Thresholds::default()
    };
    for (eye, c) in common::check_against_reference(&app, &images, SIZE, &bar)
        .iter()
        .enumerate()
    {
        eprintln!("eye {eye}: {c}");
    }
    assert!(
        images[0] != images[1],
        "the two eyes are the same image: no stereo disparity"
    );
    common::assert_finite(&app, SIZE);
    let _ = std::fs::remove_dir_all(&dir);
}
