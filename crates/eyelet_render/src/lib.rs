//! eyelet's GPU renderer (wgpu): renders the [`GatheredFrame`] that `eyelet_scene` gathers,
//! the same frame the f64 reference rasterizer renders, into a headset's 2-layer eye targets.
//!
//! A frame reads as its stages, one module each: `batch` (items sorted into instanced
//! draws), `upload` (only what changed), `encode` (render passes), `submit` (the queue
//! and the GPU time); beside them `device` (set-up), `targets` (eye targets, depth, MSAA),
//! `pipeline` (shaders and the pipeline cache), `lights` (the light array), `resolve`
//! (MSAA resolved by a draw where the driver's resolve misses a layer), `probe` (driver
//! checks), `reuse` (a still frame's image left in its targets), `readback` and `stats`;
//! [`Preset`] names the measured speed/accuracy points.
//!
//! ```no_run
//! use eyelet_render::{EyeTextures, GpuContext, Renderer, RendererSettings};
//! # fn frame(world: &bevy_ecs::world::World) -> Result<(), eyelet_render::RenderError> {
//! let ctx = GpuContext::headless()?;
//! let mut renderer = Renderer::new(&ctx, RendererSettings::default());
//! let eyes = EyeTextures::new(&ctx, 256, 256, wgpu::TextureFormat::Rgba8UnormSrgb)?;
//! let assets = eyelet_scene::SceneAssets::from_world(world).expect("init_scene ran");
//! let frame = world.resource::<eyelet_scene::GatheredFrame>();
//! renderer.render(frame, &assets, eyes.targets())?;
//! let [left, right] = eyelet_render::read_eyes(&ctx, &eyes.texture)?;
//! # Ok(()) }
//! ```

mod batch;
mod device;
mod encode;
mod error;
mod hidden_area;
mod hidden_clip;
mod lights;
mod pipeline;
mod preset;
mod probe;
mod readback;
mod resolve;
mod reuse;
mod settings;
mod stats;
mod submit;
mod targets;
mod upload;

use std::sync::{Arc, Mutex};
use std::time::Instant;

pub use eyelet_scene::LightingRate;
use eyelet_scene::{GatheredFrame, SceneAssets};

pub use device::{Capabilities, GpuContext, SOFTWARE_MALLOC_TUNABLE, suggests_malloc_tunable};
pub use error::RenderError;
pub use pipeline::{LightSet, PipelineKey, shader_source};
pub use preset::{Preset, UnknownPreset};
pub use readback::{EyeImage, EyeImageF32, read_eyes, read_eyes_f32};
pub use settings::{RendererSettings, StereoMode};
pub use stats::{CpuParts, FrameStats, STATS_KEYS};
pub use submit::GpuTimer;
pub use targets::{DEPTH_FORMAT, DepthTargets, EyeTargets, EyeTextures, check_target_format};
pub use upload::{GpuBytes, INSTANCE_SIZE, PLACEMENT_SIZE};

/// The GPU renderer: owns its pipelines, the scene's GPU copies, depth and MSAA attachments;
/// draws each gathered frame into the [`EyeTargets`] it is handed.
pub struct Renderer {
    ctx: GpuContext,
    settings: RendererSettings,
    pipelines: pipeline::PipelineCache,
    scene: upload::SceneBuffers,
    plan: batch::Plan,
    attachments: Option<targets::OwnedAttachments>,
    hidden: hidden_area::HiddenArea,
    timer: Option<submit::GpuTimer>,
    last_wall: Arc<Mutex<Option<f64>>>,
    stats: FrameStats,
    /// Frames rendered so far: the number of the next one.
    frames_rendered: u64,
    /// The last target format's features, as the adapter gave them.
    format_features: Option<(wgpu::TextureFormat, wgpu::TextureFormatFeatures)>,
    /// Each pass's last draws, replayed from a bundle while they repeat.
    replay: encode::Replay,
    /// The last frame drawn, and where: a frame with the same image draws nothing.
    last_image: reuse::LastImage,
}

impl Renderer {
    /// A renderer on `ctx`'s device (which it may or may not have created).
    #[must_use]
    pub fn new(ctx: &GpuContext, settings: RendererSettings) -> Self {
        let pipelines = pipeline::PipelineCache::new(ctx);
        let scene = upload::SceneBuffers::new(ctx, &pipelines.layouts);
        let timer = submit::GpuTimer::new(ctx);
        Self {
            ctx: ctx.clone(),
            settings,
            pipelines,
            scene,
            plan: batch::Plan::default(),
            attachments: None,
            hidden: hidden_area::HiddenArea::default(),
            timer,
            last_wall: Arc::default(),
            stats: FrameStats::default(),
            frames_rendered: 0,
            format_features: None,
            replay: encode::Replay::default(),
            last_image: reuse::LastImage::default(),
        }
    }

    /// The device this renderer draws with.
    #[must_use]
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The current settings.
    #[must_use]
    pub fn settings(&self) -> &RendererSettings {
        &self.settings
    }

    /// Changes the settings; attachments follow on the next frame.
    pub fn set_settings(&mut self, settings: RendererSettings) {
        self.settings = settings;
    }

    /// Whether the next frame draws both eyes in one multiview pass: the device has
    /// multiview, [`StereoMode::TwoPass`] is not forced, and MSAA (if on) can use a
    /// multisampled 2-layer texture.
    #[must_use]
    pub fn uses_multiview(&self) -> bool {
        let caps = &self.ctx.caps;
        let available = match self.settings.stereo {
            StereoMode::Auto => caps.multiview,
            StereoMode::TwoPass => false,
            StereoMode::ForceMultiview => caps.multiview_feature,
        };
        available && (self.settings.sample_count == 1 || caps.multisample_array)
    }

    /// Whether the pipelines write each fragment's depth from the fragment stage: where the
    /// device's rasterized depth loses reversed-Z's precision
    /// ([`Capabilities::depth_precision_lost`]).
    #[must_use]
    pub fn writes_fragment_depth(&self) -> bool {
        self.ctx.caps.depth_precision_lost.is_some()
    }

    /// Whether the scene's draws may be clipped to the octagon around each eye's visible
    /// area (where a hidden area's octagon clips something): the setting
    /// ([`RendererSettings::clip_hidden_area`]), the device's clip distances, and a fragment
    /// stage that writes the depth. Only there: where the depth test runs early it already
    /// ends the hidden fragments before shading, and on lavapipe the clip planes measured
    /// 0–5 % slower there (`docs/benchmarks.md`, session 20).
    fn may_clip_hidden_area(&self) -> bool {
        self.settings.clip_hidden_area
            && self.ctx.caps.clip_distances
            && self.writes_fragment_depth()
    }

    /// The statistics of the last frame.
    #[must_use]
    pub fn stats(&self) -> &FrameStats {
        &self.stats
    }

    /// Live GPU bytes this renderer allocated (buffers and textures, attachments included).
    #[must_use]
    pub fn gpu_bytes(&self) -> GpuBytes {
        let mut b = self.scene.tally;
        b.textures += self.attachments.as_ref().map_or(0, |a| a.bytes);
        if self.timer.is_some() {
            b.buffers += submit::TIMER_BYTES;
        }
        b
    }

    /// Forgets what was uploaded, so the next frame uploads the whole scene again. Frames
    /// gathered but not rendered need no call: uploads follow the frame's change stamps.
    pub fn invalidate(&mut self) {
        self.scene.invalidate();
        self.plan.forget();
        self.replay.forget();
        self.last_image.forget();
    }

    /// Renders `frame` (with the asset stores it refers to) into `targets`: batch, upload,
    /// encode, submit. Returns the frame's statistics. A frame whose image `targets` already
    /// hold (nothing changed since the last frame drawn into them) records and submits
    /// nothing ([`RendererSettings::reuse_still_frames`], [`FrameStats::reused`]).
    ///
    /// Refused, with nothing drawn: a frame that fails [`GatheredFrame::validate`]
    /// ([`RenderError::Frame`]) or has other than two views, and targets whose format is
    /// neither sRGB nor float ([`check_target_format`]) or cannot be rendered to with the
    /// sample count ([`RenderError::InvalidTargets`]).
    pub fn render(
        &mut self,
        frame: &GatheredFrame,
        assets: &SceneAssets,
        targets: &EyeTargets,
    ) -> Result<&FrameStats, RenderError> {
        let start = Instant::now();
        self.check(frame, targets)?;
        let multiview = self.uses_multiview();
        let new_attachments = self.prepare_attachments(targets, multiview);

        let batch_start = Instant::now();
        // The hidden area first: whether its octagon clips is part of every pipeline key.
        let shape = (multiview, self.settings.sample_count, targets.format);
        let clip = self.may_clip_hidden_area();
        let hidden_bytes = self.hidden.prepare(&self.ctx, frame, shape, clip);
        let hidden_clip = self.hidden.clips();
        self.plan.build(
            frame,
            multiview,
            self.settings.sample_count,
            targets.format,
            self.writes_fragment_depth(),
            self.settings.lighting,
            self.settings.specialise_lights,
            self.settings.share_materials,
            hidden_clip,
        );
        let upload_start = Instant::now();
        let mut uploaded = self.upload(frame, assets);
        uploaded.hidden = hidden_bytes;
        let hidden_pixels = if frame.views.iter().any(|v| !v.hidden.is_empty()) {
            self.hidden.hidden_pixels(targets.width, targets.height)
        } else {
            0
        };
        let wrote = uploaded.any() || new_attachments || self.pipelines.created > 0;
        let changes = self.plan.changes;
        if self
            .last_image
            .holds(targets, &self.settings, changes, wrote)
        {
            let cpu = reuse::Times {
                start,
                batch: batch_start,
                upload: upload_start,
            };
            self.stats = reuse::stats(&self.stats, frame, cpu, self.gpu_bytes());
            self.stats.frame = self.frames_rendered;
            self.frames_rendered += 1;
            return Ok(&self.stats);
        }
        self.last_image.forget();
        let encode_start = Instant::now();
        let (encoder, encoded) = self.encode(targets, multiview);
        let timer = frame_timer(&self.timer, &self.settings);
        // wgpu records a pass as a list and encodes it here: part of encoding.
        let commands = encoder.finish();
        // The frame's CPU time ends here: on GL the submit runs the frame's GL calls, so
        // it holds the driver's rendering too; it is counted apart (`submit_ms`).
        let submit_start = Instant::now();
        let wait = self.settings.wait_for_gpu;
        let (time, submitted) = submit::submit(&self.ctx, commands, timer, wait, &self.last_wall)?;
        let cpu_ms = (submit_start - start).as_secs_f64() * 1e3;
        let ms = |from: Instant, to: Instant| (to - from).as_secs_f64() * 1e3;
        // A validation error of the frame reached the device's error slot (no error scope:
        // pushing and popping one every frame costs more than the check).
        if let Some(e) = self.ctx.take_error() {
            return Err(RenderError::Gpu(e));
        }

        let passes = encoded.passes.max(1);
        self.stats = FrameStats {
            frame: self.frames_rendered,
            backend: self.ctx.backend_name(),
            multiview,
            reused: false,
            passes: encoded.passes,
            draw_calls: encoded.draw_calls,
            batches: encoded.draw_calls / passes,
            instances: self.plan.order().len() as u32,
            visible: frame.items.len() as u32,
            culled: frame.culled,
            pipelines: self.plan.keys.len() as u32,
            pipelines_created: self.pipelines.created,
            texture_binds: encoded.texture_binds,
            buffer_binds: encoded.buffer_binds,
            replayed_draws: encoded.replayed,
            bytes_uploaded: uploaded.total(),
            asset_bytes: uploaded.assets,
            instance_bytes: uploaded.instances.instances,
            light_list_bytes: uploaded.instances.light_lists,
            light_bytes: uploaded.lights,
            order_bytes: uploaded.order,
            lights: frame.lights.len() as u32,
            light_list_entries: frame.light_indices.len() as u32,
            lights_cut: frame.lights_cut,
            hidden_pixels,
            hidden_clip,
            cpu_ms,
            cpu_parts: CpuParts {
                render_ms: cpu_ms,
                batch_ms: ms(batch_start, upload_start),
                upload_ms: ms(upload_start, encode_start),
                encode_ms: ms(encode_start, submit_start),
                submit_ms: ms(submit_start, submitted),
                ..CpuParts::default()
            },
            gpu_ms: time.ms,
            gpu_timer: time.timer,
            gpu_bytes: GpuBytes::default(),
        };
        self.stats.gpu_bytes = self.gpu_bytes();
        self.frames_rendered += 1;
        self.last_image.drew(targets, &self.settings, changes);
        Ok(&self.stats)
    }

    /// Refuses a frame or targets this renderer cannot draw, before anything is touched.
    fn check(&mut self, frame: &GatheredFrame, targets: &EyeTargets) -> Result<(), RenderError> {
        frame.validate()?;
        if frame.views.len() != 2 {
            return Err(RenderError::InvalidFrame(format!(
                "a stereo frame needs 2 views, got {}",
                frame.views.len()
            )));
        }
        let samples = self.settings.sample_count;
        if samples != 1 && samples != 4 {
            return Err(RenderError::InvalidTargets(format!(
                "sample count {samples} (1 or 4)"
            )));
        }
        check_target_format(targets.format)?;
        // Asked of the driver once per format, not every frame.
        let format_features = match self.format_features {
            Some((format, features)) if format == targets.format => features,
            _ => {
                let features = self.ctx.texture_format_features(targets.format);
                self.format_features = Some((targets.format, features));
                features
            }
        };
        if !format_features
            .allowed_usages
            .contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
            || (samples > 1 && !format_features.flags.sample_count_supported(samples))
        {
            return Err(RenderError::InvalidTargets(format!(
                "{:?} cannot be rendered to with {samples} samples",
                targets.format
            )));
        }
        if let Some(e) = self.ctx.take_error() {
            return Err(RenderError::Gpu(e));
        }
        Ok(())
    }

    /// (Re)creates depth and MSAA attachments when the targets or settings no longer fit;
    /// returns whether it did.
    fn prepare_attachments(&mut self, targets: &EyeTargets, multiview: bool) -> bool {
        let samples = self.settings.sample_count;
        // Two-pass MSAA resolves by a draw where the driver's resolve cannot address a layer.
        let shader_resolve =
            samples > 1 && !multiview && self.ctx.caps.layer_resolve_broken.is_some();
        // 2-layer attachments for multiview, and for MSAA wherever multisampled arrays exist
        // (and the pass resolves them); else one texture per eye.
        let array =
            multiview || (samples > 1 && self.ctx.caps.multisample_array && !shader_resolve);
        if !self
            .attachments
            .as_ref()
            .is_some_and(|a| a.fits(targets, samples, array, shader_resolve))
        {
            self.attachments = Some(targets::OwnedAttachments::new(
                &self.ctx,
                targets,
                samples,
                array,
                shader_resolve,
            ));
            return true;
        }
        false
    }

    /// Records the frame's passes (and the GPU timer around them).
    fn encode(
        &mut self,
        targets: &EyeTargets,
        multiview: bool,
    ) -> (wgpu::CommandEncoder, encode::Encoded) {
        let mut encoder = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("eyelet frame"),
            });
        let c = self.settings.clear_color;
        let attachments = self.attachments.as_ref().expect("prepared before encoding");
        let timer = frame_timer(&self.timer, &self.settings);
        let encoded = encode::encode(
            &mut encoder,
            &encode::EncodeInput {
                device: &self.ctx.device,
                plan: &self.plan,
                scene: &self.scene,
                pipelines: &self.pipelines,
                attachments,
                targets,
                clear: wgpu::Color {
                    r: c.x,
                    g: c.y,
                    b: c.z,
                    a: c.w,
                },
                multiview,
                samples: self.settings.sample_count,
                hidden: &self.hidden,
                timer,
                replay: self.settings.replay_draws,
            },
            &mut self.replay,
        );
        if let Some(t) = timer {
            t.resolve(&mut encoder);
        }
        (encoder, encoded)
    }

    /// The number of pipelines built so far.
    #[must_use]
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len()
    }

    /// The distinct pipeline keys of the last frame's draws (which of them are specialised
    /// for a [`LightSet`], for instance).
    #[must_use]
    pub fn pipeline_keys(&self) -> &[PipelineKey] {
        &self.plan.keys
    }
}

/// The GPU timer a frame uses: where the renderer waits for the GPU (its time is read).
/// Of the renderer's fields, so that encoding can hold it beside its mutable replay state.
fn frame_timer<'a>(
    timer: &'a Option<submit::GpuTimer>,
    settings: &RendererSettings,
) -> Option<&'a submit::GpuTimer> {
    timer.as_ref().filter(|_| settings.wait_for_gpu)
}
