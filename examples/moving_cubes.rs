//! `bench scale`'s block of cubes for a profiler: its dynamic mode (every transform moved
//! every frame), its static mode, and the bare-wgpu floor drawing the same cubes. Wall
//! times on a shared machine move by 2× within minutes; instruction counts do not, so count
//! them (`docs/benchmarks.md`, "Instructions per moved entity"):
//!
//! ```sh
//! cargo build --release --example moving_cubes
//! # the scene systems alone (no GPU): the instructions of 30 frames less those of 2,
//! # divided by 28 × N, are a moved entity's
//! valgrind --tool=callgrind target/release/examples/moving_cubes 10000 30
//! valgrind --tool=callgrind target/release/examples/moving_cubes 10000 2
//! # whole frames on the GPU adapter, with each stage's median CPU time
//! target/release/examples/moving_cubes 10000 200 --render
//! # a still frame (nothing moves), and the floor's frame of the same cubes
//! target/release/examples/moving_cubes 100000 200 --render --still
//! target/release/examples/moving_cubes 100000 200 --floor
//! ```
//!
//! `--size S` sets the eye targets' size (64 px by default).

use eyelet::bench::ab::{SceneRun, Variant};
use eyelet::bench::floor::{Floor, Order};
use eyelet::bench::scenes::{block_scene, move_all};
use eyelet::render::{EyeTextures, GpuContext, RendererSettings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number =
        |i: usize, default: usize| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(default);
    let (n, frames) = (number(0, 10_000), number(1, 30));
    let flag = |name: &str| args.iter().any(|a| a == name);
    let size = args
        .iter()
        .position(|a| a == "--size")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(64);
    let scene = block_scene(n, |_| false);
    if !flag("--render") && !flag("--floor") {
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
    // The first frames upload everything: left out, as bench scale leaves them.
    let warm_up = 5;
    if flag("--floor") {
        let eyes = EyeTextures::new(&gpu, size, size, wgpu::TextureFormat::Rgba8UnormSrgb)?;
        let (frame, assets) = (scene.frame(), scene.assets());
        // One multiview pass or two passes, as the engine's renderer draws them.
        let multiview = gpu.caps.multiview;
        let floor = Floor::new(
            &gpu,
            frame,
            &assets,
            eyes.targets(),
            multiview,
            Order::NearToFar,
        );
        let mut rows = Vec::new();
        for i in 0..frames {
            let start = std::time::Instant::now();
            let f = floor.render(&gpu, frame, eyes.targets());
            let wall = start.elapsed().as_secs_f64() * 1e3;
            if i >= warm_up {
                rows.push([wall, f.cpu_ms, f.gpu_ms.unwrap_or(f64::NAN)]);
            }
        }
        print_medians(
            &format!("{n} cubes, the floor"),
            &["wall", "cpu", "gpu"],
            &rows,
        );
        return Ok(());
    }
    let run = SceneRun::new(&gpu, "dynamic", scene, RendererSettings::default(), size)?;
    let (mut run, what) = if flag("--still") {
        (run, "still")
    } else {
        (run.with_step(move_all), "moving")
    };
    let mut rows = Vec::new();
    for i in 0..frames {
        let sample = run.frame()?;
        let (s, p) = (&sample.stats, &sample.stats.cpu_parts);
        if i >= warm_up {
            rows.push([
                sample.wall_ms,
                s.gpu_ms.unwrap_or(f64::NAN),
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
        "wall",
        "gpu",
        "cpu",
        "propagate",
        "bounds",
        "cull",
        "gather",
        "batch",
        "upload",
        "encode",
    ];
    print_medians(&format!("{n} {what} cubes"), &names, &rows);
    Ok(())
}

/// Prints each column's median, milliseconds.
fn print_medians<const N: usize>(what: &str, names: &[&str; N], rows: &[[f64; N]]) {
    print!("{what}, median ms over {} frames:", rows.len());
    for (i, name) in names.iter().enumerate() {
        let mut v: Vec<f64> = rows.iter().map(|r| r[i]).collect();
        v.sort_by(f64::total_cmp);
        let median = v.get(v.len() / 2).copied().unwrap_or(f64::NAN);
        print!(" {name} {median:.4}");
    }
    println!();
}
