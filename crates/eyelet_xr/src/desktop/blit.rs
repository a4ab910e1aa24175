//! The mirror blit: draws the eye images already rendered (the 2-layer `EyeTargets::array`
//! view) into a window's surface texture: the left eye, the right eye, or both side by side,
//! scaled to fit and letterboxed so the aspect is kept, with black bars around.
//!
//! Colour is copied, not converted: the window shows the eye image's 8-bit sRGB values
//! whether or not the surface format is sRGB (`shaders/mirror.wgsl` says how), and at scale 1
//! each texel is fetched rather than filtered, so the values are exact.

use eyelet_render::{EyeTargets, GpuContext};

use crate::XrError;

const MIRROR_WGSL: &str = include_str!("../../../../shaders/mirror.wgsl");

/// What the window shows of the two eyes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ViewMode {
    /// The left eye alone.
    Left,
    /// The right eye alone.
    Right,
    /// Both eyes side by side, left on the left.
    #[default]
    Both,
}

impl ViewMode {
    /// The next mode of the toggle key's cycle: left, right, both, left, ...
    #[must_use]
    pub fn next(self) -> Self {
        match self {
            Self::Left => Self::Right,
            Self::Right => Self::Both,
            Self::Both => Self::Left,
        }
    }

    /// How many eyes are shown side by side (1 or 2).
    #[must_use]
    pub fn eye_count(self) -> u32 {
        if self == Self::Both { 2 } else { 1 }
    }

    /// The layer shown first (0 left, 1 right).
    #[must_use]
    pub fn first_layer(self) -> u32 {
        u32::from(self == Self::Right)
    }

    /// The size of what is shown in eye pixels: one eye, or two side by side.
    #[must_use]
    pub fn content_size(self, eye_width: u32, eye_height: u32) -> (u32, u32) {
        (eye_width * self.eye_count(), eye_height)
    }
}

/// A rectangle of a surface, in pixels from the top-left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    /// Left edge.
    pub x: u32,
    /// Top edge.
    pub y: u32,
    /// Width (at least 1).
    pub width: u32,
    /// Height (at least 1).
    pub height: u32,
}

/// Where content of `content` pixels goes in a surface of `surface` pixels: scaled by the
/// largest factor that fits both ways, centred, so the aspect ratio is kept and the rest is
/// bars. A surface or content of zero width or height has no rectangle (`None`): a minimized
/// window shows nothing. At equal sizes the rectangle is the whole surface at scale 1.
///
/// ```
/// use eyelet_xr::desktop::{Rect, letterbox};
/// // A 2:1 image in a square window: bars above and below.
/// assert_eq!(letterbox((100, 100), (200, 100)), Some(Rect { x: 0, y: 25, width: 100, height: 50 }));
/// assert_eq!(letterbox((0, 100), (200, 100)), None);
/// ```
#[must_use]
pub fn letterbox(surface: (u32, u32), content: (u32, u32)) -> Option<Rect> {
    let (sw, sh) = surface;
    let (cw, ch) = content;
    if sw == 0 || sh == 0 || cw == 0 || ch == 0 {
        return None;
    }
    // Compare sw/cw with sh/ch in integers: the narrower fit decides the scale.
    let (width, height) = if u64::from(sw) * u64::from(ch) <= u64::from(sh) * u64::from(cw) {
        let h = (u64::from(ch) * u64::from(sw) + u64::from(cw) / 2) / u64::from(cw);
        (sw, (h as u32).clamp(1, sh))
    } else {
        let w = (u64::from(cw) * u64::from(sh) + u64::from(ch) / 2) / u64::from(ch);
        ((w as u32).clamp(1, sw), sh)
    };
    Some(Rect {
        x: (sw - width) / 2,
        y: (sh - height) / 2,
        width,
        height,
    })
}

/// The blit pipeline for one surface format.
#[derive(Debug)]
pub struct Blit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    uniforms: wgpu::Buffer,
    /// The surface format the pipeline writes.
    format: wgpu::TextureFormat,
}

impl Blit {
    /// A blit into surfaces of `format` (sRGB or not; 8-bit formats show the eye image's
    /// values exactly). A pipeline the device refuses is [`XrError::Window`] with its
    /// validation message.
    pub fn new(gpu: &GpuContext, format: wgpu::TextureFormat) -> Result<Self, XrError> {
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("mirror blit"),
            source: wgpu::ShaderSource::Wgsl(MIRROR_WGSL.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("mirror blit"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mirror blit"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("mirror blit"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("mirror blit"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("mirror blit"),
            size: 32,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(XrError::Window(format!("the mirror blit pipeline: {e}")));
        }
        Ok(Self {
            pipeline,
            layout,
            sampler,
            uniforms,
            format,
        })
    }

    /// The surface format this blit writes.
    #[must_use]
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Encodes the blit of `targets` (shown as `mode`) into `surface` (a view of a texture
    /// of `surface_size` pixels in this blit's format): cleared to black, the eyes drawn
    /// into their letterboxed rectangle. Refused when the eye format cannot be sampled with
    /// filtering (only `Rgba32Float`, which no window shows).
    pub fn encode(
        &self,
        gpu: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        targets: &EyeTargets,
        mode: ViewMode,
        surface: &wgpu::TextureView,
        surface_size: (u32, u32),
    ) -> Result<(), XrError> {
        if targets.format == wgpu::TextureFormat::Rgba32Float {
            return Err(XrError::InvalidConfig(
                "the mirror cannot show Rgba32Float eye targets (not filterable)".into(),
            ));
        }
        let content = mode.content_size(targets.width, targets.height);
        let rect = letterbox(surface_size, content);
        let bind = rect.map(|rect| {
            let exact = (rect.width, rect.height) == content;
            let mut bytes = [0u8; 32];
            for (i, v) in [rect.x, rect.y, rect.width, rect.height].iter().enumerate() {
                bytes[i * 4..i * 4 + 4].copy_from_slice(&(*v as f32).to_le_bytes());
            }
            let params = [
                mode.first_layer(),
                mode.eye_count(),
                u32::from(!self.format.is_srgb()),
                u32::from(exact),
            ];
            for (i, v) in params.iter().enumerate() {
                bytes[16 + i * 4..20 + i * 4].copy_from_slice(&v.to_le_bytes());
            }
            gpu.queue.write_buffer(&self.uniforms, 0, &bytes);
            let group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("mirror blit"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&targets.array),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(&self.sampler),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: self.uniforms.as_entire_binding(),
                    },
                ],
            });
            (rect, group)
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("mirror blit"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: surface,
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
            multiview_mask: None,
        });
        if let Some((rect, group)) = bind {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.set_viewport(
                rect.x as f32,
                rect.y as f32,
                rect.width as f32,
                rect.height as f32,
                0.0,
                1.0,
            );
            pass.draw(0..3, 0..1);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_sizes_fill_the_surface_at_scale_one() {
        assert_eq!(
            letterbox((256, 128), (256, 128)),
            Some(Rect {
                x: 0,
                y: 0,
                width: 256,
                height: 128
            })
        );
    }

    #[test]
    fn a_wide_window_gets_bars_left_and_right() {
        // A square eye in a 3:1 window: scaled up to the height, centred.
        assert_eq!(
            letterbox((300, 100), (50, 50)),
            Some(Rect {
                x: 100,
                y: 0,
                width: 100,
                height: 100
            })
        );
    }

    #[test]
    fn a_tall_window_gets_bars_above_and_below() {
        assert_eq!(
            letterbox((100, 301), (200, 100)),
            Some(Rect {
                x: 0,
                y: 125,
                width: 100,
                height: 50
            })
        );
    }

    #[test]
    fn zero_sizes_have_no_rectangle_and_tiny_ones_keep_a_pixel() {
        assert_eq!(letterbox((0, 0), (10, 10)), None);
        assert_eq!(letterbox((10, 10), (10, 0)), None);
        assert_eq!(
            letterbox((1, 100), (1000, 1)),
            Some(Rect {
                x: 0,
                y: 49,
                width: 1,
                height: 1
            })
        );
    }

    #[test]
    fn the_toggle_cycles_left_right_both() {
        let m = ViewMode::Left;
        assert_eq!(m.next(), ViewMode::Right);
        assert_eq!(m.next().next(), ViewMode::Both);
        assert_eq!(m.next().next().next(), ViewMode::Left);
        assert_eq!(ViewMode::Both.content_size(64, 48), (128, 48));
        assert_eq!(ViewMode::Right.first_layer(), 1);
    }
}
