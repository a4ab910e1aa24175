//! Encode: the frame's draws recorded into render passes: the hidden area first, then
//! opaque and masked batches, then blended ones back to front (the order [`Plan`] gives).
//!
//! One multiview pass draws both eyes where the device has multiview; otherwise one pass per
//! eye layer binds the view uniforms at that eye's dynamic offset, each followed by its
//! resolve draw where the attachments carry a [`resolver`](OwnedAttachments::resolver).
//! Each pass's draws are a list of commands (`draws`), replayed from a render bundle where
//! they repeat the same pass's last frame (`replay`).

mod draws;
mod replay;

pub(crate) use replay::Replay;

use crate::batch::Plan;
use crate::hidden_area::HiddenArea;
use crate::pipeline::PipelineCache;
use crate::submit::GpuTimer;
use crate::targets::{EyeTargets, OwnedAttachments, PassAttachments};
use crate::upload::SceneBuffers;

/// What a frame's passes need.
pub(crate) struct EncodeInput<'a> {
    /// Makes the bundles of draws that repeat.
    pub device: &'a wgpu::Device,
    pub plan: &'a Plan,
    pub scene: &'a SceneBuffers,
    pub pipelines: &'a PipelineCache,
    pub attachments: &'a OwnedAttachments,
    pub targets: &'a EyeTargets,
    /// Linear clear colour.
    pub clear: wgpu::Color,
    /// One multiview pass instead of one pass per eye.
    pub multiview: bool,
    /// Samples per pixel of the passes' attachments.
    pub samples: u32,
    /// The hidden area, drawn first in each pass.
    pub hidden: &'a HiddenArea,
    /// Timestamps at the start of the first and the end of the last pass.
    pub timer: Option<&'a GpuTimer>,
    /// Replay draws that repeat from a bundle ([`RendererSettings::replay_draws`]).
    ///
    /// [`RendererSettings::replay_draws`]: crate::RendererSettings::replay_draws
    pub replay: bool,
}

/// What was recorded.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Encoded {
    /// Draw calls over all passes.
    pub draw_calls: u32,
    /// Texture bind-group binds over all passes.
    pub texture_binds: u32,
    /// Vertex- and index-buffer binds over all passes.
    pub buffer_binds: u32,
    /// Render passes.
    pub passes: u32,
    /// Draw calls replayed from a bundle.
    pub replayed: u32,
}

/// Records the frame into `encoder`.
pub(crate) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    input: &EncodeInput,
    replay: &mut Replay,
) -> Encoded {
    let mut out = Encoded::default();
    if input.multiview {
        if let Some(both) = input.attachments.both(input.targets) {
            pass(
                encoder,
                input,
                replay,
                &both,
                (None, 0),
                (true, true),
                &mut out,
            );
        }
    } else {
        let resolver = input.attachments.resolver.as_ref();
        for eye in 0..2 {
            let att = input.attachments.eye(input.targets, eye);
            let offset = if eye == 0 { 0 } else { input.scene.view_slot };
            let last = eye == 1 && resolver.is_none();
            pass(
                encoder,
                input,
                replay,
                &att,
                (Some(eye), offset),
                (eye == 0, last),
                &mut out,
            );
            if let Some(r) = resolver {
                // The eye's samples averaged into its layer (the pass could not resolve there).
                let timestamps = input.timer.and_then(|t| t.pass_writes(false, eye == 1));
                r.encode(encoder, eye, &input.targets.layers[eye], timestamps);
            }
        }
    }
    out
}

fn pass(
    encoder: &mut wgpu::CommandEncoder,
    input: &EncodeInput,
    replay: &mut Replay,
    att: &PassAttachments,
    (eye, view_offset): (Option<usize>, u32),
    (first, last): (bool, bool),
    out: &mut Encoded,
) {
    let timestamp_writes = input.timer.and_then(|t| t.pass_writes(first, last));
    let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("eyelet eyes"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: att.color,
            depth_slice: None,
            resolve_target: att.resolve,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(input.clear),
                store: if att.resolve.is_some() {
                    wgpu::StoreOp::Discard
                } else {
                    wgpu::StoreOp::Store
                },
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: att.depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(0.0),
                store: if att.store_depth {
                    wgpu::StoreOp::Store
                } else {
                    wgpu::StoreOp::Discard
                },
            }),
            stencil_ops: None,
        }),
        timestamp_writes,
        occlusion_query_set: None,
        multiview_mask: input
            .multiview
            .then(|| std::num::NonZeroU32::new(0b11).expect("nonzero")),
    });
    out.passes += 1;
    let shape = (input.multiview, input.samples, input.targets.format);
    input.hidden.draw(&mut rp, shape, eye);
    let drawn = replay.draw(&mut rp, input, eye.unwrap_or(0), view_offset, input.replay);
    out.draw_calls += drawn.draw_calls;
    out.texture_binds += drawn.texture_binds;
    out.buffer_binds += drawn.buffer_binds;
    out.replayed += drawn.replayed;
}
