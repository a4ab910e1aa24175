//! The tradeoff suite's tables, marks and plot.

use std::path::Path;

use eyelet_render::{GpuContext, Preset};

use super::{Measurement, SCENES, front, noise, preset_settable};
use crate::bench::plot::{self, Dot};
use crate::bench::report::{Mark, SuiteReport, Table, num};
use crate::bench::{BenchError, BenchOptions};

/// The `balanced` preset's accuracy target on every scene, dB (issue 9).
pub const BALANCED_MIN_DB: f64 = 50.0;

/// The columns of `tradeoff.csv`, one row per point and scene.
pub const COLUMNS: [&str; 23] = [
    "scene",
    "axis",
    "value",
    "preset",
    "front",
    "preset_front",
    "model",
    "lighting",
    "sectors",
    "samples",
    "scale",
    "format",
    "light_cap",
    "gpu_ms",
    "wall_ms",
    "ratio_to_base",
    "psnr_same_db",
    "p999_same",
    "max_same",
    "psnr_best_db",
    "p999_best",
    "max_best",
    "share_best",
];

fn db(x: f64) -> String {
    if x.is_infinite() {
        "inf".to_owned()
    } else {
        format!("{x:.1}")
    }
}

fn preset_name(m: &Measurement) -> String {
    m.label
        .preset
        .map_or(String::new(), |p| p.name().to_owned())
}

pub(super) fn report(gpu: &GpuContext, o: &BenchOptions, points: &[Measurement]) -> SuiteReport {
    let tol = noise(points);
    let on_front = front(points, tol, |_| true);
    let on_preset_front = front(points, tol, preset_settable);
    let mut csv = Table::new(&COLUMNS);
    for ((m, &f), &pf) in points.iter().zip(&on_front).zip(&on_preset_front) {
        let p = m.label.point;
        for c in &m.cells {
            csv.push(vec![
                c.scene.to_owned(),
                m.label.axis.clone(),
                m.label.value.clone(),
                preset_name(m),
                f.to_string(),
                pf.to_string(),
                format!("{:?}", p.model),
                format!("{:?}", p.lighting),
                p.sectors.to_string(),
                p.samples.to_string(),
                p.scale.to_string(),
                p.format_name().to_owned(),
                p.light_cap.to_string(),
                format!("{:.4}", c.gpu_ms),
                format!("{:.4}", c.wall_ms),
                format!("{:.4}", c.ratio),
                db(c.same.psnr_db),
                c.same.p999.to_string(),
                c.same.max.to_string(),
                db(c.best.psnr_db),
                c.best.p999.to_string(),
                c.best.max.to_string(),
                format!("{:.3}", c.best.share),
            ]);
        }
    }

    let mut columns = vec!["point", "preset", "front", "preset front", "time ÷ base"];
    let scene_cols: Vec<String> = SCENES
        .iter()
        .flat_map(|(s, _)| [format!("{s}: ms"), format!("{s}: dB same / best")])
        .collect();
    columns.extend(scene_cols.iter().map(String::as_str));
    columns.push("worst dB vs best");
    let mut summary = Table::new(&columns);
    let dot = |on: bool| if on { "●".to_owned() } else { String::new() };
    for ((m, &f), &pf) in points.iter().zip(&on_front).zip(&on_preset_front) {
        let mut row = vec![
            format!("{}: {}", m.label.axis, m.label.value),
            preset_name(m),
            dot(f),
            dot(pf),
            num(m.time_ratio()),
        ];
        for c in &m.cells {
            row.push(num(c.gpu_ms));
            row.push(format!("{} / {}", db(c.same.psnr_db), db(c.best.psnr_db)));
        }
        row.push(db(m.psnr_best()));
        summary.push(row);
    }

    let mut marks = Vec::new();
    if let Some(b) = points
        .iter()
        .find(|m| m.label.preset == Some(Preset::Balanced))
    {
        for c in &b.cells {
            marks.push(Mark {
                claim: format!(
                    "balanced preset, {}: PSNR against the best reference",
                    c.scene
                ),
                target: format!(">= {BALANCED_MIN_DB} dB"),
                measured: format!("{} dB", db(c.best.psnr_db)),
                pass: Some(c.best.psnr_db >= BALANCED_MIN_DB),
            });
            marks.push(Mark {
                claim: format!(
                    "balanced preset, {}: PSNR against the reference at its settings",
                    c.scene
                ),
                target: format!(">= {BALANCED_MIN_DB} dB"),
                measured: format!("{} dB", db(c.same.psnr_db)),
                pass: Some(c.same.psnr_db >= BALANCED_MIN_DB),
            });
        }
    }
    let preset = |p: Preset| {
        points
            .iter()
            .zip(&on_preset_front)
            .find(|(m, _)| m.label.preset == Some(p))
    };
    for p in [Preset::Fast, Preset::Balanced] {
        if let Some((m, &f)) = preset(p) {
            marks.push(Mark {
                claim: format!("{p} preset is on the front of the preset-settable points"),
                target: "on the front".to_owned(),
                measured: format!(
                    "time ÷ base {}, worst {} dB",
                    num(m.time_ratio()),
                    db(m.psnr_best())
                ),
                pass: Some(f),
            });
        }
    }
    if let (Some((e, _)), Some((b, _))) = (preset(Preset::Exact), preset(Preset::Balanced)) {
        marks.push(Mark {
            claim: "exact preset: no scene less accurate than balanced".to_owned(),
            target: "every scene's dB vs best >= balanced's − 0.5".to_owned(),
            measured: format!(
                "worst {} dB (balanced {} dB)",
                db(e.psnr_best()),
                db(b.psnr_best())
            ),
            pass: Some(
                e.cells
                    .iter()
                    .zip(&b.cells)
                    .all(|(e, b)| e.best.psnr_db >= b.best.psnr_db - 0.5),
            ),
        });
    }

    SuiteReport {
        suite: "tradeoff".to_owned(),
        device: super::super::device_line(gpu),
        context: format!(
            "{} {} Points vary one setting at a time around the base (the balanced \
             preset), then the presets; shading model and tessellation rebuild the scene's \
             content. Errors are in 1/255 sRGB steps over both eyes (the worse eye), masked \
             by the reference's coverage per item; \"same\" is against the f64 reference at \
             the point's settings (the renderer's error), \"best\" against the reference at \
             the best settings (per pixel, 128 × 64 spheres, every light, full size; the \
             setting's error); a smaller resolution is upsampled bilinearly before the \
             latter; a float target is encoded to sRGB8 as the reference is.",
            super::super::context_line(gpu, o),
            if o.quick { "Quick grid." } else { "Full grid." },
        ),
        tables: vec![
            (
                "Points (front: over every point; preset front: over the points that differ \
                 from the base only in lighting rate, MSAA and light cap)"
                    .to_owned(),
                summary,
            ),
            ("Every point on every scene".to_owned(), csv.clone()),
        ],
        csv: vec![("tradeoff".to_owned(), csv)],
        marks,
        notes: vec![
            "time ÷ base is the geometric mean over the scenes of each point's median \
             per-pair frame-time ratio to the base, measured interleaved in one run; ms \
             columns are median GPU times."
                .to_owned(),
            format!(
                "Noise: the A/A point (the base measured again, interleaved) came out at {}× \
                 the base over the scenes and {}% from it on its worst scene; a point is off \
                 the front only where another is faster by more than that (at least 3%) and \
                 at least as accurate, or as fast within it and more accurate.",
                super::again(points).map_or("(not measured)".to_owned(), |m| num(m.time_ratio())),
                num((tol.exp() - 1.0) * 100.0)
            ),
        ],
    }
}

/// `tradeoff.png`: time ÷ base against the worst scene's PSNR against the best reference,
/// the front joined, the presets marked. Reads the suite's CSV rows back from `report`.
pub fn plot(report: &SuiteReport, path: &Path) -> Result<(), BenchError> {
    let Some((_, table)) = report.csv.iter().find(|(s, _)| s == "tradeoff") else {
        return Ok(());
    };
    let col = |name: &str| {
        table
            .columns
            .iter()
            .position(|c| c == name)
            .expect("a column")
    };
    let (axis, value, preset, on_front, ratio, best) = (
        col("axis"),
        col("value"),
        col("preset"),
        col("front"),
        col("ratio_to_base"),
        col("psnr_best_db"),
    );
    let mut dots: Vec<(String, Dot, usize)> = Vec::new();
    for r in &table.rows {
        let name = format!("{}: {}", r[axis], r[value]);
        let t: f64 = r[ratio].parse().unwrap_or(f64::NAN);
        let e: f64 = r[best].parse().unwrap_or(f64::INFINITY).min(80.0);
        match dots.iter_mut().find(|(n, _, _)| *n == name) {
            Some((_, d, n)) => {
                d.x *= t;
                d.y = d.y.min(e);
                *n += 1;
            }
            None => dots.push((
                name,
                Dot {
                    x: t,
                    y: e,
                    label: if r[preset].is_empty() {
                        format!("{} {}", r[axis], r[value])
                    } else {
                        format!("{} ({})", r[preset], r[value])
                    },
                    marked: !r[preset].is_empty(),
                    front: r[on_front] == "true",
                },
                1,
            )),
        }
    }
    let dots: Vec<Dot> = dots
        .into_iter()
        .map(|(_, mut d, n)| {
            d.x = d.x.powf(1.0 / n as f64);
            d
        })
        .collect();
    plot::front(
        path,
        "eyelet bench tradeoff: time against error (presets in orange, the front in green)",
        (
            "frame time ÷ base (geometric mean over the scenes)",
            "worst scene's PSNR against the best reference, dB",
        ),
        &dots,
    )
}
