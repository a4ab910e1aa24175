//! The scale suite's pass/short marks against the targets.

use super::super::MemorySpeed;
use super::super::ab::{self, Measured};
use super::super::report::{Mark, num};
use super::{MODES, Size};

/// The marks: the CPU, memory and engine ÷ floor targets at the sizes measured, and the
/// growth exponents `k` (one per mode) with the floor's `floor_k`, and those of the static
/// mode and the floor in frames in a row (`row_k`), which the static growth mark quotes.
/// `memory` (the start and the end of the run) is quoted beside the absolute CPU targets.
/// On the noop backend (`draws_nothing`) the marks that need a GPU's work or memory are
/// `n/a`: the CPU marks there are the engine's and wgpu-core's own share of the frame.
pub(super) fn marks(
    sizes: &[Size],
    k: &[f64],
    floor_k: f64,
    row_k: [f64; 2],
    memory: &[MemorySpeed; 2],
    draws_nothing: bool,
) -> Vec<Mark> {
    let mut marks = Vec::new();
    let at = |n: usize| sizes.iter().find(|s| s.n == n);
    marks.push(match at(10_000) {
        Some(s) => Mark {
            claim: "10k dynamic entities: CPU frame preparation".into(),
            target: "≤ 1 ms".into(),
            measured: format!(
                "{} ms (memory: {} ns per random read at the start, {} ns at the end)",
                num(s.m[1].cpu_ms()),
                num(memory[0].latency_ns),
                num(memory[1].latency_ns)
            ),
            pass: Some(s.m[1].cpu_ms() <= 1.0),
        },
        None => not_measured("10k dynamic entities: CPU frame preparation", "≤ 1 ms"),
    });
    // Judged on the engine's default settings, which leave a still frame's image in its
    // targets, and on the slower of two measurements: frames in a row (as an app runs a still
    // scene) and interleaved with the dynamic mode. Beside it, the frame drawn every time (as
    // where the targets change each frame: a compositor's swapchain images) and the floor's.
    marks.push(match at(100_000) {
        Some(s) => {
            let (row, mixed) = (s.reused[0].cpu_ms(), s.reused[1].cpu_ms());
            let frames = s.reused[0].samples.len() + s.reused[1].samples.len();
            Mark {
                claim: "100k static entities: CPU per frame after the first".into(),
                target: "≤ 0.1 ms".into(),
                measured: format!(
                    "{} ms in a row, {} ms interleaved, the still frame left in its targets \
                     ({} of {frames} frames reused; first frame {} ms). Drawn every frame: {} \
                     ms in a row, {} ms interleaved; the bare-wgpu floor records it in {} ms \
                     in a row, {} ms interleaved",
                    num(row),
                    num(mixed),
                    s.reused[0].reused_frames() + s.reused[1].reused_frames(),
                    num(s.first_cpu_ms[0]),
                    num(s.in_a_row[0].cpu_ms()),
                    num(s.m[0].cpu_ms()),
                    num(s.in_a_row[1].cpu_ms()),
                    num(s.floor.cpu_ms())
                ),
                pass: Some(row.max(mixed) <= 0.1),
            }
        }
        None => not_measured(
            "100k static entities: CPU per frame after the first",
            "≤ 0.1 ms",
        ),
    });
    // Per entity between the two largest sizes: what one more entity costs, fixed costs apart.
    let marginal = |f: &dyn Fn(&Size) -> Option<f64>| -> Option<f64> {
        let mut by_n: Vec<&Size> = sizes.iter().collect();
        by_n.sort_by_key(|s| s.n);
        let [.., a, b] = by_n[..] else { return None };
        Some((f(b)? - f(a)?) / (b.n - a.n) as f64)
    };
    let host_marginal = marginal(&|s| s.host_bytes.map(|(a, b)| (a + b) as f64));
    let gpu_marginal = marginal(&|s| Some(s.gpu_buffers as f64));
    let also = |m: Option<f64>| {
        m.map_or(String::new(), |m| {
            format!("; {} B per added entity", num(m))
        })
    };
    if let Some(big) = sizes.iter().max_by_key(|s| s.n) {
        let label = if big.n == 100_000 {
            "100k".to_owned()
        } else {
            format!("{} (largest run)", big.n)
        };
        marks.push(match big.host_bytes {
            Some((a, _)) if draws_nothing => Mark {
                claim: format!("{label} entities: engine host memory per entity"),
                target: "≤ 1024 B".into(),
                measured: format!(
                    "not the engine's alone on the noop backend, which keeps a GPU's buffers \
                     in host memory (World and gather {} B)",
                    num(a as f64 / big.n as f64)
                ),
                pass: None,
            },
            Some((a, b)) => {
                let per = (a + b) as f64 / big.n as f64;
                Mark {
                    claim: format!("{label} entities: engine host memory per entity"),
                    target: "≤ 1024 B".into(),
                    measured: format!(
                        "{} B (World and gather {} B, renderer {} B){}",
                        num(per),
                        num(a as f64 / big.n as f64),
                        num(b as f64 / big.n as f64),
                        also(host_marginal)
                    ),
                    pass: Some(per <= 1024.0),
                }
            }
            None => not_measured(
                "host memory per entity (no counting allocator in this program)",
                "≤ 1024 B",
            ),
        });
        let per = big.gpu_buffers as f64 / big.n as f64;
        marks.push(Mark {
            claim: format!("{label} entities: GPU buffer bytes per entity"),
            target: "≤ 256 B".into(),
            measured: format!("{} B{}", num(per), also(gpu_marginal)),
            pass: Some(per <= 256.0),
        });
    }
    for n in [1_000, 10_000] {
        let claim = format!("{n} cubes, static: engine frame ÷ the bare-wgpu floor's");
        if draws_nothing {
            let measured = at(n).map_or_else(
                || "not measured in this run".to_owned(),
                |s| {
                    format!(
                        "no GPU work on the noop backend (CPU alone: the engine's {} ms, the \
                         floor's {} ms)",
                        num(s.m[0].cpu_ms()),
                        num(s.floor.cpu_ms())
                    )
                },
            );
            marks.push(Mark {
                claim,
                target: "≤ 1.1".into(),
                measured,
                pass: None,
            });
            marks.push(Mark {
                claim: format!(
                    "{n} cubes, static: engine GPU time ÷ the floor's (timestamps, passes only)"
                ),
                target: "≤ 1.1".into(),
                measured: "no GPU work on the noop backend".into(),
                pass: None,
            });
            continue;
        }
        marks.push(match at(n) {
            Some(s) => ratio_mark(
                claim,
                ab::ratio(&s.floor, &s.m[0]),
                s.m[0].wall_ms(),
                s.floor.wall_ms(),
            ),
            None => not_measured(&claim, "≤ 1.1"),
        });
        // The measure: GPU time alone, both by timestamps around their passes (the
        // whole frame above adds each side's CPU work, waits and readbacks).
        let claim =
            format!("{n} cubes, static: engine GPU time ÷ the floor's (timestamps, passes only)");
        let timed = |m: &Measured| m.last().gpu_timer == "timestamp";
        // Only the pairs whose timestamps bracket both frames' work as their variants' usually
        // do (`ab::MIN_GPU_SPAN`); with fewer than a quarter of the pairs left, the measure
        // says nothing.
        let span = format!("{:.0} %", 100.0 * ab::MIN_GPU_SPAN);
        marks.push(match at(n) {
            Some(s) if timed(&s.floor) && timed(&s.m[0]) => {
                let (kept, all) = (ab::gpu_pairs(&s.floor, &s.m[0]), s.floor.samples.len());
                let (engine_ms, floor_ms) = (s.m[0].gpu_ms(), s.floor.gpu_ms());
                if 4 * kept < all {
                    Mark {
                        claim,
                        target: "≤ 1.1".into(),
                        measured: format!(
                            "not comparable here: the timestamps span {span} of their usual \
                             share of both frames in {kept} of {all} pairs ({} ms ÷ {} ms)",
                            num(engine_ms),
                            num(floor_ms)
                        ),
                        pass: None,
                    }
                } else {
                    let r = ab::gpu_ratio(&s.floor, &s.m[0]);
                    // The medians of the pairs the ratio counts.
                    let (floor_ms, engine_ms) = ab::gpu_pair_medians(&s.floor, &s.m[0]);
                    let mut mark = ratio_mark(claim, r, engine_ms, floor_ms);
                    if kept < all {
                        mark.measured += &format!(
                            "; {kept} of {all} pairs, where the timestamps span {span} of \
                             their usual share of both frames"
                        );
                    }
                    mark
                }
            }
            Some(_) => Mark {
                claim,
                target: "≤ 1.1".into(),
                measured: "not measured: the device has no timestamp queries".into(),
                pass: None,
            },
            None => not_measured(&claim, "≤ 1.1"),
        });
    }
    if sizes.len() >= 2 {
        for (i, mode) in MODES.iter().enumerate().skip(1) {
            marks.push(Mark {
                claim: format!("{mode} CPU cost grows linearly or better"),
                target: "exponent ≤ 1.1".into(),
                measured: format!("{:.2}", k[i]),
                pass: Some(k[i] <= 1.1),
            });
        }
        // The floor's frame is the same work at every N, yet its time grows with N: the
        // other modes' memory traffic between its frames, and on a software GPU the
        // rasterizer's larger frames, leave colder caches. Interleaved, the engine's frame
        // and the floor's meet the same caches at each N, so the engine's growth is judged
        // beyond the floor's there. In a row (quoted), the engine's smaller frames can stay
        // in a cache the floor's do not, so there the two part at small N.
        marks.push(Mark {
            claim: "static CPU cost does not grow with N".into(),
            target: "exponent ≤ the bare-wgpu floor's + 0.2".into(),
            measured: format!(
                "{:.2} (the floor's, the same work at every N: {floor_k:.2}); frames in a \
                 row {:.2} (the floor's {:.2})",
                k[0], row_k[0], row_k[1]
            ),
            pass: Some(k[0] - floor_k <= 0.2),
        });
    }
    marks
}

/// An engine ÷ floor mark against 1.1: the pair-median ratio `r`, and the two medians.
fn ratio_mark(claim: String, r: f64, engine_ms: f64, floor_ms: f64) -> Mark {
    Mark {
        claim,
        target: "≤ 1.1".into(),
        measured: format!("{} ({} ms ÷ {} ms)", num(r), num(engine_ms), num(floor_ms)),
        pass: Some(r <= 1.1),
    }
}

fn not_measured(claim: &str, target: &str) -> Mark {
    Mark {
        claim: claim.into(),
        target: target.into(),
        measured: "not measured in this run (--quick stops at 10k; a test runs smaller sizes)"
            .into(),
        pass: None,
    }
}
