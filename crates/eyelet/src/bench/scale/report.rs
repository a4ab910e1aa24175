//! The scale suite's tables, marks and plot.

use std::path::Path;

use eyelet_render::GpuContext;

use super::super::ab::{self, Measured};
use super::super::plot::{self, Curve};
use super::super::report::{SuiteReport, Table, num};
use super::super::{BenchOptions, MemorySpeed, context_line, device_line};
use super::idle::{self, AfterPause};
use super::marks;
use super::{FLOOR_MODES, MODES, R, Size, growth};

pub(super) fn report(
    gpu: &GpuContext,
    o: &BenchOptions,
    sizes: &[Size],
    pauses: Option<&(usize, Vec<AfterPause>)>,
    memory: [MemorySpeed; 2],
) -> SuiteReport {
    let mut table = Table::new(&[
        "n",
        "mode",
        "cpu_ms",
        "propagate_ms",
        "bounds_ms",
        "cull_ms",
        "gather_ms",
        "batch_ms",
        "upload_ms",
        "encode_ms",
        "submit_ms",
        "render_ms",
        "gpu_ms",
        "wall_ms",
        "first_frame_cpu_ms",
        "second_frame_cpu_ms",
        "draw_calls",
        "visible",
        "bytes_uploaded",
        "order_bytes",
        "host_bytes_per_entity",
        "gpu_buffer_bytes_per_entity",
        "floor_ms",
        "floor_cpu_ms",
        "engine_over_floor",
        "floor_gpu_ms",
        "engine_gpu_over_floor",
        "gpu_pairs",
    ]);
    for s in sizes {
        for (i, m) in s.m.iter().enumerate() {
            let p = m.cpu_parts();
            let host = s.host_bytes.map_or(String::new(), |(a, b)| {
                format!("{:.1}", (a + b) as f64 / s.n as f64)
            });
            // The wall modes draw a wall the floor does not: no ratio to it.
            let floor = (i < FLOOR_MODES).then(|| {
                [
                    format!("{:.3}", s.floor.wall_ms()),
                    format!("{:.4}", s.floor.cpu_ms()),
                    format!("{:.4}", ab::ratio(&s.floor, m)),
                    format!("{:.3}", s.floor.gpu_ms()),
                    format!("{:.4}", ab::gpu_ratio(&s.floor, m)),
                    // The pairs that ratio counts (`ab::MIN_GPU_SPAN`).
                    ab::gpu_pairs(&s.floor, m).to_string(),
                ]
            });
            table.push(
                vec![
                    s.n.to_string(),
                    m.name.clone(),
                    format!("{:.4}", m.cpu_ms()),
                    format!("{:.4}", p[0]),
                    format!("{:.4}", p[1]),
                    format!("{:.4}", p[2]),
                    format!("{:.4}", p[3]),
                    format!("{:.4}", p[4]),
                    format!("{:.4}", p[5]),
                    format!("{:.4}", p[6]),
                    format!("{:.4}", p[7]),
                    format!("{:.4}", m.median_of(|s| s.cpu_parts.render_ms)),
                    format!("{:.3}", m.gpu_ms()),
                    format!("{:.3}", m.wall_ms()),
                    format!("{:.3}", s.first_cpu_ms[i]),
                    format!("{:.3}", s.second_cpu_ms[i]),
                    m.last().draw_calls.to_string(),
                    m.last().visible.to_string(),
                    format!("{:.0}", m.median_of(|s| s.bytes_uploaded as f64)),
                    format!("{:.0}", m.median_of(|s| s.order_bytes as f64)),
                    host,
                    format!("{:.1}", s.gpu_buffers as f64 / s.n as f64),
                ]
                .into_iter()
                .chain(floor.unwrap_or_default())
                .collect(),
            );
        }
    }
    let md = markdown(&table);
    let series = |mode: usize, f: &dyn Fn(&Size, &Measured) -> f64| -> Vec<(f64, f64)> {
        sizes
            .iter()
            .map(|s| (s.n as f64, f(s, &s.m[mode])))
            .collect()
    };
    let mut fit = Table::new(&["cost", "exponent k (cost ∝ N^k)", "points"]);
    let mut add_fit = |name: &str, pts: Vec<(f64, f64)>| {
        let k = growth(&pts);
        let shown: Vec<String> = pts
            .iter()
            .map(|(n, y)| format!("{n}: {}", num(*y)))
            .collect();
        fit.push(vec![name.to_owned(), format!("{k:.2}"), shown.join("; ")]);
        k
    };
    let mut k = Vec::new();
    for (i, mode) in MODES.iter().enumerate() {
        k.push(add_fit(
            &format!("CPU ms, {mode}"),
            series(i, &|_, m| m.cpu_ms()),
        ));
    }
    // The floor's frame is the same work at every N: its growth is what this machine adds.
    let floor_k = add_fit(
        "CPU ms, the bare-wgpu floor (static)",
        sizes
            .iter()
            .map(|s| (s.n as f64, s.floor.cpu_ms()))
            .collect(),
    );
    // The static mode and the floor alone, frames in a row (`Size::in_a_row`): how a still
    // scene's own cost grows, without six other scenes' memory traffic between its frames.
    let in_a_row = |i: usize| -> Vec<(f64, f64)> {
        sizes
            .iter()
            .map(|s| (s.n as f64, s.in_a_row[i].cpu_ms()))
            .collect()
    };
    let row_k = [
        add_fit("CPU ms, static, frames in a row", in_a_row(0)),
        add_fit("CPU ms, the bare-wgpu floor, frames in a row", in_a_row(1)),
    ];
    add_fit("GPU ms, static", series(0, &|_, m| m.gpu_ms()));
    add_fit("GPU ms, behind a wall", series(3, &|_, m| m.gpu_ms()));
    add_fit(
        "GPU ms, behind a wall, no occlusion culling",
        series(4, &|_, m| m.gpu_ms()),
    );
    add_fit(
        "bytes uploaded, dynamic",
        series(1, &|_, m| m.median_of(|s| s.bytes_uploaded as f64)),
    );
    add_fit(
        "bytes uploaded, churn",
        series(2, &|_, m| m.median_of(|s| s.bytes_uploaded as f64)),
    );
    let host: Vec<(f64, f64)> = sizes
        .iter()
        .filter_map(|s| s.host_bytes.map(|(a, b)| (s.n as f64, (a + b) as f64)))
        .collect();
    if !host.is_empty() {
        add_fit("host bytes (scene + renderer)", host);
    }
    add_fit(
        "GPU buffer bytes",
        sizes
            .iter()
            .map(|s| (s.n as f64, s.gpu_buffers as f64))
            .collect(),
    );

    let marks = marks::marks(sizes, &k, floor_k, row_k, &memory, gpu.draws_nothing());
    let mut row = Table::new(&[
        "n",
        "static_cpu_ms_in_a_row",
        "floor_cpu_ms_in_a_row",
        "static_cpu_ms_interleaved",
        "floor_cpu_ms_interleaved",
        "static_reused_cpu_ms_in_a_row",
        "static_reused_cpu_ms_interleaved",
    ]);
    for s in sizes {
        row.push(vec![
            s.n.to_string(),
            format!("{:.4}", s.in_a_row[0].cpu_ms()),
            format!("{:.4}", s.in_a_row[1].cpu_ms()),
            format!("{:.4}", s.m[0].cpu_ms()),
            format!("{:.4}", s.floor.cpu_ms()),
            format!("{:.4}", s.reused[0].cpu_ms()),
            format!("{:.4}", s.reused[1].cpu_ms()),
        ]);
    }
    let mut notes = Vec::new();
    if let Some(big) = sizes.iter().max_by_key(|s| s.n) {
        for m in &big.m {
            let p = m.cpu_parts();
            // The submit (the last part) is counted apart from the CPU time (on GL it holds
            // the driver's rendering): the largest part is one of the others.
            let (i, ms) = p[..p.len() - 1]
                .iter()
                .enumerate()
                .fold(
                    (0, f64::MIN),
                    |b, (i, x)| if *x > b.1 { (i, *x) } else { b },
                );
            notes.push(format!(
                "At {} entities, {}: the largest part of the {} ms CPU is {} ({} ms).",
                big.n,
                m.name,
                num(m.cpu_ms()),
                ab::CPU_PARTS[i],
                num(ms)
            ));
        }
    }
    for s in sizes {
        let (on, off) = (&s.m[3], &s.m[4]);
        notes.push(format!(
            "Behind a wall, {} cubes: occlusion culling draws {} of {} instances (without it \
             {}); the frame takes {}× the time of the one without it (pair median), its GPU \
             {} ms against {} ms; cull costs {} ms of CPU against {} ms.",
            s.n,
            on.last().visible,
            s.n + 1,
            off.last().visible,
            num(ab::ratio(off, on)),
            num(on.gpu_ms()),
            num(off.gpu_ms()),
            num(on.median_of(|f| f.cpu_parts.cull_ms)),
            num(off.median_of(|f| f.cpu_parts.cull_ms)),
        ));
    }
    for s in sizes {
        if let Some(r) = &s.floor_rasterized {
            notes.push(format!(
                "{} cubes: on this backend the engine writes each fragment's depth (the \
                 rasterized depth loses reversed-Z's precision), and so does the floor it is \
                 measured against; the floor with the rasterized depth takes {} ms ({}× the \
                 floor's time), the engine {}× that.",
                s.n,
                num(r.wall_ms()),
                num(ab::ratio(&s.floor, r)),
                num(ab::ratio(r, &s.m[0])),
            ));
        }
    }
    notes.push(
        "Host memory is the Rust heap's growth (a counting global allocator) while the static \
         scene was built and run (World, gathered frame, instance slots) and while its \
         renderer drew the first frame (batch plan, staging, wgpu's bookkeeping); the C \
         driver's memory (Mesa) is not in it. GPU bytes are the renderer's live buffers \
         (`Renderer::gpu_bytes`), attachments apart. Figures per entity include each \
         run's fixed costs, which the exponents show."
            .into(),
    );
    let mut speed = Table::new(&["when", "latency_ns", "copy_gb_s"]);
    for (when, m) in ["start", "end"].iter().zip(&memory) {
        speed.push(vec![
            (*when).to_owned(),
            num(m.latency_ns),
            num(m.copy_gb_s),
        ]);
    }
    let mut tables = vec![
        ("Per N and mode (medians)".into(), md),
        (
            "How each cost grows with N (log-log fit)".into(),
            fit.clone(),
        ),
    ];
    tables.push((
        "The static frame alone, frames in a row, and interleaved with the other modes (CPU ms, medians)"
            .into(),
        row.clone(),
    ));
    tables.push((
        "Memory speed at the start and the end of the run (absolute CPU times follow it)".into(),
        speed.clone(),
    ));
    let mut csv = vec![
        ("scale".into(), table),
        ("scale_fit".into(), fit),
        ("scale_in_a_row".into(), row),
        ("scale_memory".into(), speed),
    ];
    if let Some((n, rows)) = pauses {
        let t = idle::table(*n, rows);
        tables.push((
            "The dynamic mode's scene systems after a pause (no rendering; medians)".into(),
            t.clone(),
        ));
        csv.push(("scale_pause".into(), t));
        let in_suite = sizes.iter().find(|s| s.n == *n).map_or(f64::NAN, |s| {
            s.m[1].median_of(|f| {
                let p = &f.cpu_parts;
                p.propagate_ms + p.bounds_ms + p.cull_ms + p.gather_ms
            })
        });
        notes.extend(idle::note(*n, rows, in_suite));
    }
    SuiteReport {
        suite: "scale".into(),
        device: device_line(gpu),
        context: format!(
            "{} Memory: {} at the start, {} at the end (CPU times in ms scale with it on a \
             shared machine; ratios within the run do not).",
            context_line(gpu, o),
            memory[0].describe(),
            memory[1].describe()
        ),
        tables,
        csv,
        marks,
        notes,
    }
}

/// The Markdown form of the main table: fewer columns, short numbers.
fn markdown(t: &Table) -> Table {
    let keep = [
        ("n", "N"),
        ("mode", "mode"),
        ("cpu_ms", "CPU ms"),
        ("propagate_ms", "propagate"),
        ("bounds_ms", "bounds"),
        ("cull_ms", "cull"),
        ("gather_ms", "gather"),
        ("batch_ms", "batch"),
        ("upload_ms", "upload"),
        ("encode_ms", "encode"),
        ("submit_ms", "submit"),
        ("gpu_ms", "GPU ms"),
        ("first_frame_cpu_ms", "1st frame CPU ms"),
        ("second_frame_cpu_ms", "2nd frame CPU ms"),
        ("draw_calls", "draws"),
        ("visible", "visible"),
        ("bytes_uploaded", "uploaded B"),
        ("order_bytes", "order B"),
        ("host_bytes_per_entity", "host B/entity"),
        ("gpu_buffer_bytes_per_entity", "GPU B/entity"),
        ("floor_ms", "floor ms"),
        ("floor_cpu_ms", "floor CPU ms"),
        ("engine_over_floor", "engine ÷ floor"),
    ];
    let idx: Vec<usize> = keep
        .iter()
        .map(|(c, _)| t.columns.iter().position(|x| x == c).expect("a column"))
        .collect();
    let heads: Vec<&str> = keep.iter().map(|(_, h)| *h).collect();
    let mut out = Table::new(&heads);
    for r in &t.rows {
        out.push(
            idx.iter()
                .map(|&i| {
                    r[i].parse::<f64>()
                        .map_or(r[i].clone(), |x| if i < 2 { r[i].clone() } else { num(x) })
                })
                .collect(),
        );
    }
    out
}

/// CPU time per frame against N, one curve per mode, GPU time dashed.
pub fn plot(report: &SuiteReport, path: &Path) -> R<()> {
    let Some((_, t)) = report.csv.first() else {
        return Ok(());
    };
    let col = |name: &str| t.columns.iter().position(|c| c == name).expect("a column");
    let (n, mode, cpu, gpu) = (col("n"), col("mode"), col("cpu_ms"), col("gpu_ms"));
    let mut curves = Vec::new();
    for (i, m) in MODES.iter().enumerate() {
        let pts = |c: usize| -> Vec<(f64, f64)> {
            t.rows
                .iter()
                .filter(|r| r[mode] == *m)
                .filter_map(|r| Some((r[n].parse().ok()?, r[c].parse().ok()?)))
                .collect()
        };
        curves.push(Curve {
            name: format!("CPU, {m}"),
            points: pts(cpu),
            color: i,
            dashed: false,
        });
        curves.push(Curve {
            name: format!("GPU, {m}"),
            points: pts(gpu),
            color: i,
            dashed: true,
        });
    }
    let floor: Vec<(f64, f64)> = t
        .rows
        .iter()
        .filter(|r| r[mode] == MODES[0])
        .filter_map(|r| Some((r[n].parse().ok()?, r[col("floor_ms")].parse().ok()?)))
        .collect();
    curves.push(Curve {
        name: "bare-wgpu floor, whole frame".into(),
        points: floor,
        color: MODES.len(),
        dashed: false,
    });
    let title = format!(
        "ms per frame against entities (log-log) — {}",
        report.device
    );
    plot::loglog(path, &title, ("entities", "ms per frame"), &curves)
}
