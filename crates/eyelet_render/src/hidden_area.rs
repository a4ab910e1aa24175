//! The hidden area: each eye's hidden-area triangles (OpenXR's visibility mask, in the
//! gathered views as normalized device coordinates) are drawn first in the eye pass, into
//! depth only, at reversed-Z depth 1, so the scene's fragments fail the depth test there:
//! pixels the lenses never show are never shaded (`shaders/hidden_area.wgsl`).
//!
//! The vertices of both eyes share one small buffer, rewritten only when the triangles
//! change or the scene starts or stops clipping to their octagon ([`hidden_clip`]: then
//! only the triangles' parts inside it are drawn); a frame whose views hide nothing costs
//! nothing here.
//!
//! [`hidden_clip`]: crate::hidden_clip

use std::collections::HashMap;
use std::ops::Range;

use eyelet_scene::GatheredFrame;
use glam::Vec2;

use crate::GpuContext;
use crate::hidden_clip::{NO_CLIP, PLANES, clips, inside_octagon, reach};
use crate::targets::DEPTH_FORMAT;

const HIDDEN_WGSL: &str = include_str!("../../../shaders/hidden_area.wgsl");

/// The multiview entry point, added only where the device has multiview (`view_index`
/// needs it).
const MULTIVIEW_WGSL: &str = "
@vertex
fn vs_hidden_multiview(@location(0) v: vec3<f32>, @builtin(view_index) view: u32) -> @builtin(position) vec4<f32> {
    if (u32(v.z) != view) {
        return vec4<f32>(2.0, 2.0, 1.0, 1.0);
    }
    return vec4<f32>(v.xy, 1.0, 1.0);
}
";

/// The shape of the pass a pipeline draws in.
type PassShape = (bool, u32, wgpu::TextureFormat);

/// The hidden area's vertices on the GPU and its pipelines.
#[derive(Default)]
pub(crate) struct HiddenArea {
    buffer: Option<wgpu::Buffer>,
    /// Each eye's vertex range in the buffer.
    ranges: [Range<u32>; 2],
    pipelines: HashMap<PassShape, wgpu::RenderPipeline>,
    /// Hidden pixel centres per eye, for the last triangles and size.
    pixels: Option<([Vec<Vec2>; 2], u32, u32, u64)>,
    /// Each eye's triangles as the frame gave them, and the reach of their clip planes
    /// ([`hidden_clip`](crate::hidden_clip)): found only where the scene may clip (a few
    /// milliseconds per eye), and again only when the triangles change.
    triangles: [Vec<Vec2>; 2],
    reach: [Option<[f32; PLANES]>; 2],
    /// Which eyes' triangles the buffer holds cut to the octagon (`None`: nothing uploaded).
    uploaded_clipped: Option<[bool; 2]>,
    /// Whether the scene's draws clip to the octagons this frame.
    clipping: bool,
}

impl HiddenArea {
    /// Uploads `frame`'s hidden triangles when they changed and builds the pipeline for the
    /// pass shape; returns the bytes written. With `clip` (the device and settings allow
    /// the octagon, see [`clips`](Self::clips)) an eye whose octagon clips has only the
    /// parts of its triangles inside the octagon drawn (with a margin): the clip planes
    /// keep the scene's fragments from the rest, and each hidden pixel drawn costs a
    /// software rasterizer as much as a cheap shaded one.
    pub fn prepare(
        &mut self,
        ctx: &GpuContext,
        frame: &GatheredFrame,
        shape: PassShape,
        clip: bool,
    ) -> u64 {
        let mut changed = false;
        for (eye, view) in frame.views.iter().take(2).enumerate() {
            if view.hidden != self.triangles[eye] {
                self.triangles[eye].clone_from(&view.hidden);
                self.reach[eye] = None;
                changed = true;
            }
            if clip && self.reach[eye].is_none() && !self.triangles[eye].is_empty() {
                self.reach[eye] = Some(reach(&self.triangles[eye]));
            }
        }
        let clipped: [bool; 2] =
            std::array::from_fn(|eye| clip && self.reach[eye].as_ref().is_some_and(clips));
        self.clipping = clipped.contains(&true);
        if self.triangles.iter().all(Vec::is_empty) {
            self.ranges = [0..0, 0..0];
            self.uploaded_clipped = None;
            return 0;
        }
        self.pipelines
            .entry(shape)
            .or_insert_with(|| pipeline(&ctx.device, shape));
        if !changed && self.uploaded_clipped == Some(clipped) {
            return 0;
        }
        self.uploaded_clipped = Some(clipped);
        let mut vertices: Vec<[f32; 3]> = Vec::new();
        for (eye, hidden) in self.triangles.iter().enumerate() {
            let start = vertices.len() as u32;
            let e = eye as f32;
            if let (true, Some(r)) = (clipped[eye], &self.reach[eye]) {
                inside_octagon(hidden, r, |v| vertices.push([v.x, v.y, e]));
            } else {
                vertices.extend(hidden.iter().map(|v| [v.x, v.y, e]));
            }
            self.ranges[eye] = start..vertices.len() as u32;
        }
        if vertices.is_empty() {
            return 0;
        }
        let bytes: &[u8] = bytemuck::cast_slice(&vertices);
        let size = bytes.len() as u64;
        if self.buffer.as_ref().is_none_or(|b| b.size() < size) {
            self.buffer = Some(ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("eyelet hidden area"),
                size,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        if let Some(b) = &self.buffer {
            ctx.queue.write_buffer(b, 0, bytes);
        }
        size
    }

    /// Each eye's clip-plane reach for this frame's triangles ([`NO_CLIP`] for an eye that
    /// hides nothing, or where the scene may not clip).
    pub fn reach(&self) -> [[f32; PLANES]; 2] {
        self.reach.map(|r| r.unwrap_or([NO_CLIP; PLANES]))
    }

    /// Whether the scene's draws clip to the octagons this frame: `clip` was given to
    /// [`prepare`](Self::prepare) and some eye's octagon clips something.
    pub fn clips(&self) -> bool {
        self.clipping
    }

    /// Draws the hidden area of `eye` (`None`: both, in a multiview pass) into `rp`, before
    /// anything else; the caller binds its own pipeline and groups afterwards.
    pub fn draw(&self, rp: &mut wgpu::RenderPass, shape: PassShape, eye: Option<usize>) {
        let (Some(buffer), Some(pipeline)) = (&self.buffer, self.pipelines.get(&shape)) else {
            return;
        };
        let range = match eye {
            Some(e) => self.ranges[e].clone(),
            None => 0..self.ranges[1].end,
        };
        if range.is_empty() {
            return;
        }
        rp.set_pipeline(pipeline);
        rp.set_vertex_buffer(0, buffer.slice(..));
        rp.draw(range, 0..1);
    }

    /// How many pixel centres of a `width × height` eye the current triangles hide, both
    /// eyes together (computed again only when the triangles or the size change).
    pub fn hidden_pixels(&mut self, width: u32, height: u32) -> u64 {
        if let Some((t, w, h, n)) = &self.pixels
            && *t == self.triangles
            && (*w, *h) == (width, height)
        {
            return *n;
        }
        let vertices: Vec<[f32; 3]> = (0..2)
            .flat_map(|eye| {
                self.triangles[eye]
                    .iter()
                    .map(move |v| [v.x, v.y, eye as f32])
            })
            .collect();
        let n = count_hidden(&vertices, width, height);
        self.pixels = Some((self.triangles.clone(), width, height, n));
        n
    }
}

/// Pixel centres inside any triangle, per eye, summed (a centre in two overlapping
/// triangles counts once).
fn count_hidden(vertices: &[[f32; 3]], width: u32, height: u32) -> u64 {
    let mut hidden = vec![false; 2 * width as usize * height as usize];
    for tri in vertices.chunks_exact(3) {
        let eye = (tri[0][2] as usize).min(1);
        let tri = [tri[0], tri[1], tri[2]];
        let p = tri.map(|v| {
            glam::DVec2::new(
                (f64::from(v[0]) + 1.0) * 0.5 * f64::from(width),
                (1.0 - f64::from(v[1])) * 0.5 * f64::from(height),
            )
        });
        let edge = |a: glam::DVec2, b: glam::DVec2, c: glam::DVec2| {
            (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
        };
        let area = edge(p[0], p[1], p[2]);
        if area == 0.0 || !area.is_finite() {
            continue;
        }
        let lo = p[0].min(p[1]).min(p[2]).max(glam::DVec2::ZERO);
        let hi = p[0]
            .max(p[1])
            .max(p[2])
            .min(glam::DVec2::new(f64::from(width), f64::from(height)));
        for y in lo.y.floor() as u32..hi.y.ceil() as u32 {
            for x in lo.x.floor() as u32..hi.x.ceil() as u32 {
                let c = glam::DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                let e = [
                    edge(p[1], p[2], c),
                    edge(p[2], p[0], c),
                    edge(p[0], p[1], c),
                ];
                if e.iter().all(|&e| e * area >= 0.0) {
                    hidden[(eye * height as usize + y as usize) * width as usize + x as usize] =
                        true;
                }
            }
        }
    }
    hidden.iter().filter(|&&h| h).count() as u64
}

fn pipeline(
    device: &wgpu::Device,
    (multiview, samples, format): PassShape,
) -> wgpu::RenderPipeline {
    let source = if multiview {
        format!("{HIDDEN_WGSL}{MULTIVIEW_WGSL}")
    } else {
        HIDDEN_WGSL.to_string()
    };
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("eyelet hidden area"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let attributes = wgpu::vertex_attr_array![0 => Float32x3];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("eyelet hidden area"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some(if multiview {
                "vs_hidden_multiview"
            } else {
                "vs_hidden"
            }),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &attributes,
            })],
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Always),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_hidden"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::empty(),
            })],
        }),
        multiview_mask: multiview.then(|| std::num::NonZeroU32::new(0b11).expect("nonzero")),
        cache: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hidden_area_shader_validates_with_and_without_multiview() {
        crate::pipeline::validate_wgsl(HIDDEN_WGSL, "the hidden area shader");
        crate::pipeline::validate_wgsl(
            &format!("{HIDDEN_WGSL}{MULTIVIEW_WGSL}"),
            "the hidden area shader, multiview",
        );
    }

    #[test]
    fn hidden_pixels_count_centres_once_per_eye() {
        // The left half of the left eye, as two triangles, and one overlapping again.
        let left_half = [
            [-1.0, -1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, -1.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ];
        let mut v = left_half.to_vec();
        v.extend_from_slice(&left_half[..3]);
        assert_eq!(count_hidden(&v, 8, 4), 16);
        // The same on the right eye adds as many.
        v.extend(left_half.iter().map(|p| [p[0], p[1], 1.0]));
        assert_eq!(count_hidden(&v, 8, 4), 32);
    }
}
