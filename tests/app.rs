//! The umbrella `App` as an example uses it, headless on the software adapter.

use eyelet::prelude::*;
use eyelet::render::GpuContext;

#[test]
fn app_runs_headless_frames_and_refuses_an_endless_headless_run() {
    let gpu =
        GpuContext::headless().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let mut app = App::new();
    let mesh = app.add_mesh(Mesh::cube(0.5)).unwrap();
    let material = app.add_material(Material::default()).unwrap();
    app.world_mut().spawn((
        Mesh3d(mesh),
        Material3d(material),
        Transform::from_xyz(0.0, 1.6, -2.0),
    ));
    // A user system sees the frame the headset is about to show.
    #[derive(Resource, Default)]
    struct Seen(Vec<u64>);
    app.world_mut().init_resource::<Seen>();
    app.add_systems(|time: Res<FrameTime>, mut seen: ResMut<Seen>| seen.0.push(time.frame));
    app.head_path(Path::walk_forward(
        Pose::new(DVec3::new(0.0, 1.6, 0.0), DQuat::IDENTITY),
        1.0,
        1.0,
    ));

    let dir = std::env::temp_dir().join(format!("eyelet_app_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let stats = app.run_headless_on(&gpu, 2, (32, 24), &dir).unwrap();
    assert_eq!(stats.iter().map(|s| s.frame).collect::<Vec<_>>(), [0, 1]);
    assert_eq!(app.world().resource::<Seen>().0, [0, 1]);
    for f in ["frame_0001_left.png", "frame_0001_right.png", "stats.json"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // The head walked: frame 1's eyes are 1/90 m further along −Z than frame 0's.
    let z = app.world().resource::<StereoView>().head_position().z;
    assert!((z + 1.0 / 90.0).abs() < 1e-9, "{z}");

    // Headless with a frame count of 0 would never end: refused, naming the flags.
    let err = app.run(&RunArgs::headless(0, (8, 8), &dir)).unwrap_err();
    assert!(err.to_string().contains("--frames 0"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
