//! `eyelet bench skip` and `scale` through their library call at tiny sizes (a few frames,
//! 32 × 32 per eye, 50 and 500 entities), on the software adapter this binary gets: each
//! writes a CSV that parses, a Markdown page and a PNG, and the claims that do not depend on
//! timing hold (a static scene uploads nothing after its first frame, the visibility mask
//! hides pixels, culled objects are counted). The command's `--quick` run is the same with
//! more frames.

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

/// The CSV's rows, all as wide as the header.
fn parse_csv(path: &std::path::Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let rows: Vec<Vec<String>> = text.lines().map(bench::report::parse_csv_line).collect();
    assert!(rows.len() > 1, "{}: no data rows", path.display());
    for r in &rows {
        assert_eq!(r.len(), rows[0].len(), "{}: {r:?}", path.display());
    }
    rows
}

fn column<'a>(rows: &'a [Vec<String>], name: &str) -> impl Iterator<Item = &'a str> {
    let i = rows[0]
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no {name}"));
    rows[1..].iter().map(move |r| r[i].as_str())
}

fn check_files(dir: &std::path::Path, suite: &str) {
    let md = std::fs::read_to_string(dir.join(format!("{suite}.md"))).unwrap();
    assert!(md.starts_with(&format!("# eyelet bench {suite}")), "{md}");
    assert!(md.contains("PASS") || md.contains("SHORT"), "{md}");
    let png = image::open(dir.join(format!("{suite}.png"))).unwrap();
    assert!(png.width() > 100 && png.height() > 50);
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

/// Runs `eyelet bench SUITE --quick --size 32 --out DIR` as CI runs it and returns its
/// standard output; panics with both outputs when it fails.
fn quick_suite(suite: &str, dir: &std::path::Path) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_eyelet"))
        .args(["bench", suite, "--quick", "--size", "32", "--out"])
        .arg(dir)
        .output()
        .expect("the eyelet command runs");
    succeeded(&out, &format!("bench {suite}"))
}

/// The standard output of a command that must have succeeded; panics with both outputs,
/// naming `what`, when it failed.
fn succeeded(out: &std::process::Output, what: &str) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{what} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// Runs `eyelet bench SUITE --quick --size 32 --backends BACKENDS --out DIR`, whatever
/// its outcome.
fn quick_on(suite: &str, backends: &str, dir: &std::path::Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_eyelet"))
        .args([
            "bench",
            suite,
            "--quick",
            "--size",
            "32",
            "--backends",
            backends,
        ])
        .arg("--out")
        .arg(dir)
        .output()
        .expect("the eyelet command runs")
}

/// The command as CI runs it: `eyelet bench skip --quick` (here at 32 × 32) writes its
/// files and prints its Markdown.
#[test]
fn the_bench_command_runs_the_quick_skip_suite() {
    let dir = std::env::temp_dir().join(format!("eyelet_bench_cli_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let stdout = quick_suite("skip", &dir);
    assert!(stdout.contains("# eyelet bench skip"), "{stdout}");
    check_files(&dir, "skip");
    parse_csv(&dir.join("skip.csv"));
}

/// `--backends` picks a single suite's backend over `WGPU_BACKEND` (here the other software
/// backend than this test's), and several backends are refused with a pointer to `all`,
/// before anything runs.
#[test]
fn a_single_suite_runs_on_the_one_backend_given_and_refuses_several() {
    let dir = std::env::temp_dir().join(format!("eyelet_bench_one_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let this = std::env::var("WGPU_BACKEND").unwrap_or_default();
    let other = if this.eq_ignore_ascii_case("gl") {
        "vulkan"
    } else {
        "gl"
    };
    let run = |backends: &str| quick_on("skip", backends, &dir);
    let stdout = succeeded(&run(other), &format!("bench skip --backends {other}"));
    assert!(
        stdout.contains(&format!(" on {other},")),
        "the page should name {other} as the backend it ran on:\n{stdout}"
    );

    let _ = std::fs::remove_dir_all(&dir);
    let out = run("vulkan,gl");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "two backends for one suite should be refused"
    );
    assert!(
        stderr.contains("runs on one backend") && stderr.contains("bench all --backends vulkan,gl"),
        "the refusal should say a suite runs on one backend and point to bench all:\n{stderr}"
    );
    assert!(!dir.join("skip.csv").exists(), "a refused run wrote files");
}

#[test]
fn the_scale_suite_runs_on_the_noop_backend_and_the_suites_that_compare_images_refuse_it() {
    let dir = std::env::temp_dir().join(format!("eyelet_bench_noop_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |suite: &str| quick_on(suite, "noop", &dir);
    let stdout = succeeded(&run("scale"), "bench scale --backends noop");
    assert!(
        stdout.contains(" on noop,") && stdout.contains("The noop backend draws nothing"),
        "the page should name the noop backend and say what its figures are:\n{stdout}"
    );
    let rows = parse_csv(&dir.join("scale.csv"));
    let cpu: Vec<f64> = column(&rows, "cpu_ms")
        .map(|v| v.parse().expect("a number"))
        .collect();
    assert!(
        !cpu.is_empty() && cpu.iter().all(|&ms| ms > 0.0 && ms.is_finite()),
        "every mode should have a CPU time on noop, got {cpu:?}"
    );
    for suite in ["skip", "tradeoff"] {
        let out = run(suite);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && stderr.contains("cannot run on the noop backend"),
            "bench {suite} on noop should be refused, saying why; got {}:\n{stderr}",
            out.status
        );
        assert!(
            !dir.join(format!("{suite}.csv")).exists(),
            "the refused {suite} run wrote files"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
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

/// `eyelet bench tradeoff --quick` as CI runs it (here at 32 × 32): it writes
/// `tradeoff.csv` with one row per point and scene and the expected columns, `tradeoff.md`
/// with the presets' marks, and `tradeoff.png`; every point has a time and both errors, and
/// each preset is among the points.
#[test]
fn the_quick_tradeoff_suite_writes_its_csv_markdown_and_png() {
    let dir = std::env::temp_dir().join(format!("eyelet_tradeoff_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let stdout = quick_suite("tradeoff", &dir);
    check_files(&dir, "tradeoff");
    let rows = parse_csv(&dir.join("tradeoff.csv"));
    assert_eq!(rows[0], bench::tradeoff_columns(), "tradeoff.csv's header");
    let scenes: std::collections::BTreeSet<&str> = column(&rows, "scene").collect();
    assert_eq!(scenes.len(), 3, "three scenes: {scenes:?}");
    let presets: Vec<&str> = column(&rows, "preset").filter(|p| !p.is_empty()).collect();
    for p in ["fast", "balanced", "exact"] {
        assert_eq!(
            presets.iter().filter(|&&q| q == p).count(),
            3,
            "{p} measured on each scene: {presets:?}"
        );
    }
    for name in ["gpu_ms", "ratio_to_base"] {
        for x in column(&rows, name) {
            let x: f64 = x.parse().unwrap_or_else(|e| panic!("{name} {x}: {e}"));
            assert!(x.is_finite() && x > 0.0, "{name} {x}");
        }
    }
    for name in ["psnr_same_db", "psnr_best_db"] {
        for x in column(&rows, name) {
            let x: f64 = x.parse().unwrap_or_else(|e| panic!("{name} {x}: {e}"));
            assert!(x > 0.0, "{name} {x}");
        }
    }
    let md = std::fs::read_to_string(dir.join("tradeoff.md")).unwrap();
    assert!(md.contains("balanced preset, 200 lights"), "{md}");
    assert!(stdout.contains("# eyelet bench tradeoff"), "{stdout}");
}

/// `eyelet bench all --quick` (here at 32 × 32, on this test's backend alone): each suite
/// runs in its own process, its files land under per-backend names (each page linking its
/// own plot), and `marks.csv` and `summary.md` hold every suite's marks.
#[test]
fn bench_all_runs_every_suite_and_gathers_their_files_and_marks() {
    let dir = std::env::temp_dir().join(format!("eyelet_bench_all_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let backend = std::env::var("WGPU_BACKEND")
        .ok()
        .filter(|b| !b.is_empty())
        .unwrap_or_else(|| "vulkan".to_owned());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_eyelet"))
        .args([
            "bench",
            "all",
            "--quick",
            "--size",
            "32",
            "--backends",
            &format!("{backend},noop"),
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .expect("the eyelet command runs");
    assert!(
        out.status.success(),
        "bench all failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for suite in ["skip", "tradeoff", "scale"] {
        let page = format!("{suite}-{backend}");
        let md = std::fs::read_to_string(dir.join(format!("{page}.md")))
            .unwrap_or_else(|e| panic!("{page}.md: {e}"));
        assert!(
            md.contains(&format!("]({page}.png)")),
            "{page}.md should link {page}.png:\n{md}"
        );
        let png = image::open(dir.join(format!("{page}.png"))).unwrap();
        assert!(png.width() > 100 && png.height() > 50, "{page}.png");
        parse_csv(&dir.join(format!("{page}.csv")));
        assert!(
            !dir.join(format!(".{page}")).exists(),
            "the staging folder of {page} is left behind"
        );
    }
    let marks = parse_csv(&dir.join("marks.csv"));
    assert_eq!(
        marks[0],
        ["backend", "suite", "mark", "claim", "target", "measured"]
    );
    for suite in ["skip", "tradeoff", "scale"] {
        assert!(
            column(&marks, "suite").any(|s| s == suite),
            "marks.csv has no mark of {suite}"
        );
    }
    // The noop backend runs the scale suite alone: its CPU figures beside the GPU backend's.
    assert!(dir.join("scale-noop.md").exists(), "no scale-noop.md");
    for suite in ["skip", "tradeoff"] {
        assert!(
            !dir.join(format!("{suite}-noop.md")).exists(),
            "{suite} ran on noop"
        );
    }
    let backends: Vec<&str> = column(&marks, "backend").collect();
    let suites: Vec<&str> = column(&marks, "suite").collect();
    for (b, suite) in backends.iter().zip(&suites) {
        assert!(
            *b == backend || (*b == "noop" && *suite == "scale"),
            "a {suite} mark from {b} in marks.csv"
        );
    }
    assert!(backends.contains(&"noop"), "marks.csv has no noop mark");
    assert!(column(&marks, "mark").all(|m| ["PASS", "SHORT", "n/a"].contains(&m)));
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    for needle in [
        "## skip",
        "## tradeoff",
        "## scale",
        "10k dynamic entities: CPU frame preparation",
        "balanced preset, 200 lights",
    ] {
        assert!(
            summary.contains(needle),
            "summary.md lacks {needle:?}:\n{summary}"
        );
    }
    // Each suite's table has a column for each backend that ran it, and only those.
    let header = |suite: &str| {
        let at = summary.find(&format!("## {suite}")).expect("the section");
        summary[at..]
            .lines()
            .find(|l| l.starts_with("| claim"))
            .expect("a table")
            .to_owned()
    };
    assert!(!header("skip").contains("noop"), "{}", header("skip"));
    assert!(
        header("scale").contains(&format!("| {backend} | noop |")),
        "{}",
        header("scale")
    );
}
