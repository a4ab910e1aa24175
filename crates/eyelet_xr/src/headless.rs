//! The headless runner: drives a scene with the [`MockHeadset`] for a number of frames,
//! renders each with eyelet_render, and writes what a user would have seen.
//!
//! Each frame is one [`FrameLoop::step`]; after it the mock's read-back images and the
//! statistics are written:
//!
//! - `DIR/frame_NNNN_left.png`, `DIR/frame_NNNN_right.png` (frames from 0, 4 digits);
//! - `DIR/stats.json`: a JSON array with one [`FrameStats`] object per frame, numbered like
//!   the images.

use std::path::{Path, PathBuf};

use bevy_ecs::schedule::Schedule;
use bevy_ecs::world::World;
use eyelet_render::{EyeImage, FrameStats, GpuContext, RendererSettings};

use crate::{FrameLoop, MockHeadset, Step, XrError};

/// The path of frame `frame`'s image of one eye (`"left"` or `"right"`) under `dir`.
#[must_use]
pub fn image_path(dir: &Path, frame: u64, eye: &str) -> PathBuf {
    dir.join(format!("frame_{frame:04}_{eye}.png"))
}

/// The path of the statistics file under `dir`.
#[must_use]
pub fn stats_path(dir: &Path) -> PathBuf {
    dir.join("stats.json")
}

/// Runs `frames` frames of `world` with `headset` and writes the eye images and
/// `stats.json` into `out_dir` (created if missing). Returns the statistics written. Stops
/// early when the headset's session ends (a replayed recording runs out, a scripted
/// EXITING); `frames == 0` runs until then.
///
/// `world` must hold the scene resources ([`eyelet_scene::init_scene`]) and `schedule` the
/// scene systems ([`eyelet_scene::add_scene_systems`]) after any user systems.
pub fn run(
    gpu: &GpuContext,
    world: &mut World,
    schedule: &mut Schedule,
    headset: &mut MockHeadset,
    frames: u64,
    out_dir: &Path,
) -> Result<Vec<FrameStats>, XrError> {
    let mut frame_loop = FrameLoop::new(gpu, RendererSettings::default());
    run_loop(&mut frame_loop, world, schedule, headset, frames, out_dir)
}

/// [`run`] with a frame loop the caller set up (its renderer settings, a recorder, which
/// this finishes at the end).
pub fn run_loop(
    frame_loop: &mut FrameLoop,
    world: &mut World,
    schedule: &mut Schedule,
    headset: &mut MockHeadset,
    frames: u64,
    out_dir: &Path,
) -> Result<Vec<FrameStats>, XrError> {
    std::fs::create_dir_all(out_dir).map_err(|source| XrError::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;
    // Not `with_capacity(frames)`: the count comes from the command line.
    let mut all = Vec::new();
    let mut i = 0;
    while frames == 0 || i < frames {
        // Long runs show progress (about ten lines in all).
        if frames >= 100 && i % (frames / 10) == 0 {
            eprintln!("frame {i}/{frames}");
        }
        i += 1;
        let stats = match frame_loop.step(world, schedule, headset, None)? {
            Step::Rendered(stats) => stats,
            Step::Skipped(_) => continue,
            Step::Exit => break,
        };
        let n = stats.frame;
        if let Some([left, right]) = headset.images() {
            write_png(&image_path(out_dir, n, "left"), left)?;
            write_png(&image_path(out_dir, n, "right"), right)?;
        }
        all.push(stats);
    }
    if let Some(recorder) = frame_loop.take_recorder() {
        recorder.finish()?;
    }
    let path = stats_path(out_dir);
    let json = serde_json::to_string_pretty(&all)?;
    std::fs::write(&path, json + "\n").map_err(|source| XrError::Io { path, source })?;
    Ok(all)
}

fn write_png(path: &Path, image: &EyeImage) -> Result<(), XrError> {
    image::save_buffer(
        path,
        image.rgba8.as_flattened(),
        image.width,
        image.height,
        image::ExtendedColorType::Rgba8,
    )
    .map_err(|source| XrError::Image {
        path: path.to_path_buf(),
        source,
    })
}
