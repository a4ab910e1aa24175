//! Encode: the frame's draws recorded into render passes: the hidden area first, then
//! opaque and masked batches, then blended ones back to front (the order [`Plan`] gives).
//!
//! One multiview pass draws both eyes where the device has multiview; otherwise one pass per
//! eye layer binds the view uniforms at that eye's dynamic offset, each followed by its
//! resolve draw where the attachments carry a [`resolver`](OwnedAttachments::resolver). A
//! draw whose instances share one material binds group 0 again at its material entry's
//! offset, where that differs from the bound one.

use crate::batch::Plan;
use crate::hidden_area::HiddenArea;
use crate::pipeline::PipelineCache;
use crate::submit::GpuTimer;
use crate::targets::{EyeTargets, OwnedAttachments, PassAttachments};
use crate::upload::SceneBuffers;

/// What a frame's passes need.
pub(crate) struct EncodeInput<'a> {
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
}

/// What was recorded.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Encoded {
    /// Draw calls over all passes.
    pub draw_calls: u32,
    /// Texture bind-group binds over all passes.
    pub texture_binds: u32,
    /// Render passes.
    pub passes: u32,
}

/// Records the frame into `encoder`.
pub(crate) fn encode(encoder: &mut wgpu::CommandEncoder, input: &EncodeInput) -> Encoded {
    let mut out = Encoded::default();
    if input.multiview {
        if let Some(both) = input.attachments.both(input.targets) {
            pass(encoder, input, &both, (None, 0), (true, true), &mut out);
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
    // Group 0 at the eye's view offset and, for a shared-material draw, its material entry.
    let frame_group = &input.scene.frame_group;
    let stride = input.scene.material_stride;
    rp.set_bind_group(0, frame_group, &[view_offset, 0]);
    let mut bound_entry = 0;
    let mut bound_pipeline = None;
    let mut bound_mesh = None;
    let mut bound_texture = None;
    let mut bound_maps = None;
    for b in &input.plan.batches {
        let (Some(pipeline), Some(mesh)) = (input.pipelines.get(&b.key), input.scene.mesh(b.mesh))
        else {
            continue;
        };
        if mesh.index_count == 0 || b.count == 0 {
            continue;
        }
        if bound_pipeline != Some(b.key) {
            rp.set_pipeline(pipeline);
            bound_pipeline = Some(b.key);
            // A pipeline change may change the vertex-buffer slots.
            bound_mesh = None;
        }
        if let Some((_, entry)) = b.material_entry
            && entry != bound_entry
        {
            rp.set_bind_group(0, frame_group, &[view_offset, entry * stride]);
            bound_entry = entry;
        }
        if b.key.textured {
            let Some(tex) = b.texture.and_then(|t| input.scene.texture(t)) else {
                continue;
            };
            if bound_texture != b.texture {
                rp.set_bind_group(1, &tex.bind_group, &[]);
                bound_texture = b.texture;
                out.texture_binds += 1;
            }
        }
        if b.key.has_maps() {
            let Some(group) = input.scene.maps(&b.maps) else {
                continue;
            };
            if bound_maps != Some(b.maps) {
                rp.set_bind_group(2, group, &[]);
                bound_maps = Some(b.maps);
                out.texture_binds += 1;
            }
        }
        if bound_mesh != Some(b.mesh) {
            let mut slot = 0;
            let mut set = |buf: &wgpu::Buffer| {
                rp.set_vertex_buffer(slot, buf.slice(..));
                slot += 1;
            };
            set(&mesh.positions);
            set(&mesh.normals);
            if b.key.uses_uvs() {
                let Some(uvs) = &mesh.uvs else { continue };
                set(uvs);
            }
            if b.key.vertex_colors {
                let Some(colors) = &mesh.colors else { continue };
                set(colors);
            }
            if b.key.normal_mapped {
                let Some(tangents) = &mesh.tangents else {
                    continue;
                };
                set(tangents);
            }
            // The placements in draw order, after the mesh's attributes (the pipeline's
            // instance-rate buffer).
            set(&input.scene.placements.buffer);
            rp.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            bound_mesh = Some(b.mesh);
        }
        rp.draw_indexed(0..mesh.index_count, 0, b.first..b.first + b.count);
        out.draw_calls += 1;
    }
}
