//! Submit: the encoded frame handed to the queue, and how long the GPU took.
//!
//! With timestamp queries the GPU time is the span between the first pass's start and the
//! last pass's end (`gpu_timer = "timestamp"`); otherwise it is the wall time from submit to
//! the queue reporting the work done (`"wall"`).

use std::sync::{Arc, Mutex};
use std::time::Instant;

use crate::{GpuContext, RenderError};

/// Timestamp queries around a frame's passes: the renderer's, and any program's that wants
/// its GPU time measured the same way (the benchmarks' bare-wgpu floor). The first pass
/// writes query 0 at its beginning, the last query 1 at its end ([`pass_writes`]); then
/// [`resolve`] records their copy and, once the frame is done, [`read`] gives the span.
///
/// ```no_run
/// use eyelet_render::{GpuContext, GpuTimer};
/// # fn pass(e: &mut wgpu::CommandEncoder, t: Option<wgpu::RenderPassTimestampWrites>) {}
/// # fn time() -> Result<(), eyelet_render::RenderError> {
/// let ctx = GpuContext::headless()?;
/// let timer = GpuTimer::new(&ctx); // None where the device has no timestamp queries
/// let mut encoder = ctx.device.create_command_encoder(&Default::default());
/// // One pass here, so it writes both timestamps.
/// pass(&mut encoder, timer.as_ref().and_then(|t| t.pass_writes(true, true)));
/// if let Some(t) = &timer {
///     t.resolve(&mut encoder);
/// }
/// ctx.queue.submit([encoder.finish()]);
/// ctx.wait_idle()?;
/// let gpu_ms: Option<f64> = timer.and_then(|t| t.read(&ctx));
/// # Ok(()) }
/// ```
///
/// [`pass_writes`]: Self::pass_writes
/// [`resolve`]: Self::resolve
/// [`read`]: Self::read
pub struct GpuTimer {
    query_set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f32,
}

/// The bytes a [`GpuTimer`] holds in buffers.
pub(crate) const TIMER_BYTES: u64 = 2 * 16;

impl GpuTimer {
    /// A timer where the device has timestamp queries (`None` elsewhere).
    #[must_use]
    pub fn new(ctx: &GpuContext) -> Option<Self> {
        if !ctx.caps.timestamps {
            return None;
        }
        let query_set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("eyelet frame timer"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let buffer = |usage| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("eyelet frame timer"),
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(Self {
            query_set,
            resolve: buffer(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
            readback: buffer(wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST),
            period_ns: ctx.queue.get_timestamp_period(),
        })
    }

    /// The timestamp writes of one of the frame's passes: query 0 at the beginning of the
    /// `first` pass, query 1 at the end of the `last` (`None` for a pass that is neither).
    #[must_use]
    pub fn pass_writes(
        &self,
        first: bool,
        last: bool,
    ) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        (first || last).then_some(wgpu::RenderPassTimestampWrites {
            query_set: &self.query_set,
            beginning_of_pass_write_index: first.then_some(0),
            end_of_pass_write_index: last.then_some(1),
        })
    }

    /// Records the copy of both timestamps to the readable buffer.
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.query_set, 0..2, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, 16);
    }

    /// The span between the two timestamps in milliseconds, after the frame completed
    /// (`None` where the readback failed or the span is negative).
    pub fn read(&self, ctx: &GpuContext) -> Option<f64> {
        // Waits for the map callback, which another thread's poll may run: a mapping left
        // pending here would still be mapped when the next frame copies into the buffer.
        crate::readback::map_for_reading(ctx, &self.readback).ok()?;
        let ticks: Option<[u64; 2]> = self
            .readback
            .slice(..)
            .get_mapped_range()
            .ok()
            .map(|view| bytemuck::pod_read_unaligned(&view[..16]));
        self.readback.unmap();
        let ticks = ticks?;
        let span = ticks[1].checked_sub(ticks[0])?;
        Some(span as f64 * self.period_ns as f64 / 1e6)
    }
}

/// How long the GPU took for a frame.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct GpuTime {
    /// Milliseconds, if known yet.
    pub ms: Option<f64>,
    /// `"timestamp"` or `"wall"`.
    pub timer: &'static str,
}

/// Submits `commands`; returns the GPU time and the moment the queue took them (what
/// follows is waiting). With `wait`, blocks until the GPU has finished and returns its
/// time; without, the wall time of the latest frame that has completed since.
pub(crate) fn submit(
    ctx: &GpuContext,
    commands: wgpu::CommandBuffer,
    timer: Option<&GpuTimer>,
    wait: bool,
    last_wall: &Arc<Mutex<Option<f64>>>,
) -> Result<(GpuTime, Instant), RenderError> {
    let start = Instant::now();
    ctx.queue.submit([commands]);
    if !wait {
        // The frame completes later: its wall time arrives through a callback.
        let slot = last_wall.clone();
        ctx.queue.on_submitted_work_done(move || {
            if let Ok(mut s) = slot.lock() {
                *s = Some(start.elapsed().as_secs_f64() * 1e3);
            }
        });
        let submitted = Instant::now();
        let _ = ctx.device.poll(wgpu::PollType::Poll);
        let ms = last_wall.lock().ok().and_then(|s| *s);
        return Ok((GpuTime { ms, timer: "wall" }, submitted));
    }
    let submitted = Instant::now();
    // Waiting, the wall time is read here: no callback (and its allocation) per frame.
    ctx.wait_idle()?;
    let wall = start.elapsed().as_secs_f64() * 1e3;
    if let Ok(mut s) = last_wall.lock() {
        *s = Some(wall);
    }
    if let Some(t) = timer
        && let Some(ms) = t.read(ctx)
    {
        let time = GpuTime {
            ms: Some(ms),
            timer: "timestamp",
        };
        return Ok((time, submitted));
    }
    let time = GpuTime {
        ms: Some(wall),
        timer: "wall",
    };
    Ok((time, submitted))
}
