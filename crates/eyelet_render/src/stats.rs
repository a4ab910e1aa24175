//! Frame statistics: what a frame drew, what it skipped and what it uploaded.

use bevy_ecs::resource::Resource;
use serde::Serialize;

use crate::GpuBytes;

/// The keys every object of a headless run's `stats.json` carries (more may follow).
pub const STATS_KEYS: [&str; 16] = [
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
    "order_bytes",
    "lights",
    "cpu_ms",
    "gpu_ms",
    "gpu_timer",
];

/// What the last rendered frame cost and skipped. A bevy resource, also written out by
/// headless runs (serde).
///
/// The byte counts are scene data only: `bytes_uploaded` counts meshes, textures, instances
/// and lights, `order_bytes` the draw-order lists; the per-eye view uniforms, written every
/// frame, are in neither.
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
    /// Scene bytes uploaded this frame: meshes, textures, instances, materials, lights.
    pub bytes_uploaded: u64,
    /// Draw-order bytes uploaded this frame.
    pub order_bytes: u64,
    /// Lights in the frame's light array.
    pub lights: u32,
    /// Lights left out because the array holds at most [`MAX_LIGHTS`](crate::MAX_LIGHTS).
    pub lights_dropped: u32,
    /// CPU time from the start of `render` to the submit, milliseconds.
    pub cpu_ms: f64,
    /// GPU time, milliseconds (see `gpu_timer`); `None` until known.
    pub gpu_ms: Option<f64>,
    /// `"timestamp"` (GPU timestamp queries) or `"wall"` (submit to completion).
    pub gpu_timer: &'static str,
    /// Live GPU bytes this renderer allocated, after the frame.
    pub gpu_bytes: GpuBytes,
}
