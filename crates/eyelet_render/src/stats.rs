//! Frame statistics: what a frame drew, what it skipped and what it uploaded.

use bevy_ecs::resource::Resource;
use eyelet_scene::SceneTimings;
use serde::Serialize;

use crate::GpuBytes;

/// The keys every object of a headless run's `stats.json` carries (more may follow).
pub const STATS_KEYS: [&str; 24] = [
    "frame",
    "backend",
    "multiview",
    "draw_calls",
    "reused",
    "batches",
    "instances",
    "visible",
    "culled",
    "pipelines",
    "pipelines_created",
    "bytes_uploaded",
    "asset_bytes",
    "instance_bytes",
    "light_list_bytes",
    "light_bytes",
    "order_bytes",
    "lights",
    "light_list_entries",
    "hidden_pixels",
    "cpu_ms",
    "cpu_parts",
    "gpu_ms",
    "gpu_timer",
];

/// What the last rendered frame cost and skipped. A bevy resource: the headless runner
/// (`eyelet_xr::headless`, and so `eyelet::App`) inserts each frame's into the world after
/// the frame, and writes them all to `stats.json` (serde).
///
/// The byte counts are scene data only: `bytes_uploaded` is the sum of `asset_bytes`,
/// `instance_bytes`, `light_list_bytes` and `light_bytes`; `order_bytes` counts the
/// placements a changed draw order wrote apart; the per-eye view uniforms (written when the
/// head moved) are in none.
///
/// A reused frame ([`reused`](Self::reused)) recorded nothing: its passes, draw calls,
/// binds, replayed draws, bytes and GPU time are 0; what it shows (batches, instances,
/// visible, culled, pipelines, lights, hidden pixels) is the image's, as last drawn.
#[derive(Resource, Clone, Debug, Default, PartialEq, Serialize)]
pub struct FrameStats {
    /// The frame's number: frames this renderer rendered before it (0 for the first). A
    /// headset run numbers it as the headset numbered the frame, like its images.
    pub frame: u64,
    /// The backend (`"vulkan"`, `"gl"`).
    pub backend: &'static str,
    /// Whether both eyes were drawn in one multiview pass.
    pub multiview: bool,
    /// Whether the frame drew nothing, its image being the one its targets already held
    /// ([`RendererSettings::reuse_still_frames`](crate::RendererSettings::reuse_still_frames)).
    pub reused: bool,
    /// Render passes this frame (1 with multiview, 2 without; 0 when reused).
    pub passes: u32,
    /// Draw calls over all passes.
    pub draw_calls: u32,
    /// Instanced draws per pass.
    pub batches: u32,
    /// Instances drawn per pass.
    pub instances: u32,
    /// Draw items gathered (visible).
    pub visible: u32,
    /// Entities with a mesh that were culled or hidden.
    pub culled: u32,
    /// Pipelines used this frame.
    pub pipelines: u32,
    /// Pipelines built this frame.
    pub pipelines_created: u32,
    /// Texture binds over all passes (0 for a scene without textures).
    pub texture_binds: u32,
    /// Vertex- and index-buffer binds over all passes: a few per pass where the meshes
    /// share buffers ([`RendererSettings::share_mesh_buffers`](crate::RendererSettings::share_mesh_buffers)),
    /// some for each mesh drawn where they do not.
    pub buffer_binds: u32,
    /// Draw calls replayed from a render bundle: a pass whose draws were the same commands
    /// as its last frame's ([`RendererSettings::replay_draws`](crate::RendererSettings::replay_draws)).
    pub replayed_draws: u32,
    /// Scene bytes uploaded this frame: the four kinds below.
    pub bytes_uploaded: u64,
    /// Mesh and texture bytes (added or changed assets).
    pub asset_bytes: u64,
    /// Instance bytes: the placements of items that moved (at their draw positions,
    /// [`PLACEMENT_SIZE`](crate::PLACEMENT_SIZE) each), and the material numbers of slots
    /// whose material changed or that a new entity took ([`INSTANCE_SIZE`](crate::INSTANCE_SIZE)
    /// each).
    pub instance_bytes: u64,
    /// Light-list bytes: the lists of items whose set of lights changed.
    pub light_list_bytes: u64,
    /// Light-array bytes (the lights or the ambient term changed).
    pub light_bytes: u64,
    /// Bytes the draw order changing uploaded this frame: the placements at the draw
    /// positions whose instance slot changed (the placements are a vertex buffer in draw
    /// order).
    pub order_bytes: u64,
    /// Lights in the frame's light array.
    pub lights: u32,
    /// Light-list entries over the visible items: the lights the fragment stage walks.
    pub light_list_entries: u32,
    /// Light-list entries left out by [`MaxLightsPerItem`](eyelet_scene::MaxLightsPerItem).
    pub lights_cut: u32,
    /// Pixel centres of both eyes in the headset's hidden area, covered before the scene
    /// and never shaded (0 without a visibility mask).
    pub hidden_pixels: u64,
    /// Whether the scene's draws were clipped to the octagon around each eye's visible
    /// area, so most hidden pixels made no fragment at all
    /// ([`RendererSettings::clip_hidden_area`](crate::RendererSettings::clip_hidden_area)).
    pub hidden_clip: bool,
    /// The frame's CPU time, milliseconds: from the schedule's run (user systems, then
    /// propagation, bounds, culling, gather) to the renderer's submit (wgpu's encoding of
    /// the passes in `CommandEncoder::finish` included; the submit itself is
    /// `cpu_parts.submit_ms`), where a frame runner
    /// filled it ([`add_scene_time`](Self::add_scene_time)); the renderer alone knows only
    /// its own part and gives `cpu_parts.render_ms`. The parts sum to at most this.
    pub cpu_ms: f64,
    /// Where `cpu_ms` went.
    pub cpu_parts: CpuParts,
    /// GPU time, milliseconds (see `gpu_timer`); `None` until known.
    pub gpu_ms: Option<f64>,
    /// `"timestamp"` (GPU timestamp queries) or `"wall"` (submit to completion).
    pub gpu_timer: &'static str,
    /// Live GPU bytes this renderer allocated, after the frame.
    pub gpu_bytes: GpuBytes,
}

/// The parts of a frame's CPU time, milliseconds. What `cpu_ms` holds beyond their sum is
/// the user's systems and the render-origin recentre.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct CpuParts {
    /// Transform propagation.
    pub propagate_ms: f64,
    /// World bounds.
    pub bounds_ms: f64,
    /// Stereo culling.
    pub cull_ms: f64,
    /// Gather.
    pub gather_ms: f64,
    /// `Renderer::render` up to the submit: batch, upload, encode, and the checks and
    /// set-up around them.
    pub render_ms: f64,
    /// Of `render_ms`: the batch plan (draw order, instanced draws, pipeline keys).
    pub batch_ms: f64,
    /// Of `render_ms`: pipelines built and what changed uploaded (assets, instance slots,
    /// light lists, placements in draw order, lights, views, the hidden area).
    pub upload_ms: f64,
    /// Of `render_ms`: the passes recorded and encoded (wgpu encodes a pass's commands in
    /// `CommandEncoder::finish`, so that is counted here).
    pub encode_ms: f64,
    /// After `render_ms`, not in it nor in `cpu_ms`: the command buffer handed to the queue
    /// (`Queue::submit`, without the wait for the GPU that may follow). On Vulkan this is
    /// wgpu's and the driver's bookkeeping; on GL the submit issues the frame's GL calls, so
    /// a software driver (llvmpipe) renders the frame inside it.
    pub submit_ms: f64,
}

impl CpuParts {
    /// The parts added up, milliseconds (`batch_ms`, `upload_ms` and `encode_ms` lie inside
    /// `render_ms` and are not added again; `submit_ms` follows `cpu_ms`).
    #[must_use]
    pub fn sum_ms(&self) -> f64 {
        self.propagate_ms + self.bounds_ms + self.cull_ms + self.gather_ms + self.render_ms
    }
}

impl FrameStats {
    /// Adds the scene's share to statistics the renderer returned: `schedule_ms`, the wall
    /// time of the schedule's run that gathered this frame, joins `cpu_ms`, and `timings`
    /// (its scene systems' laps) fill the scene parts.
    pub fn add_scene_time(&mut self, schedule_ms: f64, timings: &SceneTimings) {
        self.cpu_parts.propagate_ms = timings.propagate_ms;
        self.cpu_parts.bounds_ms = timings.bounds_ms;
        self.cpu_parts.cull_ms = timings.cull_ms;
        self.cpu_parts.gather_ms = timings.gather_ms;
        // The laps lie inside the schedule's run; the max keeps the sum ≤ the total even
        // when a caller times the run more coarsely than the laps.
        self.cpu_ms = self.cpu_parts.render_ms + schedule_ms.max(timings.total_ms());
    }
}
