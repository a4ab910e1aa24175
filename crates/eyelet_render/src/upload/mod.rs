//! Upload: what the GPU holds of the scene, written as rarely as possible.
//!
//! - meshes and textures only when added or changed (their asset stamp is newer than the
//!   one uploaded), freed when their handle no longer resolves in the store;
//! - per instance slot, the material numbers and the light list only where they changed;
//! - per draw position, the placement (an instance-rate vertex buffer in draw order) where
//!   its entity moved or, when the order changed, where the slot drawn there changed
//!   (counted apart, in `order_bytes`);
//! - the light array (and the uniform block of the first lights) only when the lights
//!   changed;
//! - per shared-material draw, its material numbers in a uniform entry, only when the
//!   draws or the materials changed ([`draw_materials`]);
//! - the per-eye view uniforms every frame (in no byte count).
//!
//! Every buffer and texture created here is tallied in [`GpuBytes`], so tests can check that
//! freeing gives back what was allocated.

//!
//! [`assets`] holds the meshes and textures (the meshes' vertices in the shared buffers of
//! [`mesh_arena`]), [`instances`] the per-slot material numbers and
//! light lists, [`placements`] the placements in draw order, [`draw_materials`] the
//! shared-material draws' numbers; this module the buffers they share (views, lights, the
//! frame bind group).

mod assets;
mod draw_materials;
mod frame;
mod free_ranges;
mod instances;
mod mesh_arena;
mod placements;

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};
use eyelet_scene::{Assets, GatheredFrame, Handle, Mesh, SceneAssets, Texture};
use serde::Serialize;

use crate::GpuContext;
use crate::hidden_clip::PLANES;
use crate::lights::{FRAME_LIGHTS_SIZE, LIGHTS_MIN_SIZE};
use crate::pipeline::Layouts;

pub(crate) use assets::GpuTexture;
pub use draw_materials::DRAW_MATERIAL_SIZE;
pub use instances::INSTANCE_SIZE;
pub(crate) use instances::InstanceBytes;
pub(crate) use mesh_arena::VertexArray;
pub use placements::PLACEMENT_SIZE;

/// One eye's view uniform.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuView {
    pub clip_from_origin: [[f32; 4]; 4],
    pub position_exposure: [f32; 4],
    /// The reach of the hidden area's eight clip planes (`hidden_clip`), read only by
    /// pipelines that clip to them.
    pub hidden_reach: [[f32; 4]; 2],
}

/// The size of the `Views` uniform (both eyes) one binding sees.
pub(crate) const VIEWS_SIZE: u64 = 2 * std::mem::size_of::<GpuView>() as u64;

/// Live GPU memory this renderer allocated, in bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct GpuBytes {
    /// Buffers: meshes, instances, light lists, placements, lights, views, timer queries.
    pub buffers: u64,
    /// Textures: base-colour textures, depth and MSAA attachments.
    pub textures: u64,
}

/// A storage (or vertex) buffer that grows as `Vec` does, by half its size at least (to what is needed
/// when that is more, so a scene built in one go gets an exact fit), and shrinks when far
/// too large. Power-of-two growth left 100,000 instances in a 131,072-slot buffer (up to
/// twice what they need); growth by 1.5 keeps the slack under a half while a scene grows
/// and the number of reallocations logarithmic.
pub(crate) struct GrowBuffer {
    label: &'static str,
    pub buffer: wgpu::Buffer,
    usage: wgpu::BufferUsages,
}

impl GrowBuffer {
    const MIN: u64 = 4096;
    /// Sizes are multiples of this (storage bindings need 4-byte sizes; 256 keeps them round).
    const ALIGN: u64 = 256;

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

    /// The size to allocate for `need` bytes in a buffer of `cap` bytes, or `None` to keep
    /// it: it fits, and is not more than four times what is needed.
    fn new_size(need: u64, cap: u64) -> Option<u64> {
        let need = need.max(Self::MIN);
        if need <= cap && cap <= need.saturating_mul(4) {
            return None;
        }
        // Growing: at least half again; shrinking: half again above what is needed.
        let want = if need > cap {
            need.max(cap + cap / 2)
        } else {
            need + need / 2
        };
        Some(want.next_multiple_of(Self::ALIGN))
    }

    /// Makes room for `need` bytes; true if the buffer was replaced (its bind group too).
    fn reserve(&mut self, device: &wgpu::Device, need: u64, tally: &mut GpuBytes) -> bool {
        let cap = self.buffer.size();
        let Some(want) = Self::new_size(need, cap) else {
            return false;
        };
        tally.buffers -= cap;
        self.buffer.destroy();
        self.buffer = Self::alloc(device, self.label, self.usage, want);
        tally.buffers += want;
        true
    }
}

/// The scene as the GPU holds it.
pub(crate) struct SceneBuffers {
    meshes: HashMap<Handle<Mesh>, assets::GpuMesh>,
    /// The meshes' vertices and indices, in shared buffers.
    arena: mesh_arena::MeshArena,
    textures: HashMap<Handle<Texture>, GpuTexture>,
    /// Counts texture uploads and removals: a material-map bind group built at an older
    /// count may name a replaced texture.
    texture_generation: u64,
    /// Material-map bind groups (group 2) by the maps they bind, with the generation built at.
    map_groups: HashMap<eyelet_scene::DrawMaps, (u64, wgpu::BindGroup)>,
    /// The 1×1 texture (view and sampler) bound for a map a draw does not have.
    placeholder: Option<(wgpu::Texture, wgpu::TextureView, wgpu::Sampler)>,
    /// The mesh and texture store stamps at the last check for removed assets.
    mesh_stamp: Option<u64>,
    texture_stamp: Option<u64>,
    views: wgpu::Buffer,
    /// What the views buffer holds (None: unknown).
    views_written: Option<[GpuView; 2]>,
    /// The dynamic offset of the second eye's slot in the views buffer.
    pub view_slot: u32,
    lights: GrowBuffer,
    /// The ambient term and the frame's first lights (a uniform block).
    frame_lights: wgpu::Buffer,
    /// The gathered lights stamp and the list stride at the last light upload.
    lights_seen: Option<(u64, u32)>,
    instances: GrowBuffer,
    light_lists: GrowBuffer,
    shadow: instances::SlotShadow,
    /// The placements in draw order (an instance-rate vertex buffer).
    pub placements: GrowBuffer,
    positions: placements::PositionShadow,
    light_bytes: Vec<u8>,
    /// One material entry per shared-material draw (uniform, bound at a dynamic offset).
    draw_materials: GrowBuffer,
    /// The bytes between two entries of `draw_materials` (the device's uniform offset
    /// alignment, at least 256).
    pub material_stride: u32,
    materials: draw_materials::Written,
    /// Group 0, rebuilt when a storage buffer is replaced.
    pub frame_group: wgpu::BindGroup,
    /// Live bytes allocated here.
    pub tally: GpuBytes,
}

/// The buffers group 0 binds.
struct FrameBuffers<'a> {
    views: &'a wgpu::Buffer,
    lights: &'a wgpu::Buffer,
    instances: &'a wgpu::Buffer,
    light_lists: &'a wgpu::Buffer,
    frame_lights: &'a wgpu::Buffer,
    draw_materials: &'a wgpu::Buffer,
}

fn frame_group(device: &wgpu::Device, layouts: &Layouts, b: FrameBuffers) -> wgpu::BindGroup {
    let FrameBuffers {
        views,
        lights,
        instances,
        light_lists,
        frame_lights,
        draw_materials,
    } = b;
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
                binding: 4,
                resource: light_lists.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: frame_lights.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 6,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: draw_materials,
                    offset: 0,
                    size: wgpu::BufferSize::new(DRAW_MATERIAL_SIZE),
                }),
            },
        ],
    })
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
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
        let lights = GrowBuffer::new(device, "eyelet lights", storage);
        let frame_lights = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("eyelet first lights"),
            size: FRAME_LIGHTS_SIZE,
            usage: uniform,
            mapped_at_creation: false,
        });
        let draw_materials = GrowBuffer::new(device, "eyelet draw materials", uniform);
        let instances = GrowBuffer::new(device, "eyelet instances", storage);
        let light_lists = GrowBuffer::new(device, "eyelet light lists", storage);
        let placements = GrowBuffer::new(
            device,
            "eyelet placements",
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        );
        let tally = GpuBytes {
            buffers: views.size()
                + lights.buffer.size()
                + instances.buffer.size()
                + light_lists.buffer.size()
                + placements.buffer.size()
                + frame_lights.size()
                + draw_materials.buffer.size(),
            textures: 0,
        };
        let group = frame_group(
            device,
            layouts,
            FrameBuffers {
                views: &views,
                lights: &lights.buffer,
                instances: &instances.buffer,
                light_lists: &light_lists.buffer,
                frame_lights: &frame_lights,
                draw_materials: &draw_materials.buffer,
            },
        );
        Self {
            meshes: HashMap::new(),
            arena: mesh_arena::MeshArena::default(),
            textures: HashMap::new(),
            texture_generation: 0,
            map_groups: HashMap::new(),
            placeholder: None,
            mesh_stamp: None,
            texture_stamp: None,
            views,
            views_written: None,
            view_slot,
            lights,
            frame_lights,
            lights_seen: None,
            instances,
            light_lists,
            shadow: instances::SlotShadow::default(),
            placements,
            positions: placements::PositionShadow::default(),
            light_bytes: Vec::new(),
            draw_materials,
            material_stride: align,
            materials: draw_materials::Written::default(),
            frame_group: group,
            tally,
        }
    }

    /// Forgets everything uploaded so the next frame uploads it again.
    pub fn invalidate(&mut self) {
        self.shadow.forget();
        self.lights_seen = None;
        self.views_written = None;
        self.materials = draw_materials::Written::default();
        self.positions.forget();
        for m in self.meshes.values_mut() {
            m.stamp = u64::MAX;
        }
        for t in self.textures.values_mut() {
            t.stamp = u64::MAX;
        }
    }

    /// Frees the GPU copies of meshes and textures whose handles no longer resolve (removed
    /// from their stores). Checked only when a store changed; handles carry a generation, so
    /// a slot reused by a new asset does not keep the old one's copy alive. The stores keep
    /// no removal history for this.
    pub fn free_removed(&mut self, assets: &SceneAssets) {
        fn free<T: eyelet_scene::Asset, G>(
            store: &Assets<T>,
            seen: &mut Option<u64>,
            map: &mut HashMap<Handle<T>, G>,
            mut drop_one: impl FnMut(G),
        ) {
            if *seen == Some(store.stamp()) {
                return;
            }
            *seen = Some(store.stamp());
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
        let textures_before = self.textures.len();
        let (tally, arena) = (&mut self.tally, &mut self.arena);
        free(assets.meshes, &mut self.mesh_stamp, &mut self.meshes, |m| {
            if let Some(placed) = &m.placed {
                arena.remove(placed, tally);
            }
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
        if self.textures.len() != textures_before {
            // A freed texture may be in a map group: drop them all (rebuilt when drawn).
            self.texture_generation += 1;
            self.map_groups.clear();
        }
    }

    /// Writes the light array if the lights or the light-list stride changed since the last
    /// upload; returns the bytes written.
    pub fn upload_lights(
        &mut self,
        ctx: &GpuContext,
        layouts: &Layouts,
        frame: &GatheredFrame,
    ) -> u64 {
        let seen = Some((frame.stamps.lights, self.shadow.stride.max(1)));
        if self.lights_seen == seen {
            return 0;
        }
        self.lights_seen = seen;
        let mut bytes = std::mem::take(&mut self.light_bytes);
        crate::lights::pack(frame, self.shadow.stride.max(1), &mut bytes);
        let need = (bytes.len() as u64).max(LIGHTS_MIN_SIZE);
        if self.lights.reserve(&ctx.device, need, &mut self.tally) {
            self.rebind(ctx, layouts);
        }
        ctx.queue.write_buffer(&self.lights.buffer, 0, &bytes);
        let first = crate::lights::frame_lights(frame);
        ctx.queue
            .write_buffer(&self.frame_lights, 0, bytemuck::bytes_of(&first));
        let n = bytes.len() as u64 + FRAME_LIGHTS_SIZE;
        self.light_bytes = bytes;
        n
    }

    /// Writes both eyes' view uniforms (when they differ from the last ones written): slot 0
    /// holds (left, right), slot 1 (right, left), so a one-eye pass bound at slot `e` reads
    /// its eye as `eyes[0]`. Returns the bytes written.
    pub fn upload_views(
        &mut self,
        ctx: &GpuContext,
        frame: &GatheredFrame,
        hidden_reach: [[f32; PLANES]; 2],
    ) -> u64 {
        let exposure = frame.exposure as f32;
        let view = |i: usize| {
            let r = hidden_reach[i];
            GpuView {
                clip_from_origin: frame.views[i].clip_from_origin.to_cols_array_2d(),
                position_exposure: frame.views[i]
                    .position_from_origin
                    .extend(exposure)
                    .to_array(),
                hidden_reach: [[r[0], r[1], r[2], r[3]], [r[4], r[5], r[6], r[7]]],
            }
        };
        let (l, r) = (view(0), view(1));
        if self.views_written == Some([l, r]) {
            return 0;
        }
        self.views_written = Some([l, r]);
        ctx.queue
            .write_buffer(&self.views, 0, bytemuck::cast_slice(&[l, r]));
        ctx.queue.write_buffer(
            &self.views,
            self.view_slot as u64,
            bytemuck::cast_slice(&[r, l]),
        );
        4 * std::mem::size_of::<GpuView>() as u64
    }

    fn rebind(&mut self, ctx: &GpuContext, layouts: &Layouts) {
        self.frame_group = frame_group(
            &ctx.device,
            layouts,
            FrameBuffers {
                views: &self.views,
                lights: &self.lights.buffer,
                instances: &self.instances.buffer,
                light_lists: &self.light_lists.buffer,
                frame_lights: &self.frame_lights,
                draw_materials: &self.draw_materials.buffer,
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::GrowBuffer;

    #[test]
    fn storage_buffers_grow_by_half_or_to_the_need_and_shrink_only_when_four_times_too_large() {
        let min = GrowBuffer::MIN;
        // A scene built in one go: an exact fit (rounded to 256 bytes), not the next power
        // of two (100,000 instances of 112 bytes took 32 MiB before, 10.7 MiB now).
        assert_eq!(GrowBuffer::new_size(11_200_000, min), Some(11_200_000));
        assert_eq!(GrowBuffer::new_size(11_200_001, min), Some(11_200_256));
        // One more after that: half again, so a growing scene reallocates log(N) times.
        assert_eq!(
            GrowBuffer::new_size(11_200_112, 11_200_000),
            Some(16_800_000)
        );
        // Fits: kept, down to a quarter of the size.
        assert_eq!(GrowBuffer::new_size(100, min), None);
        assert_eq!(GrowBuffer::new_size(4_000_000, 16_000_000), None);
        // Far too large: shrunk to half again what is needed.
        assert_eq!(GrowBuffer::new_size(1_000_000, 16_000_000), Some(1_500_160));
    }
}
