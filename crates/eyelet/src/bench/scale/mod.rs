//! `eyelet bench scale`: N = 1k, 10k, 100k cubes (one mesh, one material, a block ahead of
//! the viewer), each N in three modes rendered interleaved: *static* (nothing changes),
//! *dynamic* (every transform changes every frame), *churn* (1% of the entities despawned
//! and as many spawned each frame), and occlusion culling's two: *behind a wall* (a wall
//! hides the block; the head moves 1 mm each frame, as a worn headset always does, so cull
//! tests every entity against the occluders every frame) and the same with occlusion culling
//! off; and two of a still block that a headset's wearer changes: *a lantern moving* (a
//! 3 m point light carried 1 cm a frame through the block's near face) and *looking around*
//! (the head turning 0.2 rad left and back, past the turn that recomputes the sort depths,
//! every frame). Per mode: the CPU time of each stage (the scene systems' laps and the renderer's
//! batch, upload and encode up to the submit, and the submit apart), GPU time,
//! draw calls, bytes uploaded; per N: the engine's host memory (the Rust heap through
//! [`CountingAlloc`](super::CountingAlloc), where the program installed it) and its GPU
//! buffer bytes, per entity. Beside the modes, interleaved with them, the bare-wgpu
//! [`Floor`] draws the same cubes: `engine ÷ floor` per N. The modes draw every frame
//! (`reuse_still_frames` off). After them the static mode and the floor run again, each
//! alone for frames in a row, as an app runs one still scene; then the static mode as the
//! engine's defaults run it, a still frame's image left in its targets, in a row and
//! interleaved with the dynamic mode (the 100k static mark reads the slower of these two).
//! A log-log fit over N gives each cost's growth exponent. Before the first frame and after the last, the memory's
//! speed ([`MemorySpeed`]), which the absolute CPU times follow on a shared machine.

mod idle;
mod marks;
mod report;

pub use report::plot;

use std::time::Instant;

use bevy_ecs::prelude::*;
use eyelet_render::{EyeTextures, FrameStats, GpuContext, RendererSettings};

use super::ab::{self, Frames, Measured, Sample, SceneRun, Variant};
use super::floor::{Floor, Order};
use super::report::SuiteReport;
use super::{BenchError, BenchOptions, MemorySpeed, live_bytes, scenes};

pub(super) type R<T> = std::result::Result<T, BenchError>;

pub(super) const MODES: [&str; 7] = [
    "static",
    "dynamic",
    "churn",
    "behind a wall",
    "behind a wall, no occlusion culling",
    "a lantern moving",
    "looking around",
];

/// The modes the bare-wgpu floor draws the same cubes as (the wall modes add a wall, the
/// lantern a light; the floor's view does not turn).
pub(super) const FLOOR_MODES: usize = 3;

/// One N: the three modes measured, and the memory the first mode's scene took.
pub(super) struct Size {
    n: usize,
    m: Vec<Measured>,
    /// CPU time of each mode's first frame (everything uploaded), milliseconds.
    first_cpu_ms: Vec<f64>,
    /// CPU time of each mode's second frame, milliseconds: the first with everything
    /// uploaded before it. (Where the head moves, the wall modes, cull places the still
    /// entities in its grid in the first frame, and tests its cells member by member, with
    /// no decision kept yet, in the second: at 100k, cull 7.6 ms, then 2.5 ms, then 0.43.)
    second_cpu_ms: Vec<f64>,
    /// Host bytes the scene (World, gather) and the renderer's first frame took.
    host_bytes: Option<(i64, i64)>,
    /// GPU buffer bytes of the static mode's renderer.
    gpu_buffers: u64,
    /// The floor drawing the same cubes, interleaved with the modes.
    floor: Measured,
    /// Where the engine writes fragment depth (GL): the floor with the rasterized depth
    /// instead, what the backend's depth costs a bare program that accepts its precision.
    floor_rasterized: Option<Measured>,
    /// The static mode and the floor again, each alone for frames in a row, as an app with
    /// one still scene runs them: in the interleaved rounds six other scenes of `n`
    /// entities ran between two of its frames, and their memory traffic, which grows with
    /// `n`, emptied the caches its frame then refills ([`in_a_row`]).
    in_a_row: [Measured; 2],
    /// The static mode as the engine's default settings run it, a still frame's image left
    /// in its targets (`reuse_still_frames`): frames in a row, then interleaved with the
    /// dynamic mode (whose frames empty the caches between two of its own).
    reused: [Measured; 2],
}

/// Frames of `v` one after another: what a scene that stands still costs where nothing
/// else runs between its frames.
fn in_a_row(
    v: &mut dyn Variant,
    n: usize,
    o: &BenchOptions,
    bar: &indicatif::ProgressBar,
) -> R<Measured> {
    Ok(ab::interleave(&mut [v], frames_for(n, o), bar)?.remove(0))
}

/// The bare-wgpu floor ([`Floor`]) drawing a scene's gathered cubes.
struct FloorRun {
    name: &'static str,
    gpu: GpuContext,
    scene: eyelet_testkit::scenes::TestScene,
    eyes: EyeTextures,
    floor: Floor,
}

impl Variant for FloorRun {
    fn name(&self) -> &str {
        self.name
    }

    /// One stereo frame of the floor (it waits for the GPU): its CPU time is what it took
    /// up to the submit, its GPU time the span its timestamps give (its wall time without
    /// them).
    fn frame(&mut self) -> R<Sample> {
        let start = Instant::now();
        let f = self
            .floor
            .render(&self.gpu, self.scene.frame(), self.eyes.targets());
        let wall_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(Sample {
            wall_ms,
            stats: FrameStats {
                gpu_ms: Some(f.gpu_ms.unwrap_or(wall_ms)),
                gpu_timer: if f.gpu_ms.is_some() {
                    "timestamp"
                } else {
                    "wall"
                },
                cpu_ms: f.cpu_ms,
                ..FrameStats::default()
            },
        })
    }
}

/// Moves the head 1 mm sideways and back, alternating: the view changes every frame, as a
/// worn headset's does, and nothing else.
fn sway_head(world: &mut World, frame: u64) {
    let dx = if frame.is_multiple_of(2) {
        0.001
    } else {
        -0.001
    };
    let mut view = world.resource_mut::<eyelet_scene::StereoView>();
    for eye in &mut view.eyes {
        eye.position.x += dx;
    }
}

fn frames_for(n: usize, o: &BenchOptions) -> Frames {
    if n >= 50_000 {
        Frames {
            warm_up: o.frames.warm_up.min(3),
            measured: o.frames.measured.min(10),
        }
    } else {
        o.frames
    }
}

fn measure(gpu: &GpuContext, o: &BenchOptions, n: usize, bar: &indicatif::ProgressBar) -> R<Size> {
    let mut runs = Vec::new();
    let mut first_cpu_ms = Vec::new();
    let mut second_cpu_ms = Vec::new();
    let mut host_bytes = None;
    let mut gpu_buffers = 0;
    for (i, mode) in MODES.into_iter().enumerate() {
        let before = live_bytes();
        let scene = match mode {
            "behind a wall" => scenes::walled_block_scene(n, true),
            "behind a wall, no occlusion culling" => scenes::walled_block_scene(n, false),
            "a lantern moving" => scenes::lantern_block_scene(n),
            _ => scenes::block_scene(n, |_| false),
        };
        let after_scene = live_bytes();
        let run = SceneRun::new(gpu, mode, scene, RendererSettings::default(), o.size)?;
        let mut run = match mode {
            "dynamic" => run.with_step(scenes::move_all),
            "churn" => run.with_step(scenes::churn),
            "a lantern moving" => run.with_step(scenes::move_lights),
            "looking around" => run.with_step(scenes::turn_head),
            "static" => run,
            _ => run.with_step(sway_head),
        };
        let first = run.frame()?;
        first_cpu_ms.push(first.stats.cpu_ms);
        if i == 0 {
            if let (Some(b), Some(s), Some(r)) = (before, after_scene, live_bytes()) {
                host_bytes = Some((s - b, r - s));
            }
            gpu_buffers = run.renderer().gpu_bytes().buffers;
        }
        second_cpu_ms.push(run.frame()?.stats.cpu_ms);
        runs.push(run);
    }
    bar.set_message(format!("{n} entities"));
    let multiview = runs[0].renderer().uses_multiview();
    let mut floor = floor_run(gpu, o, n, multiview, "floor")?;
    // The same floor with the backend's rasterized depth, where the engine cannot use it.
    let mut rasterized = match gpu.caps.depth_precision_lost {
        Some(_) => {
            let mut ctx = gpu.clone();
            ctx.caps.depth_precision_lost = None;
            Some(floor_run(&ctx, o, n, multiview, "floor, rasterized depth")?)
        }
        None => None,
    };
    let mut vs: Vec<&mut dyn Variant> = runs.iter_mut().map(|r| r as &mut dyn Variant).collect();
    vs.push(&mut floor);
    if let Some(r) = &mut rasterized {
        vs.push(r);
    }
    let mut m = ab::interleave(&mut vs, frames_for(n, o), bar)?;
    let floor_rasterized = rasterized.is_some().then(|| m.pop()).flatten();
    let row = [
        in_a_row(&mut runs[0], n, o, bar)?,
        in_a_row(&mut floor, n, o, bar)?,
    ];
    runs[0].reuse_still_frames();
    let reused_row = in_a_row(&mut runs[0], n, o, bar)?;
    let (still, others) = runs.split_at_mut(1);
    let mut pair: [&mut dyn Variant; 2] = [&mut still[0], &mut others[0]];
    let reused = [
        reused_row,
        ab::interleave(&mut pair, frames_for(n, o), bar)?.remove(0),
    ];
    let floor = m.pop().expect("the floor was measured");
    Ok(Size {
        n,
        m,
        first_cpu_ms,
        second_cpu_ms,
        host_bytes,
        gpu_buffers,
        floor,
        floor_rasterized,
        in_a_row: row,
        reused,
    })
}

/// The bare-wgpu floor drawing `n` cubes as the block scene lays them out.
fn floor_run(
    gpu: &GpuContext,
    o: &BenchOptions,
    n: usize,
    multiview: bool,
    name: &'static str,
) -> R<FloorRun> {
    let scene = scenes::block_scene(n, |_| false);
    let eyes = EyeTextures::new(gpu, o.size, o.size, wgpu::TextureFormat::Rgba8UnormSrgb)?;
    let floor = Floor::new(
        gpu,
        scene.frame(),
        &scene.assets(),
        eyes.targets(),
        multiview,
        Order::NearToFar,
    );
    Ok(FloorRun {
        name,
        gpu: gpu.clone(),
        scene,
        eyes,
        floor,
    })
}

/// Runs the suite.
pub fn run(gpu: &GpuContext, o: &BenchOptions) -> R<SuiteReport> {
    let total: u64 = o
        .counts
        .iter()
        .map(|&n| {
            let f = frames_for(n, o);
            let floors = if gpu.caps.depth_precision_lost.is_some() {
                2
            } else {
                1
            };
            // The modes and floors interleaved, then the static mode and the floor in a row,
            // then the static mode reusing its still frames, in a row and beside the dynamic.
            ((MODES.len() + floors + 2 + 3) * (f.warm_up + f.measured)) as u64
        })
        .sum();
    // Before the progress bar: the memory's speed decides the absolute CPU times.
    let memory_before = MemorySpeed::measure();
    let bar = o.bar(total, "bench scale");
    let mut sizes = Vec::new();
    for &n in &o.counts {
        sizes.push(measure(gpu, o, n, &bar)?);
    }
    // The dynamic mode's scene systems again, without rendering, after pauses: at 10k (or
    // the largest size under it), after no pause, a headset's frame and one software-GPU
    // frame of the dynamic mode.
    let pauses = sizes
        .iter()
        .filter(|s| s.n <= 10_000)
        .max_by_key(|s| s.n)
        .map(|s| {
            bar.set_message(format!("{} entities after pauses", s.n));
            let pauses = [0.0, idle::HEADSET_FRAME_MS, s.m[1].wall_ms()];
            (s.n, idle::measure(s.n, &pauses, frames_for(s.n, o)))
        });
    bar.finish_and_clear();
    let memory = [memory_before, MemorySpeed::measure()];
    Ok(report::report(gpu, o, &sizes, pauses.as_ref(), memory))
}

/// The exponent `k` of the least-squares fit `y = c·Nᵏ` over the positive points (NaN for
/// fewer than two).
#[must_use]
pub fn growth(points: &[(f64, f64)]) -> f64 {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if p.len() < 2 {
        return f64::NAN;
    }
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let sxy: f64 = p.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = p.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::growth;

    #[test]
    fn growth_is_the_log_log_slope() {
        let lin: Vec<(f64, f64)> = [1e3, 1e4, 1e5].iter().map(|&n| (n, 3.0 * n)).collect();
        assert!((growth(&lin) - 1.0).abs() < 1e-9);
        let flat = [(1e3, 2.0), (1e5, 2.0)];
        assert!(growth(&flat).abs() < 1e-9);
        assert!(growth(&[(1e3, 1.0)]).is_nan());
    }
}
