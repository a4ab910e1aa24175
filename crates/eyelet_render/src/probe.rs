//! Probes of driver behaviour the features and limits do not tell.
//!
//! [`multiview`] draws one triangle that needs clipping (it covers the screen with vertices
//! far outside it) in a multiview pass, coloured by `view_index`, and checks both layers.
//! Mesa 22's lavapipe fails it: when its clipper cuts a triangle of view 1, the pieces lose
//! their layer and land in layer 0 (where the fragment stage's `view_index` also reads 0,
//! while a flat varying written by the vertex stage still says 1). Any clip does it (a
//! triangle reaching 1.5 NDC past the edge, or through the near plane); triangles inside the
//! view land right. WGSL has no layer output to set it by hand, so where the probe fails the
//! renderer draws one pass per eye.
//!
//! [`layer_resolve`] resolves a 4× MSAA pass into layer 1 of a 2-layer target. The same
//! lavapipe resolves layer 0 into layer 0 whatever the views say; where it fails, the
//! renderer resolves each eye by a draw ([`crate::resolve`]).
//!
//! [`depth_precision`] draws 64 pairs of squares a hair apart at 400–794 m and checks that
//! the nearer of each, drawn second, wins, as a `Depth32Float` buffer holding reversed-Z's
//! `near / d` resolves. wgpu's GL backend fails it: it rewrites clip z as `2z − w` (naga's
//! GLSL `ADJUST_COORDINATE_SPACE`), so `ndc = 2·near/d − 1` lies near −1, where f32 steps
//! are ~6e-8, and GL's window transform `(ndc + 1) / 2` keeps that absolute step, where the
//! pairs' depths differ by ~1.5e-9. Where it fails, the
//! mesh pipelines write the depth from the fragment stage ([`crate::PipelineKey`]'s
//! `fragment_depth`).

use crate::{GpuContext, RenderError};

const PROBE_WGSL: &str = "
@vertex
fn vs(@builtin(vertex_index) i: u32, @builtin(view_index) view: u32) -> @builtin(position) vec4<f32> {
    // One triangle over the whole screen, reaching far past its edges (clipped).
    let p = array<vec2<f32>, 3>(vec2(-4.0, -4.0), vec2(12.0, -4.0), vec2(-4.0, 12.0));
    return vec4<f32>(p[i], 0.5, 1.0);
}
@fragment
fn fs(@builtin(view_index) view: u32) -> @location(0) vec4<f32> {
    return select(vec4(1.0, 0.0, 0.0, 1.0), vec4(0.0, 1.0, 0.0, 1.0), view == 1u);
}
";

/// `Ok` if a multiview pass draws a clipped triangle into both layers with each layer's
/// view index; the reason otherwise.
pub(crate) fn multiview(ctx: &GpuContext) -> Result<(), String> {
    let device = &ctx.device;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let format = wgpu::TextureFormat::Rgba8Unorm;
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("eyelet multiview probe"),
        size: wgpu::Extent3d {
            width: 4,
            height: 4,
            depth_or_array_layers: 2,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        array_layer_count: Some(2),
        ..Default::default()
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("eyelet multiview probe"),
        source: wgpu::ShaderSource::Wgsl(PROBE_WGSL.into()),
    });
    let mask = std::num::NonZeroU32::new(0b11);
    let pipeline = crate::pipeline::screen_pipeline(
        device,
        "eyelet multiview probe",
        &module,
        ("vs", "fs"),
        None,
        format,
        1,
        mask,
    );
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("eyelet multiview probe"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: mask,
        });
        pass.set_pipeline(&pipeline);
        pass.draw(0..3, 0..1);
    }
    ctx.queue.submit([encoder.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(format!("the multiview probe was refused: {e}"));
    }
    let layers =
        crate::readback::read_layers(ctx, &texture).map_err(|e: RenderError| e.to_string())?;
    texture.destroy();
    let want = [[255u8, 0, 0, 255], [0, 255, 0, 255]];
    for (layer, (bytes, want)) in layers.iter().zip(want).enumerate() {
        if let Some(px) = bytes.chunks_exact(4).find(|px| *px != want) {
            return Err(format!(
                "the driver's multiview pass left layer {layer} at {px:?} where a clipped \
                 triangle should give {want:?}: both eyes are drawn in one pass each"
            ));
        }
    }
    Ok(())
}

/// Two triangles over the whole view (nothing to clip), red for instance 0, green for 1.
const RESOLVE_PROBE_WGSL: &str = "
struct Out { @builtin(position) position: vec4<f32>, @location(0) @interpolate(flat) eye: u32 };
@vertex
fn vs(@builtin(vertex_index) i: u32, @builtin(instance_index) eye: u32) -> Out {
    let p = array<vec2<f32>, 6>(vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0),
                                vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, 1.0));
    return Out(vec4<f32>(p[i], 0.5, 1.0), eye);
}
@fragment
fn fs(in: Out) -> @location(0) vec4<f32> {
    return select(vec4(1.0, 0.0, 0.0, 1.0), vec4(0.0, 1.0, 0.0, 1.0), in.eye == 1u);
}
";

/// `Ok` if a 4× MSAA pass per layer (a draw over the whole view), each resolved into its layer of a 2-layer target through
/// one-layer views, writes each layer with its own pass's colour; the reason otherwise.
///
/// It tries the attachments the renderer would use for two-pass MSAA: one multisampled
/// 2-layer texture where the device has `MULTISAMPLE_ARRAY`, and one multisampled texture
/// per eye (always). Mesa 22's lavapipe fails both: its resolve reads layer 0 of the
/// multisampled image and writes layer 0 of the target whatever the views' base layers.
pub(crate) fn layer_resolve(ctx: &GpuContext) -> Result<(), String> {
    let device = &ctx.device;
    let format = wgpu::TextureFormat::Rgba8Unorm;
    let texture = |layers: u32, samples: u32| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some("eyelet resolve probe"),
            size: wgpu::Extent3d {
                width: 4,
                height: 4,
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            // The multisampled textures as the renderer makes them: attachments only (the GL
            // backend makes those renderbuffers).
            usage: if samples == 1 {
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC
            } else {
                wgpu::TextureUsages::RENDER_ATTACHMENT
            },
            view_formats: &[],
        })
    };
    let layer = |t: &wgpu::Texture, i: u32| {
        t.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_array_layer: i,
            array_layer_count: Some(1),
            ..Default::default()
        })
    };
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("eyelet resolve probe"),
        source: wgpu::ShaderSource::Wgsl(RESOLVE_PROBE_WGSL.into()),
    });
    let pipeline = crate::pipeline::screen_pipeline(
        device,
        "eyelet resolve probe",
        &module,
        ("vs", "fs"),
        None,
        format,
        4,
        None,
    );
    let want = [[255u8, 0, 0, 255], [0, 255, 0, 255]];
    let mut shapes = vec![("one multisampled texture per eye", false)];
    if ctx.caps.multisample_array {
        shapes.push(("a multisampled 2-layer texture", true));
    }
    for (shape, array) in shapes {
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let textures: Vec<wgpu::Texture> = if array {
            vec![texture(2, 4)]
        } else {
            vec![texture(1, 4), texture(1, 4)]
        };
        let msaa: Vec<wgpu::TextureView> = if array {
            vec![layer(&textures[0], 0), layer(&textures[0], 1)]
        } else {
            textures.iter().map(|t| layer(t, 0)).collect()
        };
        let target = texture(2, 1);
        let mut encoder = device.create_command_encoder(&Default::default());
        for eye in 0..2u32 {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("eyelet resolve probe"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &msaa[eye as usize],
                    depth_slice: None,
                    resolve_target: Some(&layer(&target, eye)),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Discard,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&pipeline);
            pass.draw(0..6, eye..eye + 1);
        }
        ctx.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(format!("the resolve probe was refused: {e}"));
        }
        let layers =
            crate::readback::read_layers(ctx, &target).map_err(|e: RenderError| e.to_string())?;
        target.destroy();
        for (i, (bytes, want)) in layers.iter().zip(want).enumerate() {
            if let Some(px) = bytes.chunks_exact(4).find(|px| *px != want) {
                return Err(format!(
                    "resolving 4x MSAA ({shape}) into layer {i} of a 2-layer target left \
                     {px:?} where {want:?} belongs: each eye is resolved by a draw instead"
                ));
            }
        }
    }
    Ok(())
}

/// The near plane distance of the depth probe's clip space (the engine's default view's).
const DEPTH_PROBE_NEAR: f32 = 0.05;

/// The depth probe's 64 pairs of squares, in the engine's clip space (`z = near`,
/// `w = distance`, so the depth is `near / d`). Each pair fills one 2 × 2-pixel cell of a
/// 16 × 16 target at its own distance, 400–794 m: instances 0–63 (red) at `d`, then 64–127
/// (green) nearer by `2⁻¹⁶ d` (6–12 mm). Their depths, 6e-5–1.3e-4, differ by ~130 float
/// ulps, but by a twentieth of the ~6e-8 step of GL's `ndc = (2·near − d) / d` near −1, whose
/// rounding then decides each pair by chance: 64 distances make a lucky pass impossible.
const DEPTH_PROBE_WGSL: &str = "
struct Out { @builtin(position) clip: vec4<f32>, @location(0) @interpolate(flat) layer: u32 };
@vertex
fn vs(@builtin(vertex_index) i: u32, @builtin(instance_index) instance: u32) -> Out {
    let corner = array<vec2<f32>, 6>(vec2(0.0, 0.0), vec2(1.0, 0.0), vec2(1.0, 1.0),
                                     vec2(0.0, 0.0), vec2(1.0, 1.0), vec2(0.0, 1.0));
    let cell = instance % 64u;
    let layer = instance / 64u;
    let xy = (vec2<f32>(f32(cell % 8u), f32(cell / 8u)) + corner[i]) / 4.0 - 1.0;
    var d = 400.0 * (1.0 + f32(cell) / 64.0);
    if layer == 1u {
        d = d * (1.0 - 1.0 / 65536.0);
    }
    return Out(vec4<f32>(xy * d, NEAR, d), layer);
}
@fragment
fn fs(in: Out) -> @location(0) vec4<f32> {
    return select(vec4(1.0, 0.0, 0.0, 1.0), vec4(0.0, 1.0, 0.0, 1.0), in.layer == 1u);
}
";

/// `Ok` if, of 64 pairs of squares whose depths differ by ~130 float ulps (and by far less
/// than GL's rounding of them), the nearer, drawn second, wins the `Greater` test on every
/// pixel of a 16 × 16 `Depth32Float` target; the reason otherwise. It draws, instead of reading the backend's
/// name, so a driver that keeps the precision on GL, or loses it elsewhere, is seen as it is.
pub(crate) fn depth_precision(ctx: &GpuContext) -> Result<(), String> {
    let device = &ctx.device;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let format = wgpu::TextureFormat::Rgba8Unorm;
    let size = wgpu::Extent3d {
        width: 16,
        height: 16,
        depth_or_array_layers: 2,
    };
    let texture = |format, usage| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some("eyelet depth probe"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let color = texture(
        format,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let depth = texture(crate::DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT);
    let layer0 = |t: &wgpu::Texture| {
        t.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_array_layer: 0,
            array_layer_count: Some(1),
            ..Default::default()
        })
    };
    let source = format!("const NEAR: f32 = {DEPTH_PROBE_NEAR:?};\n{DEPTH_PROBE_WGSL}");
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("eyelet depth probe"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("eyelet depth probe"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: crate::DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Greater),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(format.into())],
        }),
        multiview_mask: None,
        cache: None,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("eyelet depth probe"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &layer0(&color),
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &layer0(&depth),
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.draw(0..6, 0..128);
    }
    ctx.queue.submit([encoder.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(format!("the depth probe was refused: {e}"));
    }
    let layers =
        crate::readback::read_layers(ctx, &color).map_err(|e: RenderError| e.to_string())?;
    color.destroy();
    depth.destroy();
    let pixels = layers[0].len() / 4;
    let near_won = layers[0]
        .chunks_exact(4)
        .filter(|px| *px == [0, 255, 0, 255])
        .count();
    if near_won < pixels {
        return Err(format!(
            "of 64 pairs of squares at 400–794 m, each 2^-16 × d apart, the nearer won the \
             depth test on {near_won} of {pixels} pixels where a float depth buffer resolves \
             all: the \
             rasterized depth lost reversed-Z's precision (wgpu's GL backend rewrites clip \
             z as 2z - w), so depth is written from the fragment stage"
        ));
    }
    Ok(())
}
