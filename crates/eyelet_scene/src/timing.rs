//! How long each scene system took: [`SceneTimings`], written by small lap systems that
//! [`add_scene_systems`](crate::add_scene_systems) puts between the scene systems, so a
//! frame runner can say where a frame's CPU time went (eyelet_render's `FrameStats`).

use std::time::Instant;

use bevy_ecs::resource::Resource;
use bevy_ecs::system::ResMut;

/// The CPU time of the scene systems in the last run of the schedule, milliseconds.
/// Written every run by the systems [`add_scene_systems`](crate::add_scene_systems) adds;
/// left at zero where the world has no `SceneTimings` resource.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneTimings {
    /// [`propagate_transforms`](crate::propagate_transforms), which writes a moved entity's
    /// bounds with its placement.
    pub propagate_ms: f64,
    /// [`update_bounds`](crate::update_bounds): the bounds of entities whose mesh changed.
    pub bounds_ms: f64,
    /// [`cull`](crate::cull).
    pub cull_ms: f64,
    /// [`gather`](crate::gather).
    pub gather_ms: f64,
    /// When the last lap ended.
    lap: Option<Instant>,
}

impl SceneTimings {
    /// The scene systems' time in all, milliseconds.
    #[must_use]
    pub fn total_ms(&self) -> f64 {
        self.propagate_ms + self.bounds_ms + self.cull_ms + self.gather_ms
    }

    /// Milliseconds since the last lap (0 for the first), and starts the next.
    fn lap(&mut self) -> f64 {
        let now = Instant::now();
        let ms = self
            .lap
            .map_or(0.0, |then| (now - then).as_secs_f64() * 1e3);
        self.lap = Some(now);
        ms
    }
}

/// Starts the clock before [`propagate_transforms`](crate::propagate_transforms).
pub(crate) fn start_scene_timing(timings: Option<ResMut<SceneTimings>>) {
    if let Some(mut t) = timings {
        t.lap = Some(Instant::now());
    }
}

pub(crate) fn time_propagate(timings: Option<ResMut<SceneTimings>>) {
    if let Some(mut t) = timings {
        t.propagate_ms = t.lap();
    }
}

pub(crate) fn time_bounds(timings: Option<ResMut<SceneTimings>>) {
    if let Some(mut t) = timings {
        t.bounds_ms = t.lap();
    }
}

pub(crate) fn time_cull(timings: Option<ResMut<SceneTimings>>) {
    if let Some(mut t) = timings {
        t.cull_ms = t.lap();
    }
}

pub(crate) fn time_gather(timings: Option<ResMut<SceneTimings>>) {
    if let Some(mut t) = timings {
        t.gather_ms = t.lap();
    }
}
