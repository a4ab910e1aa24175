//! `eyelet bench`: the engine's own measurements, each a ratio or a curve taken in one run
//! on this machine (DESIGN.md, "Tests and measurements"). Criterion is not a ratio harness:
//! [`ab`] renders variants of a scene interleaved (A B A B …), reads each clock after the
//! GPU finished the frame, drops warm-up frames and reports medians.
//!
//! - [`Suite::Skip`] (`eyelet bench skip`): each feature with and without it on the same
//!   scene, the frame-time ratio and the [`FrameStats`](eyelet_render::FrameStats) that
//!   explain it, and whether a scene that does not use a feature pays for it;
//! - [`Suite::Scale`] (`eyelet bench scale`): 1k, 10k and 100k entities, static, dynamic
//!   and churning: CPU time per stage, GPU time, uploads, host and GPU memory per entity,
//!   the engine against the bare-wgpu [`floor`] drawing the same cubes, and how each cost
//!   grows with N.
//!
//! - [`Suite::Tradeoff`] (`eyelet bench tradeoff`): GPU time against error (the f64
//!   reference at the same and at the best settings) over a grid of settings, the front,
//!   and the presets on it.
//!
//! Each suite shows a progress bar, writes `<suite>.csv`, `<suite>.md` and `<suite>.png`
//! into the output folder, and prints its tables; [`BenchOptions::quick`] is a smoke run
//! under a minute. `eyelet bench all` runs every suite on each backend, each in its own
//! process, into one folder with a summary of the marks (`all`).

pub mod ab;
mod all;
mod alloc;
mod cli;
pub mod floor;
mod memory;
mod plot;
pub mod report;
mod scale;
pub mod scenes;
mod skip;
pub mod tradeoff;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use eyelet_render::GpuContext;
use indicatif::{ProgressBar, ProgressStyle};

pub use ab::Frames;
pub use alloc::{CountingAlloc, live_bytes};
pub use cli::{BenchArgs, SuiteArg, command};
pub use memory::MemorySpeed;
pub use report::{Mark, SuiteReport, Table};

/// Why a suite could not run or write its files.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The renderer refused a frame or its targets.
    #[error(transparent)]
    Render(#[from] eyelet_render::RenderError),
    /// A file or folder could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The reference renderer refused a scene.
    #[error("the reference could not render {scene}: {message}")]
    Reference {
        /// The scene.
        scene: String,
        /// Why.
        message: String,
    },
    /// `eyelet bench --backends` named no backend, or one `WGPU_BACKEND` does not read as
    /// one backend.
    #[error(
        "unknown backend {0:?} for --backends: give a comma-separated list of vulkan, gl, \
         metal or dx12 (or noop, for `bench scale` alone)"
    )]
    Backend(String),
    /// A single suite was given several backends (`eyelet bench all` runs on several).
    #[error(
        "eyelet bench {suite} runs on one backend, not {backends}: give one, or run \
         `eyelet bench all --backends {backends}`"
    )]
    OneBackend {
        /// The suite.
        suite: &'static str,
        /// The backends given, comma-separated.
        backends: String,
    },
    /// A suite's run under `eyelet bench all` failed.
    #[error("eyelet bench {suite} on {backend} failed ({status}); its output is above")]
    Run {
        /// The suite.
        suite: String,
        /// The `WGPU_BACKEND` it ran on.
        backend: String,
        /// How its process ended.
        status: String,
    },
    /// A suite that compares images or GPU times was asked to run on the noop backend,
    /// which draws nothing: only `bench scale`'s CPU figures mean something there (`bench
    /// all` runs that suite alone on it).
    #[error(
        "eyelet bench {suite} cannot run on the noop backend, which draws nothing: run \
         `eyelet bench scale --backends noop` for the CPU's share of each frame"
    )]
    DrawsNothing {
        /// The suite.
        suite: &'static str,
    },
    /// A plot could not be drawn.
    #[error("cannot draw {path}: {message}")]
    Plot {
        /// The PNG file.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
}

/// The suites of `eyelet bench`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Suite {
    /// Each feature with and without it.
    Skip,
    /// 1k to 100k entities, static, dynamic and churning.
    Scale,
    /// GPU time against error over a grid of settings; the presets.
    Tradeoff,
}

impl Suite {
    /// The suite's name, the stem of its files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Skip => "skip",
            Self::Scale => "scale",
            Self::Tradeoff => "tradeoff",
        }
    }
}

/// How much a suite measures.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchOptions {
    /// Frames per variant.
    pub frames: Frames,
    /// Eye targets are `size × size` pixels.
    pub size: u32,
    /// Entity counts of the scale suite.
    pub counts: Vec<usize>,
    /// Draw a progress bar on stderr.
    pub progress: bool,
    /// A smoke run: the tradeoff suite measures its quick grid.
    pub quick: bool,
}

impl BenchOptions {
    /// The full run: 256 × 256 per eye, 10 warm-up and 40 measured frames per variant
    /// (scale: 5 and 20 at 100k), 1k, 10k and 100k entities.
    #[must_use]
    pub fn full() -> Self {
        Self {
            frames: Frames {
                warm_up: 10,
                measured: 40,
            },
            size: 256,
            counts: vec![1_000, 10_000, 100_000],
            progress: true,
            quick: false,
        }
    }

    /// A smoke run under a minute (what CI runs): 64 × 64 per eye, 2 warm-up and 6
    /// measured frames, up to 10k entities. Its figures are too few to quote.
    #[must_use]
    pub fn quick() -> Self {
        Self {
            frames: Frames {
                warm_up: 2,
                measured: 6,
            },
            size: 64,
            counts: vec![1_000, 10_000],
            progress: true,
            quick: true,
        }
    }

    fn bar(&self, total: u64, what: &str) -> ProgressBar {
        if !self.progress {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::new(total);
        bar.set_style(
            ProgressStyle::with_template("{prefix:>12} [{bar:40}] {pos}/{len} frames {msg}")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(what.to_owned());
        bar
    }
}

/// Runs `suite` on `gpu`, writes its CSV, Markdown and PNG into `out`, and returns what it
/// measured (print [`SuiteReport::markdown`] or its tables).
pub fn run(
    gpu: &GpuContext,
    suite: Suite,
    options: &BenchOptions,
    out: &Path,
) -> Result<SuiteReport, BenchError> {
    if gpu.draws_nothing() && suite != Suite::Scale {
        return Err(BenchError::DrawsNothing {
            suite: suite.name(),
        });
    }
    let report = match suite {
        Suite::Skip => skip::run(gpu, options)?,
        Suite::Scale => scale::run(gpu, options)?,
        Suite::Tradeoff => tradeoff::run(gpu, options)?,
    };
    report.write(out)?;
    let png = out.join(format!("{}.png", suite.name()));
    match suite {
        Suite::Skip => skip::plot(&report, &png)?,
        Suite::Scale => scale::plot(&report, &png)?,
        Suite::Tradeoff => tradeoff::plot(&report, &png)?,
    }
    Ok(report)
}

/// The columns of `tradeoff.csv` (one row per point of the grid and scene).
#[must_use]
pub fn tradeoff_columns() -> Vec<String> {
    tradeoff::COLUMNS.iter().map(|c| (*c).to_owned()).collect()
}

/// The adapter and the backend.
fn device_line(gpu: &GpuContext) -> String {
    format!("{} on {}", gpu.caps.adapter_name, gpu.backend_name())
}

/// A line saying which device and backend ran a suite, and at what size (and, on a software
/// rasterizer, glibc's malloc tunables, which decide how much of its frame is page faults).
fn context_line(gpu: &GpuContext, options: &BenchOptions) -> String {
    let mut line = format!(
        "{}, {} × {} per eye, {} warm-up + {} measured frames per variant, A and B \
         interleaved; the renderer waits for the GPU before each clock is read. Ratios are \
         medians of per-pair ratios (B_i / A_i).",
        device_line(gpu),
        options.size,
        options.size,
        options.frames.warm_up,
        options.frames.measured
    );
    if gpu.draws_nothing() {
        line.push_str(
            " The noop backend draws nothing: its CPU times are the engine's and wgpu-core's \
             own, with no driver and no rasterizer sharing the cores; its GPU times are zero, \
             and its host memory holds the buffers a GPU would.",
        );
    } else if gpu.adapter.get_info().device_type == wgpu::DeviceType::Cpu {
        let tunables = std::env::var("GLIBC_TUNABLES").ok();
        let _ = write!(
            line,
            " GLIBC_TUNABLES: {} (`{}` roughly halves a software rasterizer's 10k-cube \
             frame, for the floor as for the engine: docs/benchmarks.md).",
            tunables.as_deref().unwrap_or("unset"),
            eyelet_render::SOFTWARE_MALLOC_TUNABLE,
        );
    }
    line
}
