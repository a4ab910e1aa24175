//! Record and replay: the file format round-trips exactly, other versions and truncated
//! files are refused with a clear error, and a recorded run replayed headless twice gives
//! identical images, the same as the run that recorded it.

use std::f64::consts::FRAC_PI_2;
use std::sync::OnceLock;

use bevy_ecs::prelude::*;
use eyelet_render::GpuContext;
use eyelet_scene::*;
use eyelet_xr::record::RECORD_BYTES;
use eyelet_xr::{
    Control, ControlKey, Hand, MockHeadset, MockRig, Path, Recorder, Recording, XrError,
};
use glam::{DVec3, Vec3};

fn gpu() -> &'static GpuContext {
    static GPU: OnceLock<GpuContext> = OnceLock::new();
    GPU.get_or_init(|| {
        GpuContext::headless().unwrap_or_else(|e| panic!("these tests need a GPU adapter: {e}"))
    })
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("eyelet_record_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A rig that turns, walks, and pulls the right trigger half way through.
fn rig() -> MockRig {
    let mut rig = MockRig::new(Path::turn_in_place(
        DVec3::new(0.0, 1.6, 0.0),
        FRAC_PI_2 / 3.0,
        0.05,
    ));
    rig.controls = vec![
        ControlKey::new(0.02, Hand::Right, Control::Trigger, 0.75),
        ControlKey::new(0.03, Hand::Left, Control::StickX, -1.0),
        ControlKey::new(0.03, Hand::Left, Control::Primary, 1.0),
    ];
    rig
}

fn recording(frames: u64) -> Recording {
    let rig = rig();
    Recording {
        eye_size: (40, 30),
        frames: (0..frames).map(|n| rig.frame(n)).collect(),
    }
}

#[test]
fn a_recording_round_trips_bit_for_bit() {
    let rec = recording(6);
    let path = temp("round_trip.eyrec");
    rec.write(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bytes.len(), 24 + 6 * RECORD_BYTES);
    let back = Recording::read(&path).unwrap();
    assert_eq!(back, rec, "expected the same frames back");
    let last = back.frames[5].input;
    assert_eq!(last.hand(Hand::Right).trigger, 0.75);
    assert_eq!(last.hand(Hand::Left).thumbstick.x, -1.0);
    assert!(last.hand(Hand::Left).buttons[0]);
}

#[test]
fn another_version_a_truncated_file_and_garbage_are_refused_naming_why() {
    let path = temp("refused.eyrec");
    recording(3).write(&path).unwrap();
    let good = std::fs::read(&path).unwrap();
    let refused = |bytes: &[u8], expected: &str| {
        let why = Recording::from_bytes(bytes).expect_err("expected a refusal");
        assert!(why.contains(expected), "expected '{expected}' in: {why}");
    };
    let mut v2 = good.clone();
    v2[8] = 2;
    refused(&v2, "format version 2; this eyelet reads version 1");
    refused(&good[..good.len() - 10], "truncated: frame 2 has");
    refused(&good[..10], "truncated: 10 bytes");
    refused(
        b"PNG\x89 not a recording at all....",
        "not an eyelet recording",
    );
    let mut nan = good.clone();
    // The first record's left-eye x position.
    nan[24 + 32..24 + 40].copy_from_slice(&f64::NAN.to_le_bytes());
    refused(&nan, "record 0: left eye pose is not finite");
    // Through a file, the error names it.
    std::fs::write(&path, &v2).unwrap();
    match Recording::read(&path) {
        Err(e @ XrError::Recording { .. }) => {
            assert!(e.to_string().contains("refused.eyrec"), "{e}")
        }
        other => panic!("expected a recording error, got {other:?}"),
    }
}

/// A lit sphere and cube, with the scene systems.
fn scene() -> (World, Schedule) {
    let mut world = World::new();
    init_scene(&mut world);
    let sphere = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::uv_sphere(0.5, 24, 12))
        .unwrap();
    let material = world
        .resource_mut::<Assets<Material>>()
        .insert(Material::new(
            ShadingModel::BlinnPhong,
            Vec3::new(0.2, 0.6, 0.9),
        ))
        .unwrap();
    for x in [-0.8, 0.8] {
        world.spawn((
            Mesh3d(sphere),
            Material3d(material),
            Transform::from_xyz(x, 1.5, -2.5),
        ));
    }
    world.spawn((
        PointLight {
            color: Vec3::ONE,
            intensity: 6.0,
            range: None,
        },
        Transform::from_xyz(0.5, 2.5, -1.0),
    ));
    let mut schedule = Schedule::default();
    add_scene_systems(&mut schedule);
    (world, schedule)
}

/// Runs `headset` headless, returning each frame's two eye images.
fn images(
    headset: &mut MockHeadset,
    frames: u64,
    out: &str,
    rec: Option<Recorder>,
) -> Vec<Vec<u8>> {
    let gpu = gpu();
    let (mut world, mut schedule) = scene();
    let dir = temp(out);
    let mut frame_loop = eyelet_xr::FrameLoop::new(gpu, Default::default());
    if let Some(rec) = rec {
        frame_loop.record(rec);
    }
    let stats = eyelet_xr::headless::run_loop(
        &mut frame_loop,
        &mut world,
        &mut schedule,
        headset,
        frames,
        &dir,
    )
    .unwrap();
    stats
        .iter()
        .flat_map(|s| ["left", "right"].map(|eye| (s.frame, eye)))
        .map(|(n, eye)| std::fs::read(eyelet_xr::headless::image_path(&dir, n, eye)).unwrap())
        .collect()
}

#[test]
fn a_recorded_run_replayed_twice_gives_identical_images_equal_to_the_original() {
    let gpu = gpu();
    let path = temp("replay.eyrec");
    let mut live = MockHeadset::new(gpu, rig(), 40, 30).unwrap();
    let original = images(
        &mut live,
        5,
        "live",
        Some(Recorder::create(&path, (40, 30)).unwrap()),
    );
    let rec = Recording::read(&path).unwrap();
    assert_eq!(rec.frames.len(), 5);
    assert_eq!(rec.eye_size, (40, 30));
    // Frames 0 to 4 exactly as the rig predicted them.
    assert_eq!(rec.frames[4], rig().frame(4));

    // Asked for more frames than recorded, the replay ends with the recording.
    let first = images(
        &mut MockHeadset::replay(gpu, rec.clone()).unwrap(),
        9,
        "a",
        None,
    );
    let second = images(&mut MockHeadset::replay(gpu, rec).unwrap(), 0, "b", None);
    assert_eq!(first.len(), 10, "5 frames of 2 eyes");
    assert!(first == second, "two replays of one recording differ");
    assert!(
        first == original,
        "the replay differs from the run it recorded"
    );
}
