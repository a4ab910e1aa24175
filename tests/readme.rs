//! README.md's main job, as the first line of its first code block writes it, run through
//! the example's own code (`examples/lantern_cave.rs`, compiled into this test) with the
//! README's arguments parsed by the example's own parser; only `--out` is moved to a
//! temporary folder (and `--frames` capped at 3). What it wrote is then checked: the PNGs of
//! both eyes and `stats.json`.
//!
//! The README is read with `include_str!`, so an edit to it rebuilds and reruns this test.

#[allow(dead_code)] // its `main` parses this process's arguments: the test calls `run`
#[path = "../examples/lantern_cave.rs"]
mod lantern_cave;

use clap::Parser;
use eyelet::render::STATS_KEYS;

/// The example this test includes, which the README's main job must name.
const EXAMPLE: &str = "lantern_cave";

/// The README's main job: the words of the first line of its first code block, without its
/// trailing comment.
fn main_job() -> Vec<String> {
    let readme = include_str!("../README.md");
    let mut lines = readme.lines().skip_while(|l| !l.starts_with("```"));
    lines.next();
    let line = lines
        .next()
        .expect("README.md has a code block with a line in it");
    let command = line.split('#').next().unwrap_or_default();
    command.split_whitespace().map(str::to_string).collect()
}

/// The example's arguments from the README's `cargo run … --example NAME -- ARGS`, with
/// `--out` set to `out` and `--frames` at most 3.
fn example_args(job: &[String], out: &std::path::Path) -> Vec<String> {
    assert_eq!(
        job.get(..2),
        Some(&["cargo".to_string(), "run".to_string()][..]),
        "expected the README's main job to be a `cargo run`, got {job:?}"
    );
    let name = job.iter().skip_while(|w| *w != "--example").nth(1);
    assert_eq!(
        name.map(String::as_str),
        Some(EXAMPLE),
        "expected the README's main job to run --example {EXAMPLE} (the example this test \
         includes), got {job:?}"
    );
    let mut args: Vec<String> = job
        .iter()
        .skip_while(|w| *w != "--")
        .skip(1)
        .cloned()
        .collect();
    let mut set = |flag: &str, value: &dyn Fn(Option<&str>) -> String| match args
        .iter()
        .position(|a| a == flag)
    {
        Some(i) if i + 1 < args.len() => args[i + 1] = value(Some(&args[i + 1])),
        _ => args.extend([flag.to_string(), value(None)]),
    };
    set("--out", &|_| out.display().to_string());
    set("--frames", &|v| {
        let n: u64 = v.map_or(3, |v| v.parse().expect("--frames is a number"));
        n.min(3).to_string()
    });
    std::iter::once(EXAMPLE.to_string()).chain(args).collect()
}

#[test]
fn the_readme_main_job_writes_both_eyes_of_each_frame_and_stats_json() {
    let job = main_job();
    let out = std::env::temp_dir().join(format!("eyelet_readme_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let argv = example_args(&job, &out);
    let args = lantern_cave::Args::try_parse_from(&argv)
        .unwrap_or_else(|e| panic!("the README's arguments {argv:?} do not parse: {e}"));
    let (frames, (width, height)) = (args.run.frames, args.run.eye_size());
    assert!(frames > 0, "the README's job renders no frame: {job:?}");
    lantern_cave::build()
        .and_then(|mut app| app.run(&args.run))
        .unwrap_or_else(|e| panic!("{job:?} failed: {e:#}"));

    for n in 0..frames {
        for eye in ["left", "right"] {
            let path = out.join(format!("frame_{n:04}_{eye}.png"));
            let img = image::open(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                .to_rgba8();
            assert_eq!(img.dimensions(), (width, height), "{}", path.display());
            // The crystals glow: some pixels are clearly coloured (cyan, violet or green),
            // and the cave is dark: most are not bright.
            let glowing = img
                .pixels()
                .filter(|p| p[0].max(p[1]).max(p[2]) as i32 - p[0].min(p[1]).min(p[2]) as i32 > 60)
                .count();
            let bright = img
                .pixels()
                .filter(|p| p[0].max(p[1]).max(p[2]) > 200)
                .count();
            let n = (width * height) as usize;
            assert!(
                glowing > n / 500 && bright < n / 4,
                "{}: expected glowing crystals ({glowing} coloured pixels of {n}) in a dark cave \
                 ({bright} bright)",
                path.display()
            );
        }
    }
    let json = std::fs::read_to_string(out.join("stats.json")).expect("stats.json written");
    let stats: serde_json::Value = serde_json::from_str(&json).expect("stats.json is JSON");
    let stats = stats.as_array().expect("stats.json is an array");
    assert_eq!(stats.len() as u64, frames, "one object per frame");
    for (n, f) in stats.iter().enumerate() {
        for key in STATS_KEYS {
            assert!(f.get(key).is_some(), "frame {n} lacks `{key}`: {f}");
        }
        assert_eq!(f["frame"], n as u64, "frame numbers");
        assert_eq!(f["lights"], 32, "frame {n}: the lantern and 31 crystals");
    }
    let _ = std::fs::remove_dir_all(&out);
}
