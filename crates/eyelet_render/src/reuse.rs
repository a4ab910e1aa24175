//! Reuse: a frame whose image is the one its targets already hold draws nothing.
//!
//! Why: a still scene before a still head (a desktop view left open, a system test's
//! pause, a menu) renders the same pixels frame after frame. Recording and submitting its
//! passes is most of such a frame's CPU time (wgpu's pass set-up and validation, however
//! few the draws), and all of its GPU time.
//!
//! A frame's image follows from its draws (the plan's batches and pipeline keys), what the
//! GPU buffers and textures hold, the settings, the attachments and the targets. The
//! renderer already tracks each of them for its own sake: the plan counts the builds that
//! did anything, every upload counts the bytes it wrote, the attachments say when they were
//! made again. So the frame after a drawn one is the same image when the plan did nothing,
//! no byte was written, no pipeline or attachment was made, and the settings and targets
//! are the last ones; the targets must also keep what was drawn in them
//! ([`EyeTargets::keeps_image`]). Conservative: a change that leaves the image as it was
//! (a stamp that moved, a light list written with the same entries) still draws, and so do
//! targets whose views were made again, even of the same textures (views are compared by
//! identity).

use std::time::Instant;

use eyelet_scene::GatheredFrame;

use crate::{CpuParts, EyeTargets, FrameStats, GpuBytes, RendererSettings};

/// What was last drawn, and where.
#[derive(Debug, Default)]
pub(crate) struct LastImage {
    drawn: Option<Drawn>,
}

/// The targets, settings and plan of the last drawn frame. The views are kept (a clone of
/// a view is a reference), so their identity cannot pass to another texture while held.
#[derive(Debug)]
struct Drawn {
    colour: [wgpu::TextureView; 3],
    depth: Option<[wgpu::TextureView; 3]>,
    settings: RendererSettings,
    plan_changes: u64,
}

/// The views of `targets`, in a fixed order: both layers, then both together.
fn views(layers: &[wgpu::TextureView; 2], array: &wgpu::TextureView) -> [wgpu::TextureView; 3] {
    [layers[0].clone(), layers[1].clone(), array.clone()]
}

/// Whether `kept` are these views (by identity), compared without cloning them.
fn same(
    kept: &[wgpu::TextureView; 3],
    layers: &[wgpu::TextureView; 2],
    array: &wgpu::TextureView,
) -> bool {
    kept[0] == layers[0] && kept[1] == layers[1] && kept[2] == *array
}

impl LastImage {
    /// Whether this frame's image is the one `targets` hold: the last frame was drawn into
    /// these same views with these settings (which allow reuse) and this plan, they keep
    /// what was drawn, and this frame `wrote` nothing (no byte uploaded, no pipeline or
    /// attachment made).
    pub fn holds(
        &self,
        targets: &EyeTargets,
        settings: &RendererSettings,
        plan_changes: u64,
        wrote: bool,
    ) -> bool {
        let Some(d) = &self.drawn else {
            return false;
        };
        let same_depth = match (&d.depth, &targets.depth) {
            (None, None) => true,
            (Some(kept), Some(t)) => same(kept, &t.layers, &t.array),
            _ => false,
        };
        settings.reuse_still_frames
            && targets.keeps_image
            && !wrote
            && d.settings == *settings
            && d.plan_changes == plan_changes
            && same(&d.colour, &targets.layers, &targets.array)
            && same_depth
    }

    /// Forgets what was drawn (before a frame is drawn: a frame that fails on the way
    /// leaves targets that hold no known image).
    pub fn forget(&mut self) {
        self.drawn = None;
    }

    /// Records that a frame of `settings` and this plan was drawn into `targets`.
    pub fn drew(&mut self, targets: &EyeTargets, settings: &RendererSettings, plan_changes: u64) {
        self.drawn = Some(Drawn {
            colour: views(&targets.layers, &targets.array),
            depth: targets.depth.as_ref().map(|t| views(&t.layers, &t.array)),
            settings: *settings,
            plan_changes,
        });
    }
}

/// When a reused frame's renderer started, and started its batch and upload stages.
pub(crate) struct Times {
    pub start: Instant,
    pub batch: Instant,
    pub upload: Instant,
}

/// The statistics of a frame that reused the `last` drawn one's image: what it shows
/// (batches, instances, pipelines, hidden pixels) is the last frame's and `frame`'s, what
/// it did (passes, draws, binds, bytes, GPU time) is nothing; its CPU time ends now.
pub(crate) fn stats(
    last: &FrameStats,
    frame: &GatheredFrame,
    times: Times,
    gpu_bytes: GpuBytes,
) -> FrameStats {
    let now = Instant::now();
    let ms = |from: Instant| (now - from).as_secs_f64() * 1e3;
    FrameStats {
        reused: true,
        visible: frame.items.len() as u32,
        culled: frame.culled,
        lights: frame.lights.len() as u32,
        light_list_entries: frame.light_indices.len() as u32,
        lights_cut: frame.lights_cut,
        cpu_ms: ms(times.start),
        cpu_parts: CpuParts {
            render_ms: ms(times.start),
            batch_ms: (times.upload - times.batch).as_secs_f64() * 1e3,
            upload_ms: ms(times.upload),
            ..CpuParts::default()
        },
        gpu_ms: Some(0.0),
        gpu_bytes,
        passes: 0,
        draw_calls: 0,
        texture_binds: 0,
        buffer_binds: 0,
        replayed_draws: 0,
        pipelines_created: 0,
        bytes_uploaded: 0,
        asset_bytes: 0,
        instance_bytes: 0,
        light_list_bytes: 0,
        light_bytes: 0,
        order_bytes: 0,
        ..last.clone()
    }
}
