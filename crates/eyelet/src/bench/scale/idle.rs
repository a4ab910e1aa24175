//! The same CPU work after different pauses: what a frame's preparation costs depends on how
//! long ago the previous one touched the data.
//!
//! On this machine the GPU is software: a 10k-cube stereo frame keeps lavapipe or llvmpipe
//! busy for tens of milliseconds, and the engine's next frame starts only after it. By then
//! the scene's data (transforms, bounds, draw items, a few hundred bytes per entity) has
//! left the CPU's caches, so every stage pays memory latency on every entity. A headset's
//! frame is 11.1 ms at 90 Hz, and a hardware GPU does not run on the CPU's cores.
//!
//! This measures the scene systems (propagate, bounds, cull, gather) of the dynamic scene
//! (every transform changes every frame), with no rendering at all, after a pause of 0 ms,
//! of one 90 Hz frame, and of one software-GPU frame (the dynamic mode's measured wall time)
//! before each frame, the pauses interleaved frame by frame. The renderer's own share
//! (upload, encode) cannot be measured this way: it needs the GPU frame it submits.

use std::time::Duration;

use eyelet_scene::SceneTimings;

use super::super::ab::{Frames, median};
use super::super::report::{Table, num};
use super::super::scenes;

/// A 90 Hz headset's frame period, milliseconds.
pub(super) const HEADSET_FRAME_MS: f64 = 1000.0 / 90.0;

/// The scene systems' medians after one pause.
pub(super) struct AfterPause {
    /// The pause before each frame, milliseconds.
    pub pause_ms: f64,
    /// Medians: propagate, bounds, cull, gather, and their sum per frame.
    pub parts: [f64; 5],
}

/// Measures `n` moving cubes' scene systems after each of `pauses_ms` (interleaved: frame
/// `i` pauses `pauses_ms[i % len]`), `frames` per pause.
pub(super) fn measure(n: usize, pauses_ms: &[f64], frames: Frames) -> Vec<AfterPause> {
    let mut scene = scenes::block_scene(n, |_| false);
    let mut laps: Vec<Vec<[f64; 5]>> = vec![Vec::new(); pauses_ms.len()];
    let per = frames.warm_up + frames.measured;
    for f in 0..per * pauses_ms.len() {
        let which = f % pauses_ms.len();
        std::thread::sleep(Duration::from_secs_f64(pauses_ms[which] / 1e3));
        scenes::move_all(&mut scene.world, f as u64);
        scene.update();
        // As a frame loop ends a frame (see `SceneRun`).
        scene.world.clear_trackers();
        let t = *scene.world.resource::<SceneTimings>();
        if f / pauses_ms.len() >= frames.warm_up {
            laps[which].push([
                t.propagate_ms,
                t.bounds_ms,
                t.cull_ms,
                t.gather_ms,
                t.total_ms(),
            ]);
        }
    }
    pauses_ms
        .iter()
        .zip(&laps)
        .map(|(&pause_ms, l)| AfterPause {
            pause_ms,
            parts: std::array::from_fn(|k| median(l.iter().map(|p| p[k]))),
        })
        .collect()
}

/// The table of [`measure`]'s results: one row per pause, the last column each sum over the
/// first row's (no pause).
pub(super) fn table(n: usize, rows: &[AfterPause]) -> Table {
    let mut t = Table::new(&[
        "n",
        "pause_ms",
        "propagate_ms",
        "bounds_ms",
        "cull_ms",
        "gather_ms",
        "scene_ms",
        "over_no_pause",
    ]);
    let base = rows.first().map_or(f64::NAN, |r| r.parts[4]);
    for r in rows {
        let mut row = vec![n.to_string(), format!("{:.1}", r.pause_ms)];
        row.extend(r.parts.iter().map(|x| format!("{x:.4}")));
        row.push(format!("{:.2}", r.parts[4] / base));
        t.push(row);
    }
    t
}

/// One sentence on what the pauses did; `in_suite_ms` is the same systems' time in the
/// suite's dynamic mode, whose frames take turns with the other modes'.
pub(super) fn note(n: usize, rows: &[AfterPause], in_suite_ms: f64) -> Option<String> {
    let [none, headset, gpu] = rows else {
        return None;
    };
    Some(format!(
        "The dynamic mode's scene systems again ({n} moving cubes, no rendering, the pauses \
         interleaved): {} ms with no pause, {} ms after a 90 Hz headset's {} ms frame, {} ms \
         after the {} ms one software-GPU frame takes here ({}× the no-pause time); {} ms in \
         the suite, where the modes take turns. The rest of the dynamic mode's CPU time is \
         the renderer's.",
        num(none.parts[4]),
        num(headset.parts[4]),
        num(headset.pause_ms),
        num(gpu.parts[4]),
        num(gpu.pause_ms),
        num(gpu.parts[4] / none.parts[4]),
        num(in_suite_ms),
    ))
}
