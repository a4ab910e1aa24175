//! `eyelet bench <suite> --out DIR [--quick]`: the command line of the suites, and
//! `eyelet bench all`, which runs each of them on each backend.

use std::path::PathBuf;

use eyelet_render::GpuContext;

use super::{BenchError, BenchOptions, Suite};

/// The suite to run (`eyelet bench skip`, `eyelet bench scale`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SuiteArg {
    /// Each feature with and without it on the same scene.
    Skip,
    /// 1k, 10k and 100k entities: static, dynamic, churning.
    Scale,
    /// GPU time against error over a grid of settings; the presets fast/balanced/exact.
    Tradeoff,
    /// Every suite on each of `--backends`, each in its own process, into one folder with
    /// `summary.md` and `marks.csv`: what regenerates the README's figures.
    All,
}

/// `eyelet bench`'s arguments.
#[derive(Clone, Debug, clap::Args)]
pub struct BenchArgs {
    /// Which suite.
    #[arg(value_enum)]
    pub suite: SuiteArg,
    /// Where to write `<suite>.csv`, `<suite>.md` and `<suite>.png`.
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
    /// A smoke run under a minute (64 × 64 per eye, few frames, up to 10k entities): what
    /// CI runs; its figures are too few to quote.
    #[arg(long)]
    pub quick: bool,
    /// Pixels per eye side (default 256, or 64 with --quick).
    #[arg(long)]
    pub size: Option<u32>,
    /// Measured frames per variant (default 40, or 6 with --quick; the scale suite takes
    /// at most 10 at 100k entities).
    #[arg(long)]
    pub frames: Option<usize>,
    /// The backends to run on, as `WGPU_BACKEND` names them. With `all`: every suite on
    /// each, in order (default vulkan,gl,noop; noop, which draws nothing, runs the scale
    /// suite alone); with one suite: the one backend it runs on (default `WGPU_BACKEND`'s,
    /// else Vulkan, else GL).
    #[arg(long, value_delimiter = ',')]
    pub backends: Option<Vec<String>>,
}

/// Runs the suite `args` names on the headless GPU of `--backends` (or the default one),
/// prints its Markdown and says where the files went (`all`: every suite on each backend, each in a process of its own).
pub fn command(args: &BenchArgs) -> Result<(), BenchError> {
    let suite = match args.suite {
        SuiteArg::Skip => Suite::Skip,
        SuiteArg::Scale => Suite::Scale,
        SuiteArg::Tradeoff => Suite::Tradeoff,
        SuiteArg::All => return super::all::run(args),
    };
    let gpu = match &args.backends {
        None => GpuContext::headless()?,
        Some(names) => match super::all::backends(names)?.as_slice() {
            [one] => GpuContext::headless_on(*one)?,
            _ => {
                return Err(BenchError::OneBackend {
                    suite: suite.name(),
                    backends: names.join(","),
                });
            }
        },
    };
    let mut options = if args.quick {
        BenchOptions::quick()
    } else {
        BenchOptions::full()
    };
    if let Some(size) = args.size {
        options.size = size;
    }
    if let Some(frames) = args.frames {
        options.frames.measured = frames.max(1);
    }
    let report = super::run(&gpu, suite, &options, &args.out)?;
    println!("{}", report.markdown());
    println!(
        "wrote {}/{}.csv, .md and .png",
        args.out.display(),
        suite.name()
    );
    Ok(())
}
