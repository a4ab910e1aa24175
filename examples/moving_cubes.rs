//! `bench scale`'s 10k dynamic mode (cubes in a block, every transform moved every frame),
//! for a profiler. Wall times on a shared machine move by 2× within minutes; instruction
//! counts do not, so count them (`docs/benchmarks.md`, "Instructions per moved entity"):
//!
//! ```sh
//! cargo build --release --example moving_cubes
//! # the scene systems alone (no GPU): the instructions of 30 frames less those of 2,
//! # divided by 28 × N, are a moved entity's
//! valgrind --tool=callgrind target/release/examples/moving_cubes 10000 30
//! valgrind --tool=callgrind target/release/examples/moving_cubes 10000 2
//! # the whole frame on the GPU adapter, with each stage's median CPU time
//! target/release/examples/moving_cubes 10000 200 --render
//! ```

use eyelet::bench::ab::{SceneRun, Variant};
use eyelet::bench::scenes::{block_scene, move_all};
use eyelet::render::{GpuContext, RendererSettings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number =
        |i: usize, default: usize| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(default);
    let (n, frames) = (number(0, 10_000), number(1, 30));
    let scene = block_scene(n, |_| false);
    if !args.iter().any(|a| a == "--render") {
        let mut scene = scene;
        let start = std::time::Instant::now();
        for frame in 0..frames as u64 {
            move_all(&mut scene.world, frame);
            scene.update();
        }
        let ms = start.elapsed().as_secs_f64() * 1e3 / frames.max(1) as f64;
        println!("{n} moving cubes, {frames} frames: scene systems {ms:.3} ms a frame");
        return Ok(());
    }
    let gpu = GpuContext::headless()?;
    let run = SceneRun::new(&gpu, "dynamic", scene, RendererSettings::default(), 64)?;
    let mut run = run.with_step(move_all);
    let mut parts: Vec<[f64; 8]> = Vec::new();
    for frame in 0..frames {
        let s = run.frame()?.stats;
        let p = &s.cpu_parts;
        // The first frames upload everything: left out, as bench scale leaves them.
        if frame >= 5 {
            parts.push([
                s.cpu_ms,
                p.propagate_ms,
                p.bounds_ms,
                p.cull_ms,
                p.gather_ms,
                p.batch_ms,
                p.upload_ms,
                p.encode_ms,
            ]);
        }
    }
    let names = [
        "cpu",
        "propagate",
        "bounds",
        "cull",
        "gather",
        "batch",
        "upload",
        "encode",
    ];
    print!("{n} moving cubes, median ms over {} frames:", parts.len());
    for (i, name) in names.iter().enumerate() {
        let mut v: Vec<f64> = parts.iter().map(|r| r[i]).collect();
        v.sort_by(f64::total_cmp);
        print!(
            " {name} {:.4}",
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        );
    }
    println!();
    Ok(())
}
