//! Frame statistics: what a frame drew, what it skipped and what it uploaded.

use bevy_ecs::resource::Resource;
use serde::Serialize;

use crate::GpuBytes;

/// The keys every object of a headless run's `stats.json` carries (more may follow).
pub const STATS_KEYS: [&str; 21] = [
    "frame",
    "backend",
    "multiview",
    "draw_calls",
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
    "cpu_ms",
    "gpu_ms",
    "gpu_timer",
];

/// What the last rendered frame cost and skipped. A bevy resource, also written out by
/// headless runs (serde).
///
/// The byte counts are scene data only: `bytes_uploaded` is the sum of `asset_bytes`,
/// `instance_bytes`, `light_list_bytes` and `light_bytes`; `order_bytes` counts the
/// draw-order list apart; the per-eye view uniforms, written every frame, are in none.
#[derive(Resource, Clone, Debug, Default, PartialEq, Serialize)]
pub struct FrameStats {
    /// The frame's number: frames this renderer rendered before it (0 for the first). A
    /// headset run numbers it as the headset numbered the frame, like its images.
    pub frame: u64,
    /// The backend (`"vulkan"`, `"gl"`).
    pub backend: &'static str,
    /// Whether both eyes were drawn in one multiview pass.
    pub multiview: bool,
    /// Render passes this frame (1 with multiview, 2 without).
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
    /// Scene bytes uploaded this frame: the four kinds below.
    pub bytes_uploaded: u64,
    /// Mesh and texture bytes (added or changed assets).
    pub asset_bytes: u64,
    /// Instance-slot bytes: placements and material numbers of items that moved, changed
    /// material or came into a new slot.
    pub instance_bytes: u64,
    /// Light-list bytes: the lists of items whose set of lights changed.
    pub light_list_bytes: u64,
    /// Light-array bytes (the lights or the ambient term changed).
    pub light_bytes: u64,
    /// Draw-order bytes uploaded this frame.
    pub order_bytes: u64,
    /// Lights in the frame's light array.
    pub lights: u32,
    /// Light-list entries over the visible items: the lights the fragment stage walks.
    pub light_list_entries: u32,
    /// Light-list entries left out by [`MaxLightsPerItem`](eyelet_scene::MaxLightsPerItem).
    pub lights_cut: u32,
    /// CPU time from the start of `render` to the submit, milliseconds.
    pub cpu_ms: f64,
    /// GPU time, milliseconds (see `gpu_timer`); `None` until known.
    pub gpu_ms: Option<f64>,
    /// `"timestamp"` (GPU timestamp queries) or `"wall"` (submit to completion).
    pub gpu_timer: &'static str,
    /// Live GPU bytes this renderer allocated, after the frame.
    pub gpu_bytes: GpuBytes,
}
