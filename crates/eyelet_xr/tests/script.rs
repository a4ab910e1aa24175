//! The mock headset's script, eyes and clock: pure functions of time, tested without a GPU.

use eyelet_xr::{FrameClock, Hand, Keyframe, MockRig, Path, Pose, RIGHT_EYE_FOV, mirrored};
use glam::{DQuat, DVec3};
use std::f64::consts::FRAC_PI_2;

fn key(time: f64, position: DVec3, yaw: f64) -> Keyframe {
    Keyframe {
        time,
        pose: Pose::from_yaw(position, yaw),
    }
}

fn close_quat(a: DQuat, b: DQuat) -> bool {
    // q and −q are the same rotation.
    a.dot(b).abs() > 1.0 - 1e-12
}

#[test]
fn path_hits_keyframes_exactly_and_interpolates_halfway() {
    let a = DVec3::new(0.0, 1.6, 0.0);
    let b = DVec3::new(2.0, 1.6, -4.0);
    let c = DVec3::new(2.0, 1.0, -6.0);
    let path = Path::new(vec![
        key(0.0, a, 0.0),
        key(1.0, b, FRAC_PI_2),
        key(3.0, c, 0.0),
    ])
    .unwrap();
    for k in path.keyframes() {
        let p = path.sample(k.time);
        assert_eq!(p.position, k.pose.position, "at keyframe time {}", k.time);
        assert!(close_quat(p.orientation, k.pose.orientation));
    }
    let half = path.sample(0.5);
    assert!(half.position.distance(DVec3::new(1.0, 1.6, -2.0)) < 1e-12);
    assert!(close_quat(
        half.orientation,
        DQuat::from_rotation_y(FRAC_PI_2 / 2.0)
    ));
    assert!((half.orientation.length() - 1.0).abs() < 1e-12);
    let half2 = path.sample(2.0);
    assert!(half2.position.distance((b + c) / 2.0) < 1e-12);
    assert!(close_quat(
        half2.orientation,
        DQuat::from_rotation_y(FRAC_PI_2 / 2.0)
    ));
}

#[test]
fn path_holds_its_ends_outside_the_keyframes() {
    let path = Path::new(vec![key(1.0, DVec3::X, 0.3), key(2.0, DVec3::Y, 0.6)]).unwrap();
    assert_eq!(path.sample(-5.0), path.keyframes()[0].pose);
    assert_eq!(path.sample(f64::NAN), path.keyframes()[0].pose);
    assert_eq!(path.sample(99.0), path.keyframes()[1].pose);
}

#[test]
fn path_refuses_bad_keyframes() {
    assert!(Path::new(vec![]).is_err());
    assert!(Path::new(vec![key(1.0, DVec3::ZERO, 0.0), key(1.0, DVec3::X, 0.0)]).is_err());
    assert!(Path::new(vec![key(f64::NAN, DVec3::ZERO, 0.0)]).is_err());
    let zero = Keyframe {
        time: 0.0,
        pose: Pose::new(DVec3::ZERO, DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)),
    };
    assert!(Path::new(vec![zero]).is_err());
}

#[test]
fn turn_in_place_turns_the_whole_angle_without_moving() {
    let at = DVec3::new(0.0, 1.6, 0.0);
    let path = Path::turn_in_place(at, 2.0 * std::f64::consts::PI, 4.0);
    for i in 0..=40 {
        let t = i as f64 * 0.1;
        let p = path.sample(t);
        assert_eq!(p.position, at);
        let expected = DQuat::from_rotation_y(2.0 * std::f64::consts::PI * t / 4.0);
        assert!(close_quat(p.orientation, expected), "t = {t}");
    }
    // Three quarters through, the head looks along +X (a left turn of 270°).
    assert!(path.sample(3.0).forward().distance(DVec3::X) < 1e-9);
}

#[test]
fn walk_forward_moves_level_at_the_given_speed() {
    let start = Pose::new(
        DVec3::new(0.0, 1.6, 0.0),
        DQuat::from_rotation_y(FRAC_PI_2) * DQuat::from_rotation_x(-0.3),
    );
    let path = Path::walk_forward(start, 1.5, 2.0);
    let p = path.sample(1.0);
    assert!(p.position.distance(DVec3::new(-1.5, 1.6, 0.0)) < 1e-12);
    assert_eq!(p.orientation, start.orientation.normalize());
    assert_eq!(path.sample(10.0).position, path.sample(2.0).position);
}

#[test]
fn eyes_are_ipd_apart_perpendicular_to_the_head_forward() {
    let mut rig = MockRig::new(Path::turn_in_place(DVec3::new(1.0, 1.7, -2.0), 3.0, 1.0));
    rig.ipd = 0.07;
    for n in 0..90 {
        let frame = rig.frame(n);
        let head = rig.head.sample(frame.time.display_time);
        let [l, r] = frame.view.eyes;
        let between = r.position - l.position;
        assert!((between.length() - 0.07).abs() < 1e-12, "frame {n}");
        assert!(between.dot(head.forward()).abs() < 1e-12, "frame {n}");
        assert!(between.dot(head.orientation * DVec3::Y).abs() < 1e-12);
        // Right eye to the right, and the head midway between.
        assert!(between.dot(head.right()) > 0.0);
        assert!(frame.view.head_position().distance(head.position) < 1e-12);
        assert_eq!(l.orientation, head.orientation);
    }
}

#[test]
fn right_eye_fov_mirrors_the_left() {
    let rig = MockRig::default();
    assert_eq!(rig.fov[1], RIGHT_EYE_FOV);
    assert_eq!(mirrored(rig.fov[0]), rig.fov[1]);
    assert_eq!(rig.fov[0].angle_left, -0.82);
    assert_eq!(rig.fov[1].angle_right, 0.82);
    assert!(rig.validate().is_ok());
}

#[test]
fn hands_follow_the_head() {
    let rig = MockRig::new(Path::turn_in_place(
        DVec3::new(0.0, 1.6, 0.0),
        FRAC_PI_2,
        1.0,
    ));
    let start = rig.input_at(0.0).hand(Hand::Right).grip;
    let end = rig.input_at(1.0).hand(Hand::Right).grip;
    assert!(rig.input_at(1.0).hand(Hand::Right).tracked);
    // The right hand starts right of and in front of the head; after a quarter turn to the
    // left it is in front (−X) and to the right (−Z) of the turned head.
    assert!(start.position.distance(DVec3::new(0.2, 1.2, -0.35)) < 1e-12);
    assert!(end.position.distance(DVec3::new(-0.35, 1.2, -0.2)) < 1e-12);
}

#[test]
fn frame_timing_is_deterministic() {
    let clock = FrameClock::hz(90.0).unwrap();
    let times: Vec<f64> = (0..1000).map(|n| clock.display_time(n)).collect();
    let again: Vec<f64> = (0..1000).map(|n| clock.display_time(n)).collect();
    assert_eq!(times, again);
    assert_eq!(times[0], 0.0);
    assert_eq!(times[90], 1.0);
    for (n, t) in times.iter().enumerate() {
        assert_eq!(*t, n as f64 * (1.0 / 90.0));
    }
    // Two rigs with the same script predict the same frames, in any order of asking.
    let rig = MockRig::default();
    let late = rig.frame(500);
    for n in 0..500 {
        let _ = rig.frame(n);
    }
    assert_eq!(rig.frame(500), late);
    assert!((rig.frame(1).time.delta - 1.0 / 90.0).abs() < 1e-15);
    assert_eq!(rig.frame(0).time.delta, 0.0);
    assert!(FrameClock::hz(0.0).is_err());
    assert!(FrameClock::hz(f64::NAN).is_err());
}

#[test]
fn rig_refuses_bad_settings() {
    let rig = MockRig {
        ipd: -1.0,
        ..MockRig::default()
    };
    assert!(rig.validate().is_err());
    let rig = MockRig {
        near: 0.0,
        ..MockRig::default()
    };
    assert!(rig.validate().is_err());
    let mut rig = MockRig::default();
    rig.fov[0].angle_left = 2.0;
    assert!(rig.validate().is_err());
}
