//! The mock headset and the headless runner on a real (software) GPU adapter: lavapipe with
//! `WGPU_BACKEND=vulkan`, llvmpipe with `WGPU_BACKEND=gl`. Without an adapter these fail
//! with the renderer's message naming what to install; they never pass silently.

use std::sync::OnceLock;

use bevy_ecs::prelude::*;
use eyelet_render::{FrameStats, GpuContext, STATS_KEYS};
use eyelet_scene::*;
use eyelet_xr::{FrameBegin, FrameLoop, Headset, MockHeadset, MockRig, Path, Step, XrError};
use glam::{DVec3, Vec3};

/// One device per test binary: many GL/EGL instances in one process are fragile.
fn gpu() -> &'static GpuContext {
    static GPU: OnceLock<GpuContext> = OnceLock::new();
    GPU.get_or_init(|| {
        GpuContext::headless().unwrap_or_else(|e| panic!("these tests need a GPU adapter: {e}"))
    })
}

/// A lit red sphere in front of the default head, with the scene systems scheduled.
fn scene() -> (World, Schedule) {
    let mut world = World::new();
    init_scene(&mut world);
    let mesh = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::uv_sphere(0.6, 24, 12))
        .unwrap();
    let material = world
        .resource_mut::<Assets<Material>>()
        .insert(Material::new(ShadingModel::Phong, Vec3::new(0.8, 0.1, 0.1)))
        .unwrap();
    world.spawn((
        Mesh3d(mesh),
        Material3d(material),
        Transform::from_xyz(0.0, 1.6, -2.0),
    ));
    world.spawn((
        PointLight {
            color: Vec3::ONE,
            intensity: 5.0,
            range: None,
        },
        Transform::from_xyz(1.0, 2.5, 0.0),
    ));
    let mut schedule = Schedule::default();
    add_scene_systems(&mut schedule);
    (world, schedule)
}

#[test]
fn headless_run_of_three_frames_writes_six_pngs_and_stats_with_all_keys() {
    let gpu = gpu();
    let dir = std::env::temp_dir().join(format!("eyelet_xr_headless_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (mut world, mut schedule) = scene();
    let rig = MockRig::new(Path::turn_in_place(DVec3::new(0.0, 1.6, 0.0), 0.2, 1.0));
    let mut headset = MockHeadset::new(gpu, rig, 64, 48).unwrap();
    let stats =
        eyelet_xr::headless::run(gpu, &mut world, &mut schedule, &mut headset, 3, &dir).unwrap();
    assert_eq!(stats.len(), 3);

    for n in 0..3 {
        for eye in ["left", "right"] {
            let path = dir.join(format!("frame_{n:04}_{eye}.png"));
            let img = image::open(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                .to_rgba8();
            assert_eq!(img.dimensions(), (64, 48), "{}", path.display());
            // The red sphere is in view.
            let red = |p: &image::Rgba<u8>| p[0] as i32 > p[1] as i32 + 60;
            assert!(img.pixels().any(red), "{}", path.display());
        }
    }
    let count = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(count, 7, "6 PNGs and stats.json, nothing else");

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("stats.json")).unwrap()).unwrap();
    let frames = json.as_array().expect("stats.json is an array");
    assert_eq!(frames.len(), 3);
    for (n, f) in frames.iter().enumerate() {
        for key in STATS_KEYS {
            assert!(f.get(key).is_some(), "frame {n} lacks {key}: {f}");
        }
        assert_eq!(f["frame"], n as u64);
        assert_eq!(f["backend"], gpu.backend_name());
        assert_eq!(f["visible"], 1);
        for part in [
            "propagate_ms",
            "bounds_ms",
            "cull_ms",
            "gather_ms",
            "render_ms",
        ] {
            let ms = f["cpu_parts"][part].as_f64();
            assert!(
                ms.is_some_and(|ms| ms >= 0.0),
                "frame {n}: cpu_parts.{part} is {ms:?}"
            );
        }
    }
    // A static scene uploads on its first frame only.
    assert!(frames[0]["bytes_uploaded"].as_u64().unwrap() > 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mock_reads_both_eyes_back_and_numbers_frames_from_zero() {
    let gpu = gpu();
    let (mut world, mut schedule) = scene();
    let mut headset = MockHeadset::new(gpu, MockRig::default(), 32, 32).unwrap();
    let mut frame_loop = FrameLoop::new(gpu, Default::default());
    assert!(headset.images().is_none());
    for n in 0..2 {
        let stats = rendered(frame_loop.step(&mut world, &mut schedule, &mut headset, None));
        assert_eq!(stats.frame, n);
        let [left, right] = headset.images().expect("end_frame read the eyes back");
        assert_eq!(
            (left.width, left.height, left.rgba8.len()),
            (32, 32, 32 * 32)
        );
        // The eyes are apart, so the two images differ.
        assert_ne!(left.rgba8, right.rgba8);
    }
    assert_eq!(headset.next_frame(), 2);
    // The views the mock wrote are the rig's prediction for the frame.
    assert_eq!(
        *world.resource::<StereoView>(),
        MockRig::default().frame(1).view
    );
}

#[test]
fn after_a_frame_the_world_holds_its_stats_and_cpu_ms_covers_every_part() {
    let gpu = gpu();
    let (mut world, mut schedule) = scene();
    let mut headset = MockHeadset::new(gpu, MockRig::default(), 32, 32).unwrap();
    let mut frame_loop = FrameLoop::new(gpu, Default::default());
    assert!(world.get_resource::<FrameStats>().is_none());
    for n in 0..2 {
        let stats = rendered(frame_loop.step(&mut world, &mut schedule, &mut headset, None));
        let held = world.get_resource::<FrameStats>();
        assert_eq!(
            held,
            Some(&stats),
            "frame {n}: expected the world to hold the frame's stats"
        );
        let p = stats.cpu_parts;
        let parts = [
            ("propagate", p.propagate_ms),
            ("bounds", p.bounds_ms),
            ("cull", p.cull_ms),
            ("gather", p.gather_ms),
            ("render", p.render_ms),
        ];
        for (name, ms) in parts {
            assert!(ms > 0.0 && ms.is_finite(), "frame {n}: {name} took {ms} ms");
        }
        assert!(
            p.sum_ms() <= stats.cpu_ms,
            "frame {n}: expected the parts ({} ms: {p:?}) within cpu_ms ({} ms)",
            p.sum_ms(),
            stats.cpu_ms
        );
        assert!(
            stats.cpu_ms > p.render_ms,
            "frame {n}: cpu_ms {} covers only the render ({} ms)",
            stats.cpu_ms,
            p.render_ms
        );
    }
}

#[test]
fn mock_refuses_frames_out_of_order_and_bad_sizes() {
    let gpu = gpu();
    let mut headset = MockHeadset::new(gpu, MockRig::default(), 16, 16).unwrap();
    assert!(matches!(headset.end_frame(), Err(XrError::FrameOrder(_))));
    assert!(matches!(headset.begin_frame(), Ok(FrameBegin::Render(_))));
    assert!(matches!(headset.begin_frame(), Err(XrError::FrameOrder(_))));
    assert!(MockHeadset::new(gpu, MockRig::default(), 0, 16).is_err());
    let rig = MockRig {
        ipd: f64::NAN,
        ..MockRig::default()
    };
    assert!(matches!(
        MockHeadset::new(gpu, rig, 16, 16),
        Err(XrError::InvalidConfig(_))
    ));
}

/// The frame's statistics, or a failure saying what the step did instead.
fn rendered(step: Result<Step, XrError>) -> FrameStats {
    match step {
        Ok(Step::Rendered(stats)) => stats,
        other => panic!("expected a rendered frame, got {other:?}"),
    }
}

#[test]
fn a_change_made_during_a_skipped_frame_reaches_the_next_rendered_frame() {
    let gpu = gpu();
    let (mut world, mut schedule) = scene();
    // The runtime says not to render frame 1, as OpenXR does when it would not be shown.
    let rig = MockRig {
        dropped_frames: vec![1],
        ..MockRig::default()
    };
    let mut headset = MockHeadset::new(gpu, rig, 48, 48).unwrap();
    let mut frame_loop = FrameLoop::new(gpu, Default::default());
    // The mean column of the red sphere's pixels in the left eye.
    let red_column = |h: &MockHeadset| {
        let [left, _] = h.images().expect("read back");
        let xs: Vec<f64> = (0..left.rgba8.len())
            .filter(|&i| left.rgba8[i][0] as i32 > left.rgba8[i][1] as i32 + 60)
            .map(|i| (i % left.width as usize) as f64)
            .collect();
        assert!(!xs.is_empty(), "the red sphere is out of view");
        xs.iter().sum::<f64>() / xs.len() as f64
    };
    let mut next = |world: &mut World, schedule: &mut Schedule, h: &mut MockHeadset| {
        frame_loop.step(world, schedule, h, None)
    };
    rendered(next(&mut world, &mut schedule, &mut headset));
    let before = red_column(&headset);

    // The sphere moves right while the headset skips frame 1.
    let mut spheres = world.query_filtered::<&mut Transform, With<Mesh3d>>();
    spheres.single_mut(&mut world).unwrap().translation.x += 0.5;
    let skipped = next(&mut world, &mut schedule, &mut headset);
    assert!(
        matches!(skipped, Ok(Step::Skipped(t)) if t.frame == 1),
        "expected frame 1 skipped, got {skipped:?}"
    );

    let stats = rendered(next(&mut world, &mut schedule, &mut headset));
    let after = red_column(&headset);
    assert!(
        after > before + 3.0,
        "frame 2 shows the sphere at column {after:.1}, where frame 0 had it ({before:.1}): \
         the move made during the skipped frame was lost (uploaded {} bytes)",
        stats.bytes_uploaded
    );
}
