//! The A/B runner: variants of one scene rendered interleaved (A B A B …), each frame's
//! clock read after the GPU finished it (the renderer waits for the GPU), warm-up frames
//! first, medians over the measured frames. Ratios are taken pair by pair (`B_i / A_i`)
//! and their median reported, so a machine that slows down between pairs (another
//! process compiling) moves both sides of each pair alike.

use std::time::Instant;

use bevy_ecs::world::World;
use eyelet_render::{EyeTextures, FrameStats, GpuContext, Renderer, RendererSettings, StereoMode};
use eyelet_scene::SceneTimings;
use eyelet_testkit::scenes::TestScene;
use indicatif::ProgressBar;

use super::BenchError;

/// How many frames each variant renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frames {
    /// Frames rendered before measuring (pipelines built, uploads done, caches warm).
    pub warm_up: usize,
    /// Frames measured.
    pub measured: usize,
}

/// One measured frame.
#[derive(Clone, Debug)]
pub struct Sample {
    /// Wall time of the frame, milliseconds: the scene systems, the render and the wait
    /// for the GPU to finish it.
    pub wall_ms: f64,
    /// The frame's statistics, with the scene systems' share in `cpu_ms` and `cpu_parts`.
    pub stats: FrameStats,
}

/// Something the runner can render a frame of.
pub trait Variant {
    /// A short name for tables.
    fn name(&self) -> &str;
    /// Renders one whole frame and waits for the GPU to finish it.
    fn frame(&mut self) -> Result<Sample, BenchError>;
}

/// The frames one variant rendered while measured.
#[derive(Clone, Debug)]
pub struct Measured {
    /// The variant's name.
    pub name: String,
    /// Its measured frames, in order.
    pub samples: Vec<Sample>,
}

impl Measured {
    /// Median wall time per frame, milliseconds.
    #[must_use]
    pub fn wall_ms(&self) -> f64 {
        median(self.samples.iter().map(|s| s.wall_ms))
    }

    /// Median CPU time per frame (scene systems to submit), milliseconds.
    #[must_use]
    pub fn cpu_ms(&self) -> f64 {
        median(self.samples.iter().map(|s| s.stats.cpu_ms))
    }

    /// Median GPU time per frame, milliseconds (NaN where the renderer knew none).
    #[must_use]
    pub fn gpu_ms(&self) -> f64 {
        median(
            self.samples
                .iter()
                .map(|s| s.stats.gpu_ms.unwrap_or(f64::NAN)),
        )
    }

    /// The measured frames that drew nothing, their image left in the targets
    /// ([`FrameStats::reused`]).
    #[must_use]
    pub fn reused_frames(&self) -> usize {
        self.samples.iter().filter(|s| s.stats.reused).count()
    }

    /// Median of one field of the statistics.
    #[must_use]
    pub fn median_of(&self, f: impl Fn(&FrameStats) -> f64) -> f64 {
        median(self.samples.iter().map(|s| f(&s.stats)))
    }

    /// Medians of the frame's CPU parts, named as [`CPU_PARTS`] names them: the scene
    /// systems, then the renderer's batch, upload and encode (`CommandEncoder::finish`
    /// included; `render_ms` holds them with the rest of `Renderer::render` up to the
    /// submit), and the submit after them (outside `cpu_ms`: on GL it holds the driver's
    /// rendering).
    #[must_use]
    pub fn cpu_parts(&self) -> [f64; 8] {
        [
            self.median_of(|s| s.cpu_parts.propagate_ms),
            self.median_of(|s| s.cpu_parts.bounds_ms),
            self.median_of(|s| s.cpu_parts.cull_ms),
            self.median_of(|s| s.cpu_parts.gather_ms),
            self.median_of(|s| s.cpu_parts.batch_ms),
            self.median_of(|s| s.cpu_parts.upload_ms),
            self.median_of(|s| s.cpu_parts.encode_ms),
            self.median_of(|s| s.cpu_parts.submit_ms),
        ]
    }

    /// The last measured frame's statistics (counts are the same every frame of a variant,
    /// or change only as its scene does).
    #[must_use]
    pub fn last(&self) -> &FrameStats {
        &self
            .samples
            .last()
            .expect("at least one frame measured")
            .stats
    }
}

/// The median of pair ratios `b_i / a_i` of wall times: how much longer B's frame took.
#[must_use]
pub fn ratio(a: &Measured, b: &Measured) -> f64 {
    median(
        a.samples
            .iter()
            .zip(&b.samples)
            .map(|(a, b)| b.wall_ms / a.wall_ms),
    )
}

/// The median of pair ratios `b_i / a_i` of CPU times (up to the submit): how much longer
/// B's frame took to prepare and record.
#[must_use]
pub fn cpu_ratio(a: &Measured, b: &Measured) -> f64 {
    median(
        a.samples
            .iter()
            .zip(&b.samples)
            .map(|(a, b)| b.stats.cpu_ms / a.stats.cpu_ms),
    )
}

/// The names of [`Measured::cpu_parts`], in its order.
pub const CPU_PARTS: [&str; 8] = [
    "propagate",
    "bounds",
    "cull",
    "gather",
    "batch",
    "upload",
    "encode",
    "submit",
];

/// The least part of its variant's usual span (the 90th percentile, over the variant's
/// frames, of the share of each frame's wall time its timestamps span) a frame's timestamps
/// must span for [`gpu_ratio`] to count it. On llvmpipe (GL) the timestamps around the
/// passes span over 90 % of about half the frames and 35–45 % of the others, whose GPU work
/// they do not bracket (`docs/benchmarks.md`, "GL's timestamps"); on lavapipe every frame's
/// span is within a few per cent of the others. (A fixed share would drop every frame of a
/// small scene, where CPU work and waits fill most of the wall time.)
pub const MIN_GPU_SPAN: f64 = 0.8;

/// The median of pair ratios `b_i / a_i` of GPU times, over the pairs where both frames'
/// timestamps span at least [`MIN_GPU_SPAN`] of what their variant's usually span (NaN
/// where no pair does): how much longer B's GPU work took, when both measure it alike.
/// Pairing the other frames too gave 1.16 where the medians of the two sides' GPU times were
/// 3.41 ms and 4.10 ms.
#[must_use]
pub fn gpu_ratio(a: &Measured, b: &Measured) -> f64 {
    median(spanned_pairs(a, b).map(|(a, b)| b / a))
}

/// The medians of A's and of B's GPU times over the pairs [`gpu_ratio`] counts (NaN for
/// none), milliseconds: the times that ratio is made of.
#[must_use]
pub fn gpu_pair_medians(a: &Measured, b: &Measured) -> (f64, f64) {
    (
        median(spanned_pairs(a, b).map(|(a, _)| a)),
        median(spanned_pairs(a, b).map(|(_, b)| b)),
    )
}

/// How many pairs [`gpu_ratio`] counts.
#[must_use]
pub fn gpu_pairs(a: &Measured, b: &Measured) -> usize {
    spanned_pairs(a, b).count()
}

/// The share of `s`'s wall time its timestamps span, where it has them.
fn span(s: &Sample) -> Option<f64> {
    s.stats
        .gpu_ms
        .filter(|&g| g > 0.0 && g.is_finite() && s.wall_ms > 0.0)
        .map(|g| g / s.wall_ms)
}

/// The GPU times of the pairs whose timestamps span enough of both frames.
fn spanned_pairs<'a>(a: &'a Measured, b: &'a Measured) -> impl Iterator<Item = (f64, f64)> + 'a {
    let least = |m: &Measured| {
        let mut spans: Vec<f64> = m.samples.iter().filter_map(span).collect();
        spans.sort_by(f64::total_cmp);
        MIN_GPU_SPAN * percentile(&spans, 0.9)
    };
    let (least_a, least_b) = (least(a), least(b));
    let kept = |s: &Sample, least: f64| span(s).filter(|&x| x >= least).and(s.stats.gpu_ms);
    a.samples
        .iter()
        .zip(&b.samples)
        .filter_map(move |(a, b)| Some((kept(a, least_a)?, kept(b, least_b)?)))
}

/// The 10th and 90th percentiles of the pair ratios `b_i / a_i`: their spread.
#[must_use]
pub fn ratio_spread(a: &Measured, b: &Measured) -> (f64, f64) {
    let mut r: Vec<f64> = a
        .samples
        .iter()
        .zip(&b.samples)
        .map(|(a, b)| b.wall_ms / a.wall_ms)
        .collect();
    r.sort_by(f64::total_cmp);
    (percentile(&r, 0.1), percentile(&r, 0.9))
}

/// Renders the variants round-robin: `frames.warm_up` rounds unmeasured, then
/// `frames.measured` rounds measured; `bar` advances once per frame rendered.
pub fn interleave(
    variants: &mut [&mut dyn Variant],
    frames: Frames,
    bar: &ProgressBar,
) -> Result<Vec<Measured>, BenchError> {
    let mut out: Vec<Measured> = variants
        .iter()
        .map(|v| Measured {
            name: v.name().to_owned(),
            samples: Vec::with_capacity(frames.measured),
        })
        .collect();
    for round in 0..frames.warm_up + frames.measured {
        for (v, m) in variants.iter_mut().zip(&mut out) {
            let sample = v.frame()?;
            if round >= frames.warm_up {
                m.samples.push(sample);
            }
            bar.inc(1);
        }
    }
    Ok(out)
}

/// A per-frame change to a scene's world before its systems run (`frame` counts from 0).
pub type Step = Box<dyn FnMut(&mut World, u64)>;

/// A [`TestScene`] rendered by its own [`Renderer`] into its own eye targets, with an
/// optional change to the world before each frame.
pub struct SceneRun {
    name: String,
    /// The scene (public so a suite can look at what it built).
    pub scene: TestScene,
    renderer: Renderer,
    eyes: EyeTextures,
    step: Option<Step>,
    frame: u64,
}

impl SceneRun {
    /// `scene` drawn with `settings` into `size × size` sRGB eye targets. The renderer
    /// always waits for the GPU, whatever `settings` says: a clock is read only after it.
    /// It draws every frame (`reuse_still_frames` off): a still scene's frames are what the
    /// suites measure; [`reusing_still_frames`](Self::reusing_still_frames) lets it leave
    /// them in its targets.
    pub fn new(
        gpu: &GpuContext,
        name: impl Into<String>,
        scene: TestScene,
        settings: RendererSettings,
        size: u32,
    ) -> Result<Self, BenchError> {
        let settings = RendererSettings {
            wait_for_gpu: true,
            reuse_still_frames: false,
            ..settings
        };
        Ok(Self {
            name: name.into(),
            scene,
            renderer: Renderer::new(gpu, settings),
            eyes: EyeTextures::new(gpu, size, size, wgpu::TextureFormat::Rgba8UnormSrgb)?,
            step: None,
            frame: 0,
        })
    }

    /// Runs `step` on the world before each frame's systems (not timed: it is the user's
    /// work, the engine's is what follows).
    #[must_use]
    pub fn with_step(mut self, step: impl FnMut(&mut World, u64) + 'static) -> Self {
        self.step = Some(Box::new(step));
        self
    }

    /// Leaves a still frame's image in the targets, as the engine's default settings do
    /// ([`RendererSettings::reuse_still_frames`]); the next frame is drawn.
    #[must_use]
    pub fn reusing_still_frames(mut self) -> Self {
        self.reuse_still_frames();
        self
    }

    /// [`reusing_still_frames`](Self::reusing_still_frames) for a run already in a list.
    pub fn reuse_still_frames(&mut self) {
        let settings = *self.renderer.settings();
        self.renderer.set_settings(RendererSettings {
            reuse_still_frames: true,
            ..settings
        });
    }

    /// Draws the eyes as `stereo` says.
    #[must_use]
    pub fn with_stereo(mut self, stereo: StereoMode) -> Self {
        let settings = *self.renderer.settings();
        self.renderer
            .set_settings(RendererSettings { stereo, ..settings });
        self
    }

    /// The renderer (its capabilities, its GPU bytes).
    #[must_use]
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }
}

impl Variant for SceneRun {
    fn name(&self) -> &str {
        &self.name
    }

    fn frame(&mut self) -> Result<Sample, BenchError> {
        if let Some(step) = &mut self.step {
            step(&mut self.scene.world, self.frame);
        }
        self.frame += 1;
        let start = Instant::now();
        self.scene.update();
        let schedule_ms = start.elapsed().as_secs_f64() * 1e3;
        let timings = *self.scene.world.resource::<SceneTimings>();
        let mut stats = self
            .renderer
            .render(
                self.scene.frame(),
                &self.scene.assets(),
                self.eyes.targets(),
            )?
            .clone();
        let wall_ms = start.elapsed().as_secs_f64() * 1e3;
        stats.add_scene_time(schedule_ms, &timings);
        // The end of a frame as a bevy App and `FrameLoop::step` end it: despawns' removal
        // messages are dropped (`TestScene::update` keeps them, and a churning world grows).
        self.scene.world.clear_trackers();
        Ok(Sample { wall_ms, stats })
    }
}

/// The median (NaN for no values; NaNs sort last).
#[must_use]
pub fn median(values: impl Iterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    percentile(&v, 0.5)
}

/// The `q` quantile of sorted values, linearly interpolated (NaN for none).
fn percentile(sorted: &[f64], q: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n => {
            let x = q * (n - 1) as f64;
            let (i, f) = (x.floor() as usize, x.fract());
            let next = sorted[(i + 1).min(n - 1)];
            sorted[i] + f * (next - sorted[i])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Fixed(&'static str, f64);

    impl Variant for Fixed {
        fn name(&self) -> &str {
            self.0
        }
        fn frame(&mut self) -> Result<Sample, BenchError> {
            Ok(Sample {
                wall_ms: self.1,
                stats: FrameStats::default(),
            })
        }
    }

    #[test]
    fn variants_alternate_and_warm_up_frames_are_dropped() {
        let (mut a, mut b) = (Fixed("a", 2.0), Fixed("b", 3.0));
        let frames = Frames {
            warm_up: 2,
            measured: 5,
        };
        let bar = ProgressBar::hidden();
        let m = interleave(&mut [&mut a, &mut b], frames, &bar).unwrap();
        assert_eq!(bar.position(), 14);
        assert_eq!((m[0].samples.len(), m[1].samples.len()), (5, 5));
        assert_eq!((m[0].name.as_str(), m[1].name.as_str()), ("a", "b"));
        assert!((ratio(&m[0], &m[1]) - 1.5).abs() < 1e-12);
    }

    fn timed(samples: &[(f64, f64)]) -> Measured {
        Measured {
            name: "timed".into(),
            samples: samples
                .iter()
                .map(|&(wall_ms, gpu_ms)| Sample {
                    wall_ms,
                    stats: FrameStats {
                        gpu_ms: Some(gpu_ms),
                        ..FrameStats::default()
                    },
                })
                .collect(),
        }
    }

    #[test]
    fn gpu_ratio_counts_only_pairs_whose_timestamps_span_both_frames() {
        // As GL gave them: some frames' timestamps span 40 % of the frame, most over 90 %.
        let floor = timed(&[(2.6, 2.5), (2.6, 1.0), (2.7, 2.5), (2.6, 2.4)]);
        let engine = timed(&[(3.0, 2.75), (3.0, 2.8), (3.0, 1.2), (3.0, 2.64)]);
        assert_eq!(gpu_pairs(&floor, &engine), 2, "pairs 0 and 3 are spanned");
        let (f, e) = gpu_pair_medians(&floor, &engine);
        assert!(
            (f - 2.45).abs() < 1e-12 && (e - 2.695).abs() < 1e-12,
            "pairs 0 and 3's medians: expected 2.45 and 2.695, got {f} and {e}"
        );
        let r = gpu_ratio(&floor, &engine);
        assert!(
            (r - 1.1).abs() < 1e-12,
            "the median of 1.1 and 1.1, got {r}"
        );
        // A small scene's frames, whose timestamps span a third of each: all count.
        let small = timed(&[(0.9, 0.3), (1.0, 0.31), (0.95, 0.3)]);
        let other = timed(&[(1.0, 0.33), (1.1, 0.36), (1.0, 0.33)]);
        assert_eq!(
            gpu_pairs(&small, &other),
            3,
            "a steady share counts, however small"
        );
        let none = timed(&[(2.6, 0.0)]);
        assert!(gpu_ratio(&none, &none).is_nan(), "no pair counts");
        assert_eq!(gpu_pairs(&none, &none), 0);
    }

    #[test]
    fn median_and_percentiles() {
        assert_eq!(median([3.0, 1.0, 2.0].into_iter()), 2.0);
        assert_eq!(median([4.0, 1.0, 2.0, 3.0].into_iter()), 2.5);
        assert!(median(std::iter::empty()).is_nan());
        assert_eq!(percentile(&[0.0, 10.0], 0.1), 1.0);
    }
}
