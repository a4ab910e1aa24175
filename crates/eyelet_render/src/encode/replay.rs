//! Replay: a pass whose draws are the same commands as the same pass's last frame replays
//! them from a render bundle, recorded once, instead of recording every draw again.
//!
//! Why: recording is most of a still frame's CPU time, and wgpu validates and encodes each
//! command of a recorded pass at `finish`; a bundle's commands were validated when it was
//! made, and executing it replays them. A scene that stands still, or whose objects move
//! but keep their batches (placements are buffer contents, not commands), draws the same
//! commands frame after frame. The list is built every frame from the plan and compared
//! whole (resources by identity), so a bundle is never replayed for draws it does not hold.
//!
//! A list first seen is recorded into the pass; the bundle is made the second frame in a
//! row it is seen, so a scene whose draws change every frame never pays for making one.

use super::EncodeInput;
use super::draws::{DrawList, record};

/// What a bundle must match in the pass it is executed in: the colour format, the samples
/// per pixel and whether the pass is multiview.
pub(crate) type BundleShape = (wgpu::TextureFormat, u32, bool);

/// The draws kept for each of a frame's passes (one multiview pass, or one per eye).
#[derive(Debug, Default)]
pub(crate) struct Replay {
    passes: [Kept; 2],
    /// The list being built, swapped with a pass's kept one.
    scratch: DrawList,
}

/// One pass's last draws, and their bundle once they repeated.
#[derive(Debug, Default)]
struct Kept {
    shape: Option<BundleShape>,
    list: DrawList,
    bundle: Option<wgpu::RenderBundle>,
}

/// What [`Replay::draw`] recorded.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Drawn {
    pub draw_calls: u32,
    pub texture_binds: u32,
    pub buffer_binds: u32,
    /// Draw calls replayed from a bundle (0 where they were recorded).
    pub replayed: u32,
}

impl Replay {
    /// Records the draws of `input`'s plan for pass `pass` (0 or 1) into `rp`, group 0 at
    /// `view_offset`: replayed from the pass's bundle where they are the commands it holds;
    /// otherwise recorded, and kept (as a bundle the second frame they repeat) where
    /// `replay` allows.
    pub fn draw(
        &mut self,
        rp: &mut wgpu::RenderPass<'_>,
        input: &EncodeInput,
        pass: usize,
        view_offset: u32,
        replay: bool,
    ) -> Drawn {
        self.scratch.build(input, view_offset);
        let shape = (input.targets.format, input.samples, input.multiview);
        let kept = &mut self.passes[pass];
        let (draw_calls, texture_binds) = (self.scratch.draw_calls, self.scratch.texture_binds);
        let buffer_binds = self.scratch.buffer_binds;
        let drawn = |replayed: bool| Drawn {
            draw_calls,
            texture_binds,
            buffer_binds,
            replayed: if replayed { draw_calls } else { 0 },
        };
        let repeats = kept.shape == Some(shape) && kept.list.commands == self.scratch.commands;
        if !replay || !repeats {
            record!(rp, &self.scratch.commands);
            let out = drawn(false);
            if replay {
                std::mem::swap(&mut kept.list, &mut self.scratch);
                kept.shape = Some(shape);
            } else {
                *kept = Kept::default();
            }
            kept.bundle = None;
            return out;
        }
        let bundle = kept
            .bundle
            .get_or_insert_with(|| make_bundle(input.device, &kept.list, shape));
        rp.execute_bundles(std::iter::once(&*bundle));
        drawn(true)
    }

    /// Drops every kept list and bundle (what they hold stays alive until then).
    pub fn forget(&mut self) {
        *self = Self::default();
    }
}

/// A bundle of `list`'s commands for passes of `shape` (reversed-Z depth, written).
fn make_bundle(
    device: &wgpu::Device,
    list: &DrawList,
    (format, samples, multiview): BundleShape,
) -> wgpu::RenderBundle {
    let mut encoder = device.create_render_bundle_encoder(&wgpu::RenderBundleEncoderDescriptor {
        label: Some("eyelet draws"),
        color_formats: &[Some(format)],
        depth_stencil: Some(wgpu::RenderBundleDepthStencil {
            format: crate::targets::DEPTH_FORMAT,
            depth_read_only: false,
            stencil_read_only: true,
        }),
        sample_count: samples,
        multiview: multiview.then(|| std::num::NonZeroU32::new(0b11).expect("nonzero")),
    });
    record!(encoder, &list.commands);
    encoder.finish(&wgpu::RenderBundleDescriptor {
        label: Some("eyelet draws"),
    })
}
