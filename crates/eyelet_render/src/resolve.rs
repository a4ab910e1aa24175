//! Resolve: each eye's MSAA image averaged into its target layer by a draw
//! (`shaders/resolve.wgsl`), where the driver's resolve attachment cannot address a layer.
//!
//! A render pass normally resolves its multisampled colour into `resolve_target`. Mesa 22's
//! lavapipe ignores both views' base array layer when it resolves: it reads layer 0 of the
//! multisampled image and writes layer 0 of the target, so the right eye (layer 1) stays
//! unwritten and, with one multisampled texture per eye, overwrites the left. Drawing into a
//! layer view works there, so where [`probe::layer_resolve`](crate::probe::layer_resolve)
//! fails ([`Capabilities::layer_resolve_broken`](crate::Capabilities::layer_resolve_broken))
//! each eye's pass stores its multisampled image and one more pass per eye averages its
//! samples into the target layer. It needs nothing of the target beyond its layer views, so
//! a headset's swapchain image works as it is.

use crate::GpuContext;

const RESOLVE_WGSL: &str = include_str!("../../../shaders/resolve.wgsl");

/// The resolve pipeline for one target format, with a bind group per eye's MSAA view.
pub(crate) struct ShaderResolve {
    pipeline: wgpu::RenderPipeline,
    groups: [wgpu::BindGroup; 2],
}

impl ShaderResolve {
    /// A resolve of `msaa` (one multisampled single-layer view per eye, created with
    /// `TEXTURE_BINDING`) into targets of `format`.
    pub fn new(
        ctx: &GpuContext,
        msaa: &[wgpu::TextureView; 2],
        format: wgpu::TextureFormat,
    ) -> Self {
        let device = &ctx.device;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("eyelet resolve"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: true,
                },
                count: None,
            }],
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("eyelet resolve"),
            source: wgpu::ShaderSource::Wgsl(RESOLVE_WGSL.into()),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("eyelet resolve"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = crate::pipeline::screen_pipeline(
            device,
            "eyelet resolve",
            &module,
            ("vs_resolve", "fs_resolve"),
            Some(&pipeline_layout),
            format,
            1,
            None,
        );
        let group = |view: &wgpu::TextureView| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("eyelet resolve"),
                layout: &layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(view),
                }],
            })
        };
        Self {
            pipeline,
            groups: [group(&msaa[0]), group(&msaa[1])],
        }
    }

    /// Records the pass that resolves eye `eye` into `target` (that eye's layer view).
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        eye: usize,
        target: &wgpu::TextureView,
        timestamp_writes: Option<wgpu::RenderPassTimestampWrites>,
    ) {
        let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("eyelet resolve"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        rp.set_pipeline(&self.pipeline);
        rp.set_bind_group(0, &self.groups[eye], &[]);
        rp.draw(0..6, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::RESOLVE_WGSL;

    /// The resolve shader parses and validates (no GPU needed).
    #[test]
    fn the_resolve_shader_validates() {
        let module = naga::front::wgsl::parse_str(RESOLVE_WGSL)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(RESOLVE_WGSL)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(RESOLVE_WGSL)));
    }
}
