//! Meshes in shared buffers: the vertices of many meshes with the same attributes lie in one
//! set of vertex buffers, and their indices in one index buffer, so a pass binds the buffers
//! once for all of them and each draw names its mesh by its index range alone.
//!
//! The buffers come in *chunks*. A mesh goes into the first chunk with its attributes that
//! has room for its vertices and indices (first fit); where none has, a new chunk is made,
//! as large as the chunks of those attributes together (so a growing scene makes few of
//! them) and at least [`MIN_VERTICES`] / [`MIN_INDICES`]. A chunk is never grown or moved,
//! so nothing is copied on the GPU and a placed mesh keeps its place; a removed mesh's
//! ranges are free for the next, and a chunk whose last mesh went is freed whole. A mesh
//! edited in place goes back into its chunk where it fits, often into the same range (a
//! mesh deformed every frame keeps its buffers, and its draws replay). Indices
//! are stored rebased to the chunk (each plus the mesh's first vertex), so a draw needs no
//! base vertex, which not every GL device has.
//!
//! With sharing off ([`RendererSettings::share_mesh_buffers`]), every mesh gets a chunk of
//! its own, of exactly its size.
//!
//! A mesh one of whose arrays is larger than the device's largest buffer is left out (the
//! frame is drawn without it, and a `tracing` warning names it once a version); where its
//! arrays fit, so does its chunk, which is made no larger than the device allows.
//!
//! [`RendererSettings::share_mesh_buffers`]: crate::RendererSettings::share_mesh_buffers

use std::ops::Range;

use eyelet_scene::Mesh;

use super::GpuBytes;
use super::free_ranges::FreeRanges;
use crate::GpuContext;

/// The fewest vertices a shared chunk holds: a small scene's chunk of every attribute
/// takes 36–76 KiB with its indices.
pub(crate) const MIN_VERTICES: u32 = 1024;
/// The fewest indices a shared chunk holds.
pub(crate) const MIN_INDICES: u32 = 3 * 1024;

/// A vertex array a chunk may hold: one vertex buffer, with its bytes per vertex as the
/// pipelines' vertex layouts read them. Every mesh has positions and normals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum VertexArray {
    Positions,
    Normals,
    Uvs,
    Colors,
    Tangents,
}

impl VertexArray {
    const ALL: [Self; 5] = [
        Self::Positions,
        Self::Normals,
        Self::Uvs,
        Self::Colors,
        Self::Tangents,
    ];

    /// Bytes per vertex.
    fn size(self) -> u64 {
        match self {
            Self::Positions | Self::Normals => 12,
            Self::Uvs => 8,
            Self::Colors | Self::Tangents => 16,
        }
    }

    /// What a message calls it, and its buffer's label.
    fn names(self) -> (&'static str, &'static str) {
        match self {
            Self::Positions => ("positions", "mesh positions"),
            Self::Normals => ("normals", "mesh normals"),
            Self::Uvs => ("uvs", "mesh uvs"),
            Self::Colors => ("colours", "mesh colours"),
            Self::Tangents => ("tangents", "mesh tangents"),
        }
    }

    /// `mesh`'s data of this array, if it has it.
    fn data(self, mesh: &Mesh) -> Option<&[u8]> {
        match self {
            Self::Positions => Some(bytemuck::cast_slice(mesh.positions())),
            Self::Normals => Some(bytemuck::cast_slice(mesh.normals())),
            Self::Uvs => mesh.uvs().map(bytemuck::cast_slice),
            Self::Colors => mesh.colors().map(bytemuck::cast_slice),
            Self::Tangents => mesh.tangents().map(bytemuck::cast_slice),
        }
    }
}

/// Bytes per index (`u32`).
const INDEX_SIZE: u64 = 4;

/// Which vertex arrays a mesh has, in [`VertexArray::ALL`]'s order: meshes share a chunk
/// only where these agree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Attributes([bool; 5]);

impl Attributes {
    fn of(mesh: &Mesh) -> Self {
        Self(VertexArray::ALL.map(|a| a.data(mesh).is_some()))
    }

    /// The arrays it has.
    fn arrays(self) -> impl Iterator<Item = VertexArray> {
        VertexArray::ALL
            .into_iter()
            .zip(self.0)
            .filter_map(|(a, has)| has.then_some(a))
    }
}

/// One chunk's buffers, as a pass binds them.
pub(crate) struct MeshBuffers {
    /// By [`VertexArray`], those the chunk's meshes have.
    vertex: [Option<wgpu::Buffer>; 5],
    pub indices: wgpu::Buffer,
}

impl MeshBuffers {
    /// The vertex buffer of `array` (`None` where the chunk's meshes lack it).
    pub fn vertex(&self, array: VertexArray) -> Option<&wgpu::Buffer> {
        self.vertex[array as usize].as_ref()
    }

    fn all(&self) -> impl Iterator<Item = &wgpu::Buffer> {
        self.vertex.iter().flatten().chain([&self.indices])
    }
}

struct Chunk {
    attributes: Attributes,
    buffers: MeshBuffers,
    vertex_capacity: u32,
    index_capacity: u32,
    vertices: FreeRanges,
    indices: FreeRanges,
    /// Meshes placed in it.
    meshes: u32,
    bytes: u64,
}

/// Where a mesh lies: its chunk, and its vertices and indices there (never empty).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Placed {
    pub chunk: usize,
    pub vertices: Range<u32>,
    pub indices: Range<u32>,
    /// The bytes its upload wrote.
    pub bytes: u64,
}

/// Every mesh's vertices and indices, in chunks of shared buffers.
#[derive(Default)]
pub(crate) struct MeshArena {
    /// By number; a freed chunk leaves `None` (its number is taken by the next one).
    chunks: Vec<Option<Chunk>>,
}

impl MeshArena {
    /// Places `mesh` and writes its vertices and indices; `None` for a mesh with nothing to
    /// draw (no vertices or no indices), which takes no room. `shared`: in the first chunk
    /// with room, else in a chunk of its own. Refused, taking no room, where one of its
    /// arrays is larger than the device's largest buffer.
    pub fn insert(
        &mut self,
        ctx: &GpuContext,
        mesh: &Mesh,
        shared: bool,
        tally: &mut GpuBytes,
    ) -> Result<Option<Placed>, TooLarge> {
        let (n_vertices, n_indices) = (mesh.positions().len() as u64, mesh.indices().len() as u64);
        if n_vertices == 0 || n_indices == 0 {
            return Ok(None);
        }
        let attributes = Attributes::of(mesh);
        check_size(
            attributes,
            n_vertices,
            n_indices,
            ctx.device.limits().max_buffer_size,
        )?;
        // (Both fit in u32: checked.)
        let (n_vertices, n_indices) = (n_vertices as u32, n_indices as u32);
        let found = shared
            .then(|| {
                self.chunks.iter().position(|c| {
                    c.as_ref().is_some_and(|c| {
                        c.attributes == attributes
                            && c.vertices.fits(n_vertices)
                            && c.indices.fits(n_indices)
                    })
                })
            })
            .flatten();
        let chunk = match found {
            Some(i) => i,
            None => {
                let (vertices, indices) = if shared {
                    self.shared_size(ctx, attributes, n_vertices, n_indices)
                } else {
                    (n_vertices, n_indices)
                };
                let c = new_chunk(&ctx.device, attributes, vertices, indices);
                tally.buffers += c.bytes;
                match self.chunks.iter().position(Option::is_none) {
                    Some(i) => {
                        self.chunks[i] = Some(c);
                        i
                    }
                    None => {
                        self.chunks.push(Some(c));
                        self.chunks.len() - 1
                    }
                }
            }
        };
        let c = self.chunks[chunk].as_mut().expect("a live chunk");
        let vertices = c.vertices.take(n_vertices).expect("checked to fit");
        let indices = c.indices.take(n_indices).expect("checked to fit");
        c.meshes += 1;
        let bytes = write(ctx, &c.buffers, mesh, vertices.start, indices.start);
        Ok(Some(Placed {
            chunk,
            vertices,
            indices,
            bytes,
        }))
    }

    /// The size of a new shared chunk for a mesh of `n_vertices` and `n_indices`: those of
    /// the live chunks with the same attributes together, at least the minimum and the
    /// mesh's, at most what the device's largest buffer holds (where the mesh fits in that).
    fn shared_size(
        &self,
        ctx: &GpuContext,
        attributes: Attributes,
        n_vertices: u32,
        n_indices: u32,
    ) -> (u32, u32) {
        let (mut vertices, mut indices) = (0u32, 0u32);
        for c in self.chunks.iter().flatten() {
            if c.attributes == attributes {
                vertices = vertices.saturating_add(c.vertex_capacity);
                indices = indices.saturating_add(c.index_capacity);
            }
        }
        // As many as the widest of the chunk's arrays holds.
        let max = ctx.device.limits().max_buffer_size;
        let widest = attributes
            .arrays()
            .map(VertexArray::size)
            .max()
            .unwrap_or(1);
        let most_vertices = u32::try_from(max / widest).unwrap_or(u32::MAX);
        let most_indices = u32::try_from(max / INDEX_SIZE).unwrap_or(u32::MAX);
        (
            vertices
                .max(MIN_VERTICES)
                .min(most_vertices)
                .max(n_vertices),
            indices.max(MIN_INDICES).min(most_indices).max(n_indices),
        )
    }

    /// Frees `placed`'s ranges, and its chunk where it was the last mesh there.
    pub fn remove(&mut self, placed: &Placed, tally: &mut GpuBytes) {
        self.release(placed);
        self.free_if_empty(placed.chunk, tally);
    }

    /// Gives `placed`'s ranges back, keeping its chunk even where it is now empty (a mesh
    /// edited in place goes back there, into the same buffers).
    pub fn release(&mut self, placed: &Placed) {
        if let Some(c) = self.chunks.get_mut(placed.chunk).and_then(Option::as_mut) {
            c.vertices.give(placed.vertices.clone());
            c.indices.give(placed.indices.clone());
            c.meshes -= 1;
        }
    }

    /// Frees chunk `chunk` if no mesh lies in it.
    pub fn free_if_empty(&mut self, chunk: usize, tally: &mut GpuBytes) {
        let Some(slot) = self.chunks.get_mut(chunk) else {
            return;
        };
        if let Some(c) = slot.as_ref().filter(|c| c.meshes == 0) {
            tally.buffers -= c.bytes;
            c.buffers.all().for_each(wgpu::Buffer::destroy);
            *slot = None;
        }
    }

    /// The buffers of chunk `chunk`.
    pub fn buffers(&self, chunk: usize) -> Option<&MeshBuffers> {
        self.chunks.get(chunk)?.as_ref().map(|c| &c.buffers)
    }
}

/// Why a mesh was left out: it does not fit the device's buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub(crate) enum TooLarge {
    /// One array takes more bytes than the device's largest buffer.
    #[error("its {what} take {bytes} bytes, more than the device's largest buffer ({limit} bytes)")]
    Buffer {
        what: &'static str,
        bytes: u64,
        limit: u64,
    },
    /// More vertices or indices than 32-bit indices can count.
    #[error("its {0} {1} are more than 32-bit indices count")]
    Count(u64, &'static str),
}

/// Fails where an array of a mesh of `vertices` and `indices` with `attributes` takes more
/// than `limit` bytes (the device's `max_buffer_size`), or a count exceeds `u32`.
fn check_size(
    attributes: Attributes,
    vertices: u64,
    indices: u64,
    limit: u64,
) -> Result<(), TooLarge> {
    for (n, what) in [(vertices, "vertices"), (indices, "indices")] {
        if n > u64::from(u32::MAX) {
            return Err(TooLarge::Count(n, what));
        }
    }
    let arrays = attributes
        .arrays()
        .map(|a| (a.names().0, vertices * a.size()))
        .chain([("indices", indices * INDEX_SIZE)]);
    for (what, bytes) in arrays {
        if bytes > limit {
            return Err(TooLarge::Buffer { what, bytes, limit });
        }
    }
    Ok(())
}

fn new_chunk(device: &wgpu::Device, attributes: Attributes, vertices: u32, indices: u32) -> Chunk {
    let make = |label: &str, bytes: u64, usage: wgpu::BufferUsages| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    };
    let vertex = VertexArray::ALL.map(|a| {
        attributes.0[a as usize].then(|| {
            make(
                a.names().1,
                vertices as u64 * a.size(),
                wgpu::BufferUsages::VERTEX,
            )
        })
    });
    let indices_buffer = make(
        "mesh indices",
        indices as u64 * INDEX_SIZE,
        wgpu::BufferUsages::INDEX,
    );
    let buffers = MeshBuffers {
        vertex,
        indices: indices_buffer,
    };
    Chunk {
        attributes,
        bytes: buffers.all().map(wgpu::Buffer::size).sum(),
        buffers,
        vertex_capacity: vertices,
        index_capacity: indices,
        vertices: FreeRanges::new(vertices),
        indices: FreeRanges::new(indices),
        meshes: 0,
    }
}

/// Writes `mesh` into `buffers` from vertex `first_vertex` and index `first_index`, its
/// indices rebased to the chunk; returns the bytes written.
fn write(
    ctx: &GpuContext,
    buffers: &MeshBuffers,
    mesh: &Mesh,
    first_vertex: u32,
    first_index: u32,
) -> u64 {
    let queue = &ctx.queue;
    let mut bytes = 0;
    for a in VertexArray::ALL {
        if let (Some(buffer), Some(data)) = (buffers.vertex(a), a.data(mesh)) {
            queue.write_buffer(buffer, first_vertex as u64 * a.size(), data);
            bytes += data.len() as u64;
        }
    }
    let offset = first_index as u64 * INDEX_SIZE;
    if first_vertex == 0 {
        queue.write_buffer(
            &buffers.indices,
            offset,
            bytemuck::cast_slice(mesh.indices()),
        );
    } else {
        let rebased: Vec<u32> = mesh.indices().iter().map(|i| i + first_vertex).collect();
        queue.write_buffer(&buffers.indices, offset, bytemuck::cast_slice(&rebased));
    }
    bytes + mesh.indices().len() as u64 * INDEX_SIZE
}

#[cfg(test)]
mod tests {
    use super::{Attributes, TooLarge, check_size};

    #[test]
    fn a_mesh_is_refused_only_where_an_array_outgrows_the_largest_buffer() {
        let plain = Attributes([true, true, false, false, false]);
        let tangents = Attributes([true, true, false, false, true]);
        // 100 vertices: 1,200 bytes of positions and normals, 1,600 of tangents.
        assert_eq!(
            check_size(plain, 100, 300, 1200),
            Ok(()),
            "exactly the limit fits"
        );
        assert_eq!(
            check_size(plain, 100, 300, 1199),
            Err(TooLarge::Buffer {
                what: "positions",
                bytes: 1200,
                limit: 1199
            })
        );
        assert_eq!(
            check_size(tangents, 100, 300, 1200),
            Err(TooLarge::Buffer {
                what: "tangents",
                bytes: 1600,
                limit: 1200
            }),
            "the widest array the mesh has is named"
        );
        assert_eq!(
            check_size(plain, 3, 400, 1200),
            Err(TooLarge::Buffer {
                what: "indices",
                bytes: 1600,
                limit: 1200
            })
        );
        let huge = u64::from(u32::MAX) + 1;
        assert_eq!(
            check_size(plain, huge, 3, u64::MAX),
            Err(TooLarge::Count(huge, "vertices"))
        );
        assert_eq!(
            check_size(plain, 3, huge, u64::MAX),
            Err(TooLarge::Count(huge, "indices"))
        );
        let message = check_size(tangents, 100, 300, 1200)
            .unwrap_err()
            .to_string();
        assert_eq!(
            message,
            "its tangents take 1600 bytes, more than the device's largest buffer (1200 bytes)"
        );
    }
}
