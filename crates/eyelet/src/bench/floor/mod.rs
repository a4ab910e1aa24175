//! The floor: a bare-wgpu renderer drawing the same triangles as the engine, shaded alike
//! (the same lighting model, the frame's lights, ambient and exposure, the items' material
//! numbers), with the least a stereo frame needs: one vertex buffer, one instance buffer of
//! matrices and kD as vertex attributes, the lights and the shared material numbers as
//! shader constants. So `engine / floor` is what the engine's generality costs. The criterion
//! benches (`benches/`) and `eyelet bench scale` both measure against it.
//!
//! Depth is resolved as the engine must resolve it on the device: where the rasterized depth
//! loses reversed-Z's precision (`Capabilities::depth_precision_lost`, wgpu's GL backend),
//! the floor's fragment stage writes the same `near / d` depth the engine's does, or it
//! would draw a different image (far surfaces a hair apart resolved by chance) and the
//! ratio would price the backend's depth, not the engine. A context with the capability
//! cleared gives the floor with the rasterized depth, which `eyelet bench scale` reports
//! beside it.

mod shader;

use std::num::NonZeroU32;

use eyelet_render::{EyeTargets, GpuContext, GpuTimer};
use eyelet_scene::{GatheredFrame, Handle, Mesh, SceneAssets};
use glam::{DVec4, Mat4, Vec4};

/// The colour the floor clears to, linear: magenta, which no lit surface of the benchmark
/// scenes produces, so a pixel that differs from it is covered.
pub const CLEAR: DVec4 = DVec4::new(1.0, 0.0, 1.0, 1.0);

/// The order the floor draws its instances in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// Nearest first, as the engine orders opaque instances (hidden fragments fail the
    /// depth test before shading).
    NearToFar,
    /// Farthest first: every fragment is shaded, then overdrawn.
    FarToNear,
}

/// Bytes of one eye's `View` in the uniform.
const VIEW_BYTES: usize = 80;
/// Bytes of the `Views` uniform: two views and the light.
const VIEWS_BYTES: usize = 2 * VIEW_BYTES + 16;
/// The second eye's copy of the uniform starts here (a one-eye pass binds it at this
/// dynamic offset and reads `eyes[0]`).
const RIGHT_OFFSET: u32 = 256;

struct FloorMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    instances: std::ops::Range<u32>,
}

/// The bare-wgpu floor: one pipeline, per mesh one interleaved vertex buffer and one index
/// buffer, one instance buffer of model matrices (vertex attributes), one uniform with both
/// eyes' matrices; the same eye targets and the same passes as the engine (one multiview
/// pass, or one pass per layer). Everything but the views is uploaded once.
pub struct Floor {
    pipeline: wgpu::RenderPipeline,
    views: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    meshes: Vec<FloorMesh>,
    instances: wgpu::Buffer,
    depth_layers: [wgpu::TextureView; 2],
    depth_array: wgpu::TextureView,
    multiview: bool,
    fragment_depth: bool,
    /// Timestamps around its passes, as the engine takes them (where the device has them).
    timer: Option<GpuTimer>,
}

/// What one frame of the floor took.
#[derive(Clone, Copy, Debug)]
pub struct FloorFrame {
    /// CPU time up to the submit, milliseconds, measured as the engine's
    /// `FrameStats::cpu_ms` is: what recording this frame costs a program with no engine.
    pub cpu_ms: f64,
    /// The span from its first pass's start to its last pass's end, milliseconds, by
    /// timestamp queries as the engine's `FrameStats::gpu_ms` (`None` without them).
    pub gpu_ms: Option<f64>,
}

impl Floor {
    /// A floor for `frame`'s draw items (placement only; every item is shaded alike), drawing
    /// into targets like `targets`, with one multiview pass or two passes.
    #[must_use]
    pub fn new(
        ctx: &GpuContext,
        frame: &GatheredFrame,
        assets: &SceneAssets,
        targets: &EyeTargets,
        multiview: bool,
        order: Order,
    ) -> Self {
        let device = &ctx.device;
        let material = frame
            .items
            .first()
            .and_then(|i| assets.materials.get(i.material))
            .cloned()
            .unwrap_or_default();
        for item in &frame.items {
            let m = assets
                .materials
                .get(item.material)
                .expect("the item's material");
            assert!(
                m.model == material.model
                    && m.ka == material.ka
                    && m.ks == material.ks
                    && m.ns == material.ns
                    && m.emissive == material.emissive,
                "the floor shades every item with the first one's material but kD"
            );
        }
        let fragment_depth = ctx.caps.depth_precision_lost.is_some();
        let source = shader::source(frame, &material, multiview, fragment_depth);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("floor"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("floor views"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(VIEWS_BYTES as u64),
                },
                count: None,
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("floor"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let vertex_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let instance_attributes = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4
        ];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("floor"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[
                    Some(wgpu::VertexBufferLayout {
                        array_stride: 24,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &vertex_attributes,
                    }),
                    Some(wgpu::VertexBufferLayout {
                        array_stride: 80,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: &instance_attributes,
                    }),
                ],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: eyelet_render::DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(targets.format.into())],
            }),
            multiview_mask: multiview.then(|| NonZeroU32::new(0b11).expect("nonzero")),
            cache: None,
        });

        let views = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("floor views"),
            size: RIGHT_OFFSET as u64 + VIEWS_BYTES as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("floor views"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &views,
                    offset: 0,
                    size: wgpu::BufferSize::new(VIEWS_BYTES as u64),
                }),
            }],
        });

        // Instances grouped by mesh, each group in the requested depth order.
        let mut items: Vec<_> = frame.items.iter().collect();
        items.sort_by(|a, b| {
            let depth = a.view_depth.total_cmp(&b.view_depth);
            let depth = match order {
                Order::NearToFar => depth,
                Order::FarToNear => depth.reverse(),
            };
            a.mesh.index().cmp(&b.mesh.index()).then(depth)
        });
        let per_instance: Vec<[Vec4; 5]> = items
            .iter()
            .map(|i| {
                let m: Mat4 = i.origin_from_local(frame.render_origin);
                let kd = assets
                    .materials
                    .get(i.material)
                    .map_or(Vec4::ONE, |m| m.base_color);
                [m.x_axis, m.y_axis, m.z_axis, m.w_axis, kd]
            })
            .collect();
        let instances = buffer(
            ctx,
            "floor instances",
            bytemuck::cast_slice(&per_instance),
            wgpu::BufferUsages::VERTEX,
        );
        let mut meshes: Vec<FloorMesh> = Vec::new();
        let mut last: Option<Handle<Mesh>> = None;
        for (i, item) in items.iter().enumerate() {
            let i = i as u32;
            if last == Some(item.mesh) {
                if let Some(m) = meshes.last_mut() {
                    m.instances.end = i + 1;
                }
                continue;
            }
            last = Some(item.mesh);
            let mesh = assets.meshes.get(item.mesh).expect("the item's mesh");
            let vertices: Vec<f32> = mesh
                .positions()
                .iter()
                .zip(mesh.normals())
                .flat_map(|(p, n)| [p.x, p.y, p.z, n.x, n.y, n.z])
                .collect();
            meshes.push(FloorMesh {
                vertices: buffer(
                    ctx,
                    "floor vertices",
                    bytemuck::cast_slice(&vertices),
                    wgpu::BufferUsages::VERTEX,
                ),
                indices: buffer(
                    ctx,
                    "floor indices",
                    bytemuck::cast_slice(mesh.indices()),
                    wgpu::BufferUsages::INDEX,
                ),
                index_count: mesh.indices().len() as u32,
                instances: i..i + 1,
            });
        }

        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("floor depth"),
            size: wgpu::Extent3d {
                width: targets.width,
                height: targets.height,
                depth_or_array_layers: 2,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: eyelet_render::DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let depth_view = |dimension, base_array_layer, count| {
            depth.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(dimension),
                base_array_layer,
                array_layer_count: Some(count),
                ..Default::default()
            })
        };
        Self {
            pipeline,
            views,
            bind_group,
            meshes,
            instances,
            depth_layers: [
                depth_view(wgpu::TextureViewDimension::D2, 0, 1),
                depth_view(wgpu::TextureViewDimension::D2, 1, 1),
            ],
            depth_array: depth_view(wgpu::TextureViewDimension::D2Array, 0, 2),
            multiview,
            fragment_depth,
            timer: GpuTimer::new(ctx),
        }
    }

    /// Whether the fragment stage writes each fragment's depth (as the engine's does on a
    /// device whose rasterized depth loses reversed-Z's precision).
    #[must_use]
    pub fn writes_fragment_depth(&self) -> bool {
        self.fragment_depth
    }

    /// One stereo frame: writes both eyes' views from `frame` (a headset moves every frame),
    /// encodes, submits and waits for the GPU; then reads its timestamps.
    pub fn render(
        &self,
        ctx: &GpuContext,
        frame: &GatheredFrame,
        targets: &EyeTargets,
    ) -> FloorFrame {
        let start = std::time::Instant::now();
        let view = |i: usize| {
            let v = &frame.views[i];
            let mut words = v.clip_from_origin.to_cols_array().to_vec();
            words.extend(v.position_from_origin.extend(1.0).to_array());
            words
        };
        let mut bytes = vec![0u8; RIGHT_OFFSET as usize + VIEWS_BYTES];
        for (at, eyes) in [(0, [0, 1]), (RIGHT_OFFSET as usize, [1, 1])] {
            let mut words = view(eyes[0]);
            words.extend(view(eyes[1]));
            words.extend([0.0; 4]);
            bytes[at..at + VIEWS_BYTES].copy_from_slice(bytemuck::cast_slice(&words));
        }
        ctx.queue.write_buffer(&self.views, 0, &bytes);

        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("floor frame"),
            });
        if self.multiview {
            self.pass(
                &mut encoder,
                &targets.array,
                &self.depth_array,
                0,
                (true, true),
            );
        } else {
            for eye in 0..2 {
                let offset = if eye == 0 { 0 } else { RIGHT_OFFSET };
                self.pass(
                    &mut encoder,
                    &targets.layers[eye],
                    &self.depth_layers[eye],
                    offset,
                    (eye == 0, eye == 1),
                );
            }
        }
        if let Some(t) = &self.timer {
            t.resolve(&mut encoder);
        }
        let commands = encoder.finish();
        let cpu_ms = start.elapsed().as_secs_f64() * 1e3;
        ctx.queue.submit([commands]);
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("the floor's frame completes");
        FloorFrame {
            cpu_ms,
            gpu_ms: self.timer.as_ref().and_then(|t| t.read(ctx)),
        }
    }

    fn pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        view_offset: u32,
        (first, last): (bool, bool),
    ) {
        let timestamp_writes = self.timer.as_ref().and_then(|t| t.pass_writes(first, last));
        let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("floor eyes"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: CLEAR.x,
                        g: CLEAR.y,
                        b: CLEAR.z,
                        a: CLEAR.w,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: self
                .multiview
                .then(|| NonZeroU32::new(0b11).expect("nonzero")),
        });
        rp.set_pipeline(&self.pipeline);
        rp.set_bind_group(0, &self.bind_group, &[view_offset]);
        rp.set_vertex_buffer(1, self.instances.slice(..));
        for m in &self.meshes {
            rp.set_vertex_buffer(0, m.vertices.slice(..));
            rp.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
            rp.draw_indexed(0..m.index_count, 0, m.instances.clone());
        }
    }
}

fn buffer(ctx: &GpuContext, label: &str, bytes: &[u8], usage: wgpu::BufferUsages) -> wgpu::Buffer {
    let b = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: (bytes.len() as u64).max(4).next_multiple_of(4),
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ctx.queue.write_buffer(&b, 0, bytes);
    b
}
