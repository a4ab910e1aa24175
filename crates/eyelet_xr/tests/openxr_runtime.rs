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

use std::sync::OnceLock;

use bevy_ecs::prelude::*;
use eyelet_render::{EyeImage, EyeTargets, GpuContext, RendererSettings, read_eyes};
use eyelet_scene::*;
use eyelet_testkit::compare::{Comparison, Thresholds, compare, reference_coverage};
use eyelet_xr::openxr::{OpenXrHeadset, OpenXrSettings};
use eyelet_xr::{
    EyeSink, FrameLoop, Hand, HapticPulse, Haptics, Headset, Input, SessionState, Step, XrError,
};
use glam::{DVec3, Vec2, Vec3};

const FRAMES: usize = 60;
/// Rendered frames whose eye images are read back and compared with the reference.
const CHECKED: [usize; 3] = [5, 30, 59];
/// The rendered frame after which the world is recentred on the head.
const RECENTRE_AT: usize = 40;

/// One checked frame: per eye, the comparison with the reference, and (shaded, of) hidden
/// pixels.
type FrameCheck = ([Comparison; 2], [(usize, usize); 2]);

/// What the shared run saw.
struct Run {
    name: String,
    eye_size: (u32, u32),
    submits_depth: bool,
    states: Vec<SessionState>,
    rendered: usize,
    skipped: usize,
    steps_to_exit: usize,
    hidden_triangles: [usize; 2],
    /// Per checked frame and eye: the comparison with the reference, and the hidden pixels
    /// (centres inside a hidden triangle by more than a pixel) that are not the clear colour,
    /// of how many.
    checks: Vec<FrameCheck>,
    tracked: [bool; 2],
    /// `FrameStats::hidden_pixels` of the last rendered frame (both eyes).
    hidden_pixels: u64,
    /// The last rendered frame's input.
    input: Input,
    /// The head in the frames before and after a recentring (world space).
    recentred: Option<(eyelet_xr::Pose, eyelet_xr::Pose)>,
    /// A haptic pulse was sent (through the loop's `Haptics`) once FOCUSED, without error.
    pulsed: bool,
    /// The submitted depth at each eye's centre, at the checked frames.
    depth: Vec<[f32; 2]>,
}

fn skip() -> bool {
    if std::env::var_os("XR_RUNTIME_JSON").is_none() {
        eprintln!("XR_RUNTIME_JSON not set: OpenXR runtime tests did not run");
        return true;
    }
    false
}

fn run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| session_run().unwrap_or_else(|e| panic!("the OpenXR run failed: {e}")))
}

/// A wall filling the view (so that the hidden area, if drawn, is the only clear colour),
/// a sphere in front of it, a point light and ambient light.
fn scene() -> (World, Schedule) {
    let mut world = World::new();
    init_scene(&mut world);
    let add = |world: &mut World, mesh: Mesh, kd: Vec3, at: DVec3| {
        let mesh = world.resource_mut::<Assets<Mesh>>().insert(mesh).unwrap();
        let material = world
            .resource_mut::<Assets<Material>>()
            .insert(Material::new(ShadingModel::Phong, kd))
            .unwrap();
        world.spawn((
            Mesh3d(mesh),
            Material3d(material),
            Transform::from_translation(at),
        ));
    };
    add(
        &mut world,
        Mesh::quad(40.0, 40.0),
        Vec3::new(0.2, 0.5, 0.3),
        DVec3::new(0.0, 1.6, -3.0),
    );
    add(
        &mut world,
        Mesh::uv_sphere(0.4, 32, 16),
        Vec3::new(0.8, 0.15, 0.1),
        DVec3::new(0.1, 1.6, -1.8),
    );
    world.spawn((
        PointLight {
            color: Vec3::ONE,
            intensity: 8.0,
            range: None,
        },
        Transform::from_xyz(0.8, 2.6, -0.5),
    ));
    world.insert_resource(AmbientLight {
        color: Vec3::ONE,
        intensity: 0.3,
    });
    let mut schedule = Schedule::default();
    add_scene_systems(&mut schedule);
    (world, schedule)
}

/// Reads both eyes back inside the acquired span (the loop calls it before `end_frame`;
/// `end_frame` puts the image back into its attachment layout before release).
#[derive(Default)]
struct Readback {
    want: bool,
    images: Option<[EyeImage; 2]>,
    /// The depth swapchain image's value at the centre of each eye.
    depth: Option<[f32; 2]>,
}

impl EyeSink for Readback {
    fn eyes_rendered(&mut self, gpu: &GpuContext, targets: &EyeTargets) -> Result<(), XrError> {
        if self.want {
            self.images = Some(read_eyes(gpu, targets.array.texture())?);
            if let Some(d) = &targets.depth {
                self.depth = Some(depth_at_centre(
                    gpu,
                    d.array.texture(),
                    targets.width,
                    targets.height,
                ));
            }
        }
        Ok(())
    }
}

/// Both layers' depth at the centre pixel, copied out of the acquired depth image (a depth
/// copy takes whole layers).
fn depth_at_centre(gpu: &GpuContext, texture: &wgpu::Texture, w: u32, h: u32) -> [f32; 2] {
    let row = (w * 4).div_ceil(256) * 256;
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: u64::from(row * h * 2),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::DepthOnly,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 2,
        },
    );
    gpu.queue.submit([encoder.finish()]);
    buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let data = buffer.slice(..).get_mapped_range().expect("mapped");
    let at = |layer: u32| {
        let o = (layer * row * h + h / 2 * row + w / 2 * 4) as usize;
        f32::from_le_bytes(data[o..o + 4].try_into().expect("4 bytes"))
    };
    [at(0), at(1)]
}

fn session_run() -> Result<Run, XrError> {
    let settings = OpenXrSettings {
        app_name: "eyelet openxr_runtime test".into(),
        submit_depth: true,
        ..Default::default()
    };
    let mut headset = OpenXrHeadset::new(&settings)?;
    let gpu = headset.gpu().clone();
    let renderer_settings = RendererSettings::default();
    let clear = renderer_settings.clear_color;
    let mut frame_loop = FrameLoop::new(&gpu, renderer_settings);
    let (mut world, mut schedule) = scene();
    world.init_resource::<Haptics>();
    let mut run = Run {
        name: headset.name(),
        eye_size: headset.eye_size(),
        submits_depth: headset.submits_depth(),
        states: Vec::new(),
        rendered: 0,
        skipped: 0,
        steps_to_exit: 0,
        hidden_triangles: [0; 2],
        checks: Vec::new(),
        tracked: [false; 2],
        input: Input::default(),
        hidden_pixels: 0,
        recentred: None,
        pulsed: false,
        depth: Vec::new(),
    };
    let mut sink = Readback::default();
    // 60 rendered frames (bounded: the null compositor runs at 20 Hz).
    for _ in 0..FRAMES * 4 {
        if run.rendered == FRAMES {
            break;
        }
        sink.want = CHECKED.contains(&run.rendered);
        if !run.pulsed && headset.states().last() == Some(&SessionState::Focused) {
            world
                .resource_mut::<Haptics>()
                .pulse(HapticPulse::short(Hand::Right));
            run.pulsed = true;
        }
        match frame_loop.step(&mut world, &mut schedule, &mut headset, Some(&mut sink)) {
            Ok(Step::Rendered(stats)) => run.hidden_pixels = stats.hidden_pixels,
            Ok(Step::Skipped(_)) => {
                run.skipped += 1;
                continue;
            }
            Ok(Step::Exit) => break,
            Err(e) => return Err(e),
        }
        let input = *world.resource::<Input>();
        for h in 0..2 {
            run.tracked[h] |= input.hands[h].tracked;
        }
        if run.rendered == RECENTRE_AT {
            headset.recentre();
        }
        if run.rendered == RECENTRE_AT + 1 {
            run.recentred = Some((run.input.head, input.head));
        }
        run.input = input;
        if let Some(d) = sink.depth.take() {
            run.depth.push(d);
        }
        if let Some(images) = sink.images.take() {
            run.checks.push(check_frame(&world, &images, clear));
        }
        run.rendered += 1;
    }
    let frame = world.resource::<GatheredFrame>();
    run.hidden_triangles = [0, 1].map(|e| frame.views[e].hidden.len() / 3);
    headset.request_exit()?;
    for _ in 0..200 {
        run.steps_to_exit += 1;
        if frame_loop.step(&mut world, &mut schedule, &mut headset, None)? == Step::Exit {
            break;
        }
    }
    run.states = headset.states().to_vec();
    drop(frame_loop);
    drop(gpu);
    drop(headset);
    Ok(run)
}

/// The sRGB8 encoding of a linear colour channel, as the swapchain format stores it.
fn srgb8(linear: f64) -> u8 {
    let c = linear.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// Whether pixel `(x, y)`'s centre is inside an NDC triangle of `tris` by more than a
/// pixel and a half (well inside the hidden area, whatever the rasterizer's rule at edges).
fn in_hidden(tris: &[Vec2], x: u32, y: u32, w: u32, h: u32) -> bool {
    let p = Vec2::new(
        (x as f32 + 0.5) / w as f32 * 2.0 - 1.0,
        1.0 - (y as f32 + 0.5) / h as f32 * 2.0,
    );
    let px = 2.0 / w.min(h) as f32;
    let margin = 1.5 * px;
    tris.chunks_exact(3).any(|t| {
        let edge = |a: Vec2, b: Vec2| {
            let e = b - a;
            let n = Vec2::new(-e.y, e.x).normalize_or_zero();
            n.dot(p - a)
        };
        let d = [edge(t[0], t[1]), edge(t[1], t[2]), edge(t[2], t[0])];
        let ccw = d.iter().all(|&v| v >= margin);
        let cw = d.iter().all(|&v| v <= -margin);
        ccw || cw
    })
}

/// The frame's eye images against the reference for the views the runtime gave (pixels near
/// the hidden area left out), and the hidden pixels that are not the clear colour.
fn check_frame(world: &World, images: &[EyeImage; 2], clear: glam::DVec4) -> FrameCheck {
    let frame = world.resource::<GatheredFrame>();
    let assets = eyelet_reference::SceneAssets::from_world(world).expect("scene stores");
    let (w, h) = (images[0].width, images[0].height);
    let mut settings = eyelet_reference::RenderSettings::new(w, h);
    settings.clear_color = clear;
    let reference = eyelet_reference::render(frame, &assets, &settings).expect("reference");
    let clear8 = [srgb8(clear.x), srgb8(clear.y), srgb8(clear.z)];
    let mut comparisons: [Comparison; 2] = Default::default();
    let mut hidden = [(0, 0); 2];
    for eye in 0..2 {
        let tris = &frame.views[eye].hidden;
        let gpu = &images[eye].rgba8;
        let want = &reference[eye].srgb8;
        let coverage = reference_coverage(&reference[eye].coverage, true);
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                if in_hidden(tris, x, y, w, h) {
                    hidden[eye].1 += 1;
                    if gpu[i][..3] != clear8 {
                        hidden[eye].0 += 1;
                    }
                }
            }
        }
        comparisons[eye] = compare(gpu, want, &coverage, w, h);
    }
    (comparisons, hidden)
}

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
