//! `eyelet bench all --out DIR`: every suite on every software backend, and the scale suite
//! on wgpu's noop backend (the CPU's share of each frame with no driver and no rasterizer
//! on the cores: what the software GPU adds to the CPU marks shows beside it), each run in a
//! process of its own (as a person would run them one by one, so no run inherits another's
//! heap, caches or driver state), gathered into one folder with one summary. It is the one
//! command that regenerates the figures of the README and `docs/bench/`.
//!
//! `DIR` receives `<file>-<backend>.<ext>` for each file a suite writes (`scale-vulkan.csv`,
//! `scale_fit-gl.csv`, `tradeoff-vulkan.png`, …; each Markdown page's plot link follows its
//! new name), `marks.csv` (every pass/short mark of every run: a program compares these) and
//! `summary.md` (the marks side by side, backend by backend: a person reads this).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::report::{Table, parse_csv_line, write};
use super::{BenchArgs, BenchError, Suite};

/// The suites `all` runs, in order: the quickest first, so a broken set-up fails early.
const SUITES: [Suite; 3] = [Suite::Skip, Suite::Tradeoff, Suite::Scale];

/// What `all` runs on without `--backends`: both software backends CI tests, then noop.
const DEFAULT_BACKENDS: [&str; 3] = ["vulkan", "gl", "noop"];

/// The suites `all` runs on `backend`: on noop, which draws nothing, the scale suite alone.
fn suites_on(backend: wgpu::Backends) -> &'static [Suite] {
    if backend == wgpu::Backends::NOOP {
        &[Suite::Scale]
    } else {
        &SUITES
    }
}

/// Runs every suite on each backend of `args.backends` and writes `args.out` (see the
/// module doc). Each run's progress bar shows as it runs; a run that fails stops the rest
/// with its suite, its backend and how it ended.
pub(super) fn run(args: &BenchArgs) -> Result<(), BenchError> {
    let names = args
        .backends
        .clone()
        .unwrap_or_else(|| DEFAULT_BACKENDS.map(String::from).to_vec());
    let parsed = backends(&names)?;
    let exe = std::env::current_exe().map_err(|source| BenchError::Io {
        path: PathBuf::from("the eyelet executable"),
        source,
    })?;
    let out = &args.out;
    std::fs::create_dir_all(out).map_err(|source| BenchError::Io {
        path: out.clone(),
        source,
    })?;
    let total: usize = parsed.iter().map(|&b| suites_on(b).len()).sum();
    let mut runs = Vec::new();
    for (backend, &parsed) in names.iter().zip(&parsed) {
        for &suite in suites_on(parsed) {
            eprintln!(
                "[{}/{total}] eyelet bench {} on {backend}",
                runs.len() + 1,
                suite.name()
            );
            let staging = out.join(format!(".{}-{backend}", suite.name()));
            let _ = std::fs::remove_dir_all(&staging);
            let mut child = Command::new(&exe);
            child
                .args(["bench", suite.name(), "--out"])
                .arg(&staging)
                .env("WGPU_BACKEND", backend)
                // The suite's Markdown goes to its file; its progress bar to the terminal.
                .stdout(Stdio::null());
            if args.quick {
                child.arg("--quick");
            }
            if let Some(size) = args.size {
                child.args(["--size", &size.to_string()]);
            }
            if let Some(frames) = args.frames {
                child.args(["--frames", &frames.to_string()]);
            }
            let status = child.status().map_err(|source| BenchError::Io {
                path: exe.clone(),
                source,
            })?;
            if !status.success() {
                return Err(BenchError::Run {
                    suite: suite.name().to_owned(),
                    backend: backend.clone(),
                    status: status.to_string(),
                });
            }
            runs.push(collect(&staging, out, suite, backend)?);
            let _ = std::fs::remove_dir_all(&staging);
        }
    }
    write(&out.join("marks.csv"), &marks_table(&runs).csv())?;
    write(&out.join("summary.md"), &summary(&runs, &names))?;
    eprintln!(
        "wrote {0}/summary.md, {0}/marks.csv and each suite's files",
        out.display()
    );
    Ok(())
}

/// The backends of `--backends`, each as `WGPU_BACKEND` reads its name. Refuses an empty
/// list and any name `WGPU_BACKEND` would not read as one backend (wgpu would ignore it and
/// pick its default, so the files would be named for a backend that did not run).
pub(super) fn backends(names: &[String]) -> Result<Vec<wgpu::Backends>, BenchError> {
    if names.is_empty() {
        return Err(BenchError::Backend(String::new()));
    }
    names
        .iter()
        .map(|name| {
            let parsed = wgpu::Backends::from_comma_list(name);
            if name.contains(',') || parsed.iter().count() != 1 {
                return Err(BenchError::Backend(name.clone()));
            }
            Ok(parsed)
        })
        .collect()
}

/// What one run left: its suite, backend, context line and marks.
struct Run {
    suite: Suite,
    backend: String,
    context: String,
    /// `[mark, claim, target, measured]` per target.
    marks: Vec<[String; 4]>,
}

/// Moves the files of one run from `staging` into `out` under their per-backend names, and
/// reads back its context line and marks.
fn collect(staging: &Path, out: &Path, suite: Suite, backend: &str) -> Result<Run, BenchError> {
    let name = suite.name();
    let entries = std::fs::read_dir(staging).map_err(|source| BenchError::Io {
        path: staging.to_owned(),
        source,
    })?;
    let mut marks = Vec::new();
    let mut context = String::new();
    for entry in entries {
        let from = entry
            .map_err(|source| BenchError::Io {
                path: staging.to_owned(),
                source,
            })?
            .path();
        let (Some(stem), Some(ext)) = (
            from.file_stem().and_then(|s| s.to_str()),
            from.extension().and_then(|s| s.to_str()),
        ) else {
            continue;
        };
        let to = out.join(format!("{stem}-{backend}.{ext}"));
        if ext == "md" {
            let text = read(&from)?;
            // The page's second paragraph (after its heading) says what ran where.
            context = text.split("\n\n").nth(1).unwrap_or_default().to_owned();
            let text = text.replace(&format!("({name}.png)"), &format!("({name}-{backend}.png)"));
            write(&to, &text)?;
        } else {
            if stem == format!("{name}_marks") && ext == "csv" {
                marks = read(&from)?
                    .lines()
                    .skip(1)
                    .filter_map(|line| parse_csv_line(line).try_into().ok())
                    .collect();
            }
            std::fs::copy(&from, &to).map_err(|source| BenchError::Io {
                path: to.clone(),
                source,
            })?;
        }
    }
    Ok(Run {
        suite,
        backend: backend.to_owned(),
        context,
        marks,
    })
}

/// Every mark of every run, one row each.
fn marks_table(runs: &[Run]) -> Table {
    let mut t = Table::new(&["backend", "suite", "mark", "claim", "target", "measured"]);
    for run in runs {
        for m in &run.marks {
            let mut row = vec![run.backend.clone(), run.suite.name().to_owned()];
            row.extend(m.iter().cloned());
            t.push(row);
        }
    }
    t
}

/// The summary page: per suite, each claim with its target and what each backend measured.
fn summary(runs: &[Run], backends: &[String]) -> String {
    let mut out = String::from(
        "# eyelet bench all\n\nEvery suite on each backend, each in its own process. \
         Regenerate with `cargo run --release --bin eyelet -- bench all --out DIR`.\n\n",
    );
    for suite in SUITES {
        let of_suite: Vec<&Run> = runs.iter().filter(|r| r.suite == suite).collect();
        let _ = writeln!(
            out,
            "## {0}\n\nPages: {1}.\n",
            suite.name(),
            of_suite
                .iter()
                .map(|r| format!("[{0}]({1}-{0}.md)", r.backend, suite.name()))
                .collect::<Vec<_>>()
                .join(", ")
        );
        for r in &of_suite {
            let _ = writeln!(out, "- {}: {}", r.backend, brief(&r.context));
        }
        out.push('\n');
        // The backends that ran this suite, in the order given.
        let ran: Vec<String> = backends
            .iter()
            .filter(|b| of_suite.iter().any(|r| &&r.backend == b))
            .cloned()
            .collect();
        let mut columns = vec!["claim".to_owned(), "target".to_owned()];
        columns.extend(ran.iter().cloned());
        let mut table = Table::new(&columns.iter().map(String::as_str).collect::<Vec<_>>());
        for row in side_by_side(&of_suite, &ran) {
            table.push(row);
        }
        let _ = writeln!(out, "{}", table.markdown());
    }
    out
}

/// One row per claim (in the order of the first backend that has it): the claim, its
/// target, then each backend's mark and measurement ("–" where that run has no such claim;
/// the run's own target beside it where it differs, as a noise margin measured in the run
/// does).
fn side_by_side(runs: &[&Run], backends: &[String]) -> Vec<Vec<String>> {
    let mut claims: Vec<(&str, &str)> = Vec::new();
    for run in runs {
        for [_, claim, target, _] in &run.marks {
            if !claims.iter().any(|(c, _)| c == claim) {
                claims.push((claim, target));
            }
        }
    }
    claims
        .into_iter()
        .map(|(claim, target)| {
            let mut row = vec![claim.to_owned(), target.to_owned()];
            for backend in backends {
                let cell = runs
                    .iter()
                    .filter(|r| &r.backend == backend)
                    .flat_map(|r| &r.marks)
                    .find(|[_, c, _, _]| c == claim)
                    .map_or_else(
                        || "–".to_owned(),
                        |[m, _, t, v]| {
                            if t == target {
                                format!("{m} {v}")
                            } else {
                                format!("{m} {v} (target {t})")
                            }
                        },
                    );
                row.push(cell);
            }
            row
        })
        .collect()
}

/// What a suite page's context paragraph says of the run in brief: its first sentence (the
/// device, the size, the frames) and the memory's speed where it was measured.
fn brief(context: &str) -> String {
    let sentences: Vec<&str> = context.split(". ").collect();
    let mut out = vec![sentences.first().copied().unwrap_or_default()];
    out.extend(sentences.iter().filter(|s| s.starts_with("Memory:")));
    let mut text = out.join(". ").replace('\n', " ");
    if !text.ends_with('.') {
        text.push('.');
    }
    text
}

fn read(path: &Path) -> Result<String, BenchError> {
    std::fs::read_to_string(path).map_err(|source| BenchError::Io {
        path: path.to_owned(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(backend: &str, marks: &[[&str; 4]]) -> Run {
        Run {
            suite: Suite::Scale,
            backend: backend.to_owned(),
            context: String::new(),
            marks: marks.iter().map(|m| m.map(str::to_owned)).collect(),
        }
    }

    #[test]
    fn side_by_side_puts_each_claim_once_with_every_backends_measurement() {
        let a = run(
            "vulkan",
            &[
                ["PASS", "10k dynamic", "≤ 1 ms", "0.8 ms"],
                ["SHORT", "100k static", "≤ 0.1 ms", "0.15 ms"],
            ],
        );
        let b = run(
            "gl",
            &[
                ["SHORT", "100k static", "≤ 0.1 ms", "0.16 ms"],
                ["PASS", "gl only", "≤ 2", "1"],
                ["PASS", "10k dynamic", "≤ 1.2 ms", "0.9 ms"],
            ],
        );
        let backends = ["vulkan".to_owned(), "gl".to_owned()];
        let rows = side_by_side(&[&a, &b], &backends);
        assert_eq!(
            rows,
            [
                vec![
                    "10k dynamic",
                    "≤ 1 ms",
                    "PASS 0.8 ms",
                    "PASS 0.9 ms (target ≤ 1.2 ms)"
                ],
                vec!["100k static", "≤ 0.1 ms", "SHORT 0.15 ms", "SHORT 0.16 ms"],
                vec!["gl only", "≤ 2", "–", "PASS 1"],
            ]
        );
    }

    #[test]
    fn backends_reads_each_name_as_one_backend_and_refuses_names_wgpu_would_ignore() {
        let names = |v: &[&str]| v.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
        assert_eq!(
            backends(&names(&["vulkan", "gl"])).expect("both read"),
            [wgpu::Backends::VULKAN, wgpu::Backends::GL]
        );
        assert_eq!(
            backends(&names(&["VK", "gles"])).expect("wgpu's aliases read"),
            [wgpu::Backends::VULKAN, wgpu::Backends::GL]
        );
        for bad in [&[][..], &["vulkan", "foo"], &[""], &["vulkan,gl"]] {
            let err = backends(&names(bad)).expect_err("refused");
            assert!(err.to_string().contains("backend"), "{bad:?} gave {err}");
        }
    }

    #[test]
    fn brief_keeps_the_device_sentence_and_the_memory_speed() {
        let context = "lavapipe on vulkan, 32 × 32 per eye, 6 frames. Ratios are medians. \
                       Memory: 131 ns per random read. More.";
        assert_eq!(
            brief(context),
            "lavapipe on vulkan, 32 × 32 per eye, 6 frames. Memory: 131 ns per random read."
        );
        assert_eq!(brief(""), ".", "an empty context gives an empty sentence");
    }
}
