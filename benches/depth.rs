//! What writing the depth from the fragment stage costs: the GL workaround for lost reversed-Z
//! precision ([`eyelet_render::Capabilities::depth_precision_lost`]). A shader that writes
//! `frag_depth` cannot have its fragments rejected by the depth test before it runs, so the
//! cost grows with the fragments hidden behind others.
//!
//! - `depth_*`: the same frame with the rasterizer's depth (`off`, baseline) and the fragment
//!   stage's (`on`), each forced on a cloned context whatever the probe found, on
//!   - `layers_N`: `N` opaque full-view quads 0.25 m apart from 2 m ahead, Blinn-Phong under
//!     one directional light, drawn near to far as the engine sorts them: with the early
//!     depth test only the nearest layer is shaded, without it all `N` are;
//!   - `cubes_1000`: the 1,000 cubes of `engine_vs_floor`, a scene with little overdraw.
//!
//! Every frame is a whole stereo frame (CPU work, submit, wait for the GPU) into 256 × 256
//! eye targets. `WGPU_BACKEND=gl cargo bench --bench depth` (or `=vulkan`), then
//! `cargo run --example bench_report`.

mod common;

use criterion::{BenchmarkId, Criterion};
use eyelet_render::{GpuContext, StereoMode};
use eyelet_scene::{Material, Mesh, ShadingModel, Transform};
use eyelet_testkit::scenes::{self as test_scenes, EYE_HEIGHT, TestScene};
use glam::{DVec3, Vec3};

/// `n` opaque quads covering both eyes' views, the nearest 2 m ahead, 0.25 m apart.
fn layers(n: usize) -> TestScene {
    let mut s = TestScene::new(format!("{n} layers"));
    let quad = s.mesh(Mesh::quad(40.0, 40.0));
    let material = s.material(Material {
        model: ShadingModel::BlinnPhong,
        base_color: Vec3::new(0.6, 0.5, 0.4).extend(1.0),
        ks: Vec3::splat(0.4),
        ns: 24.0,
        ..Material::default()
    });
    for i in 0..n {
        let z = -2.0 - 0.25 * i as f64;
        s.spawn(quad, material, Transform::from_xyz(0.0, EYE_HEIGHT, z));
    }
    s.directional_light(DVec3::new(0.3, -0.4, -1.0), Vec3::ONE, 2.0);
    s.update();
    s
}

/// `ctx` with the fragment-stage depth forced on or off.
fn forced(ctx: &GpuContext, fragment_depth: bool) -> GpuContext {
    let mut c = ctx.clone();
    c.caps.depth_precision_lost = fragment_depth.then(|| "forced by the benchmark".into());
    c
}

fn depth(c: &mut Criterion, ctx: &GpuContext) {
    let mut group = c.benchmark_group(common::group_name("depth", ctx));
    let scenes = [
        ("layers_1", layers(1)),
        ("layers_8", layers(8)),
        ("layers_32", layers(32)),
        (
            "cubes_1000",
            test_scenes::cubes(1_000, &[Material::default()]),
        ),
    ];
    for (param, scene) in &scenes {
        let (frame, assets) = (scene.frame(), scene.assets());
        let mut drawn = Vec::new();
        for (name, on) in [("off", false), ("on", true)] {
            let c = forced(ctx, on);
            let eyes = common::eyes(&c);
            let mut renderer = common::renderer(&c, StereoMode::Auto);
            assert_eq!(renderer.writes_fragment_depth(), on, "{param} {name}");
            renderer
                .render(frame, &assets, eyes.targets())
                .expect("the engine draws the scene");
            let stats = renderer
                .render(frame, &assets, eyes.targets())
                .expect("the engine draws the scene");
            common::describe(&format!("depth {param} fragment depth {name}"), stats);
            group.bench_function(BenchmarkId::new(name, param), |b| {
                b.iter(|| {
                    renderer
                        .render(frame, &assets, eyes.targets())
                        .expect("the engine draws the scene")
                        .draw_calls
                });
            });
            drawn.push(eyes);
        }
        if let [off, on] = &drawn[..] {
            common::assert_same_coverage(ctx, &format!("depth {param}"), off, on);
        }
    }
    group.finish();
}

fn main() {
    let ctx = common::context();
    let mut c = common::criterion();
    depth(&mut c, &ctx);
    c.final_summary();
}
