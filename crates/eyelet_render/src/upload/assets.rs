//! Meshes and textures on the GPU: uploaded when added or changed (their asset stamp is
//! newer than the one uploaded), replaced in place, freed with their store entry.

use eyelet_scene::{Assets, DrawMaps, Handle, Mesh, Texture, TextureEncoding};

use super::SceneBuffers;
use super::mesh_arena::{MeshBuffers, Placed};
use crate::GpuContext;
use crate::pipeline::Layouts;

/// Where a mesh's vertices and indices lie in the [`MeshArena`](super::mesh_arena::MeshArena).
pub(crate) struct GpuMesh {
    pub(super) stamp: u64,
    /// `None` for a mesh with nothing to draw.
    pub placed: Option<Placed>,
}

/// A texture with its bind group as a base colour (texture and sampler), and its view and
/// sampler for the material-map groups.
pub(crate) struct GpuTexture {
    pub(super) stamp: u64,
    /// Mipmap levels uploaded: the whole chain, or 1 where mipmaps are off (the renderer's
    /// setting, or a sampler without a `mipmap_filter`).
    pub(super) levels: u32,
    pub(super) texture: wgpu::Texture,
    pub bind_group: wgpu::BindGroup,
    pub(super) view: wgpu::TextureView,
    pub(super) sampler: wgpu::Sampler,
    pub(super) bytes: u64,
}

impl SceneBuffers {
    /// Uploads `handle`'s mesh unless the GPU copy is current; returns the bytes written.
    /// `shared`: into shared buffers ([`RendererSettings::share_mesh_buffers`]).
    ///
    /// [`RendererSettings::share_mesh_buffers`]: crate::RendererSettings::share_mesh_buffers
    pub fn ensure_mesh(
        &mut self,
        ctx: &GpuContext,
        meshes: &Assets<Mesh>,
        handle: Handle<Mesh>,
        shared: bool,
    ) -> u64 {
        let (Some(mesh), Some(stamp)) = (meshes.get(handle), meshes.stamp_of(handle)) else {
            return 0;
        };
        if self.meshes.get(&handle).is_some_and(|m| m.stamp == stamp) {
            return 0;
        }
        // The old copy's room is given back first and its chunk kept until the new copy is
        // placed: a mesh edited in place takes it again where it fits.
        let old = self.meshes.remove(&handle).and_then(|m| m.placed);
        if let Some(old) = &old {
            self.arena.release(old);
        }
        // One refusal a version of the mesh: kept as not placed, it is not tried again
        // until the mesh changes, and the frame is drawn without it.
        let placed = self
            .arena
            .insert(ctx, mesh, shared, &mut self.tally)
            .unwrap_or_else(|e| {
                tracing::warn!(mesh = ?handle, "a mesh was left out of the frame: {e}");
                None
            });
        if let Some(old) = &old {
            self.arena.free_if_empty(old.chunk, &mut self.tally);
        }
        // A mesh with nothing to draw takes no room and writes nothing.
        let written = placed.as_ref().map_or(0, |p| p.bytes);
        self.meshes.insert(handle, GpuMesh { stamp, placed });
        written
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
        self.texture_generation += 1;
        let size = wgpu::Extent3d {
            width: tex.width(),
            height: tex.height(),
            depth_or_array_layers: 1,
        };
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("texture"),
            size,
            mip_level_count: levels,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: match tex.encoding() {
                TextureEncoding::Srgb => wgpu::TextureFormat::Rgba8UnormSrgb,
                TextureEncoding::Linear => wgpu::TextureFormat::Rgba16Float,
            },
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        // Linear data (normal and occlusion maps) goes up as 16-bit floats holding
        // `byte / 255`: the same values as Rgba8Unorm, but filtered in float. The software
        // rasterizers filter 8-bit unorm texels to 8 bits, which on a normal map's texel-to-
        // texel noise moves the shading normal by up to 1/255 (several 1/255 steps of colour
        // under bright lights; measured on DracoSphereLights' map).
        let half_table: [u16; 256] =
            std::array::from_fn(|i| half::f16::from_f32(i as f32 / 255.0).to_bits());
        let mut widened: Vec<u16> = Vec::new();
        let mut bytes = 0;
        for (k, level) in tex.levels().take(levels as usize).enumerate() {
            let (data, texel_size): (&[u8], u32) = match tex.encoding() {
                TextureEncoding::Srgb => (level.rgba8, 4),
                TextureEncoding::Linear => {
                    widened.clear();
                    widened.extend(level.rgba8.iter().map(|&b| half_table[b as usize]));
                    (bytemuck::cast_slice(&widened), 8)
                }
            };
            ctx.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: k as u32,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                data,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(texel_size * level.width),
                    rows_per_image: Some(level.height),
                },
                wgpu::Extent3d {
                    width: level.width,
                    height: level.height,
                    depth_or_array_layers: 1,
                },
            );
            bytes += data.len() as u64;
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
                view,
                sampler: sampler.clone(),
                bytes,
            },
        );
        bytes
    }

    /// Builds the group-2 bind group of `maps` (whose textures must be uploaded) unless one
    /// built since the last texture upload or removal is kept; a map the draw has none of is
    /// bound to a 1×1 placeholder its shader does not declare.
    pub fn ensure_maps(&mut self, device: &wgpu::Device, layouts: &Layouts, maps: DrawMaps) {
        let generation = self.texture_generation;
        if self
            .map_groups
            .get(&maps)
            .is_some_and(|(g, _)| *g == generation)
        {
            return;
        }
        if self.placeholder.is_none() {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("map placeholder"),
                size: wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            self.tally.textures += 4;
            let view = texture.create_view(&Default::default());
            let sampler = device.create_sampler(&Default::default());
            self.placeholder = Some((texture, view, sampler));
        }
        let Some((_, pv, ps)) = &self.placeholder else {
            return;
        };
        let mut entries = Vec::with_capacity(6);
        for (k, h) in [maps.normal, maps.occlusion, maps.emissive]
            .into_iter()
            .enumerate()
        {
            let (view, sampler) = match h.and_then(|h| self.textures.get(&h)) {
                Some(t) => (&t.view, &t.sampler),
                None if h.is_some() => return,
                None => (pv, ps),
            };
            entries.push(wgpu::BindGroupEntry {
                binding: 2 * k as u32,
                resource: wgpu::BindingResource::TextureView(view),
            });
            entries.push(wgpu::BindGroupEntry {
                binding: 2 * k as u32 + 1,
                resource: wgpu::BindingResource::Sampler(sampler),
            });
        }
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("material maps"),
            layout: &layouts.maps,
            entries: &entries,
        });
        self.map_groups.insert(maps, (generation, group));
    }

    /// The group-2 bind group of `maps` (after [`ensure_maps`](Self::ensure_maps)).
    pub fn maps(&self, maps: &DrawMaps) -> Option<&wgpu::BindGroup> {
        self.map_groups.get(maps).map(|(_, g)| g)
    }

    /// Where a mesh lies, and the buffers of its chunk (`None` for one not uploaded, left
    /// out, or with nothing to draw).
    pub fn mesh(&self, h: Handle<Mesh>) -> Option<(&Placed, &MeshBuffers)> {
        let placed = self.meshes.get(&h)?.placed.as_ref()?;
        Some((placed, self.arena.buffers(placed.chunk)?))
    }

    /// The GPU copy of a texture.
    pub fn texture(&self, h: Handle<Texture>) -> Option<&GpuTexture> {
        self.textures.get(&h)
    }
}
