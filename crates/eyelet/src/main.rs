//! The `eyelet` command: `eyelet accuracy --out DIR` checks this machine's GPU driver
//! against the reference renderer; `eyelet demo` runs a small scene on a headset, in a
//! window or headless; `eyelet view PATH` shows a glTF file; `eyelet bench skip|scale|tradeoff|all
//! --out DIR` measures the engine.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "eyelet", about = "eyelet, a small, fast and exact VR engine")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render the test scenes on the GPU and with the f64 reference, print the error table
    /// and write DIR/accuracy.md with the image pairs and difference images.
    Accuracy {
        /// Where to write accuracy.md and the images.
        #[arg(long, default_value = "out/accuracy")]
        out: PathBuf,
        /// Pixels per eye side.
        #[arg(long, default_value_t = 256)]
        size: u32,
        /// Exit with status 1 when the lowest PSNR is below this many dB (the test suite
        /// asks 50).
        #[arg(long)]
        min_psnr: Option<f64>,
    },
    /// Measure the engine on this machine: `skip` (each feature with and without it),
    /// `scale` (1k to 100k entities) or `tradeoff` (GPU time against error) writes
    /// DIR/<suite>.csv, .md and .png; `all` runs each of them on each backend into DIR with
    /// summary.md and marks.csv.
    Bench {
        #[command(flatten)]
        args: eyelet::bench::BenchArgs,
    },
    /// Run a small lit scene with the runner's modes (`--mode auto|xr|desktop|headless`): a
    /// check that this machine's headset or window works.
    Demo {
        #[command(flatten)]
        run: eyelet::RunArgs,
    },
    /// Load a glTF 2.0 file (.gltf or .glb), frame it, light it when it has no lights,
    /// print what it holds and run it with the runner's modes (headless: eye images and
    /// stats.json in --out).
    View {
        /// The .gltf or .glb file.
        path: PathBuf,
        /// Which of the file's scenes (default: the file's `scene`, else 0).
        #[arg(long)]
        scene: Option<usize>,
        #[command(flatten)]
        run: eyelet::RunArgs,
    },
}

// The engine's host memory per entity (`eyelet bench scale`) is counted on the Rust heap.
#[global_allocator]
static ALLOC: eyelet::bench::CountingAlloc = eyelet::bench::CountingAlloc;

/// Errors end the program with status 1 and one line (the error and its causes), without a
/// backtrace: the line says what to fix.
fn main() -> std::process::ExitCode {
    // The OpenXR loader prints its own errors on stderr (four lines when no runtime is
    // installed) unless told otherwise; eyelet's one line says what is missing. A user who
    // wants the loader's diagnostics sets XR_LOADER_DEBUG themselves.
    if std::env::var_os("XR_LOADER_DEBUG").is_none() {
        // SAFETY: the first statement of `main`, before any thread exists, so nothing reads
        // the environment while it changes.
        unsafe { std::env::set_var("XR_LOADER_DEBUG", "none") };
    }
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> anyhow::Result<()> {
    eyelet::install_log();
    match Cli::parse().command {
        Command::Demo { run } => {
            let report = eyelet::demo::app()?.run(&run)?;
            println!("rendered {} frames", report.rendered);
        }
        Command::Bench { args } => eyelet::bench::command(&args)?,
        Command::Accuracy {
            out,
            size,
            min_psnr,
        } => {
            let gpu = eyelet::render::GpuContext::headless()?;
            let report = eyelet::accuracy::run(&gpu, size, &out)
                .with_context(|| format!("accuracy check into {}", out.display()))?;
            println!("{}", report.table());
            let psnr = report.min_psnr();
            if let Some(want) = min_psnr
                && (psnr.is_nan() || psnr < want)
            {
                eprintln!(
                    "accuracy check failed: min PSNR {psnr:.2} dB is below the {want} dB asked"
                );
                std::process::exit(1);
            }
        }
        Command::View { path, scene, run } => {
            eyelet::view::run(&path, scene, &run)
                .with_context(|| format!("eyelet view {}", path.display()))?;
        }
    }
    Ok(())
}
