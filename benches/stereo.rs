//! What a frame's choices cost, each against the same frame without: multiview against two
//! passes, a changing scene against a static one, a feature (a texture, 64 lights) against
//! its absence, and near-to-far against far-to-near instance order. Every frame is a whole
//! stereo frame (CPU work, submit, wait for the GPU) into 256 × 256 eye targets.
//!
//! - `stereo_*`: `two_pass` (baseline) against `multiview` on `test_scenes::inside_view`,
//!   whose triangles need no clipping, and on the floor's 1,000 cubes. Multiview is
//!   *forced* ([`StereoMode::ForceMultiview`]): Mesa 22's lavapipe draws view 1's clipped
//!   triangles into the wrong layer, so under `Auto` its probe turns multiview off; these
//!   scenes have no clipped triangles, so the timing is fair, and the images are checked
//!   against the two-pass ones. On GL (no multiview in wgpu 30) only `two_pass` runs.
//! - `upload_*`: 1,000 cubes, each frame running the scene systems and rendering: `static`
//!   (baseline: nothing is uploaded after the first frame), `reupload` (the renderer is told
//!   to forget its uploads: the same frame, every buffer uploaded again) and `moving` (every
//!   cube moves: change detection, gather, and the instance upload).
//! - `feature_*`: a wall and 16 cubes: `off` against `on` for a base-colour texture (1
//!   light), and for 64 point lights that reach every pixel (against 1).
//! - `order_*`: the floor's 10,000 cubes drawn nearest first (`near_to_far`, baseline: what
//!   the engine does) or farthest first: what ordering buys where no hierarchical Z rejects
//!   hidden fragments. The engine always sorts, so only the floor can show it.
//!
//! `WGPU_BACKEND=vulkan cargo bench --bench stereo` (or `=gl`), then
//! `cargo run --example bench_report`.

mod common;

use bevy_ecs::query::With;
use criterion::{BenchmarkId, Criterion};
use eyelet_render::{GpuContext, StereoMode};
use eyelet_scene::{Material, Mesh, Mesh3d, ShadingModel, Transform};
use eyelet_testkit::scenes as test_scenes;
use glam::{DVec3, Vec3};

use common::{Floor, Order};
use test_scenes::{EYE_HEIGHT, TestScene};

fn stereo(c: &mut Criterion, ctx: &GpuContext) {
    let mut group = c.benchmark_group(common::group_name("stereo", ctx));
    let multiview = ctx.caps.multiview_feature;
    if !multiview {
        eprintln!(
            "stereo: {} has no multiview: two passes only (the fallback the renderer uses)",
            ctx.backend_name()
        );
    }

    let scene = test_scenes::inside_view();
    let (frame, assets) = (scene.frame(), scene.assets());
    let modes: &[(&str, StereoMode)] = if multiview {
        &[
            ("two_pass", StereoMode::TwoPass),
            ("multiview", StereoMode::ForceMultiview),
        ]
    } else {
        &[("two_pass", StereoMode::TwoPass)]
    };
    let mut drawn = Vec::new();
    for &(name, mode) in modes {
        let eyes = common::eyes(ctx);
        let mut renderer = common::renderer(ctx, mode);
        renderer
            .render(frame, &assets, eyes.targets())
            .expect("the engine draws inside_view");
        let stats = renderer
            .render(frame, &assets, eyes.targets())
            .expect("the engine draws inside_view");
        common::describe(&format!("inside_view {name}"), stats);
        let passes = stats.passes;
        assert_eq!(passes, if name == "multiview" { 1 } else { 2 }, "{name}");
        group.bench_function(BenchmarkId::new(name, "inside_view"), |b| {
            b.iter(|| {
                renderer
                    .render(frame, &assets, eyes.targets())
                    .expect("the engine draws inside_view")
                    .passes
            });
        });
        drawn.push(eyes);
    }
    if let [two, multi] = &drawn[..] {
        common::assert_same_coverage(ctx, "inside_view multiview", two, multi);
    }

    let cubes = test_scenes::cubes(1_000, &[Material::default()]);
    let (frame, assets) = (cubes.frame(), cubes.assets());
    let mut drawn = Vec::new();
    for &(name, mode) in modes {
        let eyes = common::eyes(ctx);
        let mv = mode == StereoMode::ForceMultiview;
        let floor = Floor::new(ctx, frame, &assets, eyes.targets(), mv, Order::NearToFar);
        floor.render(ctx, frame, eyes.targets());
        group.bench_function(BenchmarkId::new(name, "floor_1000_cubes"), |b| {
            b.iter(|| floor.render(ctx, frame, eyes.targets()));
        });
        drawn.push(eyes);
    }
    if let [two, multi] = &drawn[..] {
        common::assert_same_coverage(ctx, "floor multiview", two, multi);
    }
    group.finish();
}

/// Moves every mesh entity by `dx` metres along x.
fn move_meshes(scene: &mut TestScene, dx: f64) {
    let mut q = scene.world.query_filtered::<&mut Transform, With<Mesh3d>>();
    for mut t in q.iter_mut(&mut scene.world) {
        t.translation.x += dx;
    }
}

fn upload(c: &mut Criterion, ctx: &GpuContext) {
    let mut group = c.benchmark_group(common::group_name("upload", ctx));
    let param = "1000_cubes";
    for name in ["static", "reupload", "moving"] {
        let mut scene = test_scenes::cubes(1_000, &[Material::default()]);
        let eyes = common::eyes(ctx);
        let mut renderer = common::renderer(ctx, StereoMode::Auto);
        let mut step = 0u64;
        let mut frame = |scene: &mut TestScene, renderer: &mut eyelet_render::Renderer| {
            match name {
                "reupload" => renderer.invalidate(),
                "moving" => {
                    step += 1;
                    move_meshes(scene, if step.is_multiple_of(2) { 0.01 } else { -0.01 });
                }
                _ => {}
            }
            scene.update();
            renderer
                .render(scene.frame(), &scene.assets(), eyes.targets())
                .expect("the engine draws the cubes")
                .bytes_uploaded
        };
        frame(&mut scene, &mut renderer);
        let bytes = frame(&mut scene, &mut renderer);
        eprintln!("upload {name}: {bytes} scene bytes uploaded per frame");
        group.bench_function(BenchmarkId::new(name, param), |b| {
            b.iter(|| frame(&mut scene, &mut renderer));
        });
    }
    group.finish();
}

/// A lit wall 5 m ahead and 16 cubes before it, Blinn-Phong, optionally textured, under
/// `lights` point lights of unlimited range spread between the cubes and the wall.
fn feature_scene(textured: bool, lights: usize) -> TestScene {
    let mut s = TestScene::new(format!("wall textured={textured} lights={lights}"));
    let texture = textured.then(|| s.texture(test_scenes::pattern_texture(64, |_, _| 1.0)));
    let material = |kd: Vec3| Material {
        model: ShadingModel::BlinnPhong,
        base_color: kd.extend(1.0),
        ks: Vec3::splat(0.4),
        ns: 24.0,
        base_color_texture: texture,
        ..Material::default()
    };
    s.add(
        Mesh::quad(8.0, 8.0),
        material(Vec3::splat(0.6)),
        Transform::from_xyz(0.0, EYE_HEIGHT, -5.0),
    );
    let cube = s.mesh(Mesh::cube(0.4));
    let cube_material = s.material(material(Vec3::new(0.7, 0.5, 0.3)));
    for i in 0..16 {
        let (x, y) = ((i % 4) as f64 - 1.5, (i / 4) as f64 - 1.5);
        s.spawn(
            cube,
            cube_material,
            Transform::from_xyz(x * 0.8, EYE_HEIGHT + y * 0.8, -3.5),
        );
    }
    for i in 0..lights {
        let (x, y) = ((i % 8) as f64 - 3.5, (i / 8 % 8) as f64 - 3.5);
        let at = DVec3::new(x * 0.9, EYE_HEIGHT + y * 0.9, -4.3);
        s.point_light(at, Vec3::ONE, 2.0 / lights as f32, None);
    }
    s.update();
    s
}

fn feature(c: &mut Criterion, ctx: &GpuContext) {
    let mut group = c.benchmark_group(common::group_name("feature", ctx));
    for (param, off, on) in [
        ("texture", feature_scene(false, 1), feature_scene(true, 1)),
        (
            "64_lights",
            feature_scene(false, 1),
            feature_scene(false, 64),
        ),
    ] {
        for (name, scene) in [("off", &off), ("on", &on)] {
            let (frame, assets) = (scene.frame(), scene.assets());
            let eyes = common::eyes(ctx);
            let mut renderer = common::renderer(ctx, StereoMode::Auto);
            renderer
                .render(frame, &assets, eyes.targets())
                .expect("the engine draws the wall");
            let stats = renderer
                .render(frame, &assets, eyes.targets())
                .expect("the engine draws the wall");
            common::describe(&format!("feature {param} {name}"), stats);
            group.bench_function(BenchmarkId::new(name, param), |b| {
                b.iter(|| {
                    renderer
                        .render(frame, &assets, eyes.targets())
                        .expect("the engine draws the wall")
                        .draw_calls
                });
            });
        }
    }
    group.finish();
}

fn order(c: &mut Criterion, ctx: &GpuContext) {
    let mut group = c.benchmark_group(common::group_name("order", ctx));
    let scene = test_scenes::cubes(10_000, &[Material::default()]);
    let (frame, assets) = (scene.frame(), scene.assets());
    // The engine's choice of stereo passes, so this is the floor of engine_vs_floor.
    let multiview = common::renderer(ctx, StereoMode::Auto).uses_multiview();
    let mut drawn = Vec::new();
    for (name, order) in [
        ("near_to_far", Order::NearToFar),
        ("far_to_near", Order::FarToNear),
    ] {
        let eyes = common::eyes(ctx);
        let floor = Floor::new(ctx, frame, &assets, eyes.targets(), multiview, order);
        floor.render(ctx, frame, eyes.targets());
        group.bench_function(BenchmarkId::new(name, "floor_10000_cubes"), |b| {
            b.iter(|| floor.render(ctx, frame, eyes.targets()));
        });
        drawn.push(eyes);
    }
    if let [near, far] = &drawn[..] {
        common::assert_same_coverage(ctx, "floor order", near, far);
    }
    group.finish();
}

fn main() {
    let ctx = common::context();
    let mut c = common::criterion();
    stereo(&mut c, &ctx);
    upload(&mut c, &ctx);
    feature(&mut c, &ctx);
    order(&mut c, &ctx);
    c.final_summary();
}
