//! The mock headset as a test double of an OpenXR runtime: a session that starts late and
//! ends by itself, dropped frames, per-eye sizes, haptics, through the one frame loop.

use std::sync::OnceLock;

use bevy_ecs::prelude::*;
use eyelet_render::GpuContext;
use eyelet_scene::*;
use eyelet_xr::{
    FrameLoop, Hand, HapticPulse, Haptics, Input, MockHeadset, MockRig, SessionState as S, Step,
};

fn gpu() -> &'static GpuContext {
    static GPU: OnceLock<GpuContext> = OnceLock::new();
    GPU.get_or_init(|| {
        GpuContext::headless().unwrap_or_else(|e| panic!("these tests need a GPU adapter: {e}"))
    })
}

fn scene() -> (World, Schedule) {
    let mut world = World::new();
    init_scene(&mut world);
    world.init_resource::<Input>();
    world.init_resource::<Haptics>();
    let mut schedule = Schedule::default();
    add_scene_systems(&mut schedule);
    (world, schedule)
}

/// What each step did: 'R' rendered, 's' skipped, 'X' exit.
fn run(headset: &mut MockHeadset, world: &mut World, schedule: &mut Schedule, n: usize) -> String {
    let mut frame_loop = FrameLoop::new(gpu(), Default::default());
    (0..n)
        .map(
            |_| match frame_loop.step(world, schedule, headset, None).unwrap() {
                Step::Rendered(_) => 'R',
                Step::Skipped(_) => 's',
                Step::Exit => 'X',
            },
        )
        .collect()
}

#[test]
fn a_session_that_becomes_visible_late_skips_until_then_and_exits_when_told() {
    let rig = MockRig {
        session: vec![
            (0, S::Idle),
            (1, S::Ready),
            (1, S::Synchronized),
            (3, S::Visible),
            (4, S::Focused),
            (6, S::Visible),
            (6, S::Synchronized),
            (6, S::Stopping),
            (7, S::Idle),
            (7, S::Exiting),
        ],
        dropped_frames: vec![4],
        ..MockRig::default()
    };
    let mut headset = MockHeadset::new(gpu(), rig, 16, 16).unwrap();
    let (mut world, mut schedule) = scene();
    // 0: idle, 1-2: synchronized (not shown), 3: visible, 4: dropped, 5: focused,
    // 6: stopping, 7: exiting.
    let steps = run(&mut headset, &mut world, &mut schedule, 8);
    assert_eq!(
        steps, "sssRsRsX",
        "expected frames rendered only while visible"
    );
    assert!(headset.session().unexpected().is_empty());
    assert!(!headset.session().is_running());
}

#[test]
fn per_eye_sizes_make_one_texture_of_the_larger_sides() {
    let headset =
        MockHeadset::with_eye_sizes(gpu(), MockRig::default(), [(40, 30), (36, 32)]).unwrap();
    let t = eyelet_xr::Headset::eye_targets(&headset);
    assert_eq!((t.width, t.height), (40, 32));
    assert_eq!(headset.eye_sizes(), [(40, 30), (36, 32)]);
}

#[test]
fn haptic_pulses_systems_ask_for_reach_the_mock_with_their_frame() {
    let (mut world, mut schedule) = scene();
    schedule.add_systems(
        (|time: Res<eyelet_xr::FrameTime>, mut haptics: ResMut<Haptics>| {
            if time.frame == 1 {
                haptics.pulse(HapticPulse::short(Hand::Left));
            }
        })
        .before(recenter_render_origin),
    );
    let mut headset = MockHeadset::new(gpu(), MockRig::default(), 16, 16).unwrap();
    assert_eq!(run(&mut headset, &mut world, &mut schedule, 3), "RRR");
    assert_eq!(
        headset.haptics_log(),
        &[(1, HapticPulse::short(Hand::Left))]
    );
    assert!(world.resource::<Haptics>().pending().is_empty(), "drained");
}

/// A hidden triangle over the lower-left corner of each eye's view, `c` wide in tangent
/// units (the default fields of view reach about tan 0.8 each way).
fn corner(c: f32) -> HiddenArea {
    let mesh = || {
        HiddenMesh::new(
            vec![
                glam::Vec2::new(-1.0, -1.0),
                glam::Vec2::new(-1.0 + c, -1.0),
                glam::Vec2::new(-1.0, -1.0 + c),
            ],
            vec![0, 1, 2],
        )
        .unwrap()
    };
    HiddenArea {
        eyes: [mesh(), mesh()],
    }
}

#[test]
fn the_scripted_hidden_area_reaches_the_renderer_and_its_change_event_replaces_it() {
    let rig = MockRig {
        hidden_area: vec![(0, corner(0.6)), (2, corner(1.2))],
        ..MockRig::default()
    };
    let mut headset = MockHeadset::new(gpu(), rig, 32, 32).unwrap();
    let (mut world, mut schedule) = scene();
    let mut frame_loop = FrameLoop::new(gpu(), Default::default());
    let hidden: Vec<u64> = (0..4)
        .map(
            |_| match frame_loop.step(&mut world, &mut schedule, &mut headset, None) {
                Ok(Step::Rendered(s)) => s.hidden_pixels,
                other => panic!("expected a rendered frame, got {other:?}"),
            },
        )
        .collect();
    assert!(hidden[0] > 0, "frame 0 hides pixels: {hidden:?}");
    assert_eq!(hidden[0], hidden[1], "{hidden:?}");
    assert!(
        hidden[2] > 2 * hidden[1],
        "the bigger mask from frame 2: {hidden:?}"
    );
    assert_eq!(*world.resource::<HiddenArea>(), corner(1.2));
}

#[test]
fn the_tracking_origin_places_head_eyes_and_hands_in_the_world_and_recordings_keep_tracking_space()
{
    let (mut world, mut schedule) = scene();
    let origin = eyelet_xr::Pose::from_yaw(
        glam::DVec3::new(5.0, 0.0, -3.0),
        std::f64::consts::FRAC_PI_2,
    );
    world.insert_resource(eyelet_xr::TrackingOrigin(origin));
    let rig = MockRig::default();
    let raw = rig.frame(0);
    let mut headset = MockHeadset::new(gpu(), rig, 16, 16).unwrap();
    let mut frame_loop = FrameLoop::new(gpu(), Default::default());
    let path = std::env::temp_dir().join(format!("eyelet_origin_{}.eyrec", std::process::id()));
    frame_loop.record(eyelet_xr::Recorder::create(&path, (16, 16)).unwrap());
    assert!(matches!(
        frame_loop.step(&mut world, &mut schedule, &mut headset, None),
        Ok(Step::Rendered(_))
    ));
    let head = world.resource::<Input>().head;
    let expected = origin.transform_point(raw.input.head.position);
    assert!(
        head.position.distance(expected) < 1e-12,
        "head at {}, expected {expected}",
        head.position
    );
    // Turned a quarter left: the head looks down −X.
    assert!(
        head.forward().distance(glam::DVec3::NEG_X) < 1e-12,
        "{}",
        head.forward()
    );
    let eye = world.resource::<StereoView>().eyes[1].position;
    assert!(eye.distance(origin.transform_point(raw.view.eyes[1].position)) < 1e-12);
    let grip = world.resource::<Input>().hand(Hand::Right).grip.position;
    assert!(
        grip.distance(origin.transform_point(raw.input.hand(Hand::Right).grip.position)) < 1e-12
    );
    frame_loop.take_recorder().unwrap().finish().unwrap();
    let rec = eyelet_xr::Recording::read(&path).unwrap();
    assert_eq!(
        rec.frames[0], raw,
        "the recording holds the headset's own poses"
    );
}

#[test]
fn the_frame_loop_clears_removal_records_each_frame_so_churn_does_not_pile_up() {
    let (mut world, mut schedule) = scene();
    let mesh = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::cube(0.2))
        .unwrap();
    let material = world
        .resource_mut::<Assets<Material>>()
        .insert(Material::default())
        .unwrap();
    let mut headset = MockHeadset::new(gpu(), MockRig::default(), 16, 16).unwrap();
    let mut frame_loop = FrameLoop::new(gpu(), Default::default());
    for n in 0..5 {
        let e = world
            .spawn((
                Mesh3d(mesh),
                Material3d(material),
                Transform::from_xyz(0.0, 1.6, -2.0),
            ))
            .id();
        frame_loop
            .step(&mut world, &mut schedule, &mut headset, None)
            .unwrap();
        world.despawn(e);
        frame_loop
            .step(&mut world, &mut schedule, &mut headset, None)
            .unwrap();
        let kept = world.removed::<Mesh3d>().count();
        assert_eq!(
            kept, 0,
            "after churn cycle {n}: {kept} removal records kept"
        );
        assert!(
            world.resource::<GatheredFrame>().items.is_empty(),
            "cycle {n}: the despawned cube is gone"
        );
    }
}
