//! What the window shows equals the eye images it was given: the blit alone, the mirror
//! in each mode, letterboxed after a resize, the flatscreen, the mock's mirror, and a
//! flatscreen recording replayed headless.

use super::*;

/// The blit into an sRGB and into a plain UNORM target (surfaces may be either) keeps the
/// eye image's bytes, for every 8-bit value, in each mode; no window involved.
pub(crate) fn blit_keeps_bytes_into_srgb_and_unorm_targets(
    _: &mut Desktop,
    gpu: &GpuContext,
    _: &X11,
) -> Result<(), String> {
    let eyes = pattern_eyes(gpu)?;
    for format in [
        wgpu::TextureFormat::Rgba8UnormSrgb,
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureFormat::Bgra8Unorm,
    ] {
        let blit = Blit::new(gpu, format).map_err(|e| e.to_string())?;
        for mode in [ViewMode::Left, ViewMode::Right, ViewMode::Both] {
            let size = mode.content_size(EYE.0, EYE.1);
            let got = blit_offscreen(gpu, &blit, &eyes.targets, mode, size)?;
            let want = expected_window(&eyes.images, mode, size);
            if let Some(d) = first_difference(&want, &got) {
                return Err(format!("{mode:?} into {format:?}: {d}"));
            }
        }
    }
    Ok(())
}

/// Each view mode in a window of exactly its content's size shows the eye images' bytes.
pub(crate) fn mirror_blit_shows_each_mode_exactly(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    x11: &X11,
) -> Result<(), String> {
    let eyes = pattern_eyes(gpu)?;
    for mode in [ViewMode::Left, ViewMode::Right, ViewMode::Both] {
        let size = mode.content_size(EYE.0, EYE.1);
        let window = open(desktop, size)?;
        let mut mirror = Mirror::new(gpu, window.clone(), mode).map_err(|e| e.to_string())?;
        let want = expected_window(&eyes.images, mode, size);
        let got = x11.until_shown(desktop, x11_window(&window)?, &want, || {
            mirror.show(gpu, &eyes.targets).map_err(|e| e.to_string())
        })?;
        if let Some(d) = first_difference(&want, &got) {
            return Err(format!(
                "{mode:?} (surface {:?}): the window differs from the eye image: {d}",
                mirror.window().format()
            ));
        }
    }
    Ok(())
}

/// A window made wider than the content keeps the eye at scale 1 between black bars; a
/// zero size (minimized) presents nothing.
pub(crate) fn resize_letterboxes_and_zero_size_skips(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    x11: &X11,
) -> Result<(), String> {
    let eyes = pattern_eyes(gpu)?;
    let window = open(desktop, EYE)?;
    let mut mirror = Mirror::new(gpu, window.clone(), ViewMode::Left).map_err(|e| e.to_string())?;
    let wide = (EYE.0 * 2, EYE.1);
    let _ = window.request_inner_size(PhysicalSize::new(wide.0, wide.1));
    // The mirror's own event handling sees the resize and reconfigures the surface.
    let start = Instant::now();
    while mirror.window().size() != wide && start.elapsed() < SHOW_TIMEOUT {
        mirror
            .pump(desktop, gpu, |_| None)
            .map_err(|e| e.to_string())?;
        std::thread::sleep(Duration::from_millis(10));
    }
    if mirror.window().size() != wide {
        return Err(format!(
            "after the resize the surface is {:?}, expected {wide:?}",
            mirror.window().size()
        ));
    }
    let want = expected_window(&eyes.images, ViewMode::Left, wide);
    let got = x11.until_shown(desktop, x11_window(&window)?, &want, || {
        mirror.show(gpu, &eyes.targets).map_err(|e| e.to_string())
    })?;
    if let Some(d) = first_difference(&want, &got) {
        return Err(format!("letterboxed {wide:?}: {d}"));
    }
    mirror.resize(gpu, 0, 0);
    let shown = mirror.show(gpu, &eyes.targets).map_err(|e| e.to_string())?;
    if shown {
        return Err("a zero-size (minimized) window presented a frame; expected none".into());
    }
    Ok(())
}

/// The flatscreen renders the scene in stereo through the frame loop and the window shows
/// the eye images it rendered, in each view mode (the head stands still, so every frame
/// renders the same images).
pub(crate) fn flatscreen_window_shows_its_eye_images(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    x11: &X11,
) -> Result<(), String> {
    let (mut world, mut schedule) = scene();
    let mut headset = flatscreen(gpu)?;
    let mut frames = FrameLoop::new(gpu, Default::default());
    for mode in [ViewMode::Left, ViewMode::Right, ViewMode::Both] {
        let mut mirror = Mirror::open(desktop, gpu, "eyelet flatscreen test", EYE, mode)
            .map_err(|e| e.to_string())?;
        let id = x11_window(mirror.window().window())?;
        frames
            .step(&mut world, &mut schedule, &mut headset, Some(&mut mirror))
            .map_err(|e| e.to_string())?;
        let images = headset
            .images()
            .cloned()
            .ok_or("the flatscreen read nothing back")?;
        let [left, right] = frames_of(&images);
        if left == right {
            return Err("the flatscreen's two eyes rendered the same image: not stereo".into());
        }
        let size = mode.content_size(EYE.0, EYE.1);
        let want = expected_window(&[left, right], mode, size);
        let got = x11.until_shown(desktop, id, &want, || {
            frames
                .step(&mut world, &mut schedule, &mut headset, Some(&mut mirror))
                .map(|s| matches!(s, Step::Rendered(_)))
                .map_err(|e| e.to_string())
        })?;
        if let Some(d) = first_difference(&want, &got) {
            return Err(format!(
                "flatscreen {mode:?}: the window differs from the eye images: {d}"
            ));
        }
        // The head stands still: the frame is left in the eye targets, and the window
        // still shows it.
        let step = frames
            .step(&mut world, &mut schedule, &mut headset, Some(&mut mirror))
            .map_err(|e| e.to_string())?;
        match step {
            Step::Rendered(st) if st.reused => {}
            other => {
                return Err(format!(
                    "flatscreen {mode:?}: a still frame is left in its targets, got {other:?}"
                ));
            }
        }
        let got = x11.until_shown(desktop, id, &want, || Ok(true))?;
        if let Some(d) = first_difference(&want, &got) {
            return Err(format!(
                "flatscreen {mode:?}: after a still frame the window differs: {d}"
            ));
        }
    }
    Ok(())
}

/// A mirror of the mock headset shows the eye images the mock read back, both side by side.
pub(crate) fn mirror_of_the_mock_shows_its_eye_images(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    x11: &X11,
) -> Result<(), String> {
    let (mut world, mut schedule) = scene();
    let size = (80, 60);
    let mut mock =
        MockHeadset::new(gpu, MockRig::default(), size.0, size.1).map_err(|e| e.to_string())?;
    let mut frames = FrameLoop::new(gpu, Default::default());
    let mut mirror = Mirror::open(desktop, gpu, "eyelet mirror test", size, ViewMode::Both)
        .map_err(|e| e.to_string())?;
    let id = x11_window(mirror.window().window())?;
    let mut images = None;
    for _ in 0..10 {
        mirror
            .step(&mut frames, &mut world, &mut schedule, &mut mock)
            .map_err(|e| e.to_string())?;
        images = mock.images().cloned();
        if images.is_some() {
            break;
        }
    }
    let images = frames_of(&images.ok_or("the mock rendered no frame in 10")?);
    let want = expected_window(&images, ViewMode::Both, (size.0 * 2, size.1));
    let got = x11.until_shown(desktop, id, &want, || {
        mirror
            .step(&mut frames, &mut world, &mut schedule, &mut mock)
            .map(|s| matches!(s, Step::Rendered(_)))
            .map_err(|e| e.to_string())
    })?;
    if let Some(d) = first_difference(&want, &got) {
        return Err(format!(
            "mirror of the mock: the window differs from its eyes: {d}"
        ));
    }
    Ok(())
}

/// A flatscreen run recorded while the head walks and turns, replayed headless with the
/// mock, gives the images the window showed, frame by frame (read back from the X server).
pub(crate) fn flatscreen_recording_replays_headless_to_what_the_window_showed(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    x11: &X11,
) -> Result<(), String> {
    use eyelet_xr::desktop::{event::ElementState, keyboard::KeyCode, keyboard::PhysicalKey};
    use eyelet_xr::{Recorder, Recording};
    let path = std::env::temp_dir().join(format!("eyelet_desktop_{}.rec", std::process::id()));
    let (mut world, mut schedule) = scene();
    let mut headset = flatscreen(gpu)?;
    let mut frames = FrameLoop::new(gpu, Default::default());
    let mut mirror = Mirror::open(desktop, gpu, "eyelet record test", EYE, ViewMode::Both)
        .map_err(|e| e.to_string())?;
    let id = x11_window(mirror.window().window())?;
    let size = ViewMode::Both.content_size(EYE.0, EYE.1);
    // Until the window is mapped and shows what is presented (the head stands still).
    let step = |frames: &mut FrameLoop,
                world: &mut World,
                schedule: &mut Schedule,
                headset: &mut FlatscreenHeadset,
                mirror: &mut Mirror|
     -> Result<Frame, String> {
        frames
            .step(world, schedule, headset, Some(mirror))
            .map_err(|e| e.to_string())?;
        let images = headset.images().cloned().ok_or("no eye images read back")?;
        Ok(expected_window(&frames_of(&images), ViewMode::Both, size))
    };
    let want = step(
        &mut frames,
        &mut world,
        &mut schedule,
        &mut headset,
        &mut mirror,
    )?;
    let got = x11.until_shown(desktop, id, &want, || {
        step(
            &mut frames,
            &mut world,
            &mut schedule,
            &mut headset,
            &mut mirror,
        )
        .map(|_| true)
    })?;
    if let Some(d) = first_difference(&want, &got) {
        return Err(format!(
            "before recording, the window never showed the eyes: {d}"
        ));
    }
    frames.record(Recorder::create(&path, EYE).map_err(|e| e.to_string())?);
    let controls = headset.controls_mut();
    controls.key(
        PhysicalKey::Code(KeyCode::KeyW),
        ElementState::Pressed,
        false,
    );
    let mut shown = Vec::new();
    for i in 0..5 {
        headset.controls_mut().mouse_motion(15.0, -4.0);
        if i == 2 {
            let c = headset.controls_mut();
            c.mouse_button(
                eyelet_xr::desktop::event::MouseButton::Left,
                ElementState::Pressed,
            );
        }
        let want = step(
            &mut frames,
            &mut world,
            &mut schedule,
            &mut headset,
            &mut mirror,
        )?;
        let got = x11.wait_for(id, &want)?;
        if let Some(d) = first_difference(&want, &got) {
            return Err(format!(
                "recorded frame {i}: the window differs from the eyes: {d}"
            ));
        }
        shown.push(got);
    }
    frames
        .take_recorder()
        .ok_or("the frame loop lost its recorder")?
        .finish()
        .map_err(|e| e.to_string())?;
    drop(mirror);
    let recording = Recording::read(&path).map_err(|e| e.to_string())?;
    let _ = std::fs::remove_file(&path);
    if recording.frames.len() != 5 {
        return Err(format!(
            "expected 5 recorded frames, got {}",
            recording.frames.len()
        ));
    }
    let (mut world, mut schedule) = scene();
    let mut mock = MockHeadset::replay(gpu, recording).map_err(|e| e.to_string())?;
    let mut replay = FrameLoop::new(gpu, Default::default());
    for (i, window) in shown.iter().enumerate() {
        replay
            .step(&mut world, &mut schedule, &mut mock, None)
            .map_err(|e| e.to_string())?;
        let images = mock
            .images()
            .cloned()
            .ok_or("the replay read nothing back")?;
        let replayed = expected_window(&frames_of(&images), ViewMode::Both, size);
        if let Some(d) = first_difference(window, &replayed) {
            return Err(format!(
                "frame {i} replayed headless differs from the window: {d}"
            ));
        }
    }
    if shown.windows(2).any(|w| w[0] == w[1]) {
        return Err("the head moved but two recorded frames look the same".into());
    }
    Ok(())
}
