//! The desktop window on a real X server: what the window shows, read back from the server
//! (`GetImage`), equals the eye image it was given. Runs on whichever software adapter
//! `WGPU_BACKEND` picks (lavapipe with `vulkan`, llvmpipe through EGL with `gl`).
//!
//! winit allows one event loop per process, on the main thread, so this binary has no test
//! harness: `main` runs the checks in turn on one [`Desktop`] and one device, prints what
//! each expected and got when it fails, and ends with a `N passed, N failed` line. Without
//! `DISPLAY` it starts its own `Xvfb` (and stops it at the end); without `Xvfb` it fails
//! with a message saying what to install.

mod support;

use std::process::ExitCode;

use bevy_ecs::prelude::*;
use eyelet_render::{EyeTargets, GpuContext};
use eyelet_scene::*;
use eyelet_xr::desktop::{
    Blit, Desktop, Mirror, ViewMode, dpi::PhysicalSize, winit_window::Window,
};
use eyelet_xr::desktop::{
    DesktopOptions, FlatscreenHeadset, FlatscreenSettings, RunEnd, run_flatscreen, run_mirror,
};
use eyelet_xr::{FrameLoop, Hand, MockHeadset, MockRig, Step};
use glam::Vec3;
use support::{Frame, X11, expected_window, eye_pattern, first_difference};

/// Pixels per eye: small, as every GPU test here.
const EYE: (u32, u32) = (96, 64);

type Check = fn(&mut Desktop, &GpuContext, &X11) -> Result<(), String>;

/// Each check with its name.
macro_rules! checks {
    ($($check:ident),* $(,)?) => {
        &[$((stringify!($check), $check as Check)),*]
    };
}

fn main() -> ExitCode {
    let server = match support::Xvfb::ensure() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("desktop_window: {e}");
            return ExitCode::FAILURE;
        }
    };
    server.watchdog(std::time::Duration::from_secs(300));
    let run = || -> Result<(u32, u32), String> {
        let mut desktop = Desktop::new().map_err(|e| e.to_string())?;
        let gpu = desktop
            .gpu_context()
            .map_err(|e| format!("these tests need a GPU adapter: {e}"))?;
        println!(
            "desktop_window on {} ({})",
            gpu.caps.adapter_name,
            gpu.backend_name()
        );
        let x11 = X11::connect()?;
        let checks: &[(&str, Check)] = checks![
            blit_keeps_bytes_into_srgb_and_unorm_targets,
            mirror_blit_shows_each_mode_exactly,
            resize_letterboxes_and_zero_size_skips,
            flatscreen_window_shows_its_eye_images,
            mirror_of_the_mock_shows_its_eye_images,
            x_keys_and_buttons_move_the_head_and_pull_the_trigger,
            run_flatscreen_renders_frames_then_ends_on_close,
            run_mirror_renders_the_mock_then_ends_on_close,
            run_mirror_steps_on_until_the_session_ends_after_an_exit_request,
            flatscreen_recording_replays_headless_to_what_the_window_showed,
        ];
        let (mut passed, mut failed) = (0, 0);
        // `desktop_window NAME` runs the checks whose names contain NAME.
        let filter = std::env::args().nth(1).unwrap_or_default();
        for (name, check) in checks.iter().filter(|(n, _)| n.contains(filter.as_str())) {
            match check(&mut desktop, &gpu, &x11) {
                Ok(()) => {
                    println!("test {name} ... ok");
                    passed += 1;
                }
                Err(e) => {
                    println!("test {name} ... FAILED\n  {}", e.replace('\n', "\n  "));
                    failed += 1;
                }
            }
        }
        Ok((passed, failed))
    };
    let result = run();
    drop(server);
    match result {
        Ok((passed, failed)) => {
            println!("{passed} passed, {failed} failed");
            if failed == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("desktop_window: {e}");
            println!("0 passed, 1 failed");
            ExitCode::FAILURE
        }
    }
}

fn open(desktop: &mut Desktop, size: (u32, u32)) -> Result<std::sync::Arc<Window>, String> {
    desktop
        .open_window(
            Window::default_attributes()
                .with_title("eyelet test")
                .with_inner_size(PhysicalSize::new(size.0, size.1))
                .with_resizable(true),
        )
        .map_err(|e| e.to_string())
}

/// A 2-layer sRGB texture holding a known pattern per eye (every 8-bit value in each
/// channel, the eyes and the top and bottom told apart), as a headset's eye image would be.
struct PatternEyes {
    _texture: wgpu::Texture,
    targets: EyeTargets,
    images: [Frame; 2],
}

fn pattern_eyes(gpu: &GpuContext) -> Result<PatternEyes, String> {
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("pattern eyes"),
        size: wgpu::Extent3d {
            width: EYE.0,
            height: EYE.1,
            depth_or_array_layers: 2,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let images = [eye_pattern(EYE, 0), eye_pattern(EYE, 1)];
    for (layer, image) in images.iter().enumerate() {
        gpu.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer as u32,
                },
                aspect: wgpu::TextureAspect::All,
            },
            image.rgba.as_flattened(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(EYE.0 * 4),
                rows_per_image: Some(EYE.1),
            },
            wgpu::Extent3d {
                width: EYE.0,
                height: EYE.1,
                depth_or_array_layers: 1,
            },
        );
    }
    let targets = EyeTargets::from_texture(&texture).map_err(|e| e.to_string())?;
    Ok(PatternEyes {
        _texture: texture,
        targets,
        images,
    })
}

/// The blit into an sRGB and into a plain UNORM target (surfaces may be either) keeps the
/// eye image's bytes, for every 8-bit value, in each mode; no window involved.
fn blit_keeps_bytes_into_srgb_and_unorm_targets(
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
            let got = support::blit_offscreen(gpu, &blit, &eyes.targets, mode, size)?;
            let want = expected_window(&eyes.images, mode, size);
            if let Some(d) = first_difference(&want, &got) {
                return Err(format!("{mode:?} into {format:?}: {d}"));
            }
        }
    }
    Ok(())
}

/// Each view mode in a window of exactly its content's size shows the eye images' bytes.
fn mirror_blit_shows_each_mode_exactly(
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
        let got = x11.until_shown(desktop, support::x11_window(&window)?, &want, || {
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
fn resize_letterboxes_and_zero_size_skips(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    x11: &X11,
) -> Result<(), String> {
    let eyes = pattern_eyes(gpu)?;
    let window = open(desktop, EYE)?;
    let mut mirror = Mirror::new(gpu, window.clone(), ViewMode::Left).map_err(|e| e.to_string())?;
    let wide = (EYE.0 * 2, EYE.1);
    let _ = window.request_inner_size(PhysicalSize::new(wide.0, wide.1));
    support::wait_for_resize(desktop, &window, wide, |w, h| mirror.resize(gpu, w, h))?;
    if mirror.window().size() != wide {
        return Err(format!(
            "after the resize the surface is {:?}, expected {wide:?}",
            mirror.window().size()
        ));
    }
    let want = expected_window(&eyes.images, ViewMode::Left, wide);
    let got = x11.until_shown(desktop, support::x11_window(&window)?, &want, || {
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

/// A lit sphere left of centre and a box to the right in front of the default head, so the
/// eyes differ and left, right and top, bottom are told apart.
fn scene() -> (World, Schedule) {
    let mut world = World::new();
    init_scene(&mut world);
    let sphere = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::uv_sphere(0.4, 24, 12))
        .unwrap();
    let cube = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::cube(0.5))
        .unwrap();
    let red = world
        .resource_mut::<Assets<Material>>()
        .insert(Material::new(ShadingModel::Phong, Vec3::new(0.8, 0.1, 0.1)))
        .unwrap();
    let green = world
        .resource_mut::<Assets<Material>>()
        .insert(Material::new(
            ShadingModel::Lambert,
            Vec3::new(0.1, 0.7, 0.2),
        ))
        .unwrap();
    world.spawn((
        Mesh3d(sphere),
        Material3d(red),
        Transform::from_xyz(-0.4, 1.8, -2.0),
    ));
    world.spawn((
        Mesh3d(cube),
        Material3d(green),
        Transform::from_xyz(0.5, 1.3, -2.5),
    ));
    world.spawn((
        PointLight {
            color: Vec3::ONE,
            intensity: 6.0,
            range: None,
        },
        Transform::from_xyz(1.0, 2.5, 0.0),
    ));
    let mut schedule = Schedule::default();
    add_scene_systems(&mut schedule);
    (world, schedule)
}

fn frames_of(images: &[eyelet_render::EyeImage; 2]) -> [Frame; 2] {
    images.clone().map(|i| Frame {
        width: i.width,
        height: i.height,
        rgba: i.rgba8,
    })
}

fn flatscreen(gpu: &GpuContext) -> Result<FlatscreenHeadset, String> {
    let mut headset = FlatscreenHeadset::new(
        gpu,
        FlatscreenSettings {
            width: EYE.0,
            height: EYE.1,
            ..Default::default()
        },
    )
    .map_err(|e| e.to_string())?;
    headset.set_read_back(true);
    Ok(headset)
}

/// The flatscreen renders the scene in stereo through the frame loop and the window shows
/// the eye images it rendered, in each view mode (the head stands still, so every frame
/// renders the same images).
fn flatscreen_window_shows_its_eye_images(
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
        let id = support::x11_window(mirror.window().window())?;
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
    }
    Ok(())
}

/// A mirror of the mock headset shows the eye images the mock read back, both side by side.
fn mirror_of_the_mock_shows_its_eye_images(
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
    let id = support::x11_window(mirror.window().window())?;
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

/// Keys and buttons sent through the X server (XTEST) reach the flatscreen's controls: W
/// walks the head forward, the left button pulls the right hand's trigger, moving the
/// pointer right turns the head right.
fn x_keys_and_buttons_move_the_head_and_pull_the_trigger(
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
    let id = support::x11_window(mirror.window().window())?;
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
    x11.key(support::KEYCODE_W, true)?;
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
    x11.key(support::KEYCODE_W, false)?;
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
fn run_flatscreen_renders_frames_then_ends_on_close(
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
    let closer = support::close_when_open(&options.title);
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
fn run_mirror_renders_the_mock_then_ends_on_close(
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
    let closer = support::close_when_open(&options.title);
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
fn run_mirror_steps_on_until_the_session_ends_after_an_exit_request(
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

/// A flatscreen run recorded while the head walks and turns, replayed headless with the
/// mock, gives the images the window showed, frame by frame (read back from the X server).
fn flatscreen_recording_replays_headless_to_what_the_window_showed(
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
    let id = support::x11_window(mirror.window().window())?;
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
