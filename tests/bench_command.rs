//! The `eyelet bench` command as a person or CI runs it: each suite's `--quick` run writes
//! its files and prints its Markdown, one backend or several, the noop backend where a suite
//! needs no image, and `bench all` gathers every suite's files and marks.

#[path = "common/bench_files.rs"]
mod bench_files;

use bench_files::{check_files, column, parse_csv};
use eyelet::bench;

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
