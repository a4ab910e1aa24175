//! The headless runner: drives a scene with the [`MockHeadset`] for a number of frames,
//! renders each with eyelet_render, and writes what a user would have seen.
//!
//! Per frame, in the order of DESIGN.md's frame: the headset predicts the views
//! (`begin_frame`), which are written into the world as [`StereoView`], [`Hands`] and
//! [`FrameTime`]; the schedule runs (user systems, then the scene systems up to gather); the
//! renderer draws the [`GatheredFrame`] into the headset's eye targets; the headset reads
//! them back (`end_frame`); the frame's [`FrameStats`] go into the world as a resource; the
//! images and statistics are written:
//!
//! - `DIR/frame_NNNN_left.png`, `DIR/frame_NNNN_right.png` (frames from 0, 4 digits);
//! - `DIR/stats.json`: a JSON array with one [`FrameStats`] object per frame, numbered like
//!   the images.

use std::path::{Path, PathBuf};
use std::time::Instant;

use bevy_ecs::schedule::Schedule;
use bevy_ecs::world::World;
use eyelet_render::{EyeImage, FrameStats, GpuContext, Renderer, RendererSettings};
use eyelet_scene::{GatheredFrame, SceneAssets, SceneTimings, StereoView};

use crate::{FrameTime, Hands, Headset, MockHeadset, XrError};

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
/// `stats.json` into `out_dir` (created if missing). Returns the statistics written.
///
/// `world` must hold the scene resources ([`eyelet_scene::init_scene`]) and `schedule` the
/// scene systems ([`eyelet_scene::add_scene_systems`]) after any user systems; the runner
/// writes [`StereoView`], [`Hands`] and [`FrameTime`] before each run of the schedule.
pub fn run(
    gpu: &GpuContext,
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
    let mut renderer = Renderer::new(gpu, RendererSettings::default());
    // Not `with_capacity(frames)`: the count comes from the command line.
    let mut all = Vec::new();
    for i in 0..frames {
        // Long runs show progress (about ten lines in all).
        if frames >= 100 && i % (frames / 10) == 0 {
            eprintln!("frame {i}/{frames}");
        }
        let Some(stats) = frame(world, schedule, headset, &mut renderer)? else {
            continue;
        };
        let n = stats.frame;
        if let Some([left, right]) = headset.images() {
            write_png(&image_path(out_dir, n, "left"), left)?;
            write_png(&image_path(out_dir, n, "right"), right)?;
        }
        all.push(stats);
    }
    let path = stats_path(out_dir);
    let json = serde_json::to_string_pretty(&all)?;
    std::fs::write(&path, json + "\n").map_err(|source| XrError::Io { path, source })?;
    Ok(all)
}

/// One frame: predict, update, render, read back. `None` when the headset skipped the
/// frame (nothing rendered); otherwise the frame's statistics, numbered as the headset
/// numbered the frame, with `cpu_ms` covering the schedule's run and the render (parts in
/// `cpu_parts`), and also inserted into `world` as its [`FrameStats`] resource.
pub fn frame(
    world: &mut World,
    schedule: &mut Schedule,
    headset: &mut impl Headset,
    renderer: &mut Renderer,
) -> Result<Option<FrameStats>, XrError> {
    let Some(views) = headset.begin_frame()? else {
        schedule.run(world);
        headset.end_frame()?;
        // Nothing is lost: the renderer compares the gathered frame's change stamps, which
        // keep this frame's changes for the next rendered one.
        return Ok(None);
    };
    world.insert_resource::<StereoView>(views.view);
    world.insert_resource::<Hands>(views.hands);
    world.insert_resource::<FrameTime>(views.time);
    let start = Instant::now();
    schedule.run(world);
    let schedule_ms = start.elapsed().as_secs_f64() * 1e3;
    let gathered = world
        .get_resource::<GatheredFrame>()
        .ok_or(XrError::MissingScene)?;
    let assets = SceneAssets::from_world(world).ok_or(XrError::MissingScene)?;
    let mut stats = renderer
        .render(gathered, &assets, headset.eye_targets())?
        .clone();
    headset.end_frame()?;
    let timings = world.get_resource::<SceneTimings>().copied();
    stats.add_scene_time(schedule_ms, &timings.unwrap_or_default());
    stats.frame = views.time.frame;
    world.insert_resource(stats.clone());
    Ok(Some(stats))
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
