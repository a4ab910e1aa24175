//! How the renderer draws: the settings a frame follows, and their defaults.

use glam::DVec4;

use crate::LightingRate;

/// How the two eyes are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum StereoMode {
    /// One multiview pass where the device has it, else one pass per eye.
    #[default]
    Auto,
    /// One pass per eye layer even where multiview is available (for comparisons).
    TwoPass,
    /// One multiview pass wherever the device has the feature, even where the driver failed
    /// the multiview probe ([`Capabilities::multiview_broken`](crate::Capabilities::multiview_broken)); for tests.
    ForceMultiview,
}

/// How the renderer draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RendererSettings {
    /// The colour the eye targets are cleared to, linear RGBA.
    pub clear_color: DVec4,
    /// Samples per pixel: 1, or 4 for 4× MSAA resolved into the targets.
    pub sample_count: u32,
    /// Multiview or one pass per eye.
    pub stereo: StereoMode,
    /// Block after submit until the GPU has finished (headless runs, exact GPU times).
    pub wait_for_gpu: bool,
    /// Sample textures through their mipmap chain as their sampler's `mipmap_filter` says
    /// (trilinear by default). `false` uploads and samples level 0 only, so minified
    /// textures alias but use a quarter less texture memory. A change re-uploads the
    /// textures on the next frame.
    pub mipmaps: bool,
    /// Per-pixel lighting (exact) or per-vertex (Gouraud: lit in the vertex stage,
    /// interpolated; `shaders/vertex_lighting.wgsl`). The reference renders either
    /// (`eyelet_reference::RenderSettings::lighting`).
    pub lighting: LightingRate,
    /// Draws whose instances are all lit by the frame's first lights `0..n` and no others
    /// (`n` at most [`LightSet::MAX`](crate::LightSet::MAX): every light of the frame, or those of them that reach
    /// the draw where the others reach none of it) use pipelines specialised for those
    /// lights: no per-instance
    /// light list, each light's kind a constant. The same equations in the same order, so
    /// the image is the same; the cost is a pipeline built the first time a draw meets a
    /// new set of light kinds. `false`: every draw walks its instances' light lists, and a
    /// light that comes or goes never builds a pipeline.
    pub specialise_lights: bool,
    /// Draws whose instances all have the same material (and alpha cutoff) read its
    /// numbers once for the draw, from a uniform entry bound at the draw's dynamic offset,
    /// instead of per fragment from each instance's slot in the storage buffer. The same
    /// numbers, so the same image. `false`: every draw reads each instance's slot.
    pub share_materials: bool,
    /// Where a view has a hidden area and the device has clip distances
    /// ([`Capabilities::clip_distances`](crate::Capabilities::clip_distances)), the scene's
    /// draws are clipped to the octagon around each eye's visible area, so the rasterizer
    /// makes no fragment in most of the hidden area (`hidden_clip`). Conservative, so the
    /// image is the same. `false`: the hidden area's depth alone rejects those fragments.
    pub clip_hidden_area: bool,
    /// A pass whose draws are the same commands on the same buffers as its last frame's
    /// (a still scene, or one whose objects move within their batches) replays them from a
    /// render bundle recorded once, the second frame they repeat, instead of recording
    /// every draw again. The same commands, so the same image. `false`: every frame records
    /// every draw.
    pub replay_draws: bool,
    /// Meshes with the same attributes share vertex and index buffers (in chunks that grow
    /// with the scene), so a pass binds them once for many meshes and a draw names its
    /// mesh by an index range. The same vertices, so the same image. `false`: each mesh
    /// has buffers of its own, bound for each mesh drawn. Applies to meshes uploaded after
    /// a change.
    pub share_mesh_buffers: bool,
    /// A frame whose image is the one its targets already hold (the same targets, which
    /// keep what was drawn in them ([`EyeTargets::keeps_image`](crate::EyeTargets::keeps_image)),
    /// the same settings, nothing uploaded, the same draws) draws nothing: no pass is
    /// recorded or submitted, and the GPU does no work ([`FrameStats::reused`](crate::FrameStats::reused)).
    /// A still scene before a still head (a desktop view, a system test) then costs only
    /// the scene's systems and the check. `false`: every frame is drawn (GPU timings of a
    /// still scene, for one).
    pub reuse_still_frames: bool,
}

impl Default for RendererSettings {
    fn default() -> Self {
        Self {
            clear_color: DVec4::new(0.0, 0.0, 0.0, 1.0),
            sample_count: 1,
            stereo: StereoMode::Auto,
            wait_for_gpu: true,
            mipmaps: true,
            lighting: LightingRate::PerPixel,
            specialise_lights: true,
            share_materials: true,
            clip_hidden_area: true,
            replay_draws: true,
            share_mesh_buffers: true,
            reuse_still_frames: true,
        }
    }
}
