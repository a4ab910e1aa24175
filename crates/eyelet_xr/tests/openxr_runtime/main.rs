//! The OpenXR headset on a real runtime (Monado with its null compositor and simulated HMD,
//! `/work/shared/tools/README.md`), driven through [`FrameLoop::step`]. They run when
//! `XR_RUNTIME_JSON` names a runtime and must then pass; without it they print that they did
//! not run.
//!
//! The loader allows one `XrInstance` per process, so the tests share one session run: the
//! first test to get there runs it (60 rendered frames, an exit request, teardown) and each
//! test checks its part of what was recorded.
//!
//! ```text
//! XR_RUNTIME_JSON=<build>/openxr_monado-dev.json XRT_COMPOSITOR_NULL=1 SIMULATED_ENABLE=1 \
//!   XRT_LOG=error WGPU_BACKEND=vulkan cargo test -p eyelet_xr --test openxr_runtime
//! ```

mod session;

use eyelet_render::RendererSettings;
use eyelet_testkit::compare::Thresholds;
use eyelet_xr::openxr::{OpenXrHeadset, OpenXrSettings};
use eyelet_xr::{FrameLoop, SessionState, Step};
use glam::DVec3;
use session::*;

#[test]
fn reaches_focused_and_renders_60_frames_with_projection_and_depth_layers() {
    if skip() {
        return;
    }
    let run = run();
    eprintln!(
        "{}: {}x{} per eye, {} rendered, {} skipped, depth layer {}, states {:?}",
        run.name,
        run.eye_size.0,
        run.eye_size.1,
        run.rendered,
        run.skipped,
        run.submits_depth,
        run.states
    );
    assert!(
        run.states.contains(&SessionState::Focused),
        "{:?}",
        run.states
    );
    assert_eq!(run.rendered, FRAMES);
    assert!(
        run.submits_depth,
        "the runtime offers XR_KHR_composition_layer_depth and D32_SFLOAT: depth is submitted"
    );
    // The submitted depth is the scene's: the wall ahead, not the cleared infinity (0).
    assert_eq!(
        run.depth.len(),
        CHECKED.len(),
        "depth read at each checked frame"
    );
    for d in &run.depth {
        assert!(
            d.iter().all(|&z| z > 1e-3 && z <= 1.0),
            "expected the wall's reversed-Z depth (near / distance) at the centre, got {d:?}"
        );
    }
    eprintln!("submitted depth at the centre: {:?}", run.depth);
}

#[test]
fn an_exit_request_ends_the_session_through_stopping_and_exiting() {
    if skip() {
        return;
    }
    let run = run();
    let pos = |s| run.states.iter().rposition(|x| *x == s);
    let (focused, stopping, idle, exiting) = (
        pos(SessionState::Focused),
        pos(SessionState::Stopping),
        pos(SessionState::Idle),
        pos(SessionState::Exiting),
    );
    assert!(
        focused < stopping && stopping < idle && idle < exiting && exiting.is_some(),
        "expected FOCUSED .. STOPPING, IDLE, EXITING; got {:?}",
        run.states
    );
    assert_eq!(run.states.last(), Some(&SessionState::Exiting));
    eprintln!("exit took {} steps", run.steps_to_exit);
}

#[test]
fn eye_images_read_back_match_the_reference_for_the_runtimes_views() {
    if skip() {
        return;
    }
    let run = run();
    assert_eq!(run.checks.len(), CHECKED.len());
    let mut failures = Vec::new();
    for (n, (comparisons, _)) in CHECKED.iter().zip(&run.checks) {
        for (eye, c) in comparisons.iter().enumerate() {
            eprintln!("frame {n} eye {eye}: {c}");
            if let Err(e) = c.check(&Thresholds::default()) {
                failures.push(format!("frame {n} eye {eye}: {e}"));
            }
            assert!(
                c.compared > 1000,
                "frame {n} eye {eye}: too little compared: {c}"
            );
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_visibility_mask_reaches_the_gathered_views() {
    if skip() {
        return;
    }
    let run = run();
    // Monado's simulated HMD: 12 indices (4 triangles) per eye.
    assert!(
        run.hidden_triangles.iter().all(|&t| t > 0),
        "{:?}",
        run.hidden_triangles
    );
}

#[test]
fn hidden_pixels_stay_at_the_clear_colour() {
    if skip() {
        return;
    }
    let run = run();
    for (n, (_, hidden)) in CHECKED.iter().zip(&run.checks) {
        for (eye, (shaded, of)) in hidden.iter().enumerate() {
            eprintln!("frame {n} eye {eye}: {shaded} of {of} hidden pixels shaded");
            assert!(*of > 0, "the hidden area covers some pixels");
            assert_eq!(*shaded, 0, "frame {n} eye {eye}: hidden pixels were shaded");
        }
    }
    let pixels = u64::from(run.eye_size.0 * run.eye_size.1) * 2;
    eprintln!(
        "FrameStats::hidden_pixels: {} of {pixels} ({:.1}%) never shaded",
        run.hidden_pixels,
        run.hidden_pixels as f64 * 100.0 / pixels as f64
    );
    let inner: usize = run.checks[0].1.iter().map(|h| h.1).sum();
    assert!(
        run.hidden_pixels >= inner as u64,
        "the renderer counts at least the pixels well inside the mask ({inner})"
    );
}

#[test]
fn haptics_reach_the_runtime_and_hands_are_tracked_when_simulated() {
    if skip() {
        return;
    }
    let run = run();
    assert!(
        run.pulsed,
        "no pulse was sent: the session never got FOCUSED"
    );
    eprintln!(
        "hands tracked: {:?}, last input {:?}",
        run.tracked, run.input
    );
    let head = run.input.head.position;
    assert!(
        (1.0..2.2).contains(&head.y),
        "the head is about 1.6 m above the STAGE floor: {head}"
    );
    for hand in &run.input.hands {
        if hand.tracked {
            let d = hand.grip.position.distance(head);
            assert!(d < 2.0, "a tracked hand within reach of the head: {d} m");
        }
    }
    for (h, var) in ["SIMULATED_LEFT", "SIMULATED_RIGHT"].iter().enumerate() {
        if std::env::var_os(var).is_some() {
            assert!(run.tracked[h], "{var} is set: that hand should be tracked");
        }
    }
}

/// The app may drop the headset before the renderer it lent its device to: the session,
/// swapchains and spaces go at once, the Vulkan device only when wgpu lets go of it too.
/// (Runs after the shared run: one `XrInstance` at a time.)
#[test]
fn the_headset_may_be_dropped_before_the_renderer() {
    if skip() {
        return;
    }
    let _ = run();
    let mut headset = OpenXrHeadset::new(&OpenXrSettings {
        actions: false,
        ..Default::default()
    })
    .expect("a second session after the first was torn down");
    let gpu = headset.gpu().clone();
    let mut frame_loop = FrameLoop::new(&gpu, RendererSettings::default());
    let (mut world, mut schedule) = scene();
    let mut rendered = 0;
    for _ in 0..100 {
        if rendered == 3 {
            break;
        }
        if let Step::Rendered(_) = frame_loop
            .step(&mut world, &mut schedule, &mut headset, None)
            .expect("a frame")
        {
            rendered += 1;
        }
    }
    assert_eq!(rendered, 3);
    drop(headset);
    // The device still works for whoever holds it.
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 256,
        usage: wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    gpu.queue.write_buffer(&buffer, 0, &[7; 256]);
    gpu.queue.submit([]);
    gpu.wait_idle().expect("the device outlives the session");
    drop(frame_loop);
    drop(gpu);
}

#[test]
fn recentring_moves_the_world_origin_under_the_head() {
    if skip() {
        return;
    }
    let (before, after) = run().recentred.expect("the run recentred");
    eprintln!(
        "head before {:?}, after {:?}",
        before.position, after.position
    );
    // The simulated head wobbles by a few centimetres between frames (50 ms apart).
    let level = |p: &eyelet_xr::Pose| {
        let f = p.orientation * DVec3::NEG_Z;
        DVec3::new(f.x, 0.0, f.z).normalize()
    };
    assert!(
        after.position.x.abs() < 0.05 && after.position.z.abs() < 0.05,
        "{after:?}"
    );
    assert!((after.position.y - before.position.y).abs() < 0.05);
    assert!(
        level(&after).dot(DVec3::NEG_Z) > 0.998,
        "{:?}",
        level(&after)
    );
}
