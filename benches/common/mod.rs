//! What the benchmarks share: one device per bench binary, criterion's settings, the scenes,
//! and the *floor* — a bare-wgpu renderer drawing the same triangles as the engine, shaded
//! alike, with the least a stereo frame needs, so `engine / floor` is what the engine's
//! work costs.
//!
//! Every claim a benchmark makes is a ratio of two measurements taken in one run (these
//! machines are shared and noisy). Within a criterion group, the benchmarks with the same
//! parameter are compared with the one whose function name is in [`BASELINES`];
//! `examples/bench_report.rs` turns that into `out/bench/bench.csv` and `bench.png`.

#![allow(dead_code)] // each bench binary uses its own part of this module

use std::time::Duration;

use criterion::Criterion;
use eyelet_render::{EyeTextures, GpuContext, Renderer, RendererSettings, StereoMode, read_eyes};

/// Function names that are the baseline of the benchmarks beside them (same group, same
/// parameter). `examples/bench_report.rs` keeps the same list.
pub const BASELINES: [&str; 6] = ["floor", "two_pass", "static", "off", "near_to_far", "gpu"];

/// Eye images are this many pixels a side (DESIGN.md: at most 256).
pub const EYE_SIZE: u32 = 256;

/// The clear colour of every target (the floor's, magenta): a pixel that differs from it
/// is covered.
pub use eyelet::bench::floor::CLEAR;

/// The one device of this bench binary (many GL/EGL instances in one process are fragile),
/// on the backend `WGPU_BACKEND` names. Panics with the renderer's message (which says what to
/// install) when there is no adapter: a benchmark never passes without a GPU.
#[must_use]
pub fn context() -> GpuContext {
    match GpuContext::headless() {
        Ok(ctx) => {
            eprintln!(
                "bench device: {} on {} (multiview feature: {}, multiview used under Auto: {}{})",
                ctx.caps.adapter_name,
                ctx.backend_name(),
                ctx.caps.multiview_feature,
                ctx.caps.multiview,
                ctx.caps
                    .multiview_broken
                    .as_deref()
                    .map(|why| format!("; {why}"))
                    .unwrap_or_default(),
            );
            ctx
        }
        Err(e) => panic!("benchmarks need a GPU adapter: {e}"),
    }
}

/// Criterion with short defaults fit for slow software GPUs: 1 s warm-up, 3 s measurement,
/// 20 samples of equal iteration counts. Command-line options (`--measurement-time`, a filter,
/// `--test`) override them; `cargo test --all-targets` runs each benchmark once.
#[must_use]
pub fn criterion() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .sample_size(20)
        .configure_from_args()
}

/// A criterion group name that carries the backend, so runs on Vulkan and GL sit side by side
/// in `target/criterion` (`engine_vs_floor_vulkan`, `engine_vs_floor_gl`).
#[must_use]
pub fn group_name(topic: &str, ctx: &GpuContext) -> String {
    format!("{topic}_{}", ctx.backend_name())
}

/// The 2-layer sRGB eye texture every benchmark draws into.
#[must_use]
pub fn eyes(ctx: &GpuContext) -> EyeTextures {
    EyeTextures::new(ctx, EYE_SIZE, EYE_SIZE, wgpu::TextureFormat::Rgba8UnormSrgb)
        .expect("256 × 256 eye textures")
}

/// A renderer that blocks until the GPU is done (a benchmark times the whole frame), draws
/// every frame (none is left in its targets), clears to [`CLEAR`], and draws the eyes as
/// `stereo` says.
#[must_use]
pub fn renderer(ctx: &GpuContext, stereo: StereoMode) -> Renderer {
    Renderer::new(
        ctx,
        RendererSettings {
            clear_color: CLEAR,
            sample_count: 1,
            stereo,
            wait_for_gpu: true,
            // Every frame drawn: a still scene's frames are what the benchmarks time.
            reuse_still_frames: false,
            ..RendererSettings::default()
        },
    )
}

/// Prints what the engine's frame `stats` drew and where its time went (after a warm frame).
pub fn describe(what: &str, stats: &eyelet_render::FrameStats) {
    eprintln!(
        "{what}: {} pass(es), {} draw call(s), {} instance(s), {} light(s), {} texture bind(s); \
         {:.2} ms CPU to submit, GPU {} ms ({})",
        stats.passes,
        stats.draw_calls,
        stats.instances,
        stats.lights,
        stats.texture_binds,
        stats.cpu_ms,
        stats.gpu_ms.map_or("?".into(), |ms| format!("{ms:.2}")),
        stats.gpu_timer
    );
}

/// The pixels of both eyes that differ from [`CLEAR`] (after one frame drawn into `eyes`).
#[must_use]
pub fn covered_pixels(ctx: &GpuContext, eyes: &EyeTextures) -> usize {
    let images = read_eyes(ctx, &eyes.texture).expect("read the eyes back");
    images
        .iter()
        .flat_map(|image| image.rgba8.iter())
        .filter(|p| **p != [255, 0, 255, 255])
        .count()
}

#[allow(unused_imports)] // not every bench binary draws the floor
pub use eyelet::bench::floor::{Floor, Order};

/// Asserts that two renderings cover the same pixels (within 1% of the covered area), so
/// they draw the same triangles (the engine and the floor, multiview and two passes): the
/// frame to check must be the last thing drawn into each of `a` and `b`.
pub fn assert_same_coverage(ctx: &GpuContext, what: &str, a: &EyeTextures, b: &EyeTextures) {
    let (ca, cb) = (covered_pixels(ctx, a), covered_pixels(ctx, b));
    assert!(
        ca > 0 && ca.abs_diff(cb) * 100 <= ca.max(cb),
        "{what}: one covers {ca} pixels, the other {cb}: they do not draw the same triangles"
    );
}
