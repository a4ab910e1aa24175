//! `eyelet bench skip` and `scale` through their library call at tiny sizes (a few frames,
//! 32 × 32 per eye, 50 and 500 entities), on the software adapter this binary gets: each
//! writes a CSV that parses, a Markdown page and a PNG, and the claims that do not depend on
//! timing hold (a static scene uploads nothing after its first frame, the visibility mask
//! hides pixels, culled objects are counted). The command's `--quick` run is the same with
//! more frames.

#[path = "common/bench_files.rs"]
mod bench_files;

use bench_files::{check_files, column, parse_csv};
use eyelet::bench::{self, BenchOptions, Frames, Suite};
use eyelet::render::GpuContext;

// Host memory per entity needs the counting allocator, as in the `eyelet` command.
#[global_allocator]
static ALLOC: bench::CountingAlloc = bench::CountingAlloc;

fn tiny() -> BenchOptions {
    BenchOptions {
        frames: Frames {
            warm_up: 1,
            measured: 3,
        },
        size: 32,
        counts: vec![50, 500],
        progress: false,
        quick: true,
    }
}

#[test]
fn skip_and_scale_write_csv_markdown_and_png() {
    let gpu =
        GpuContext::headless().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let dir = std::env::temp_dir().join(format!("eyelet_bench_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);

    let skip = bench::run(&gpu, Suite::Skip, &tiny(), &dir).unwrap();
    check_files(&dir, "skip");
    let rows = parse_csv(&dir.join("skip.csv"));
    let features: Vec<&str> = column(&rows, "feature").collect();
    for f in [
        "textures",
        "blending",
        "alpha masking",
        "specular",
        "many lights",
        "culling",
        "replayed draws",
        "shared mesh buffers",
        "still frames left in their targets",
    ] {
        assert!(features.contains(&f), "{features:?}");
    }
    assert_eq!(
        features.contains(&"multiview"),
        gpu.caps.multiview_feature,
        "multiview is measured where the device has it, and said absent elsewhere"
    );
    for r in column(&rows, "ratio") {
        let r: f64 = r.parse().unwrap();
        assert!(r.is_finite() && r > 0.0, "{r}");
    }
    // The unused marks' pairs carry gather's time (the scene systems run every frame).
    let lights = features.iter().position(|&f| f == "many lights").unwrap();
    for c in ["base_gather_ms", "unused_gather_ms"] {
        let g: f64 = column(&rows, c).nth(lights).unwrap().parse().unwrap();
        assert!(g.is_finite() && g >= 0.0, "{c} of the many-lights row: {g}");
    }
    let word = |claim: &str| {
        skip.marks
            .iter()
            .find(|m| m.claim.starts_with(claim))
            .unwrap_or_else(|| panic!("no mark {claim}"))
            .pass
    };
    assert_eq!(word("a static scene uploads nothing"), Some(true));
    let hidden: Vec<u64> = column(&rows, "b_hidden_pixels")
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(hidden.iter().any(|&h| h > 0), "the mask row hides pixels");
    // A count of one row, by its feature and its column.
    let count = |feature: &str, c: &str| -> u64 {
        let row = features.iter().position(|&f| f == feature).unwrap();
        column(&rows, c).nth(row).unwrap().parse().unwrap()
    };
    let replayed = |c: &str| count("replayed draws", c);
    assert_eq!(
        (replayed("a_replayed_draws"), replayed("b_replayed_draws")),
        (0, replayed("b_draw_calls")),
        "the replayed-draws row: A records every draw, B replays them all"
    );
    let still = |c: &str| count("still frames left in their targets", c);
    assert_eq!(
        (still("a_reused_frames"), still("b_draw_calls")),
        (0, 0),
        "the still-frames row: A draws every frame, B's last frame drew nothing"
    );
    assert!(
        still("b_reused_frames") > 0 && still("a_draw_calls") > 0,
        "B reuses its frames, A draws: B {} reused, A {} draws",
        still("b_reused_frames"),
        still("a_draw_calls")
    );
    let binds = |c: &str| count("shared mesh buffers", c);
    assert!(
        binds("b_buffer_binds") * 10 < binds("a_buffer_binds"),
        "the shared-buffers row binds far fewer buffers: A {}, B {}",
        binds("a_buffer_binds"),
        binds("b_buffer_binds")
    );

    let scale = bench::run(&gpu, Suite::Scale, &tiny(), &dir).unwrap();
    check_files(&dir, "scale");
    let rows = parse_csv(&dir.join("scale.csv"));
    assert_eq!(rows.len(), 1 + 2 * 7, "two sizes, seven modes");
    for h in column(&rows, "host_bytes_per_entity") {
        let h: f64 = h.parse().expect("the counting allocator is installed");
        assert!(h > 0.0, "{h}");
    }
    // The renderer's parts lie inside its share of the frame. Each frame's part is at most
    // its render time, so each part's median is at most the render median (order statistics
    // keep the order); their sum need not be, since medians do not add up.
    let f = |name| {
        column(&rows, name)
            .map(|x| x.parse::<f64>().unwrap())
            .collect::<Vec<_>>()
    };
    let render = f("render_ms");
    for part in ["batch_ms", "upload_ms", "encode_ms"] {
        for (i, (p, r)) in f(part).iter().zip(&render).enumerate() {
            assert!(
                *p >= 0.0 && *p <= r * 1.01 + 1e-3,
                "row {i}: the median {part} {p} ms is more than the median render time {r} ms"
            );
        }
    }
    for (first, second) in f("first_frame_cpu_ms").iter().zip(f("second_frame_cpu_ms")) {
        assert!(
            *first > 0.0 && second > 0.0,
            "the first two frames' CPU times are measured: {first} ms, {second} ms"
        );
    }
    let encode = f("encode_ms");
    assert!(
        encode.iter().all(|&e| e > 0.0),
        "every frame encodes: {encode:?}"
    );
    let modes: Vec<&str> = column(&rows, "mode").collect();
    // The floor draws the static, dynamic and churning blocks; not a wall, a lantern's
    // light or a turning view.
    let floored = |mode: &str| matches!(mode, "static" | "dynamic" | "churn");
    for (r, mode) in column(&rows, "engine_over_floor").zip(&modes) {
        if !floored(mode) {
            assert_eq!(
                r, "",
                "{mode}: the floor draws something else, so no ratio to it"
            );
            continue;
        }
        let r: f64 = r.parse().unwrap();
        assert!(r.is_finite() && r > 0.0, "{mode}: engine ÷ floor {r}");
    }
    // Occlusion culling measured: behind the wall it draws only the wall, without it all.
    let visible: Vec<u64> = column(&rows, "visible")
        .map(|x| x.parse().unwrap())
        .collect();
    let ns: Vec<u64> = column(&rows, "n").map(|x| x.parse().unwrap()).collect();
    for i in 0..modes.len() {
        match modes[i] {
            "behind a wall" => assert_eq!(visible[i], 1, "N {}: only the wall is drawn", ns[i]),
            "a lantern moving" => assert_eq!(visible[i], ns[i], "N {}: every cube", ns[i]),
            "behind a wall, no occlusion culling" => {
                assert_eq!(
                    visible[i],
                    ns[i] + 1,
                    "N {}: every cube and the wall",
                    ns[i]
                );
            }
            _ => {}
        }
    }
    // The floor's own CPU time (recording and submitting its frame) beside the engine's.
    for (c, mode) in column(&rows, "floor_cpu_ms").zip(&modes) {
        if !floored(mode) {
            assert_eq!(c, "", "{mode}: no floor");
            continue;
        }
        let c: f64 = c.parse().unwrap();
        assert!(c > 0.0 && c.is_finite(), "{mode}: floor CPU {c} ms");
    }
    // And its GPU time, measured as the engine's, with the ratio of the two over the pairs
    // whose timestamps span both frames as usual (none, on GL, among a few frames: NaN).
    for (((g, r), pairs), mode) in column(&rows, "floor_gpu_ms")
        .zip(column(&rows, "engine_gpu_over_floor"))
        .zip(column(&rows, "gpu_pairs"))
        .zip(&modes)
    {
        if !floored(mode) {
            assert_eq!((g, r, pairs), ("", "", ""), "{mode}: no floor");
            continue;
        }
        let (g, r): (f64, f64) = (g.parse().unwrap(), r.parse().unwrap());
        let pairs: usize = pairs.parse().unwrap();
        assert!(
            g > 0.0 && (r > 0.0 || (r.is_nan() && pairs == 0)),
            "{mode}: floor GPU {g} ms, engine ÷ floor {r} over {pairs} pairs (a ratio, or \
             NaN over none)"
        );
    }
    // The dynamic scene's systems after no pause, a headset's frame and a GPU frame, at the
    // largest size (500 here).
    let pause = parse_csv(&dir.join("scale_pause.csv"));
    let pauses: Vec<f64> = column(&pause, "pause_ms")
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(pauses.len(), 3, "{pause:?}");
    assert!(
        pauses[0] == 0.0 && (pauses[1] - 11.1).abs() < 0.05 && pauses[2] > 0.0,
        "no pause, 11.1 ms, one GPU frame: {pauses:?}"
    );
    assert!(column(&pause, "n").all(|n| n == "500"), "{pause:?}");
    for ms in column(&pause, "scene_ms") {
        let ms: f64 = ms.parse().unwrap();
        assert!(ms > 0.0 && ms.is_finite(), "scene systems {ms} ms");
    }
    let fit = parse_csv(&dir.join("scale_fit.csv"));
    assert!(column(&fit, "cost").any(|c| c == "CPU ms, static"));
    assert!(column(&fit, "cost").any(|c| c == "CPU ms, static, frames in a row"));
    // The static mode and the floor alone, frames in a row, beside their interleaved times.
    let row = parse_csv(&dir.join("scale_in_a_row.csv"));
    assert_eq!(row.len(), 1 + 2, "a header and the two sizes: {row:?}");
    for c in [
        "static_cpu_ms_in_a_row",
        "floor_cpu_ms_in_a_row",
        "static_cpu_ms_interleaved",
        "floor_cpu_ms_interleaved",
        "static_reused_cpu_ms_in_a_row",
        "static_reused_cpu_ms_interleaved",
    ] {
        for ms in column(&row, c) {
            let ms: f64 = ms.parse().unwrap();
            assert!(ms > 0.0 && ms.is_finite(), "{c}: {ms} ms in {row:?}");
        }
    }
    // The memory's speed at the start and the end, beside the absolute CPU marks.
    let memory = parse_csv(&dir.join("scale_memory.csv"));
    assert_eq!(
        column(&memory, "when").collect::<Vec<_>>(),
        ["start", "end"],
        "{memory:?}"
    );
    for x in column(&memory, "latency_ns").chain(column(&memory, "copy_gb_s")) {
        let x: f64 = x.parse().unwrap();
        assert!(x > 0.0 && x.is_finite(), "memory speed {x} in {memory:?}");
    }
    assert!(
        scale.context.contains("ns per random read"),
        "the run's context quotes the memory's speed: {}",
        scale.context
    );
    assert!(
        scale
            .marks
            .iter()
            .any(|m| m.claim.contains("GPU buffer bytes"))
    );
}

/// The floor is a fair baseline: for the scenes `engine ÷ floor` is measured on (the scale
/// suite's Lambert block, the criterion bench's three Blinn-Phong materials) it draws the
/// same pixels as the engine, with the depth resolved the same way (written by the fragment
/// stage where the engine writes it), so the ratio compares the same image made two ways.
#[test]
fn the_floor_shades_the_benchmark_cubes_like_the_engine() {
    use eyelet::bench::floor::{CLEAR, Floor, Order};
    use eyelet::render::{EyeTextures, Renderer, RendererSettings, read_eyes};
    use eyelet::scene::{Material, ShadingModel};
    use glam::Vec3;

    let gpu =
        GpuContext::headless().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let lambert = vec![Material::new(
        ShadingModel::Lambert,
        Vec3::new(0.3, 0.6, 0.4),
    )];
    let blinn_phong: Vec<Material> = [Vec3::new(0.8, 0.3, 0.2), Vec3::new(0.2, 0.6, 0.3)]
        .into_iter()
        .map(|kd| Material {
            model: ShadingModel::BlinnPhong,
            base_color: kd.extend(1.0),
            ks: Vec3::splat(0.5),
            ns: 32.0,
            ..Material::default()
        })
        .collect();
    for materials in [lambert, blinn_phong] {
        let scene = eyelet_testkit::scenes::cubes(125, &materials);
        let name = format!("{:?}", materials[0].model);
        let format = wgpu::TextureFormat::Rgba8UnormSrgb;
        let engine_eyes = EyeTextures::new(&gpu, 64, 64, format).expect("eye textures");
        let floor_eyes = EyeTextures::new(&gpu, 64, 64, format).expect("eye textures");
        let mut renderer = Renderer::new(
            &gpu,
            RendererSettings {
                clear_color: CLEAR,
                ..RendererSettings::default()
            },
        );
        renderer
            .render(scene.frame(), &scene.assets(), engine_eyes.targets())
            .expect("the engine draws the cubes");
        let floor = Floor::new(
            &gpu,
            scene.frame(),
            &scene.assets(),
            floor_eyes.targets(),
            renderer.uses_multiview(),
            Order::NearToFar,
        );
        assert_eq!(
            floor.writes_fragment_depth(),
            renderer.writes_fragment_depth(),
            "{name}: the floor resolves depth as the engine does on this device (expected the \
             floor to write fragment depth exactly where the engine does)"
        );
        floor.render(&gpu, scene.frame(), floor_eyes.targets());
        let a = read_eyes(&gpu, &engine_eyes.texture).expect("readback");
        let b = read_eyes(&gpu, &floor_eyes.texture).expect("readback");
        for eye in 0..2 {
            let covered = a[eye].rgba8.iter().filter(|p| p[1] > 0).count();
            let off = a[eye]
                .rgba8
                .iter()
                .zip(&b[eye].rgba8)
                .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > 1))
                .count();
            assert!(covered > 50, "{name} eye {eye}: only {covered} pixels lit");
            assert!(
                off * 200 <= covered,
                "{name} eye {eye}: the floor differs from the engine by more than 1/255 at \
                 {off} of {covered} covered pixels (expected at most 0.5%, edge pixels)"
            );
        }
    }
}
