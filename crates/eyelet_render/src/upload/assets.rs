//! Meshes and textures on the GPU: uploaded when added or changed (their asset stamp is
//! newer than the one uploaded), replaced in place, freed with their store entry.

use eyelet_scene::{Assets, Handle, Mesh, Texture};
use wgpu::util::DeviceExt;

use super::SceneBuffers;
use crate::GpuContext;
use crate::pipeline::Layouts;

/// A mesh's vertex and index buffers.
pub(crate) struct GpuMesh {
    pub(super) stamp: u64,
    pub positions: wgpu::Buffer,
    pub normals: wgpu::Buffer,
    pub uvs: Option<wgpu::Buffer>,
    pub colors: Option<wgpu::Buffer>,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
    pub(super) bytes: u64,
}

impl GpuMesh {
    fn buffers(&self) -> impl Iterator<Item = &wgpu::Buffer> {
        [&self.positions, &self.normals, &self.indices]
            .into_iter()
            .chain(self.uvs.as_ref())
            .chain(self.colors.as_ref())
    }

    pub(super) fn destroy(&self) {
        self.buffers().for_each(wgpu::Buffer::destroy);
    }
}

/// A base-colour texture with its bind group (texture and sampler).
pub(crate) struct GpuTexture {
    pub(super) stamp: u64,
    /// Mipmap levels uploaded: the whole chain, or 1 where mipmaps are off (the renderer's
    /// setting, or a sampler without a `mipmap_filter`).
    pub(super) levels: u32,
    pub(super) texture: wgpu::Texture,
    pub bind_group: wgpu::BindGroup,
    pub(super) bytes: u64,
}

impl SceneBuffers {
    /// Uploads `handle`'s mesh unless the GPU copy is current; returns the bytes written.
    pub fn ensure_mesh(
        &mut self,
        device: &wgpu::Device,
        meshes: &Assets<Mesh>,
        handle: Handle<Mesh>,
    ) -> u64 {
        let (Some(mesh), Some(stamp)) = (meshes.get(handle), meshes.stamp_of(handle)) else {
            return 0;
        };
        if self.meshes.get(&handle).is_some_and(|m| m.stamp == stamp) {
            return 0;
        }
        if let Some(old) = self.meshes.remove(&handle) {
            self.tally.buffers -= old.bytes;
            old.destroy();
        }
        let make = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
            // wgpu refuses empty buffers for binding; give an empty mesh 4 bytes.
            let bytes = if bytes.is_empty() {
                &[0u8; 4][..]
            } else {
                bytes
            };
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage: usage | wgpu::BufferUsages::COPY_DST,
            })
        };
        let v = wgpu::BufferUsages::VERTEX;
        let positions = make("mesh positions", bytemuck::cast_slice(mesh.positions()), v);
        let normals = make("mesh normals", bytemuck::cast_slice(mesh.normals()), v);
        let uvs = mesh
            .uvs()
            .map(|u| make("mesh uvs", bytemuck::cast_slice(u), v));
        let colors = mesh
            .colors()
            .map(|c| make("mesh colours", bytemuck::cast_slice(c), v));
        let indices = make(
            "mesh indices",
            bytemuck::cast_slice(mesh.indices()),
            wgpu::BufferUsages::INDEX,
        );
        let bytes = [&positions, &normals, &indices]
            .into_iter()
            .chain(uvs.as_ref())
            .chain(colors.as_ref())
            .map(wgpu::Buffer::size)
            .sum();
        self.tally.buffers += bytes;
        self.meshes.insert(
            handle,
            GpuMesh {
                stamp,
                positions,
                normals,
                uvs,
                colors,
                indices,
                index_count: mesh.indices().len() as u32,
                bytes,
            },
        );
        bytes
    }

    /// Uploads `handle`'s texture unless the GPU copy is current; returns the bytes written.
    /// With `mipmaps`, every level of its chain goes up (where its sampler has a
    /// `mipmap_filter`), else level 0 alone.
    pub fn ensure_texture(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        sampler: &wgpu::Sampler,
        textures: &Assets<Texture>,
        handle: Handle<Texture>,
        mipmaps: bool,
    ) -> u64 {
        let (Some(tex), Some(stamp)) = (textures.get(handle), textures.stamp_of(handle)) else {
            return 0;
        };
        let levels = if mipmaps && tex.sampler.mipmap_filter.is_some() {
            tex.level_count()
        } else {
            1
        };
        if (self.textures.get(&handle)).is_some_and(|t| t.stamp == stamp && t.levels == levels) {
            return 0;
        }
        if let Some(old) = self.textures.remove(&handle) {
            self.tally.textures -= old.bytes;
            old.texture.destroy();
        }
        let size = wgpu::Extent3d {
            width: tex.width(),
            height: tex.height(),
            depth_or_array_layers: 1,
        };
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("base colour"),
            size,
            mip_level_count: levels,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let mut bytes = 0;
        for (k, level) in tex.levels().take(levels as usize).enumerate() {
            ctx.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: k as u32,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                level.rgba8,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * level.width),
                    rows_per_image: Some(level.height),
                },
                wgpu::Extent3d {
                    width: level.width,
                    height: level.height,
                    depth_or_array_layers: 1,
                },
            );
            bytes += level.rgba8.len() as u64;
        }
        let view = texture.create_view(&Default::default());
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("base colour"),
            layout: &layouts.texture,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(sampler),
                },
            ],
        });
        self.tally.textures += bytes;
        self.textures.insert(
            handle,
            GpuTexture {
                stamp,
                levels,
                texture,
                bind_group,
                bytes,
            },
        );
        bytes
    }

    /// The GPU copy of a mesh.
    pub fn mesh(&self, h: Handle<Mesh>) -> Option<&GpuMesh> {
        self.meshes.get(&h)
    }

    /// The GPU copy of a texture.
    pub fn texture(&self, h: Handle<Texture>) -> Option<&GpuTexture> {
        self.textures.get(&h)
    }
}
