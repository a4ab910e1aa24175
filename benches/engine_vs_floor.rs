//! The engine against the bare-wgpu floor: `N` instanced cubes (one mesh, three materials, one
//! directional light), one whole stereo frame each (CPU batch, upload, encode, submit, and the
//! wait for the GPU), drawn by [`eyelet_render::Renderer`] and by the floor of
//! `common::Floor` into the same 256 × 256 eye targets with the same passes.
//!
//! Claim: `engine / floor` per cube count, measured in one run: what the engine's batching,
//! per-instance storage data, light loop and frame statistics cost over the least a stereo
//! frame of these triangles needs.
//!
//! `WGPU_BACKEND=vulkan cargo bench --bench engine_vs_floor` (or `=gl`), then
//! `cargo run --example bench_report`.

mod common;

use criterion::{BenchmarkId, Criterion};
use eyelet_render::{GpuContext, RendererSettings, StereoMode};
use eyelet_scene::{Material, ShadingModel};
use eyelet_testkit::scenes as test_scenes;
use glam::Vec3;

use common::{Floor, Order};

/// Three Blinn-Phong materials that differ only in their numbers (one pipeline, one batch).
fn materials() -> Vec<Material> {
    [
        Vec3::new(0.8, 0.3, 0.2),
        Vec3::new(0.2, 0.6, 0.3),
        Vec3::new(0.3, 0.4, 0.9),
    ]
    .into_iter()
    .map(|kd| Material {
        model: ShadingModel::BlinnPhong,
        base_color: kd.extend(1.0),
        ks: Vec3::splat(0.5),
        ns: 32.0,
        ..Material::default()
    })
    .collect()
}

fn engine_vs_floor(c: &mut Criterion, ctx: &GpuContext) {
    let mut group = c.benchmark_group(common::group_name("engine_vs_floor", ctx));
    for n in [1_000, 10_000] {
        let scene = test_scenes::cubes(n, &materials());
        let (frame, assets) = (scene.frame(), scene.assets());
        let param = format!("{n}_cubes");

        let engine_eyes = common::eyes(ctx);
        let mut renderer = common::renderer(ctx, StereoMode::Auto);
        let multiview = renderer.uses_multiview();
        renderer
            .render(frame, &assets, engine_eyes.targets())
            .expect("the engine draws the cubes");
        let stats = renderer
            .render(frame, &assets, engine_eyes.targets())
            .expect("the engine draws the cubes");
        common::describe(&format!("{param} ({} culled)", stats.culled), stats);

        let floor_eyes = common::eyes(ctx);
        let floor = Floor::new(
            ctx,
            frame,
            &assets,
            floor_eyes.targets(),
            multiview,
            Order::NearToFar,
        );
        floor.render(ctx, frame, floor_eyes.targets());
        common::assert_same_coverage(ctx, &param, &engine_eyes, &floor_eyes);

        group.bench_function(BenchmarkId::new("engine", &param), |b| {
            b.iter(|| {
                renderer
                    .render(frame, &assets, engine_eyes.targets())
                    .expect("the engine draws the cubes")
                    .draw_calls
            });
        });
        // The same frames with the renderer's GPU timer off (`wait_for_gpu: false`, which
        // skips the timestamp readback) and the wait done here: what the timer costs.
        let mut untimed = common::renderer(ctx, StereoMode::Auto);
        untimed.set_settings(RendererSettings {
            wait_for_gpu: false,
            ..*untimed.settings()
        });
        untimed
            .render(frame, &assets, engine_eyes.targets())
            .expect("the engine draws the cubes");
        ctx.wait_idle().expect("the frame completes");
        group.bench_function(BenchmarkId::new("engine_untimed", &param), |b| {
            b.iter(|| {
                untimed
                    .render(frame, &assets, engine_eyes.targets())
                    .expect("the engine draws the cubes");
                ctx.wait_idle().expect("the frame completes");
            });
        });
        group.bench_function(BenchmarkId::new("floor", &param), |b| {
            b.iter(|| floor.render(ctx, frame, floor_eyes.targets()));
        });
    }
    group.finish();
}

fn main() {
    let ctx = common::context();
    let mut c = common::criterion();
    engine_vs_floor(&mut c, &ctx);
    c.final_summary();
}
