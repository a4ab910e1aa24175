//! The draws of one pass as a list of commands, built from the plan each frame: what
//! [`replay`](super::replay) records into the pass, or replays from a render bundle where
//! the list is the one the same pass had last frame.
//!
//! A mesh's vertices lie in its chunk's shared buffers (`upload::mesh_arena`), so
//! meshes of one chunk bind no buffer between their draws: each draw names its index range.
//!
//! A draw whose instances share one material binds group 0 again at its material entry's
//! offset, where that differs from the bound one. A pipeline change may change which
//! attribute a vertex-buffer slot holds, so the mesh's buffers are looked at again after
//! one; a slot (or the index buffer) is bound only where its buffer changes, since a pass
//! keeps them across draws and pipelines.

use std::ops::Range;

use super::EncodeInput;
use crate::upload::VertexArray;

/// One command of a pass's draws, holding the resources it binds. wgpu's handles compare by
/// identity, so two equal lists record the same commands on the same resources (what the
/// buffers hold may differ: a bundle keeps the buffers, not their contents).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Command {
    Pipeline(wgpu::RenderPipeline),
    /// Group 0, the frame's: the eye's view offset and a material entry's offset.
    FrameGroup {
        group: wgpu::BindGroup,
        offsets: [u32; 2],
    },
    /// A group without dynamic offsets: the base texture (1) or the other maps (2).
    Group {
        index: u32,
        group: wgpu::BindGroup,
    },
    VertexBuffer {
        slot: u32,
        buffer: wgpu::Buffer,
    },
    IndexBuffer(wgpu::Buffer),
    DrawIndexed {
        indices: Range<u32>,
        instances: Range<u32>,
    },
}

/// A pass's draw commands and what they count.
#[derive(Debug, Default)]
pub(crate) struct DrawList {
    pub commands: Vec<Command>,
    /// Draw calls among the commands.
    pub draw_calls: u32,
    /// Texture bind-group binds among them.
    pub texture_binds: u32,
    /// Vertex- and index-buffer binds among them.
    pub buffer_binds: u32,
}

impl DrawList {
    /// Fills the list (emptied first, its capacity kept) with the draws of `input`'s plan,
    /// group 0 bound at `view_offset` (the eye's view uniforms).
    pub fn build(&mut self, input: &EncodeInput, view_offset: u32) {
        self.commands.clear();
        self.draw_calls = 0;
        self.texture_binds = 0;
        self.buffer_binds = 0;
        let scene = input.scene;
        let frame_group = |entry: u32| Command::FrameGroup {
            group: scene.frame_group.clone(),
            offsets: [view_offset, entry * scene.material_stride],
        };
        self.commands.push(frame_group(0));
        let mut bound_entry = 0;
        let mut bound_pipeline = None;
        let mut bound_mesh = None;
        let mut bound_texture = None;
        let mut bound_maps = None;
        // Positions, normals, up to three optional attributes, the placements.
        let mut bound_buffers: [Option<wgpu::Buffer>; 6] = Default::default();
        let mut bound_indices: Option<wgpu::Buffer> = None;
        for b in &input.plan.batches {
            let (Some(pipeline), Some((mesh, buffers))) =
                (input.pipelines.get(&b.key), scene.mesh(b.mesh))
            else {
                continue;
            };
            if b.count == 0 {
                continue;
            }
            if bound_pipeline != Some(b.key) {
                self.commands.push(Command::Pipeline(pipeline.clone()));
                bound_pipeline = Some(b.key);
                bound_mesh = None;
            }
            if let Some((_, entry)) = b.material_entry
                && entry != bound_entry
            {
                self.commands.push(frame_group(entry));
                bound_entry = entry;
            }
            if b.key.textured {
                let Some(tex) = b.texture.and_then(|t| scene.texture(t)) else {
                    continue;
                };
                if bound_texture != b.texture {
                    self.bind(1, &tex.bind_group);
                    bound_texture = b.texture;
                }
            }
            if b.key.has_maps() {
                let Some(group) = scene.maps(&b.maps) else {
                    continue;
                };
                if bound_maps != Some(b.maps) {
                    self.bind(2, group);
                    bound_maps = Some(b.maps);
                }
            }
            if bound_mesh != Some(b.mesh) {
                let optional = [
                    (b.key.uses_uvs(), VertexArray::Uvs),
                    (b.key.vertex_colors, VertexArray::Colors),
                    (b.key.normal_mapped, VertexArray::Tangents),
                ];
                // A batch whose pipeline reads an attribute its mesh lacks is not drawn.
                if optional
                    .iter()
                    .any(|&(used, a)| used && buffers.vertex(a).is_none())
                {
                    continue;
                }
                let used = optional
                    .into_iter()
                    .filter_map(|(used, a)| used.then_some(a));
                // The placements in draw order come after the mesh's attributes (the
                // pipeline's instance-rate buffer).
                let slots = [VertexArray::Positions, VertexArray::Normals]
                    .into_iter()
                    .chain(used)
                    .filter_map(|a| buffers.vertex(a))
                    .chain([&scene.placements.buffer]);
                for (slot, buffer) in (0..).zip(slots) {
                    // A slot keeps its buffer across draws and pipelines: bound once.
                    let bound = &mut bound_buffers[slot as usize];
                    if bound.as_ref() != Some(buffer) {
                        *bound = Some(buffer.clone());
                        self.commands.push(Command::VertexBuffer {
                            slot,
                            buffer: buffer.clone(),
                        });
                        self.buffer_binds += 1;
                    }
                }
                if bound_indices.as_ref() != Some(&buffers.indices) {
                    bound_indices = Some(buffers.indices.clone());
                    self.commands
                        .push(Command::IndexBuffer(buffers.indices.clone()));
                    self.buffer_binds += 1;
                }
                bound_mesh = Some(b.mesh);
            }
            self.commands.push(Command::DrawIndexed {
                indices: mesh.indices.clone(),
                instances: b.first..b.first + b.count,
            });
            self.draw_calls += 1;
        }
    }

    fn bind(&mut self, index: u32, group: &wgpu::BindGroup) {
        self.commands.push(Command::Group {
            index,
            group: group.clone(),
        });
        self.texture_binds += 1;
    }
}

/// Records `commands` (a `&[Command]`) into `$encoder`: a render pass or a render bundle's
/// encoder, which have the same methods but bind resources for different lifetimes.
macro_rules! record {
    ($encoder:expr, $commands:expr) => {
        for command in $commands {
            use $crate::encode::draws::Command as C;
            match command {
                C::Pipeline(p) => $encoder.set_pipeline(p),
                C::FrameGroup { group, offsets } => $encoder.set_bind_group(0, group, offsets),
                C::Group { index, group } => $encoder.set_bind_group(*index, group, &[]),
                C::VertexBuffer { slot, buffer } => {
                    $encoder.set_vertex_buffer(*slot, buffer.slice(..));
                }
                C::IndexBuffer(buffer) => {
                    $encoder.set_index_buffer(buffer.slice(..), wgpu::IndexFormat::Uint32);
                }
                C::DrawIndexed { indices, instances } => {
                    $encoder.draw_indexed(indices.clone(), 0, instances.clone());
                }
            }
        }
    };
}
pub(crate) use record;
