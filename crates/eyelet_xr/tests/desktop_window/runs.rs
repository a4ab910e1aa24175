//! The window as a user drives it: keys and buttons through the X server, and the runs
//! the App calls ending on their frame count, on close, and on the session's end.

use super::*;

/// Keys and buttons sent through the X server (XTEST) reach the flatscreen's controls: W
/// walks the head forward, the left button pulls the right hand's trigger, moving the
/// pointer right turns the head right.
pub(crate) fn x_keys_and_buttons_move_the_head_and_pull_the_trigger(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    x11: &X11,
) -> Result<(), String> {
    let (mut world, mut schedule) = scene();
    let mut headset = flatscreen(gpu)?;
    headset.set_read_back(false);
    let start = headset.settings().start.position;
    let mut frames = FrameLoop::new(gpu, Default::default());
    let mut mirror = Mirror::open(desktop, gpu, "eyelet input test", EYE, ViewMode::Left)
        .map_err(|e| e.to_string())?;
    let id = x11_window(mirror.window().window())?;
    let mut run_until =
        |what: &str, done: &dyn Fn(&FlatscreenHeadset) -> bool| -> Result<(), String> {
            let t = std::time::Instant::now();
            while t.elapsed() < std::time::Duration::from_secs(5) {
                mirror
                    .pump(desktop, gpu, |e| headset.controls_mut().window_event(e))
                    .map_err(|e| e.to_string())?;
                mirror
                    .step(&mut frames, &mut world, &mut schedule, &mut headset)
                    .map_err(|e| e.to_string())?;
                if done(&headset) {
                    return Ok(());
                }
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
            let input = headset.last_views().map(|v| v.input);
            Err(format!("expected {what}; after 5 s the input is {input:?}"))
        };
    run_until("a first frame", &|_| true)?;
    x11.focus_and_point(id, EYE.0 as i16 / 2, EYE.1 as i16 / 2)?;
    run_until("the pointer in the window", &|_| true)?;
    x11.key(KEYCODE_W, true)?;
    x11.button(1, true)?;
    let walked = |h: &FlatscreenHeadset| {
        h.last_views().is_some_and(|v| {
            v.input.head.position.z < start.z - 0.05 && v.input.hand(Hand::Right).trigger == 1.0
        })
    };
    run_until(
        "the head walked forward (−Z) with the trigger pulled",
        &walked,
    )?;
    x11.key(KEYCODE_W, false)?;
    x11.button(1, false)?;
    run_until("the trigger released", &|h: &FlatscreenHeadset| {
        h.last_views()
            .is_some_and(|v| v.input.hand(Hand::Right).trigger == 0.0)
    })?;
    x11.focus_and_point(id, EYE.0 as i16 / 2 + 30, EYE.1 as i16 / 2)?;
    run_until(
        "the head turned right (forward +X)",
        &|h: &FlatscreenHeadset| {
            h.last_views()
                .is_some_and(|v| v.input.head.forward().x > 0.05)
        },
    )
}

/// `run_flatscreen` renders the frames asked for and returns; with no frame limit, closing
/// the window (the window manager's delete message) ends it with `Ok(Closed)`.
pub(crate) fn run_flatscreen_renders_frames_then_ends_on_close(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    _: &X11,
) -> Result<(), String> {
    let (mut world, mut schedule) = scene();
    let mut headset = flatscreen(gpu)?;
    let mut frames = FrameLoop::new(gpu, Default::default());
    let mut options = DesktopOptions {
        title: "eyelet run test".into(),
        frames: 3,
        ..Default::default()
    };
    let run = run_flatscreen(
        desktop,
        &mut frames,
        &mut world,
        &mut schedule,
        &mut headset,
        &options,
    )
    .map_err(|e| e.to_string())?;
    let last = headset.last_views().map(|v| v.time.frame);
    let stats_frame = run.last.as_ref().map(|s| s.frame);
    if run.end != RunEnd::Frames || run.rendered != 3 || last != Some(2) || stats_frame != Some(2) {
        return Err(format!(
            "3 frames: expected Frames, 3 rendered, the last frame 2; got {:?}, {}, \
             headset {last:?}, stats {stats_frame:?}",
            run.end, run.rendered
        ));
    }
    options.frames = 0;
    options.title = "eyelet close test".into();
    let closer = close_when_open(&options.title);
    let end = run_flatscreen(
        desktop,
        &mut frames,
        &mut world,
        &mut schedule,
        &mut headset,
        &options,
    )
    .map_err(|e| e.to_string())?
    .end;
    closer.join().map_err(|_| "the closing thread panicked")??;
    if end != RunEnd::Closed {
        return Err(format!("closing the window: expected Closed, got {end:?}"));
    }
    Ok(())
}

/// `run_mirror` drives the mock from the window's loop until the window is closed.
pub(crate) fn run_mirror_renders_the_mock_then_ends_on_close(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    _: &X11,
) -> Result<(), String> {
    let (mut world, mut schedule) = scene();
    let mut mock = MockHeadset::new(gpu, MockRig::default(), 64, 64).map_err(|e| e.to_string())?;
    let mut frames = FrameLoop::new(gpu, Default::default());
    let options = DesktopOptions {
        title: "eyelet mirror close test".into(),
        ..Default::default()
    };
    let closer = close_when_open(&options.title);
    let end = run_mirror(
        desktop,
        &mut frames,
        &mut world,
        &mut schedule,
        &mut mock,
        &options,
        |_| Ok(false),
    )
    .map_err(|e| e.to_string())?
    .end;
    closer.join().map_err(|_| "the closing thread panicked")??;
    if end != RunEnd::Closed || mock.next_frame() == 0 {
        return Err(format!(
            "expected Closed after some frames, got {end:?} after {} frames",
            mock.next_frame()
        ));
    }
    Ok(())
}

/// After the frames asked for, a headset that ends its session itself (`request_exit` says
/// `true`, as OpenXR's does) is stepped on until it exits: here the mock's script stops and
/// exits at frame 8.
pub(crate) fn run_mirror_steps_on_until_the_session_ends_after_an_exit_request(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    _: &X11,
) -> Result<(), String> {
    use eyelet_xr::SessionState as S;
    let (mut world, mut schedule) = scene();
    let rig = MockRig {
        session: [S::Idle, S::Ready, S::Synchronized, S::Visible, S::Focused]
            .map(|s| (0, s))
            .into_iter()
            .chain([(8, S::Stopping), (8, S::Exiting)])
            .collect(),
        ..MockRig::default()
    };
    let mut mock = MockHeadset::new(gpu, rig, 64, 64).map_err(|e| e.to_string())?;
    let mut frames = FrameLoop::new(gpu, Default::default());
    let options = DesktopOptions {
        title: "eyelet mirror exit test".into(),
        frames: 3,
        ..Default::default()
    };
    let mut requests = 0;
    let run = run_mirror(
        desktop,
        &mut frames,
        &mut world,
        &mut schedule,
        &mut mock,
        &options,
        |_| {
            requests += 1;
            Ok(true)
        },
    )
    .map_err(|e| e.to_string())?;
    if (run.end, run.rendered, requests) != (RunEnd::Frames, 8, 1) {
        return Err(format!(
            "expected Frames after 8 rendered frames and one exit request, got {:?} after {} \
             with {requests} requests",
            run.end, run.rendered
        ));
    }
    Ok(())
}

/// Without an X server to connect to, [`Desktop::new`] is refused with
/// `XrError::NoDisplay`, one line naming the problem (run in a child process: this one has
/// its event loop already).
pub(crate) fn no_display_is_refused_in_one_clear_line(
    _: &mut Desktop,
    _: &GpuContext,
    _: &X11,
) -> Result<(), String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let out = Command::new(exe)
        .arg(crate::PROBE_NO_DISPLAY)
        .env("DISPLAY", ":4242")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .map_err(|e| e.to_string())?;
    let said = String::from_utf8_lossy(&out.stdout);
    let line = said.trim();
    if !out.status.success()
        || !line.starts_with("no display for a desktop window")
        || line.lines().count() != 1
    {
        return Err(format!(
            "with DISPLAY=:4242 expected one line 'no display for a desktop window: ...', got \
             status {} and {line:?}",
            out.status
        ));
    }
    Ok(())
}
