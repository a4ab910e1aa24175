//! Pipelines, cached by a [`PipelineKey`] of structural features; light kinds and counts
//! are data, except in pipelines specialised for a draw lit by all of the frame's lights
//! ([`LightSet`]). The WGSL is `shaders/mesh.wgsl`, `lighting.wgsl` and `fragment.wgsl`
//! behind a short prelude written from the key (`source/`).

mod layouts;
mod light_set;
mod source;

pub(crate) use layouts::Layouts;
pub use light_set::LightSet;
pub use source::shader_source;
#[cfg(test)]
pub(crate) use source::validate_wgsl;

use std::collections::HashMap;
use std::num::NonZeroU32;

use eyelet_scene::{DrawFeatures, DrawPass, LightingRate, ShadingModel};

use crate::GpuContext;
use crate::targets::DEPTH_FORMAT;
use crate::upload::PLACEMENT_SIZE;

/// What a pipeline depends on: the structural features of a draw and of the pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    /// The lighting equations.
    pub model: ShadingModel,
    /// A base-colour texture is bound and sampled.
    pub textured: bool,
    /// The mesh has vertex colours.
    pub vertex_colors: bool,
    /// Opaque, masked or blended.
    pub pass: DrawPass,
    /// Back faces are drawn (with the flipped normal).
    pub double_sided: bool,
    /// Front faces wind clockwise (a mirroring placement).
    pub mirrored: bool,
    /// Both eyes in one multiview pass.
    pub multiview: bool,
    /// Samples per pixel (1 or 4).
    pub samples: u32,
    /// The colour target's format.
    pub format: wgpu::TextureFormat,
    /// The fragment stage writes the depth (`@builtin(frag_depth)`): where the rasterized
    /// depth loses reversed-Z's precision
    /// ([`Capabilities::depth_precision_lost`](crate::Capabilities::depth_precision_lost)).
    /// It turns off the early depth test, so it is used only there.
    pub fragment_depth: bool,
    /// A normal map is sampled (and the mesh's tangents are a vertex attribute).
    pub normal_mapped: bool,
    /// An occlusion map is sampled.
    pub occlusion_mapped: bool,
    /// An emissive texture is sampled.
    pub emissive_mapped: bool,
    /// Lit per vertex (Gouraud): [`LightingRate::PerVertex`] for a lit model
    /// (`shaders/vertex_lighting.wgsl`); unlit pipelines are the same at either rate.
    pub vertex_lighting: bool,
    /// The lights every instance of the draw is lit by, where the pipeline is specialised
    /// for them (lights `0..N` of the frame, kinds known: no light list is read); `None`:
    /// each instance's own light list. Always `None` for unlit pipelines.
    pub light_set: Option<LightSet>,
    /// Every instance of the draw has the same material (and alpha cutoff), and the shaders
    /// read its numbers from the draw's entry in a uniform buffer (bound at the draw's
    /// dynamic offset) instead of each instance's slot in the storage buffer. The same
    /// numbers, so the same image; on a CPU rasterizer a uniform read is one load for the
    /// whole draw where a storage read indexed per instance is a bounds-checked gather per
    /// lane.
    pub shared_material: bool,
    /// The frame's exposure is exactly 1: the fragment stage neither reads nor applies it
    /// (x · 1 = x, so the same image), which on a CPU rasterizer saves a uniform read for
    /// every block of pixels. A frame with another exposure draws with other pipelines.
    pub unit_exposure: bool,
    /// Every view's clip z is one constant (the third row of its `clip_from_origin` is
    /// `(0, 0, 0, c)`, as the engine's infinite reversed-Z projection has it): the vertex
    /// stage reads 13 of the matrix's numbers instead of 16, and where the fragment stage
    /// writes the depth ([`fragment_depth`](Self::fragment_depth)) it is `c · 1/w`, one
    /// number instead of the row's four. The same clip positions and depths for every finite
    /// point, with fewer uniform reads (each costs a CPU rasterizer per block). A frame whose
    /// views project otherwise draws with the general pipelines.
    pub constant_clip_z: bool,
    /// The vertex stage writes the eight clip distances of the hidden area's octagon
    /// (`hidden_clip`), from the view's `hidden_reach`: no fragment outside it.
    pub hidden_clip: bool,
}

impl PipelineKey {
    /// The key of a draw with `features` in a pass of the given shape.
    #[must_use]
    pub fn new(
        features: &DrawFeatures,
        multiview: bool,
        samples: u32,
        format: wgpu::TextureFormat,
    ) -> Self {
        Self {
            model: features.model,
            textured: features.textured,
            vertex_colors: features.vertex_colors,
            pass: features.pass,
            double_sided: features.double_sided,
            mirrored: features.mirrored,
            multiview,
            samples,
            format,
            fragment_depth: false,
            normal_mapped: features.normal_mapped,
            occlusion_mapped: features.occlusion_mapped,
            emissive_mapped: features.emissive_mapped,
            vertex_lighting: false,
            light_set: None,
            shared_material: false,
            unit_exposure: false,
            constant_clip_z: false,
            hidden_clip: false,
        }
    }

    /// This key clipping to the hidden area's octagon, or not (see
    /// [`hidden_clip`](Self::hidden_clip)).
    #[must_use]
    pub fn with_hidden_clip(self, hidden_clip: bool) -> Self {
        Self {
            hidden_clip,
            ..self
        }
    }

    /// This key for views whose clip z is `constant` (see
    /// [`constant_clip_z`](Self::constant_clip_z)).
    #[must_use]
    pub fn with_constant_clip_z(self, constant: bool) -> Self {
        Self {
            constant_clip_z: constant,
            ..self
        }
    }

    /// This key for a frame whose exposure is exactly 1 (`unit`), or any other.
    #[must_use]
    pub fn with_unit_exposure(self, unit: bool) -> Self {
        Self {
            unit_exposure: unit,
            ..self
        }
    }

    /// This key reading one material for the whole draw, or each instance's own.
    #[must_use]
    pub fn with_shared_material(self, shared_material: bool) -> Self {
        Self {
            shared_material,
            ..self
        }
    }

    /// This key specialised for `set` (`None`: the general light loop); unlit pipelines
    /// read no lights and stay general.
    #[must_use]
    pub fn with_light_set(self, set: Option<LightSet>) -> Self {
        Self {
            light_set: set.filter(|_| self.model != ShadingModel::Unlit),
            ..self
        }
    }

    /// This key lit at `rate` (per vertex only where the model is lit).
    #[must_use]
    pub fn with_lighting(self, rate: LightingRate) -> Self {
        Self {
            vertex_lighting: rate == LightingRate::PerVertex && self.model != ShadingModel::Unlit,
            ..self
        }
    }

    /// Whether group 2 (the normal, occlusion and emissive maps) is bound.
    #[must_use]
    pub fn has_maps(&self) -> bool {
        self.normal_mapped || self.occlusion_mapped || self.emissive_mapped
    }

    /// Whether the mesh's UVs are a vertex attribute (some texture is sampled).
    #[must_use]
    pub fn uses_uvs(&self) -> bool {
        self.textured || self.has_maps()
    }

    /// This key with the depth written by the fragment stage or not.
    #[must_use]
    pub fn with_fragment_depth(self, fragment_depth: bool) -> Self {
        Self {
            fragment_depth,
            ..self
        }
    }
}

const fn attribute(location: u32, format: wgpu::VertexFormat) -> [wgpu::VertexAttribute; 1] {
    [wgpu::VertexAttribute {
        format,
        offset: 0,
        shader_location: location,
    }]
}

const POSITION: [wgpu::VertexAttribute; 1] = attribute(0, wgpu::VertexFormat::Float32x3);
const NORMAL: [wgpu::VertexAttribute; 1] = attribute(1, wgpu::VertexFormat::Float32x3);
const UV: [wgpu::VertexAttribute; 1] = attribute(2, wgpu::VertexFormat::Float32x2);
const COLOR: [wgpu::VertexAttribute; 1] = attribute(3, wgpu::VertexFormat::Float32x4);
const TANGENT: [wgpu::VertexAttribute; 1] = attribute(4, wgpu::VertexFormat::Float32x4);

/// The placement in draw order (`Placement` in shaders/mesh.wgsl, `GpuPlacement` in upload):
/// the linear part's x column with the normal scale, its y and z columns, the translation,
/// and the slot.
const PLACEMENT: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![
    5 => Float32x4, 6 => Float32x3, 7 => Float32x3, 8 => Float32x3, 9 => Uint32
];

fn buffer(stride: u64, attributes: &[wgpu::VertexAttribute]) -> wgpu::VertexBufferLayout<'_> {
    wgpu::VertexBufferLayout {
        array_stride: stride,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes,
    }
}

/// Builds the pipeline for `key`.
fn create(device: &wgpu::Device, layouts: &Layouts, key: &PipelineKey) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("eyelet mesh"),
        source: wgpu::ShaderSource::Wgsl(shader_source(key).into()),
    });
    let mut buffers = vec![Some(buffer(12, &POSITION)), Some(buffer(12, &NORMAL))];
    if key.uses_uvs() {
        buffers.push(Some(buffer(8, &UV)));
    }
    if key.vertex_colors {
        buffers.push(Some(buffer(16, &COLOR)));
    }
    if key.normal_mapped {
        buffers.push(Some(buffer(16, &TANGENT)));
    }
    // Last, after however many mesh attributes the key has (encode binds it there).
    buffers.push(Some(wgpu::VertexBufferLayout {
        array_stride: PLACEMENT_SIZE,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &PLACEMENT,
    }));
    let blend = key.pass == DrawPass::Blend;
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("eyelet mesh"),
        layout: Some(layouts.pipeline(key.textured, key.has_maps())),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            strip_index_format: None,
            front_face: if key.mirrored {
                wgpu::FrontFace::Cw
            } else {
                wgpu::FrontFace::Ccw
            },
            cull_mode: (!key.double_sided).then_some(wgpu::Face::Back),
            unclipped_depth: false,
            polygon_mode: wgpu::PolygonMode::Fill,
            conservative: false,
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(!blend),
            depth_compare: Some(wgpu::CompareFunction::Greater),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: key.samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: key.format,
                blend: blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: key
            .multiview
            .then(|| NonZeroU32::new(0b11).expect("nonzero")),
        cache: None,
    })
}

/// The pipelines built so far, by key.
pub(crate) struct PipelineCache {
    pub layouts: Layouts,
    pipelines: HashMap<PipelineKey, wgpu::RenderPipeline>,
    samplers: HashMap<eyelet_scene::Sampler, wgpu::Sampler>,
    /// Pipelines built since the counter was last reset.
    pub created: u32,
}

impl PipelineCache {
    pub fn new(ctx: &GpuContext) -> Self {
        Self {
            layouts: Layouts::new(&ctx.device),
            pipelines: HashMap::new(),
            samplers: HashMap::new(),
            created: 0,
        }
    }

    /// Builds the pipeline for `key` unless it is cached.
    pub fn prepare(&mut self, device: &wgpu::Device, key: &PipelineKey) {
        if !self.pipelines.contains_key(key) {
            let p = create(device, &self.layouts, key);
            self.pipelines.insert(*key, p);
            self.created += 1;
        }
    }

    /// The cached pipeline for `key` (after [`prepare`](Self::prepare)).
    pub fn get(&self, key: &PipelineKey) -> Option<&wgpu::RenderPipeline> {
        self.pipelines.get(key)
    }

    /// The number of pipelines built.
    pub fn len(&self) -> usize {
        self.pipelines.len()
    }

    /// The sampler for `s` (created once per distinct setting).
    pub fn sampler(&mut self, device: &wgpu::Device, s: &eyelet_scene::Sampler) -> wgpu::Sampler {
        self.samplers
            .entry(*s)
            .or_insert_with(|| {
                use eyelet_scene::{FilterMode, WrapMode};
                let wrap = |w: WrapMode| match w {
                    WrapMode::Repeat => wgpu::AddressMode::Repeat,
                    WrapMode::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
                    WrapMode::ClampToEdge => wgpu::AddressMode::ClampToEdge,
                };
                let filter = |f: FilterMode| match f {
                    FilterMode::Nearest => wgpu::FilterMode::Nearest,
                    FilterMode::Linear => wgpu::FilterMode::Linear,
                };
                device.create_sampler(&wgpu::SamplerDescriptor {
                    label: Some("eyelet base colour"),
                    address_mode_u: wrap(s.wrap_u),
                    address_mode_v: wrap(s.wrap_v),
                    address_mode_w: wgpu::AddressMode::ClampToEdge,
                    mag_filter: filter(s.mag_filter),
                    min_filter: filter(s.min_filter),
                    // With `mipmap_filter: None` the texture holds level 0 only, so the
                    // mode is moot.
                    mipmap_filter: match s.mipmap_filter {
                        Some(FilterMode::Linear) => wgpu::MipmapFilterMode::Linear,
                        Some(FilterMode::Nearest) | None => wgpu::MipmapFilterMode::Nearest,
                    },
                    ..Default::default()
                })
            })
            .clone()
    }
}

/// A pipeline that draws a screen-covering triangle from `vs` with no vertex buffers and
/// shades it with `fs` into one `format` target: the shape the driver probes and the MSAA
/// resolve-by-draw share.
#[allow(clippy::too_many_arguments)]
pub(crate) fn screen_pipeline(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    (vs, fs): (&str, &str),
    layout: Option<&wgpu::PipelineLayout>,
    format: wgpu::TextureFormat,
    samples: u32,
    multiview_mask: Option<std::num::NonZeroU32>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout,
        vertex: wgpu::VertexState {
            module,
            entry_point: Some(vs),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState {
            count: samples,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fs),
            compilation_options: Default::default(),
            targets: &[Some(format.into())],
        }),
        multiview_mask,
        cache: None,
    })
}
