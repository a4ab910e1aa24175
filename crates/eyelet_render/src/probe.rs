//! Probes of driver behaviour the features and limits do not tell.
//!
//! [`multiview`] draws one triangle that needs clipping (it covers the screen with vertices
//! far outside it) in a multiview pass, coloured by `view_index`, and checks both layers.
//! Mesa 22's lavapipe fails it: view 1's clipped triangles land in layer 0, so a wall that
//! reaches past the edge of the view vanishes from the right eye. Where the probe fails,
//! the renderer draws one pass per eye.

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
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("eyelet multiview probe"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(format.into())],
        }),
        multiview_mask: mask,
        cache: None,
    });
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
