//! The f64 reference rasterizer against the GPU engine on the same gathered frame: a
//! 2,024-triangle sphere under a directional light, both eyes at 256 × 256. `gpu` (the
//! baseline) is the engine's whole stereo frame on the adapter; `reference` is the CPU
//! oracle's. The ratio says what exactness costs, and how long an accuracy check takes.
//!
//! `WGPU_BACKEND=vulkan cargo bench --bench reference` (or `=gl`).

mod common;

use criterion::{BenchmarkId, Criterion};
use eyelet_reference::{RenderSettings, render};
use eyelet_render::{GpuContext, StereoMode};
use eyelet_scene::{DirectionalLight, Material, Mesh, Transform};
use eyelet_testkit::scenes::TestScene;
use glam::{DQuat, Vec3};

fn sphere() -> TestScene {
    let mut s = TestScene::new("sphere");
    s.world.spawn((
        DirectionalLight {
            color: Vec3::ONE,
            illuminance: 1.0,
        },
        Transform::IDENTITY.with_rotation(DQuat::from_rotation_x(-0.5)),
    ));
    let mesh = Mesh::uv_sphere(0.8, 46, 23);
    assert_eq!(mesh.triangle_count(), 2024);
    let eye = eyelet_testkit::scenes::EYE_HEIGHT;
    s.add(
        mesh,
        Material::default(),
        Transform::from_xyz(0.0, eye, -2.0),
    );
    s.update();
    s
}

fn reference_vs_gpu(c: &mut Criterion, ctx: &GpuContext) {
    let scene = sphere();
    let (frame, assets) = (scene.frame(), scene.assets());
    let mut group = c.benchmark_group(common::group_name("reference", ctx));
    let param = "sphere_2024_triangles";

    let eyes = common::eyes(ctx);
    let mut renderer = common::renderer(ctx, StereoMode::Auto);
    renderer
        .render(frame, &assets, eyes.targets())
        .expect("the engine draws the sphere");
    group.bench_function(BenchmarkId::new("gpu", param), |b| {
        b.iter(|| {
            renderer
                .render(frame, &assets, eyes.targets())
                .expect("the engine draws the sphere")
                .draw_calls
        });
    });

    let settings = RenderSettings::new(common::EYE_SIZE, common::EYE_SIZE);
    let covered = |eyes: &[eyelet_reference::EyeImage; 2]| {
        eyes[0].coverage.iter().filter(|c| c.is_covered()).count()
    };
    let first = render(frame, &assets, &settings).expect("the reference draws the sphere");
    assert!(covered(&first) > 5_000, "the sphere should fill ~10,000 px");
    group.bench_function(BenchmarkId::new("reference", param), |b| {
        b.iter(|| render(frame, &assets, &settings).expect("the reference draws the sphere"));
    });
    group.finish();
}

fn main() {
    let ctx = common::context();
    let mut c = common::criterion();
    reference_vs_gpu(&mut c, &ctx);
    c.final_summary();
}
