//! `eyelet bench tradeoff`: GPU time against error. Each scene
//! (`eyelet_testkit::scenes::tradeoff`: lit spheres, a textured room with a floor to the
//! horizon, 200 lights) is rendered at every point of the [`grid`] (one setting at a time
//! around the `balanced` base, then the presets), the points of one scene interleaved frame
//! by frame as [`ab`] does, each with its own renderer, scene and eye targets.
//! For each point: the median GPU time, the median of its per-pair frame-time ratios to the
//! base, and its error ([`measure`]) against the f64 reference at the same settings (the
//! renderer's error) and at the best settings ([`Point::BEST`]: the setting's error).
//!
//! The front is the set of points no other point beats on both time (the geometric mean
//! over the scenes of the ratio to the base) and error (the worst scene's PSNR against the
//! best reference). The presets (`eyelet_render::Preset`) are named points on the front of
//! the points they can choose among ([`preset_settable`]: lighting rate, MSAA, light cap).

pub mod grid;
pub mod measure;
mod report;

use eyelet_reference::{EyeImage as ReferenceImage, RenderSettings};
use eyelet_render::{
    EyeTextures, GpuContext, Renderer, RendererSettings, read_eyes, read_eyes_f32,
};
use eyelet_scene::MaxLightsPerItem;
use eyelet_testkit::scenes::TestScene;
use eyelet_testkit::scenes::tradeoff::{Content, lit_spheres, textured_room, two_hundred_lights};
use std::time::Instant;

use super::ab::{self, Measured, Sample, Variant};
use super::report::SuiteReport;
use super::{BenchError, BenchOptions};
pub use grid::{GRID, Labelled, Point};
pub use measure::Error;
pub use report::{BALANCED_MIN_DB, COLUMNS, plot};

/// A scene builder of the suite.
type Build = fn(Content) -> TestScene;

/// The suite's scenes, by name.
pub const SCENES: [(&str, Build); 3] = [
    ("lit spheres", lit_spheres),
    ("textured room", textured_room),
    ("200 lights", two_hundred_lights),
];

/// What one point measured on one scene.
#[derive(Clone, Debug)]
pub struct Cell {
    /// The scene's name.
    pub scene: &'static str,
    /// Median GPU time per frame, ms (the timer's, or the frame's wall time where the
    /// device has no timer).
    pub gpu_ms: f64,
    /// Median wall time per frame, ms.
    pub wall_ms: f64,
    /// Median of the per-pair frame-time ratios to the base point.
    pub ratio: f64,
    /// Against the reference at the same settings.
    pub same: Error,
    /// Against the reference at the best settings.
    pub best: Error,
}

/// A point and what it measured on every scene.
#[derive(Clone, Debug)]
pub struct Measurement {
    /// The point.
    pub label: Labelled,
    /// One per scene, in [`SCENES`] order.
    pub cells: Vec<Cell>,
}

impl Measurement {
    /// The geometric mean over the scenes of the time ratio to the base.
    #[must_use]
    pub fn time_ratio(&self) -> f64 {
        let n = self.cells.len().max(1) as f64;
        (self.cells.iter().map(|c| c.ratio.ln()).sum::<f64>() / n).exp()
    }

    /// The worst scene's PSNR against the best reference, dB.
    #[must_use]
    pub fn psnr_best(&self) -> f64 {
        self.cells
            .iter()
            .map(|c| c.best.psnr_db)
            .fold(f64::INFINITY, f64::min)
    }
}

/// One point's scene, renderer and eye targets.
struct PointRun {
    name: String,
    scene: TestScene,
    renderer: Renderer,
    eyes: EyeTextures,
    float: bool,
}

impl PointRun {
    fn new(gpu: &GpuContext, build: Build, l: &Labelled, size: u32) -> Result<Self, BenchError> {
        let p = l.point;
        let scene = scene_at(build, &p);
        let format = if p.float_target {
            wgpu::TextureFormat::Rgba16Float
        } else {
            wgpu::TextureFormat::Rgba8UnormSrgb
        };
        let side = p.side(size);
        Ok(Self {
            name: format!("{} {}", l.axis, l.value),
            scene,
            // Every frame drawn: a still scene's frames are what is timed.
            renderer: Renderer::new(
                gpu,
                RendererSettings {
                    reuse_still_frames: false,
                    ..p.renderer_settings()
                },
            ),
            eyes: EyeTextures::new(gpu, side, side, format)?,
            float: p.float_target,
        })
    }

    /// The last frame's eyes as sRGB8.
    fn images(&self) -> Result<[measure::Srgb8; 2], BenchError> {
        let ctx = self.renderer.context();
        if self.float {
            let [l, r] = read_eyes_f32(ctx, &self.eyes.texture)?;
            Ok([l, r].map(|e| measure::Srgb8::from_linear(e.width, e.height, &e.rgba)))
        } else {
            let [l, r] = read_eyes(ctx, &self.eyes.texture)?;
            Ok([l, r].map(|e| measure::Srgb8 {
                width: e.width,
                height: e.height,
                rgba8: e.rgba8,
            }))
        }
    }
}

impl Variant for PointRun {
    fn name(&self) -> &str {
        &self.name
    }

    fn frame(&mut self) -> Result<Sample, BenchError> {
        let start = Instant::now();
        self.scene.update();
        let stats = self
            .renderer
            .render(
                self.scene.frame(),
                &self.scene.assets(),
                self.eyes.targets(),
            )?
            .clone();
        let wall_ms = start.elapsed().as_secs_f64() * 1e3;
        self.scene.world.clear_trackers();
        Ok(Sample { wall_ms, stats })
    }
}

/// `build`'s scene with `p`'s content and light cap, updated.
fn scene_at(build: Build, p: &Point) -> TestScene {
    let mut scene = build(p.content());
    scene.world.insert_resource(MaxLightsPerItem(p.light_cap));
    scene.update();
    scene
}

/// The reference's eyes of `scene` at `side` pixels, lit and sampled as `point` says.
fn reference(
    scene: &TestScene,
    side: u32,
    point: &Point,
) -> Result<[ReferenceImage; 2], BenchError> {
    let settings = RenderSettings {
        lighting: point.lighting,
        mipmaps: point.mipmaps,
        ..RenderSettings::new(side, side)
    };
    eyelet_testkit::mask::reference(scene, &settings).map_err(|e| BenchError::Reference {
        scene: scene.name.clone(),
        message: e.to_string(),
    })
}

/// Measures every point on every scene.
pub(super) fn run(gpu: &GpuContext, o: &BenchOptions) -> Result<SuiteReport, BenchError> {
    let points = grid::points(o.quick);
    let frames = o.frames.warm_up + o.frames.measured;
    let per_scene = points.len() * (frames + 1) + 1;
    let bar = o.bar((SCENES.len() * per_scene) as u64, "tradeoff");
    let mut out: Vec<Measurement> = points
        .iter()
        .map(|l| Measurement {
            label: l.clone(),
            cells: Vec::new(),
        })
        .collect();
    for (name, build) in SCENES {
        bar.set_message(name);
        let best = reference(&scene_at(build, &Point::BEST), o.size, &Point::BEST)?;
        bar.inc(1);
        let mut runs: Vec<PointRun> = points
            .iter()
            .map(|l| PointRun::new(gpu, build, l, o.size))
            .collect::<Result<_, _>>()?;
        let measured = {
            let mut dyns: Vec<&mut dyn Variant> =
                runs.iter_mut().map(|r| r as &mut dyn Variant).collect();
            ab::interleave(&mut dyns, o.frames, &bar)?
        };
        for ((run, m), slot) in runs.iter().zip(&measured).zip(&mut out) {
            let p = slot.label.point;
            let images = run.images()?;
            let same = reference(&run.scene, p.side(o.size), &p)?;
            slot.cells
                .push(cell(name, &measured[0], m, &images, &same, &best));
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    Ok(report::report(gpu, o, &out))
}

fn cell(
    scene: &'static str,
    base: &Measured,
    m: &Measured,
    images: &[measure::Srgb8; 2],
    same: &[ReferenceImage; 2],
    best: &[ReferenceImage; 2],
) -> Cell {
    let gpu_ms = m.gpu_ms();
    Cell {
        scene,
        gpu_ms: if gpu_ms.is_finite() {
            gpu_ms
        } else {
            m.wall_ms()
        },
        wall_ms: m.wall_ms(),
        ratio: ab::ratio(base, m),
        same: measure::error(images, same),
        best: measure::error(images, best),
    }
}

/// The A/A point (the base measured again), if the run has one.
#[must_use]
pub fn again(points: &[Measurement]) -> Option<&Measurement> {
    points.iter().find(|m| m.label.axis == grid::AGAIN)
}

/// The least time noise a run is taken to have, as a log ratio (see [`noise`]).
pub const MIN_NOISE: f64 = 0.03;

/// The run's time noise: how far the A/A point (the base against itself) came from 1 on its
/// worst scene, as the distance of its ratio's logarithm from 0, at least 3% (`bench skip`'s
/// least noise bar: one A/A point can land within 1% of the base by chance, and then a twin
/// of the base 3% faster by chance took it off the front). 0 where there is no A/A point.
/// The worst scene, not the geometric mean over scenes that the front compares: one A/A
/// point's mean can land near 1 by chance while a scene moved by 8%.
#[must_use]
pub fn noise(points: &[Measurement]) -> f64 {
    again(points).map_or(0.0, |m| {
        m.cells
            .iter()
            .map(|c| c.ratio.ln().abs())
            .fold(MIN_NOISE, f64::max)
    })
}

/// The points on the front: none other is faster by more than the run's noise `tol` (a
/// difference of log time ratios, see [`noise`]) and at least as accurate, nor as fast
/// within `tol` and more accurate (time: [`Measurement::time_ratio`]; error:
/// [`Measurement::psnr_best`], infinite PSNR counted as the largest). Only points for which
/// `among` holds compete (the others are off the front); the A/A point never does.
#[must_use]
pub fn front(points: &[Measurement], tol: f64, among: impl Fn(&Measurement) -> bool) -> Vec<bool> {
    let among = |m: &Measurement| m.label.axis != grid::AGAIN && among(m);
    let key = |m: &Measurement| (m.time_ratio().ln(), m.psnr_best());
    points
        .iter()
        .map(|a| {
            let (ta, ea) = key(a);
            among(a)
                && !points.iter().filter(|b| among(b)).any(|b| {
                    let (tb, eb) = key(b);
                    (tb < ta - tol && eb >= ea) || (tb <= ta + tol && eb > ea)
                })
        })
        .collect()
}

/// Whether `m` differs from the base only in what a preset sets (lighting rate, MSAA, the
/// light cap): the points the presets are chosen among. The content (model, tessellation),
/// the eye size and the target format are the author's and the headset's.
#[must_use]
pub fn preset_settable(m: &Measurement) -> bool {
    let (p, b) = (m.label.point, Point::BASE);
    (p.model, p.sectors, p.scale, p.float_target) == (b.model, b.sectors, b.scale, b.float_target)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(axis: &str, ratio: f64, db: f64) -> Measurement {
        let error = Error {
            psnr_db: db,
            p999: 0,
            max: 0,
            share: 1.0,
        };
        Measurement {
            label: Labelled {
                axis: axis.to_owned(),
                value: String::new(),
                point: Point::BASE,
                preset: None,
            },
            cells: vec![Cell {
                scene: "s",
                gpu_ms: ratio,
                wall_ms: ratio,
                ratio,
                same: error,
                best: error,
            }],
        }
    }

    #[test]
    fn noise_is_the_a_a_points_worst_scene_and_at_least_one_percent() {
        let aa = |r| [point("base", 1.0, 50.0), point(grid::AGAIN, r, 50.0)];
        assert!((noise(&aa(1.05)) - 1.05f64.ln()).abs() < 1e-12);
        assert!((noise(&aa(1.0 / 1.05)) - 1.05f64.ln()).abs() < 1e-12);
        assert_eq!(noise(&aa(1.001)), MIN_NOISE);
        assert_eq!(noise(&[point("base", 1.0, 50.0)]), 0.0, "no A/A point");
        // Two scenes whose A/A ratios cancel in the mean: the worst one counts.
        let mut two = point(grid::AGAIN, 1.08, 50.0);
        let mut other = two.cells[0].clone();
        other.ratio = 1.0 / 1.08;
        two.cells.push(other);
        assert!((two.time_ratio() - 1.0).abs() < 1e-12, "the mean is 1");
        assert!(
            (noise(&[two]) - 1.08f64.ln()).abs() < 1e-12,
            "the worst scene's 8%"
        );
    }

    #[test]
    fn a_point_faster_only_within_the_noise_does_not_push_an_equal_one_off_the_front() {
        let points = [
            point("base", 1.0, 55.0),
            point("light cap", 0.95, 55.0),
            point("MSAA", 2.0, 58.0),
            point("fast", 0.3, 20.0),
            point(grid::AGAIN, 0.94, 55.0),
        ];
        assert_eq!(
            front(&points, 0.0, |_| true),
            [false, true, true, true, false],
            "without noise the 5% faster twin wins, and the A/A point never competes"
        );
        assert_eq!(
            front(&points, noise(&points), |_| true),
            [true, true, true, true, false],
            "within the A/A's 6% both twins are on the front"
        );
        // As fast within the noise and more accurate: that one wins.
        let sharper = [point("base", 1.0, 55.0), point("light cap", 1.03, 56.0)];
        assert_eq!(front(&sharper, 0.05, |_| true), [false, true]);
        // Faster beyond the noise and as accurate: that one wins.
        let faster = [point("base", 1.0, 55.0), point("light cap", 0.8, 55.0)];
        assert_eq!(front(&faster, 0.05, |_| true), [false, true]);
    }
}
