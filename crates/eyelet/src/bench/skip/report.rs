//! The skip suite's table, marks and plot.

use std::path::Path;

use eyelet_render::{FrameStats, GpuContext};

use super::super::ab::{self, Measured};
use super::super::plot::{self, Bar};
use super::super::report::{Mark, SuiteReport, Table, num};
use super::super::{BenchOptions, context_line, device_line};
use super::{Outcome, R};

/// `a → b` where they differ, else `a`.
fn change(a: f64, b: f64) -> String {
    if a == b {
        num(a)
    } else {
        format!("{} → {}", num(a), num(b))
    }
}

/// A mark that B takes less CPU than A (the median of the pair ratios), with the medians
/// and `counts` that explain it.
fn cpu_mark(claim: &str, a: &Measured, b: &Measured, counts: String) -> Mark {
    let ratio = ab::cpu_ratio(a, b);
    Mark {
        claim: claim.into(),
        target: "CPU B / A < 1".into(),
        measured: format!(
            "{} ({} ms ÷ {} ms; {counts})",
            num(ratio),
            num(b.cpu_ms()),
            num(a.cpu_ms())
        ),
        pass: Some(ratio < 1.0),
    }
}

/// The counts that explain a ratio, A → B, where they differ.
fn explain(a: &FrameStats, b: &FrameStats) -> String {
    let mut parts = Vec::new();
    let mut add = |what: &str, x: f64, y: f64| {
        if x != y {
            parts.push(format!("{what} {}", change(x, y)));
        }
    };
    add("draw calls", a.draw_calls.into(), b.draw_calls.into());
    add("passes", a.passes.into(), b.passes.into());
    add("instances", a.instances.into(), b.instances.into());
    add("culled", a.culled.into(), b.culled.into());
    add(
        "texture binds",
        a.texture_binds.into(),
        b.texture_binds.into(),
    );
    add("buffer binds", a.buffer_binds.into(), b.buffer_binds.into());
    add(
        "light-list entries",
        a.light_list_entries.into(),
        b.light_list_entries.into(),
    );
    add("lights", a.lights.into(), b.lights.into());
    add(
        "bytes uploaded",
        a.bytes_uploaded as f64,
        b.bytes_uploaded as f64,
    );
    add(
        "hidden pixels",
        a.hidden_pixels as f64,
        b.hidden_pixels as f64,
    );
    add("pipelines", a.pipelines.into(), b.pipelines.into());
    // Replayed draws follow the draw calls; apart from them they explain a CPU ratio.
    if a.draw_calls == b.draw_calls {
        add(
            "replayed draws",
            a.replayed_draws.into(),
            b.replayed_draws.into(),
        );
    }
    if parts.is_empty() {
        "the same counts".into()
    } else {
        parts.join(", ")
    }
}

/// Whether the counts that cost GPU work are the same.
fn same_work(a: &FrameStats, b: &FrameStats) -> bool {
    (
        a.draw_calls,
        a.instances,
        a.texture_binds,
        a.light_list_entries,
        a.pipelines,
        a.hidden_pixels,
    ) == (
        b.draw_calls,
        b.instances,
        b.texture_binds,
        b.light_list_entries,
        b.pipelines,
        b.hidden_pixels,
    )
}

const STAT_COLUMNS: [&str; 12] = [
    "draw_calls",
    "instances",
    "culled",
    "texture_binds",
    "buffer_binds",
    "light_list_entries",
    "bytes_uploaded",
    "hidden_pixels",
    "replayed_draws",
    "reused_frames",
    "cpu_ms",
    "gpu_ms",
];

fn stat_values(m: &Measured) -> Vec<String> {
    let s = m.last();
    vec![
        s.draw_calls.to_string(),
        s.instances.to_string(),
        s.culled.to_string(),
        s.texture_binds.to_string(),
        s.buffer_binds.to_string(),
        s.light_list_entries.to_string(),
        m.median_of(|s| s.bytes_uploaded as f64).to_string(),
        s.hidden_pixels.to_string(),
        s.replayed_draws.to_string(),
        m.reused_frames().to_string(),
        format!("{:.4}", m.cpu_ms()),
        format!("{:.4}", m.gpu_ms()),
    ]
}

pub(super) fn report(gpu: &GpuContext, o: &BenchOptions, results: &[Outcome]) -> SuiteReport {
    let noise = results
        .first()
        .map_or(0.05, |aa| {
            let (lo, hi) = ab::ratio_spread(&aa.m[0], &aa.m[1]);
            let n = aa.m[0].samples.len().max(1) as f64;
            (aa.ratio() - 1.0).abs() + (hi - lo) / n.sqrt()
        })
        .max(0.03);
    let mut csv_columns = vec![
        "feature",
        "a",
        "b",
        "a_ms",
        "b_ms",
        "ratio",
        "ratio_p10",
        "ratio_p90",
        "unused_ratio",
        // Gather's median time in the pair the unused mark compares (where a scene keeps
        // something it does not use, the CPU may pay for it every frame).
        "base_gather_ms",
        "unused_gather_ms",
    ];
    let a_cols: Vec<String> = STAT_COLUMNS.iter().map(|c| format!("a_{c}")).collect();
    let b_cols: Vec<String> = STAT_COLUMNS.iter().map(|c| format!("b_{c}")).collect();
    csv_columns.extend(a_cols.iter().map(String::as_str));
    csv_columns.extend(b_cols.iter().map(String::as_str));
    let mut csv = Table::new(&csv_columns);
    let mut md = Table::new(&[
        "feature",
        "A (without)",
        "B (with)",
        "A ms",
        "B ms",
        "B / A",
        "what explains it",
        "unused ÷ without",
    ]);
    let mut marks = Vec::new();
    let mut notes = Vec::new();
    for r in results {
        let (a, b) = (&r.m[0], &r.m[1]);
        let (lo, hi) = ab::ratio_spread(a, b);
        let zero = r.zero.zip(r.zero_m.as_ref()).map(|(what, [base, unused])| {
            let ratio = ab::ratio(base, unused);
            let same = same_work(base.last(), unused.last());
            (ratio, same, what, explain(base.last(), unused.last()))
        });
        let mut row = vec![
            r.feature.to_owned(),
            r.labels[0].clone(),
            r.labels[1].clone(),
            format!("{:.4}", a.wall_ms()),
            format!("{:.4}", b.wall_ms()),
            format!("{:.4}", r.ratio()),
            format!("{lo:.4}"),
            format!("{hi:.4}"),
            zero.as_ref()
                .map_or(String::new(), |z| format!("{:.4}", z.0)),
        ];
        let gather = |m: &Measured| format!("{:.4}", m.median_of(|s| s.cpu_parts.gather_ms));
        match &r.zero_m {
            Some([base, unused]) => row.extend([gather(base), gather(unused)]),
            None => row.extend([String::new(), String::new()]),
        }
        row.extend(stat_values(a));
        row.extend(stat_values(b));
        csv.push(row);
        md.push(vec![
            r.feature.to_owned(),
            r.labels[0].clone(),
            r.labels[1].clone(),
            num(a.wall_ms()),
            num(b.wall_ms()),
            format!("{} ({}–{})", num(r.ratio()), num(lo), num(hi)),
            explain(a.last(), b.last()),
            zero.as_ref().map_or("–".into(), |z| num(z.0)),
        ]);
        if let Some((ratio, same, what, differs)) = zero {
            let within = ratio <= 1.0 + noise;
            marks.push(Mark {
                claim: format!("{} unused costs nothing: {what}", r.feature),
                target: format!("same GPU work, time ≤ 1 + noise ({:.3})", 1.0 + noise),
                measured: format!(
                    "{} × the scene without it; {}",
                    num(ratio),
                    if same {
                        "the same GPU work".into()
                    } else {
                        differs
                    }
                ),
                pass: Some(within && same),
            });
        }
        if let Some(n) = &r.note {
            notes.push(format!("*{}*: {n}.", r.feature));
        }
        match r.feature {
            "change-detected uploads" => marks.push(Mark {
                claim: "a static scene uploads nothing after its first frame".into(),
                target: "0 bytes".into(),
                measured: format!(
                    "{} bytes static, {} moving",
                    a.last().bytes_uploaded,
                    b.last().bytes_uploaded
                ),
                pass: Some(a.samples.iter().all(|s| s.stats.bytes_uploaded == 0)),
            }),
            "visibility mask" => marks.push(Mark {
                claim: "the visibility mask saves fragment work".into(),
                target: "B / A < 1".into(),
                measured: format!(
                    "{} with {} hidden pixels ({:.1}% of both eyes)",
                    num(r.ratio()),
                    b.last().hidden_pixels,
                    100.0 * b.last().hidden_pixels as f64 / (2.0 * f64::from(o.size * o.size))
                ),
                pass: Some(r.ratio() < 1.0),
            }),
            "replayed draws" => marks.push(cpu_mark(
                "draws that repeat last frame's are replayed for less CPU",
                a,
                b,
                format!(
                    "{} of {} draws replayed",
                    b.last().replayed_draws,
                    b.last().draw_calls
                ),
            )),
            "shared mesh buffers" => marks.push(cpu_mark(
                "meshes in shared buffers take less CPU",
                a,
                b,
                format!(
                    "{} buffer binds against {}",
                    b.last().buffer_binds,
                    a.last().buffer_binds
                ),
            )),
            "still frames left in their targets" => marks.push(cpu_mark(
                "a still frame left in its targets takes less CPU",
                a,
                b,
                format!(
                    "{} of {} frames reused, {} drawn every frame",
                    b.reused_frames(),
                    b.samples.len(),
                    a.samples.len() - a.reused_frames()
                ),
            )),
            "culling" => marks.push(Mark {
                claim: "objects outside both views cost less".into(),
                target: "B / A < 1".into(),
                measured: format!("{} ({} culled)", num(r.ratio()), b.last().culled),
                pass: Some(r.ratio() < 1.0),
            }),
            _ => {}
        }
    }
    if !gpu.caps.multiview_feature {
        notes.push(format!(
            "*multiview*: not measured: {} has no multiview (the renderer draws two passes).",
            gpu.backend_name()
        ));
    }
    notes.push(format!(
        "Noise: {:.3} (|A/A − 1| plus the A/A pair ratios' 10–90% spread over √frames, at \
         least 0.03). These machines are shared; only ratios of interleaved runs are \
         meaningful, and a few percent either way is noise.",
        noise
    ));
    SuiteReport {
        suite: "skip".into(),
        device: device_line(gpu),
        context: context_line(gpu, o),
        tables: vec![("Each feature with and without it".into(), md)],
        csv: vec![("skip".into(), csv)],
        marks,
        notes,
    }
}

/// The ratios as bars: B / A in blue, the unused variant's in grey.
pub fn plot(report: &SuiteReport, path: &Path) -> R<()> {
    let Some((_, csv)) = report.csv.first() else {
        return Ok(());
    };
    let col = |name: &str| {
        csv.columns
            .iter()
            .position(|c| c == name)
            .expect("a column")
    };
    let (f, b, ratio, lo, hi, unused) = (
        col("feature"),
        col("b"),
        col("ratio"),
        col("ratio_p10"),
        col("ratio_p90"),
        col("unused_ratio"),
    );
    let parse = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
    let mut bars = Vec::new();
    for row in &csv.rows {
        let r = parse(&row[ratio]);
        bars.push(Bar {
            label: format!("{}: {}", row[f], row[b]),
            ratio: r,
            spread: (parse(&row[lo]), parse(&row[hi])),
            color: 0,
        });
        let u = parse(&row[unused]);
        if u.is_finite() {
            bars.push(Bar {
                label: format!("{}: unused", row[f]),
                ratio: u,
                spread: (u, u),
                color: 2,
            });
        }
    }
    let title = format!(
        "frame time with ÷ without (log; < 1 faster), grey: present but unused — {}",
        report.device
    );
    plot::bars(path, &title, &bars)
}
