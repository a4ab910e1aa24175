//! The shared session run on the runtime: the scene, the frames rendered, what was
//! recorded for the tests to check.

use std::sync::OnceLock;

use bevy_ecs::prelude::*;
use eyelet_render::{EyeImage, EyeTargets, GpuContext, RendererSettings, read_eyes};
use eyelet_scene::*;
use eyelet_testkit::compare::{Comparison, compare, reference_coverage};
use eyelet_xr::openxr::{OpenXrHeadset, OpenXrSettings};
use eyelet_xr::{
    EyeSink, FrameLoop, Hand, HapticPulse, Haptics, Headset, Input, SessionState, Step, XrError,
};
use glam::{DVec3, Vec2, Vec3};

pub const FRAMES: usize = 60;
/// Rendered frames whose eye images are read back and compared with the reference.
pub const CHECKED: [usize; 3] = [5, 30, 59];
/// The rendered frame after which the world is recentred on the head.
pub const RECENTRE_AT: usize = 40;

/// One checked frame: per eye, the comparison with the reference, and (shaded, of) hidden
/// pixels.
pub type FrameCheck = ([Comparison; 2], [(usize, usize); 2]);

/// What the shared run saw.
pub struct Run {
    pub name: String,
    pub eye_size: (u32, u32),
    pub submits_depth: bool,
    pub states: Vec<SessionState>,
    pub rendered: usize,
    pub skipped: usize,
    pub steps_to_exit: usize,
    pub hidden_triangles: [usize; 2],
    /// Per checked frame and eye: the comparison with the reference, and the hidden pixels
    /// (centres inside a hidden triangle by more than a pixel) that are not the clear colour,
    /// of how many.
    pub checks: Vec<FrameCheck>,
    pub tracked: [bool; 2],
    /// `FrameStats::hidden_pixels` of the last rendered frame (both eyes).
    pub hidden_pixels: u64,
    /// The last rendered frame's input.
    pub input: Input,
    /// The head in the frames before and after a recentring (world space).
    pub recentred: Option<(eyelet_xr::Pose, eyelet_xr::Pose)>,
    /// A haptic pulse was sent (through the loop's `Haptics`) once FOCUSED, without error.
    pub pulsed: bool,
    /// The submitted depth at each eye's centre, at the checked frames.
    pub depth: Vec<[f32; 2]>,
}

pub fn skip() -> bool {
    if std::env::var_os("XR_RUNTIME_JSON").is_none() {
        eprintln!("XR_RUNTIME_JSON not set: OpenXR runtime tests did not run");
        return true;
    }
    false
}

pub fn run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| session_run().unwrap_or_else(|e| panic!("the OpenXR run failed: {e}")))
}

/// A wall filling the view (so that the hidden area, if drawn, is the only clear colour),
/// a sphere in front of it, a point light and ambient light.
pub fn scene() -> (World, Schedule) {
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
pub struct Readback {
    pub want: bool,
    pub images: Option<[EyeImage; 2]>,
    /// The depth swapchain image's value at the centre of each eye.
    pub depth: Option<[f32; 2]>,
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
pub fn depth_at_centre(gpu: &GpuContext, texture: &wgpu::Texture, w: u32, h: u32) -> [f32; 2] {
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

pub fn session_run() -> Result<Run, XrError> {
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
pub fn srgb8(linear: f64) -> u8 {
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
pub fn in_hidden(tris: &[Vec2], x: u32, y: u32, w: u32, h: u32) -> bool {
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
pub fn check_frame(world: &World, images: &[EyeImage; 2], clear: glam::DVec4) -> FrameCheck {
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
