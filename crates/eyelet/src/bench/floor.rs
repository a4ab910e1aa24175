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

use std::num::NonZeroU32;

use eyelet_render::{EyeTargets, GpuContext, GpuTimer};
use eyelet_scene::{GatheredFrame, Handle, Material, Mesh, SceneAssets, ShadingModel};
use eyelet_shading::LightKind;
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

const FLOOR_WGSL: &str = "
struct View {
    clip_from_origin: mat4x4<f32>,
    position: vec4<f32>,
};
struct Views {
    eyes: array<View, 2>,
    // Unused (the lights are constants); kept so the uniform's size stays as it was.
    spare: vec4<f32>,
};
@group(0) @binding(0) var<uniform> views: Views;

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    // kD, linear (the one material number that differs between the items).
    @location(6) kd: vec4<f32>,
};
struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) @interpolate(flat) eye: u32,
    @location(3) @interpolate(flat) kd: vec3<f32>,
};

fn vertex(in: VertexInput, eye: u32) -> VertexOutput {
    let model = mat4x4<f32>(in.m0, in.m1, in.m2, in.m3);
    let p = model * vec4<f32>(in.position, 1.0);
    var out: VertexOutput;
    out.clip = views.eyes[eye].clip_from_origin * p;
    out.position = p.xyz;
    // Translation and uniform scale only: the model matrix's linear part is a normal matrix.
    out.normal = (model * vec4<f32>(in.normal, 0.0)).xyz;
    out.eye = eye;
    out.kd = in.kd.rgb;
    return out;
}

fn fragment(in: VertexOutput) -> vec4<f32> {
    let n = normalize(in.normal);
    let v = normalize(views.eyes[in.eye].position.xyz - in.position);
    var c = EMISSIVE + KA * AMBIENT;
    LIGHTS
    return vec4<f32>(clamp(c * EXPOSURE, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
";

/// A WGSL `vec3<f32>` constant.
fn vec3(v: glam::Vec3) -> String {
    format!("vec3<f32>({:?}, {:?}, {:?})", v.x, v.y, v.z)
}

/// The floor's fragment lighting for `frame`'s lights and `material` (its kD comes per
/// instance), written out as a bare-wgpu program that knows its scene would have it: the
/// lights and material numbers as constants, one unrolled block per light, the same
/// equations as the engine's (`shaders/lighting.wgsl`) without its guards for degenerate
/// input. Directional and point lights only (the benchmark scenes have no spot lights).
fn lighting_wgsl(frame: &GatheredFrame, material: &Material) -> String {
    use std::fmt::Write as _;
    let mut lights = String::new();
    let model = material.model;
    for light in &frame.lights {
        let l = &light.origin;
        let _ = write!(lights, "\n    {{\n");
        match l.kind {
            LightKind::Directional => {
                let to_light = (-l.direction).normalize_or_zero();
                let _ = writeln!(lights, "        let l = {};", vec3(to_light));
                lights.push_str("        let att = 1.0;\n");
            }
            LightKind::Point => {
                let _ = writeln!(
                    lights,
                    "        let to_light = {} - in.position;",
                    vec3(l.position)
                );
                lights.push_str(
                    "        let d = max(length(to_light), 1e-3);\n        \
                     let l = to_light / d;\n",
                );
                if l.range.is_finite() && l.range > 0.0 {
                    let _ = writeln!(
                        lights,
                        "        let r = d / {:?};\n        \
                         let att = clamp(1.0 - r * r * r * r, 0.0, 1.0) / (d * d);",
                        l.range
                    );
                } else {
                    lights.push_str("        let att = 1.0 / (d * d);\n");
                }
            }
            LightKind::Spot => panic!("the floor draws directional and point lights only"),
        }
        lights.push_str("        let nl = dot(n, l);\n");
        let spec = match model {
            ShadingModel::Phong => "pow(max(dot(2.0 * n * nl - l, v), 0.0), NS)",
            ShadingModel::BlinnPhong => "pow(max(dot(n, normalize(l + v)), 0.0), NS)",
            _ => "",
        };
        let _ = write!(
            lights,
            "        c += {} * att * (in.kd * max(nl, 0.0)",
            vec3(l.radiance)
        );
        if spec.is_empty() {
            lights.push_str(");\n");
        } else {
            let _ = writeln!(
                lights,
                " + KS * select(0.0, smoothstep(0.0, 0.01, nl) * {spec}, nl > 0.0));"
            );
        }
        lights.push_str("    }");
    }
    let unlit = model == ShadingModel::Unlit;
    let ambient = if unlit {
        glam::Vec3::ZERO
    } else {
        frame.ambient.as_vec3()
    };
    let mut consts = String::new();
    let _ = writeln!(consts, "const AMBIENT: vec3<f32> = {};", vec3(ambient));
    let _ = writeln!(consts, "const KA: vec3<f32> = {};", vec3(material.ka));
    let _ = writeln!(consts, "const KS: vec3<f32> = {};", vec3(material.ks));
    let _ = writeln!(consts, "const NS: f32 = {:?};", material.ns);
    let _ = writeln!(
        consts,
        "const EMISSIVE: vec3<f32> = {};",
        vec3(material.emissive)
    );
    let _ = writeln!(consts, "const EXPOSURE: f32 = {:?};", frame.exposure as f32);
    let body = if unlit {
        "c = in.kd + EMISSIVE;".to_string()
    } else {
        lights
    };
    format!("{consts}{}", FLOOR_WGSL.replace("LIGHTS", &body))
}

const FS_RASTERIZED_DEPTH: &str = "
@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> { return fragment(in); }
";

/// The engine's `fragment_depth` (shaders/fragment.wgsl): the view's clip z of the point
/// times the interpolated `1 / w`.
const FS_FRAGMENT_DEPTH: &str = "
struct FragmentOutput {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};
@fragment
fn fs_main(in: VertexOutput) -> FragmentOutput {
    let m = views.eyes[in.eye].clip_from_origin;
    let z = dot(vec4<f32>(m[0].z, m[1].z, m[2].z, m[3].z), vec4<f32>(in.position, 1.0));
    return FragmentOutput(fragment(in), saturate(z * in.clip.w));
}
";

const VS_ONE_EYE: &str = "
@vertex
fn vs_main(in: VertexInput) -> VertexOutput { return vertex(in, 0u); }
";

const VS_MULTIVIEW: &str = "
@vertex
fn vs_main(in: VertexInput, @builtin(view_index) view: u32) -> VertexOutput {
    return vertex(in, view);
}
";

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
        let source = format!(
            "{}{}{}",
            lighting_wgsl(frame, &material),
            if multiview { VS_MULTIVIEW } else { VS_ONE_EYE },
            if fragment_depth {
                FS_FRAGMENT_DEPTH
            } else {
                FS_RASTERIZED_DEPTH
            }
        );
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
