//! Upload: what the GPU holds of the scene, written as rarely as possible.
//!
//! - meshes and textures only when added or changed (their asset stamp is newer than the
//!   one uploaded), freed when [`Assets::removed_since`] lists them;
//! - the instance buffer only when an item, a material, a transform or a light list changed;
//! - the draw-order list only when the order changed (counted apart, in `order_bytes`);
//! - the light array only when the lights changed;
//! - the per-eye view uniforms every frame (in neither byte count).
//!
//! Every buffer and texture created here is tallied in [`GpuBytes`], so tests can check that
//! freeing gives back what was allocated.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};
use eyelet_scene::{Assets, GatheredFrame, Handle, Mesh, SceneAssets, Texture};
use serde::Serialize;
use wgpu::util::DeviceExt;

use crate::GpuContext;
use crate::lights::{LIGHTS_BUFFER_SIZE, light_mask};
use crate::pipeline::Layouts;

/// One instance as `shaders/mesh.wgsl` reads it (std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuInstance {
    pub origin_from_local: [[f32; 4]; 4],
    pub normal_from_local: [[f32; 4]; 3],
    pub base_color: [f32; 4],
    pub ka_ns: [f32; 4],
    pub ks_cutoff: [f32; 4],
    pub emissive: [f32; 4],
    pub light_mask: [u32; 4],
}

/// The size of one instance in the storage buffer.
pub(crate) const INSTANCE_SIZE: u64 = std::mem::size_of::<GpuInstance>() as u64;

/// One eye's view uniform.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuView {
    pub clip_from_origin: [[f32; 4]; 4],
    pub position_exposure: [f32; 4],
}

/// The size of the `Views` uniform (both eyes) one binding sees.
pub(crate) const VIEWS_SIZE: u64 = 2 * std::mem::size_of::<GpuView>() as u64;

/// Live GPU memory this renderer allocated, in bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct GpuBytes {
    /// Buffers: meshes, instances, draw order, lights, views, timer queries.
    pub buffers: u64,
    /// Textures: base-colour textures, depth and MSAA attachments.
    pub textures: u64,
}

/// A mesh's vertex and index buffers.
pub(crate) struct GpuMesh {
    stamp: u64,
    pub positions: wgpu::Buffer,
    pub normals: wgpu::Buffer,
    pub uvs: Option<wgpu::Buffer>,
    pub colors: Option<wgpu::Buffer>,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
    bytes: u64,
}

impl GpuMesh {
    fn buffers(&self) -> impl Iterator<Item = &wgpu::Buffer> {
        [&self.positions, &self.normals, &self.indices]
            .into_iter()
            .chain(self.uvs.as_ref())
            .chain(self.colors.as_ref())
    }

    fn destroy(&self) {
        self.buffers().for_each(wgpu::Buffer::destroy);
    }
}

/// A base-colour texture with its bind group (texture and sampler).
pub(crate) struct GpuTexture {
    stamp: u64,
    texture: wgpu::Texture,
    pub bind_group: wgpu::BindGroup,
    bytes: u64,
}

/// A storage buffer that grows in powers of two and shrinks when far too large.
struct GrowBuffer {
    label: &'static str,
    buffer: wgpu::Buffer,
    usage: wgpu::BufferUsages,
}

impl GrowBuffer {
    const MIN: u64 = 4096;

    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        Self {
            label,
            buffer: Self::alloc(device, label, usage, Self::MIN),
            usage,
        }
    }

    fn alloc(
        device: &wgpu::Device,
        label: &str,
        usage: wgpu::BufferUsages,
        size: u64,
    ) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: false,
        })
    }

    /// Makes room for `need` bytes; true if the buffer was replaced (its bind group too).
    fn reserve(&mut self, device: &wgpu::Device, need: u64, tally: &mut GpuBytes) -> bool {
        let cap = self.buffer.size();
        let want = need.max(Self::MIN).next_power_of_two();
        if need <= cap && want * 4 > cap {
            return false;
        }
        tally.buffers -= cap;
        self.buffer.destroy();
        self.buffer = Self::alloc(device, self.label, self.usage, want);
        tally.buffers += want;
        true
    }
}

/// The scene as the GPU holds it.
pub(crate) struct SceneBuffers {
    meshes: HashMap<Handle<Mesh>, GpuMesh>,
    textures: HashMap<Handle<Texture>, GpuTexture>,
    mesh_stamp: u64,
    texture_stamp: u64,
    material_stamp: Option<u64>,
    views: wgpu::Buffer,
    /// The dynamic offset of the second eye's slot in the views buffer.
    pub view_slot: u32,
    lights: wgpu::Buffer,
    instances: GrowBuffer,
    order: GrowBuffer,
    last_order: Vec<u32>,
    instance_count: usize,
    /// Group 0, rebuilt when the instance or order buffer is replaced.
    pub frame_group: wgpu::BindGroup,
    /// Live bytes allocated here.
    pub tally: GpuBytes,
}

fn frame_group(
    device: &wgpu::Device,
    layouts: &Layouts,
    views: &wgpu::Buffer,
    lights: &wgpu::Buffer,
    instances: &wgpu::Buffer,
    order: &wgpu::Buffer,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("eyelet frame"),
        layout: &layouts.frame,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: views,
                    offset: 0,
                    size: wgpu::BufferSize::new(VIEWS_SIZE),
                }),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: lights.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: instances.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: order.as_entire_binding(),
            },
        ],
    })
}

fn cols4(m: glam::Mat4) -> [[f32; 4]; 4] {
    m.to_cols_array_2d()
}

fn cols3(m: glam::Mat3) -> [[f32; 4]; 3] {
    [
        m.x_axis.extend(0.0).to_array(),
        m.y_axis.extend(0.0).to_array(),
        m.z_axis.extend(0.0).to_array(),
    ]
}

impl SceneBuffers {
    pub fn new(ctx: &GpuContext, layouts: &Layouts) -> Self {
        let device = &ctx.device;
        let align = ctx
            .device
            .limits()
            .min_uniform_buffer_offset_alignment
            .max(256);
        let view_slot = (VIEWS_SIZE as u32).div_ceil(align) * align;
        let views = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("eyelet views"),
            size: view_slot as u64 + VIEWS_SIZE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let lights = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("eyelet lights"),
            size: LIGHTS_BUFFER_SIZE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let instances = GrowBuffer::new(device, "eyelet instances", storage);
        let order = GrowBuffer::new(device, "eyelet draw order", storage);
        let tally = GpuBytes {
            buffers: views.size() + lights.size() + instances.buffer.size() + order.buffer.size(),
            textures: 0,
        };
        let group = frame_group(
            device,
            layouts,
            &views,
            &lights,
            &instances.buffer,
            &order.buffer,
        );
        Self {
            meshes: HashMap::new(),
            textures: HashMap::new(),
            mesh_stamp: 0,
            texture_stamp: 0,
            material_stamp: None,
            views,
            view_slot,
            lights,
            instances,
            order,
            last_order: Vec::new(),
            instance_count: usize::MAX,
            frame_group: group,
            tally,
        }
    }

    /// Forgets everything uploaded so the next frame uploads it again.
    pub fn invalidate(&mut self) {
        self.material_stamp = None;
        self.instance_count = usize::MAX;
        self.last_order.clear();
        for m in self.meshes.values_mut() {
            m.stamp = u64::MAX;
        }
        for t in self.textures.values_mut() {
            t.stamp = u64::MAX;
        }
    }

    /// Frees the GPU copies of meshes and textures removed from their stores.
    pub fn free_removed(&mut self, assets: &SceneAssets) {
        fn free<T: eyelet_scene::Asset, G>(
            store: &Assets<T>,
            seen: &mut u64,
            map: &mut HashMap<Handle<T>, G>,
            mut drop_one: impl FnMut(G),
        ) {
            for h in store.removed_since(*seen) {
                if let Some(g) = map.remove(&h) {
                    drop_one(g);
                }
            }
            *seen = store.stamp();
            if map.len() > store.len() {
                let stale: Vec<_> = map
                    .keys()
                    .filter(|h| !store.contains(**h))
                    .copied()
                    .collect();
                for h in stale {
                    if let Some(g) = map.remove(&h) {
                        drop_one(g);
                    }
                }
            }
        }
        let tally = &mut self.tally;
        free(assets.meshes, &mut self.mesh_stamp, &mut self.meshes, |m| {
            tally.buffers -= m.bytes;
            m.destroy();
        });
        free(
            assets.textures,
            &mut self.texture_stamp,
            &mut self.textures,
            |t| {
                tally.textures -= t.bytes;
                t.texture.destroy();
            },
        );
    }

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
    pub fn ensure_texture(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        sampler: &wgpu::Sampler,
        textures: &Assets<Texture>,
        handle: Handle<Texture>,
    ) -> u64 {
        let (Some(tex), Some(stamp)) = (textures.get(handle), textures.stamp_of(handle)) else {
            return 0;
        };
        if self.textures.get(&handle).is_some_and(|t| t.stamp == stamp) {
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
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            tex.rgba8(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * tex.width()),
                rows_per_image: Some(tex.height()),
            },
            size,
        );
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
        let bytes = tex.rgba8().len() as u64;
        self.tally.textures += bytes;
        self.textures.insert(
            handle,
            GpuTexture {
                stamp,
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

    /// Writes the instance buffer if an item, material, transform or light list changed
    /// (or the item count differs from the last upload); returns the bytes written.
    pub fn upload_instances(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        frame: &GatheredFrame,
        assets: &SceneAssets,
    ) -> u64 {
        let materials = assets.materials.stamp();
        let stale = frame.changes.items
            || frame.changes.lights
            || self.material_stamp != Some(materials)
            || self.instance_count != frame.items.len();
        if !stale {
            return 0;
        }
        self.material_stamp = Some(materials);
        self.instance_count = frame.items.len();
        let data: Vec<GpuInstance> = frame
            .items
            .iter()
            .map(|item| {
                let Some(m) = assets.materials.get(item.material) else {
                    return GpuInstance::default();
                };
                GpuInstance {
                    origin_from_local: cols4(item.origin_from_local),
                    normal_from_local: cols3(item.normal_from_local_f32),
                    base_color: m.base_color.to_array(),
                    ka_ns: m.ka.extend(m.ns).to_array(),
                    ks_cutoff: m.ks.extend(item.alpha_cutoff).to_array(),
                    emissive: m.emissive.extend(0.0).to_array(),
                    light_mask: light_mask(frame, item),
                }
            })
            .collect();
        let bytes: &[u8] = bytemuck::cast_slice(&data);
        if self
            .instances
            .reserve(&ctx.device, bytes.len() as u64, &mut self.tally)
        {
            self.rebind(ctx, layouts);
        }
        if !bytes.is_empty() {
            ctx.queue.write_buffer(&self.instances.buffer, 0, bytes);
        }
        bytes.len() as u64
    }

    /// Writes the draw-order list if it differs from the last one; returns the bytes written.
    pub fn upload_order(&mut self, ctx: &GpuContext, layouts: &Layouts, order: &[u32]) -> u64 {
        if order == self.last_order.as_slice() {
            return 0;
        }
        let bytes: &[u8] = bytemuck::cast_slice(order);
        if self
            .order
            .reserve(&ctx.device, bytes.len() as u64, &mut self.tally)
        {
            self.rebind(ctx, layouts);
        }
        if !bytes.is_empty() {
            ctx.queue.write_buffer(&self.order.buffer, 0, bytes);
        }
        self.last_order.clear();
        self.last_order.extend_from_slice(order);
        bytes.len() as u64
    }

    /// Writes the light array (`bytes` from [`lights::pack`](crate::lights)).
    pub fn upload_lights(&mut self, ctx: &GpuContext, bytes: &[u8]) -> u64 {
        ctx.queue.write_buffer(&self.lights, 0, bytes);
        bytes.len() as u64
    }

    /// Writes both eyes' view uniforms: slot 0 holds (left, right), slot 1 (right, left), so a
    /// one-eye pass bound at slot `e` reads its eye as `eyes[0]`.
    pub fn upload_views(&mut self, ctx: &GpuContext, frame: &GatheredFrame) {
        let exposure = frame.exposure as f32;
        let view = |i: usize| GpuView {
            clip_from_origin: cols4(frame.views[i].clip_from_origin),
            position_exposure: frame.views[i]
                .position_from_origin
                .extend(exposure)
                .to_array(),
        };
        let (l, r) = (view(0), view(1));
        ctx.queue
            .write_buffer(&self.views, 0, bytemuck::cast_slice(&[l, r]));
        ctx.queue.write_buffer(
            &self.views,
            self.view_slot as u64,
            bytemuck::cast_slice(&[r, l]),
        );
    }

    fn rebind(&mut self, ctx: &GpuContext, layouts: &Layouts) {
        self.frame_group = frame_group(
            &ctx.device,
            layouts,
            &self.views,
            &self.lights,
            &self.instances.buffer,
            &self.order.buffer,
        );
    }
}
