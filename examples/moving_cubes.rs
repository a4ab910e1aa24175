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
//! # any of these as the engine's defaults run them: a still frame's image left in its
//! # targets (`RendererSettings::reuse_still_frames`; otherwise every frame is drawn)
//! target/release/examples/moving_cubes 100000 200 --render --still --reuse
//! # 1% of the cubes despawned and spawned again each frame (bench scale's churn)
//! target/release/examples/moving_cubes 100000 60 --render --churn
//! # still cubes and a lantern (a 3 m point light) moving among them
//! target/release/examples/moving_cubes 10000 60 --render --light
//! # every cube moving and the lantern moving among them (the items a changed light
//! # reaches and those that moved: each is visited once)
//! target/release/examples/moving_cubes 10000 60 --render --light --moving
//! # still cubes and a head turning 0.2 rad each frame (every sort depth recomputed)
//! target/release/examples/moving_cubes 10000 60 --render --turn
//! # any of these with a second renderer that records every draw instead of replaying
//! # the draws that repeat (`RendererSettings::replay_draws`), interleaved, and the ratio
//! target/release/examples/moving_cubes 100000 60 --render --still --versus-recorded
//! # or with a second renderer that gives each mesh buffers of its own
//! # (`RendererSettings::share_mesh_buffers`), and the CPU and GPU ratios
//! target/release/examples/moving_cubes 10000 30 --render --still --size 256 --versus-own-buffers
//! # any of these with 64 MB written between frames, so each frame starts with cold
//! # caches, as after a software rasterizer's frame or bench's interleaved variants (on
//! # noop it gives bench scale's interleaved figures)
//! WGPU_BACKEND=noop target/release/examples/moving_cubes 10000 300 --render --flush 64
//! ```
//!
//! `--size S` sets the eye targets' size (64 px by default). `--memory` times the memory
//! before the first frame and after the last (`bench::MemorySpeed`, about half a second
//! each, as `bench scale` brackets its run): the absolute CPU times follow it on a shared
//! machine, so an A/B of two builds is read beside it.
//!
//! The memory a moved entity costs, stage by stage: lines missed in a 1 MiB cache (one
//! core's L2 here), from a cache simulation; 80 frames less 40, over 40 frames, are a
//! frame's (`docs/benchmarks.md`, session 26):
//!
//! ```sh
//! WGPU_BACKEND=noop valgrind --tool=cachegrind --cache-sim=yes --LL=1048576,16,64 \
//!     --cachegrind-out-file=cg40.out target/release/examples/moving_cubes 10000 40 --render
//! # the same with 80 frames into cg80.out, then for each:
//! cg_annotate --show=DLmr,DLmw --sort=DLmr cg40.out
//! ```

use bevy_ecs::world::World;
use eyelet::bench::MemorySpeed;
use eyelet::bench::ab::{
    CPU_PARTS, Frames, Measured, Sample, SceneRun, cpu_ratio, gpu_ratio, interleave,
};
use eyelet::bench::floor::{Floor, Order};
use eyelet::bench::scenes::{
    block_scene, churn, lantern_block_scene, move_all, move_lights, turn_head,
};
use eyelet::render::{EyeTextures, FrameStats, GpuContext, RendererSettings};
use indicatif::ProgressBar;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number =
        |i: usize, default: usize| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(default);
    let (n, frames) = (number(0, 10_000), number(1, 30));
    let flag = |name: &str| args.iter().any(|a| a == name);
    let option = |name: &str, default: usize| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1)?.parse().ok())
            .unwrap_or(default)
    };
    let size = option("--size", 64) as u32;
    let _memory = flag("--memory").then(MemoryProbe::start);
    let flush_words = option("--flush", 0) * (1 << 20) / 8;
    let scene = if flag("--light") {
        lantern_block_scene(n)
    } else {
        block_scene(n, |_| false)
    };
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
    let counts = Frames {
        warm_up: 5.min(frames),
        measured: frames.saturating_sub(5),
    };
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
        let samples = (0..frames)
            .map(|_| {
                let start = std::time::Instant::now();
                let f = floor.render(&gpu, frame, eyes.targets());
                let wall_ms = start.elapsed().as_secs_f64() * 1e3;
                let stats = FrameStats {
                    cpu_ms: f.cpu_ms,
                    gpu_ms: f.gpu_ms,
                    ..FrameStats::default()
                };
                Sample { wall_ms, stats }
            })
            .skip(counts.warm_up)
            .collect();
        let m = Measured {
            name: format!("{n} cubes, the floor"),
            samples,
        };
        println!("{}, median ms: {}", m.name, times(&m));
        return Ok(());
    }
    // A second renderer, the default with one setting off, for a ratio: (its settings,
    // what it does, what the default does).
    let versus = if flag("--versus-recorded") {
        Some((
            RendererSettings {
                replay_draws: false,
                ..RendererSettings::default()
            },
            "every draw recorded",
            "replayed",
        ))
    } else if flag("--versus-own-buffers") {
        Some((
            RendererSettings {
                share_mesh_buffers: false,
                ..RendererSettings::default()
            },
            "each mesh's buffers of its own",
            "shared mesh buffers",
        ))
    } else {
        None
    };
    // The same scene again for the second renderer.
    let twin = versus.is_some().then(|| {
        if flag("--light") {
            lantern_block_scene(n)
        } else {
            block_scene(n, |_| false)
        }
    });
    let run = SceneRun::new(&gpu, "dynamic", scene, RendererSettings::default(), size)?;
    let run = if flag("--reuse") {
        run.reusing_still_frames()
    } else {
        run
    };
    let step = |run: SceneRun| {
        let mode: fn(&mut World, u64) = if flag("--still") {
            |_, _| {}
        } else if flag("--churn") {
            churn
        } else if flag("--turn") {
            turn_head
        } else if flag("--light") && flag("--moving") {
            |world, frame| {
                move_all(world, frame);
                move_lights(world, frame);
            }
        } else if flag("--light") {
            move_lights
        } else {
            move_all
        };
        // Written before each frame's systems (outside their clocks) to evict the caches.
        let mut flush = vec![0u64; flush_words];
        run.with_step(move |world, frame| {
            for (i, x) in flush.iter_mut().enumerate().step_by(8) {
                *x = x.wrapping_add(i as u64 ^ frame);
            }
            std::hint::black_box(&flush);
            mode(world, frame);
        })
    };
    if let (Some(twin), Some((settings, other, default))) = (twin, versus) {
        let mut b = step(run);
        let mut a = step(SceneRun::new(&gpu, "versus", twin, settings, size)?);
        let m = interleave(&mut [&mut a, &mut b], counts, &ProgressBar::hidden())?;
        println!(
            "{n} cubes, median CPU ms over {} frames: {other} {:.4} (encode {:.4}), {default} \
             {:.4} (encode {:.4}; {} of {} draws replayed, buffer binds {} against {}); \
             {default} ÷ {other}: CPU {:.3}, GPU {:.3}",
            m[0].samples.len(),
            m[0].cpu_ms(),
            m[0].cpu_parts()[6],
            m[1].cpu_ms(),
            m[1].cpu_parts()[6],
            m[1].last().replayed_draws,
            m[1].last().draw_calls,
            m[1].last().buffer_binds,
            m[0].last().buffer_binds,
            cpu_ratio(&m[0], &m[1]),
            gpu_ratio(&m[0], &m[1])
        );
        return Ok(());
    }
    let what = if flag("--still") {
        "still"
    } else if flag("--churn") {
        "churning"
    } else if flag("--turn") {
        "still, the head turning over the"
    } else if flag("--light") && flag("--moving") {
        "a lantern moving among the moving"
    } else if flag("--light") {
        "still, a lantern moving among the"
    } else {
        "moving"
    };
    let mut run = step(run);
    let m = interleave(&mut [&mut run], counts, &ProgressBar::hidden())?.remove(0);
    let mut line = times(&m);
    for (name, ms) in CPU_PARTS.iter().zip(m.cpu_parts()) {
        line += &format!(" {name} {ms:.4}");
    }
    let reused = m.reused_frames();
    println!(
        "{n} {what} cubes, median ms over {} frames ({reused} reused): {line}",
        m.samples.len()
    );
    Ok(())
}

/// The memory's speed when the run started; printed with the speed at its end when dropped
/// (whichever way `main` returns).
struct MemoryProbe(MemorySpeed);

impl MemoryProbe {
    fn start() -> Self {
        Self(MemorySpeed::measure())
    }
}

impl Drop for MemoryProbe {
    fn drop(&mut self) {
        let end = MemorySpeed::measure();
        println!(
            "memory: {} at the start, {} at the end",
            self.0.describe(),
            end.describe()
        );
    }
}

/// The medians every run prints: wall, GPU and CPU time.
fn times(m: &Measured) -> String {
    format!(
        "wall {:.4} gpu {:.4} cpu {:.4}",
        m.wall_ms(),
        m.gpu_ms(),
        m.cpu_ms()
    )
}
