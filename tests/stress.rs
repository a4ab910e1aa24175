//! The numerical stress suite (issue 9, item 6) through the public API, on the software
//! adapter this binary gets; what other tests already cover is not repeated here
//! (`crates/eyelet_render/tests/large_world.rs`: a scene 10,000 km away equals the origin's
//! within 1/255; `depth_precision.rs`: reversed-Z at 0.1 m to 10 km; `validation.rs` and
//! `crates/eyelet_scene/tests/validation.rs`: invalid lights and frame values; the
//! reference's `robustness.rs`; `resources.rs`: 1,000 asset cycles give their GPU memory
//! back).
//!
//! - hostile scenes (property test, bounded cases): NaN, infinite, huge and zero scales and
//!   positions, zero-length normals, degenerate and sliver triangles, lights of zero or huge
//!   intensity and range, ns 0 and 1e4, 0 to 1,000 lights: no panic, no NaN or Inf pixel in
//!   an `Rgba16Float` target; a NaN vertex and a NaN or negative ns are refused, with a
//!   typed error saying why, and nothing valid is;
//! - a head walking 10,000 km from the origin sees what it sees at the origin (≥ 55 dB), and
//!   a still head's frames are identical;
//! - a soak of spawn/despawn churn keeps host memory (the Rust heap, through the counting
//!   allocator) and GPU memory (the renderer's tally and wgpu's counters) flat:
//!   [`SOAK_FRAMES`] frames in CI, `EYELET_SOAK_FRAMES=10000` locally.

use std::sync::{Mutex, MutexGuard, OnceLock};

use bevy_ecs::prelude::*;
use eyelet::bench::{CountingAlloc, live_bytes};
use eyelet::render::{
    EyeTextures, GpuContext, Renderer, RendererSettings, read_eyes, read_eyes_f32,
};
use eyelet::scene::*;
use eyelet_testkit::compare::image_psnr;
use eyelet_testkit::scenes::{self as test_scenes, TestScene};
use glam::{DQuat, DVec3, Vec3};
use proptest::prelude::*;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

/// Frames of the churn soak in CI (`EYELET_SOAK_FRAMES` overrides: 10,000 locally).
const SOAK_FRAMES: usize = 1_000;

/// One device for the binary (many GL/EGL instances in one process are fragile).
fn gpu() -> &'static GpuContext {
    static GPU: OnceLock<GpuContext> = OnceLock::new();
    GPU.get_or_init(|| {
        GpuContext::headless().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"))
    })
}

/// Held by every test: the soak reads process-wide heap and device-wide counters.
fn one_at_a_time() -> MutexGuard<'static, ()> {
    static ONE: Mutex<()> = Mutex::new(());
    ONE.lock().unwrap_or_else(|e| e.into_inner())
}

/// A number from the edges: NaN, ±Inf, huge, tiny, zero, or an ordinary value.
fn edgy() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(1e-30),
        Just(1e30),
        Just(-1.0),
        0.01f64..10.0,
    ]
}

#[derive(Clone, Debug)]
enum Shape {
    Cube,
    /// A triangle whose normals are all zero.
    ZeroNormals,
    /// Repeated and collinear corners: no area.
    Degenerate,
    /// A 10 m long, 1e-6 m wide triangle.
    Sliver,
    /// A NaN corner: refused by `Mesh::new`.
    NanVertex,
}

#[derive(Clone, Debug)]
struct Hostile {
    shape: Shape,
    scale: [f64; 3],
    offset: [f64; 3],
    ns: f32,
    lights: usize,
    intensity: f32,
    range: Option<f32>,
}

fn hostile() -> impl Strategy<Value = Hostile> {
    (
        prop_oneof![
            Just(Shape::Cube),
            Just(Shape::ZeroNormals),
            Just(Shape::Degenerate),
            Just(Shape::Sliver),
            Just(Shape::NanVertex)
        ],
        [edgy(), edgy(), edgy()],
        [edgy(), edgy(), edgy()],
        prop_oneof![
            Just(0.0f32),
            Just(1.0),
            Just(1e4),
            Just(f32::NAN),
            Just(-1.0),
            1.0f32..200.0
        ],
        prop_oneof![Just(0usize), Just(1), Just(1_000), 2usize..8],
        prop_oneof![
            Just(0.0f32),
            Just(1e30),
            Just(f32::INFINITY),
            Just(f32::NAN),
            0.1f32..10.0
        ],
        prop_oneof![
            Just(None),
            Just(Some(0.0f32)),
            Just(Some(1e30)),
            Just(Some(f32::NAN)),
            (0.1f32..20.0).prop_map(Some)
        ],
    )
        .prop_map(
            |(shape, scale, offset, ns, lights, intensity, range)| Hostile {
                shape,
                scale,
                offset,
                ns,
                lights,
                intensity,
                range,
            },
        )
}

fn mesh(shape: &Shape) -> Result<Mesh, AssetError> {
    let tri = |p: [Vec3; 3], n: Vec3| Mesh::new(p.to_vec(), vec![n; 3], vec![0, 1, 2]);
    match shape {
        Shape::Cube => Ok(Mesh::cube(0.5)),
        Shape::ZeroNormals => tri([Vec3::ZERO, Vec3::X, Vec3::Y], Vec3::ZERO),
        Shape::Degenerate => tri([Vec3::ZERO, Vec3::X, Vec3::X * 2.0], Vec3::Z),
        Shape::Sliver => tri(
            [
                Vec3::new(-5.0, 0.0, 0.0),
                Vec3::new(5.0, 0.0, 0.0),
                Vec3::new(0.0, 1e-6, 0.0),
            ],
            Vec3::Z,
        ),
        Shape::NanVertex => tri([Vec3::ZERO, Vec3::NAN, Vec3::Y], Vec3::Z),
    }
}

/// Builds `h` through the public API; what the API refuses is checked to be a typed error
/// with a message, and left out.
fn build(h: &Hostile) -> TestScene {
    let mut s = TestScene::new("hostile");
    // A wall behind, so the target's every pixel is shaded and a NaN would show.
    s.add(
        Mesh::quad(12.0, 12.0),
        Material::default(),
        Transform::from_xyz(0.0, 1.6, -5.0),
    );
    let material = Material {
        ns: h.ns,
        ..Material::default()
    };
    let stored = s.world.resource_mut::<Assets<Material>>().insert(material);
    let mesh = mesh(&h.shape).and_then(|m| s.world.resource_mut::<Assets<Mesh>>().insert(m));
    match (mesh, stored) {
        (Ok(mesh), Ok(mat)) => {
            let t = Transform::from_xyz(h.offset[0], 1.6 + h.offset[1], -2.0 - h.offset[2].abs())
                .with_scale(DVec3::from_array(h.scale))
                .with_rotation(DQuat::from_rotation_y(0.4));
            s.spawn(mesh, mat, t);
        }
        (mesh, mat) => {
            // Refused exactly what has no meaning, each with a typed error that says why.
            let bad_mesh = matches!(h.shape, Shape::NanVertex);
            let bad_ns = !h.ns.is_finite() || h.ns < 0.0;
            assert!(bad_mesh || bad_ns, "refused a valid asset: {h:?}");
            if let Err(e) = mat {
                assert!(bad_ns, "{e}");
                assert!(
                    matches!(e, AssetError::InvalidMaterial(_)) && e.to_string().contains("ns"),
                    "{e}"
                );
            }
            if let Err(e) = mesh {
                assert!(bad_mesh, "{e}");
                assert!(matches!(e, AssetError::InvalidMesh(_)), "{e}");
            }
        }
    }
    for i in 0..h.lights {
        let at = DVec3::new(
            (i % 10) as f64 - 4.5,
            1.6 + (i / 10 % 10) as f64 * 0.2,
            -3.0,
        );
        s.point_light(at, Vec3::ONE, h.intensity, h.range);
    }
    s.update();
    s
}

/// Renders `s` into 16 × 16 float targets; `Err` is the renderer's typed refusal.
fn render_f32(
    s: &TestScene,
) -> Result<[eyelet::render::EyeImageF32; 2], eyelet::render::RenderError> {
    let gpu = gpu();
    let eyes = EyeTextures::new(gpu, 16, 16, wgpu::TextureFormat::Rgba16Float)?;
    let mut r = Renderer::new(gpu, RendererSettings::default());
    r.render(s.frame(), &s.assets(), eyes.targets())?;
    read_eyes_f32(gpu, &eyes.texture)
}

proptest! {
    // A fixed seed, so CI never refuses a landing for a case no change of its own made fail;
    // PROPTEST_RNG_SEED (and PROPTEST_CASES) search further.
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5_7E55), ..ProptestConfig::default() })]

    #[test]
    fn hostile_scenes_never_panic_nor_shade_a_nan(h in hostile()) {
        let _serial = one_at_a_time();
        let s = build(&h);
        match render_f32(&s) {
            Ok(images) => {
                for (eye, image) in images.iter().enumerate() {
                    prop_assert_eq!(image.non_finite(), 0, "eye {}: {:?}", eye, h);
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty(), "{:?}", h),
        }
    }
}

/// Moves every root entity and both eyes by `offset` metres.
fn shift(scene: &mut TestScene, offset: DVec3) {
    let world = &mut scene.world;
    let mut roots = world.query_filtered::<&mut Transform, Without<ChildOf>>();
    for mut t in roots.iter_mut(world) {
        t.translation += offset;
    }
    let mut view = world.resource_mut::<StereoView>();
    for eye in &mut view.eyes {
        eye.position += offset;
    }
}

#[test]
fn a_head_walking_10000_km_away_sees_what_it_sees_at_the_origin_and_a_still_one_does_not_jitter() {
    let _serial = one_at_a_time();
    let gpu = gpu();
    let offset = DVec3::new(6.0e6, -4.0e6, 6.5e6); // |offset| ≈ 9,700 km
    let mut near = test_scenes::many_lights(16);
    let mut far = test_scenes::many_lights(16);
    shift(&mut far, offset);
    let eyes = [near_eyes(gpu), near_eyes(gpu)];
    // Every still frame drawn again, not left in its targets: identical images must come
    // from drawing.
    let drawing = RendererSettings {
        reuse_still_frames: false,
        ..RendererSettings::default()
    };
    let mut renderers = [Renderer::new(gpu, drawing), Renderer::new(gpu, drawing)];
    let mut still: Option<[Vec<[u8; 4]>; 2]> = None;
    for frame in 0..12 {
        // Frames 0–5: walk 2 cm a frame along −Z and turn a little; 6–11: stand still.
        let step = if frame < 6 { 0.02 } else { 0.0 };
        let turn = if frame < 6 { 0.01 } else { 0.0 };
        let mut images = Vec::new();
        for (i, s) in [&mut near, &mut far].into_iter().enumerate() {
            {
                let mut view = s.world.resource_mut::<StereoView>();
                for eye in &mut view.eyes {
                    eye.position.z -= step;
                    eye.orientation = DQuat::from_rotation_y(turn) * eye.orientation;
                }
            }
            s.update();
            renderers[i]
                .render(s.frame(), &s.assets(), eyes[i].targets())
                .unwrap();
            images.push(read_eyes(gpu, &eyes[i].texture).unwrap());
        }
        for (eye, (origin, away)) in images[0].iter().zip(&images[1]).enumerate() {
            let db = image_psnr(&origin.rgba8, &away.rgba8);
            assert!(
                db >= 55.0,
                "frame {frame} eye {eye}: {db:.1} dB against the origin (want >= 55)"
            );
        }
        if frame >= 6 {
            let now = [images[1][0].rgba8.clone(), images[1][1].rgba8.clone()];
            if let Some(before) = &still {
                assert_eq!(
                    before, &now,
                    "frame {frame}: a still head's image changed 10,000 km away"
                );
            }
            still = Some(now);
        }
    }
}

fn near_eyes(gpu: &GpuContext) -> EyeTextures {
    EyeTextures::new(gpu, 64, 64, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap()
}

/// wgpu-hal's live buffers and their bytes, after the device freed what was dropped.
fn wgpu_buffers(gpu: &GpuContext) -> (isize, isize) {
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .unwrap();
    let hal = gpu.device.get_internal_counters().hal;
    (hal.buffers.read(), hal.buffer_memory.read())
}

#[test]
fn spawn_despawn_churn_keeps_host_and_gpu_memory_flat() {
    let _serial = one_at_a_time();
    let frames = std::env::var("EYELET_SOAK_FRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(SOAK_FRAMES);
    let gpu = gpu();
    let mut s = test_scenes::cubes(500, &[Material::default()]);
    let eyes = EyeTextures::new(gpu, 16, 16, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
    let mut r = Renderer::new(gpu, RendererSettings::default());
    let churn = |s: &mut TestScene, r: &mut Renderer| {
        let world = &mut s.world;
        let mut q = world.query::<(Entity, &Mesh3d, &Material3d, &Transform)>();
        let victims: Vec<_> = q
            .iter(world)
            .take(5)
            .map(|(e, m, mat, t)| (e, m.0, mat.0, *t))
            .collect();
        for (e, m, mat, t) in victims {
            world.despawn(e);
            world.spawn((Mesh3d(m), Material3d(mat), t));
        }
        s.update();
        let visible = r
            .render(s.frame(), &s.assets(), eyes.targets())
            .unwrap()
            .visible;
        // The end of a frame, as a bevy App and `eyelet_xr::FrameLoop::step` end it
        // (`TestScene::update` also does at its start): without it, each despawn's
        // `RemovedComponents` messages would stay in the world for good (about 90 B per
        // despawned entity here).
        s.world.clear_trackers();
        visible
    };
    // Warm-up: buffers reach their size, caches fill.
    let warm = 200;
    for _ in 0..warm {
        churn(&mut s, &mut r);
    }
    let (host0, gpu0, wgpu0) = (
        live_bytes().expect("the counting allocator is installed"),
        r.gpu_bytes(),
        wgpu_buffers(gpu),
    );
    let mut host_peak = host0;
    for i in 0..frames {
        assert_eq!(churn(&mut s, &mut r), 500);
        host_peak = host_peak.max(live_bytes().unwrap());
        if std::env::var_os("EYELET_SOAK_TRACE").is_some() && i % 250 == 0 {
            eprintln!("frame {i}: host {} B", live_bytes().unwrap());
        }
    }
    let (host1, gpu1, wgpu1) = (live_bytes().unwrap(), r.gpu_bytes(), wgpu_buffers(gpu));
    eprintln!(
        "{frames} churn frames: host {host0} -> {host1} B (peak {host_peak}), renderer GPU {gpu0:?} -> {gpu1:?}, wgpu buffers {wgpu0:?} -> {wgpu1:?}"
    );
    assert!(
        host1 - host0 <= 64 * 1024,
        "host memory grew by {} B over {frames} frames",
        host1 - host0
    );
    assert_eq!(
        gpu1, gpu0,
        "the renderer's GPU bytes changed over {frames} churn frames"
    );
    assert_eq!(
        wgpu1, wgpu0,
        "wgpu's live buffers changed over {frames} churn frames"
    );
}
