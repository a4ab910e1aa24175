//! Turns criterion's results into what a person and a program want: `bench.csv` (one row per
//! benchmark: its mean, and its ratio to the baseline measured beside it in the same run) and
//! `bench.png` (a bar chart of those ratios).
//!
//! ```text
//! WGPU_BACKEND=vulkan cargo bench --bench engine_vs_floor --bench stereo --bench reference
//! WGPU_BACKEND=gl cargo bench --bench engine_vs_floor --bench stereo --bench reference
//! cargo run --example bench_report -- --out out/bench
//! ```
//!
//! A benchmark's baseline is the one in the same criterion group with the same parameter
//! whose function name is in [`BASELINES`] (`engine_vs_floor_vulkan/engine/1000_cubes`
//! against `engine_vs_floor_vulkan/floor/1000_cubes`); benches/common/mod.rs keeps the same
//! list. The chart's labels need a TrueType font: the first of [`FONTS`] that exists (or
//! `--font`); without one it draws the bars alone, and the CSV holds the names.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::Parser;
use plotters::prelude::*;
use plotters::style::FontStyle;
use serde_json::Value;

/// Function names that are the baseline of the benchmarks beside them.
const BASELINES: [&str; 6] = ["floor", "two_pass", "static", "off", "near_to_far", "gpu"];

/// Where Debian, Fedora and Arch keep a sans-serif TrueType font.
const FONTS: [&str; 5] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
];

#[derive(Parser)]
struct Args {
    /// criterion's output folder (default: $CRITERION_HOME, else $CARGO_TARGET_DIR/criterion,
    /// else target/criterion).
    #[arg(long)]
    criterion: Option<PathBuf>,
    /// Where to write bench.csv and bench.png.
    #[arg(long, default_value = "out/bench")]
    out: PathBuf,
    /// A TrueType font for the chart's labels.
    #[arg(long)]
    font: Option<PathBuf>,
}

/// One benchmark's result, as criterion stored it.
#[derive(Clone, Debug)]
struct Bench {
    group: String,
    function: String,
    parameter: String,
    /// Mean time per iteration and its 95% confidence interval, nanoseconds.
    mean_ns: f64,
    lo_ns: f64,
    hi_ns: f64,
}

impl Bench {
    fn name(&self) -> String {
        if self.parameter.is_empty() {
            format!("{}/{}", self.group, self.function)
        } else {
            format!("{}/{}/{}", self.group, self.function, self.parameter)
        }
    }
}

/// A benchmark with its baseline's result, where it has one.
struct Row {
    bench: Bench,
    baseline: Option<Bench>,
}

impl Row {
    /// `mean / baseline mean`, and the widest interval the two confidence intervals allow.
    fn ratio(&self) -> Option<(f64, f64, f64)> {
        let b = self.baseline.as_ref()?;
        Some((
            self.bench.mean_ns / b.mean_ns,
            self.bench.lo_ns / b.hi_ns,
            self.bench.hi_ns / b.lo_ns,
        ))
    }
}

fn criterion_dir(arg: Option<PathBuf>) -> PathBuf {
    arg.or_else(|| std::env::var_os("CRITERION_HOME").map(PathBuf::from))
        .or_else(|| {
            std::env::var_os("CARGO_TARGET_DIR").map(|t| PathBuf::from(t).join("criterion"))
        })
        .unwrap_or_else(|| PathBuf::from("target/criterion"))
}

/// Every `*/new/benchmark.json` under `dir` with the `estimates.json` beside it.
fn read_results(dir: &Path, out: &mut Vec<Bench>) -> anyhow::Result<()> {
    for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let path = entry?.path();
        if !path.is_dir() {
            continue;
        }
        let meta = path.join("benchmark.json");
        if path.file_name().is_some_and(|n| n == "new") && meta.is_file() {
            let json = |p: &Path| -> anyhow::Result<Value> {
                let text = std::fs::read_to_string(p).with_context(|| p.display().to_string())?;
                serde_json::from_str(&text).with_context(|| p.display().to_string())
            };
            let (meta, est) = (json(&meta)?, json(&path.join("estimates.json"))?);
            let text = |v: &Value| v.as_str().unwrap_or_default().to_string();
            let mean = &est["mean"];
            let ns = |v: &Value| v.as_f64().context("estimates.json: mean is not a number");
            out.push(Bench {
                group: text(&meta["group_id"]),
                function: text(&meta["function_id"]),
                parameter: text(&meta["value_str"]),
                mean_ns: ns(&mean["point_estimate"])?,
                lo_ns: ns(&mean["confidence_interval"]["lower_bound"])?,
                hi_ns: ns(&mean["confidence_interval"]["upper_bound"])?,
            });
        } else {
            read_results(&path, out)?;
        }
    }
    Ok(())
}

/// The results in (group, parameter) order, each with its baseline (baselines first).
fn rows(benches: Vec<Bench>) -> Vec<Row> {
    let mut sets: BTreeMap<(String, String), Vec<Bench>> = BTreeMap::new();
    for b in benches {
        sets.entry((b.group.clone(), b.parameter.clone()))
            .or_default()
            .push(b);
    }
    let mut rows = Vec::new();
    for (_, mut set) in sets {
        let is_base = |b: &Bench| BASELINES.contains(&b.function.as_str());
        set.sort_by_key(|b| (!is_base(b), b.function.clone()));
        let baseline = set.iter().find(|b| is_base(b)).cloned();
        rows.extend(set.into_iter().map(|bench| Row {
            bench,
            baseline: baseline.clone(),
        }));
    }
    rows
}

fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "name,group,function,parameter,mean_ns,mean_lo_ns,mean_hi_ns,baseline,ratio,ratio_lo,ratio_hi\n",
    );
    for r in rows {
        let b = &r.bench;
        let _ = write!(
            s,
            "{},{},{},{},{:.0},{:.0},{:.0},",
            b.name(),
            b.group,
            b.function,
            b.parameter,
            b.mean_ns,
            b.lo_ns,
            b.hi_ns
        );
        match (&r.baseline, r.ratio()) {
            (Some(base), Some((ratio, lo, hi))) => {
                let _ = writeln!(s, "{},{ratio:.3},{lo:.3},{hi:.3}", base.name());
            }
            _ => s.push_str(",,,\n"),
        }
    }
    s
}

/// Registers the first font that exists as "sans-serif"; whether one did.
fn register_font(arg: Option<PathBuf>) -> bool {
    let candidates = arg.into_iter().chain(FONTS.iter().map(PathBuf::from));
    for path in candidates {
        if let Ok(bytes) = std::fs::read(&path) {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                return true;
            }
        }
    }
    false
}

/// The colour of a backend's bars.
fn backend_color(group: &str) -> RGBColor {
    if group.ends_with("_gl") {
        RGBColor(230, 120, 30)
    } else {
        RGBColor(40, 100, 200)
    }
}

/// One horizontal bar per benchmark that has a baseline, from 1 (as fast as the baseline) to
/// its ratio on a log scale (left: faster, right: slower), with the interval the two
/// confidence intervals allow as a whisker; the first row of the CSV at the top.
fn chart(rows: &[Row], path: &Path, text: bool) -> anyhow::Result<()> {
    let bars: Vec<(String, &str, (f64, f64, f64))> = rows
        .iter()
        .filter(|r| {
            r.baseline
                .as_ref()
                .is_some_and(|b| b.name() != r.bench.name())
        })
        .filter_map(|r| {
            let base = r.baseline.as_ref()?;
            let label = format!(
                "{} {}/{} vs {}",
                r.bench.group, r.bench.function, r.bench.parameter, base.function
            );
            Some((label, r.bench.group.as_str(), r.ratio()?))
        })
        .collect();
    if bars.is_empty() {
        bail!("no benchmark has a baseline beside it: run the benches first");
    }
    let n = bars.len();
    // Row i of `bars` is drawn in segment `n - 1 - i`, so the first is at the top.
    let seg = |i: usize| n - 1 - i;
    let x_min = bars.iter().map(|b| b.2.1).fold(0.8f64, f64::min) * 0.8;
    let x_max = bars.iter().map(|b| b.2.2).fold(1.25f64, f64::max) * 1.3;
    let height = 90 + 26 * n as u32;
    let root = BitMapBackend::new(path, (1200, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut builder = ChartBuilder::on(&root);
    builder.margin(12);
    if text {
        builder
            .caption(
                "time / baseline time, one run each (log scale; < 1 faster). \
                 blue: vulkan (lavapipe), orange: gl (llvmpipe)",
                ("sans-serif", 17),
            )
            .x_label_area_size(30)
            .y_label_area_size(480);
    }
    let mut chart =
        builder.build_cartesian_2d((x_min..x_max).log_scale(), (0..n).into_segmented())?;
    if text {
        chart
            .configure_mesh()
            .disable_y_mesh()
            .light_line_style(WHITE)
            .y_labels(n)
            .y_label_formatter(&|v| match v {
                SegmentValue::CenterOf(s) | SegmentValue::Exact(s) if *s < n => {
                    bars[n - 1 - *s].0.clone()
                }
                _ => String::new(),
            })
            // Only the powers of two are labelled (the log scale's ticks crowd otherwise).
            .x_label_formatter(&|x| {
                let power = x.log2().round();
                if (x.log2() - power).abs() < 1e-6 {
                    format!("{x}")
                } else {
                    String::new()
                }
            })
            .label_style(("sans-serif", 13))
            .draw()?;
    }
    chart.draw_series(bars.iter().enumerate().map(|(i, (_, group, (r, _, _)))| {
        let mut bar = Rectangle::new(
            [
                (1.0, SegmentValue::Exact(seg(i))),
                (*r, SegmentValue::Exact(seg(i) + 1)),
            ],
            backend_color(group).filled(),
        );
        bar.set_margin(4, 4, 0, 0);
        bar
    }))?;
    chart.draw_series(bars.iter().enumerate().map(|(i, (_, _, (_, lo, hi)))| {
        PathElement::new(
            [
                (*lo, SegmentValue::CenterOf(seg(i))),
                (*hi, SegmentValue::CenterOf(seg(i))),
            ],
            BLACK.stroke_width(2),
        )
    }))?;
    chart.draw_series(std::iter::once(PathElement::new(
        [(1.0, SegmentValue::Exact(0)), (1.0, SegmentValue::Last)],
        BLACK.stroke_width(1),
    )))?;
    if text {
        chart.draw_series(bars.iter().enumerate().map(|(i, (_, _, (r, _, hi)))| {
            Text::new(
                format!("{r:.2}"),
                (hi.max(*r) * 1.03, SegmentValue::CenterOf(seg(i))),
                ("sans-serif", 13),
            )
        }))?;
    }
    root.present()?;
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let dir = criterion_dir(args.criterion);
    let mut benches = Vec::new();
    read_results(&dir, &mut benches)
        .with_context(|| format!("no criterion results in {}: run cargo bench", dir.display()))?;
    let rows = rows(benches);
    std::fs::create_dir_all(&args.out)?;
    let csv_path = args.out.join("bench.csv");
    std::fs::write(&csv_path, csv(&rows))?;
    let text = register_font(args.font);
    if !text {
        eprintln!(
            "no TrueType font found (try --font): the chart has bars only, bench.csv the names"
        );
    }
    let png_path = args.out.join("bench.png");
    chart(&rows, &png_path, text)?;
    println!("{:<56} {:>12} {:>8}", "benchmark", "mean", "ratio");
    for r in &rows {
        let ratio = r
            .ratio()
            .map_or(String::from("base"), |(x, _, _)| format!("{x:.3}"));
        let ratio = if r
            .baseline
            .as_ref()
            .is_some_and(|b| b.name() == r.bench.name())
        {
            String::from("base")
        } else {
            ratio
        };
        println!(
            "{:<56} {:>9.3} ms {:>8}",
            r.bench.name(),
            r.bench.mean_ns / 1e6,
            ratio
        );
    }
    println!("wrote {} and {}", csv_path.display(), png_path.display());
    Ok(())
}
