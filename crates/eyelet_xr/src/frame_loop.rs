//! The frame loop, written once for every headset: predict, update, gather, render,
//! present. [`FrameLoop::step`] runs one frame of a world with any [`Headset`]; the headless
//! runner, the desktop window and the OpenXR session all call it.
//!
//! Per frame, in the order of DESIGN.md's frame: the headset predicts the views
//! (`begin_frame`), which are placed in the world through the [`TrackingOrigin`] (where the
//! world has one) and written into it as [`StereoView`], [`Input`] and
//! [`FrameTime`] (and [`HiddenArea`] when the headset has a new one); the schedule runs
//! (user systems, then the scene systems up to gather); the renderer draws the
//! [`GatheredFrame`] into the headset's eye targets; an [`EyeSink`] (a mirror window) sees
//! them; the [`Haptics`] systems asked for go to the headset; the headset takes the frame
//! (`end_frame`); the frame is recorded when recording; the frame's [`FrameStats`] go into
//! the world as a resource.

use std::time::Instant;

use bevy_ecs::schedule::Schedule;
use bevy_ecs::world::World;
use eyelet_render::{EyeTargets, FrameStats, GpuContext, Renderer, RendererSettings};
use eyelet_scene::{GatheredFrame, HiddenArea, SceneAssets, SceneTimings, StereoView};

use crate::record::Recorder;
use crate::{FrameBegin, FrameTime, Haptics, Headset, Input, TrackingOrigin, XrError};

/// Sees the eye images of each rendered frame after the scene is drawn into the headset's
/// eye targets and before `end_frame` hands them back: a mirror window blits them here (for
/// OpenXR that is inside the acquired span of the swapchain image). `targets.array` is a
/// 2D-array view of both layers; headsets that allow a mirror create their textures with
/// `TEXTURE_BINDING` usage.
pub trait EyeSink {
    /// Called once per rendered frame, after rendering and before `end_frame`.
    fn eyes_rendered(&mut self, gpu: &GpuContext, targets: &EyeTargets) -> Result<(), XrError>;
}

/// What one [`FrameLoop::step`] did (returned by value once a frame: no box).
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum Step {
    /// A frame was rendered and handed to the headset; its statistics.
    Rendered(FrameStats),
    /// The headset asked not to render: the schedule ran, nothing was drawn.
    Skipped(FrameTime),
    /// The headset's session is over.
    Exit,
}

/// The renderer and what it keeps between frames, plus the recorder when recording.
pub struct FrameLoop {
    gpu: GpuContext,
    renderer: Renderer,
    recorder: Option<Recorder>,
}

impl FrameLoop {
    /// A loop rendering with a new [`Renderer`] on `gpu`.
    #[must_use]
    pub fn new(gpu: &GpuContext, settings: RendererSettings) -> Self {
        Self {
            gpu: gpu.clone(),
            renderer: Renderer::new(gpu, settings),
            recorder: None,
        }
    }

    /// The GPU the loop renders with.
    #[must_use]
    pub fn gpu(&self) -> &GpuContext {
        &self.gpu
    }

    /// The renderer (its capabilities, its settings).
    #[must_use]
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// Records every rendered frame's time, views and input with `recorder` from now on.
    pub fn record(&mut self, recorder: Recorder) {
        self.recorder = Some(recorder);
    }

    /// Stops recording and returns the recorder (to [`finish`](Recorder::finish) it).
    pub fn take_recorder(&mut self) -> Option<Recorder> {
        self.recorder.take()
    }

    /// Runs one frame of `world` with `headset` (see the module docs). `world` must hold the
    /// scene resources ([`eyelet_scene::init_scene`]) and `schedule` the scene systems
    /// ([`eyelet_scene::add_scene_systems`]) after any user systems. A rendered frame's
    /// statistics are numbered as the headset numbered the frame, with `cpu_ms` covering the
    /// schedule's run and the render (parts in `cpu_parts`), and are also inserted into
    /// `world` as its [`FrameStats`] resource.
    pub fn step(
        &mut self,
        world: &mut World,
        schedule: &mut Schedule,
        headset: &mut dyn Headset,
        sink: Option<&mut dyn EyeSink>,
    ) -> Result<Step, XrError> {
        let views = match headset.begin_frame()? {
            FrameBegin::Exit => return Ok(Step::Exit),
            FrameBegin::Skip(time) => {
                world.insert_resource(time);
                schedule.run(world);
                self.send_haptics(world, headset)?;
                headset.end_frame()?;
                world.clear_trackers();
                // Nothing is lost: the renderer compares the gathered frame's change stamps,
                // which keep this frame's changes for the next rendered one.
                return Ok(Step::Skipped(time));
            }
            FrameBegin::Render(views) => views,
        };
        // The headset's poses are in its tracking space; the recording keeps them so.
        let tracked = views;
        let views = world
            .get_resource::<TrackingOrigin>()
            .map_or(views, |origin| origin.place_views(&views));
        if let Some(hidden) = headset.hidden_area_update() {
            world.insert_resource::<HiddenArea>(hidden);
        }
        world.insert_resource::<StereoView>(views.view);
        world.insert_resource::<Input>(views.input);
        world.insert_resource::<FrameTime>(views.time);
        let start = Instant::now();
        schedule.run(world);
        let schedule_ms = start.elapsed().as_secs_f64() * 1e3;
        let gathered = world
            .get_resource::<GatheredFrame>()
            .ok_or(XrError::MissingScene)?;
        let assets = SceneAssets::from_world(world).ok_or(XrError::MissingScene)?;
        let mut stats = self
            .renderer
            .render(gathered, &assets, headset.eye_targets())?
            .clone();
        if let Some(sink) = sink {
            sink.eyes_rendered(&self.gpu, headset.eye_targets())?;
        }
        self.send_haptics(world, headset)?;
        headset.end_frame()?;
        if let Some(recorder) = &mut self.recorder {
            recorder.push(&tracked)?;
        }
        let timings = world.get_resource::<SceneTimings>().copied();
        stats.add_scene_time(schedule_ms, &timings.unwrap_or_default());
        stats.frame = views.time.frame;
        world.insert_resource(stats.clone());
        // As bevy's App does after each update: removal records and change ticks read this
        // frame are dropped, or every despawn's record would stay for good.
        world.clear_trackers();
        Ok(Step::Rendered(stats))
    }

    fn send_haptics(&self, world: &mut World, headset: &mut dyn Headset) -> Result<(), XrError> {
        let Some(mut haptics) = world.get_resource_mut::<Haptics>() else {
            return Ok(());
        };
        if haptics.pending().is_empty() {
            return Ok(());
        }
        let pulses = haptics.drain();
        headset.haptics(&pulses)
    }
}
