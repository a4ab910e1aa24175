//! The bind group and pipeline layouts every pipeline shares: group 0 (the frame), group 1
//! (the base-colour texture), group 2 (the surface maps).

use crate::lights::{FRAME_LIGHTS_SIZE, LIGHTS_MIN_SIZE};
use crate::upload::{DRAW_MATERIAL_SIZE, INSTANCE_SIZE, VIEWS_SIZE};

/// The bind group layouts every pipeline shares.
pub(crate) struct Layouts {
    /// Group 0: views (dynamic offset), lights, instances (material numbers), light lists,
    /// the frame's first lights and ambient (uniform), the draw's shared material (uniform,
    /// dynamic offset).
    pub frame: wgpu::BindGroupLayout,
    /// Group 1: the base-colour texture and its sampler (textured pipelines only).
    pub texture: wgpu::BindGroupLayout,
    /// Group 2: the normal, occlusion and emissive maps, each texture then sampler (bindings
    /// 0–5), in pipelines whose key has any; a shader declares only the maps its key has.
    pub maps: wgpu::BindGroupLayout,
    untextured: wgpu::PipelineLayout,
    textured: wgpu::PipelineLayout,
    /// With group 2, without and with group 1.
    mapped: wgpu::PipelineLayout,
    textured_mapped: wgpu::PipelineLayout,
}

fn entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty,
        count: None,
    }
}

impl Layouts {
    pub fn new(device: &wgpu::Device) -> Self {
        let vf = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
        let storage = |size: u64| wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size),
        };
        let frame = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("eyelet frame"),
            entries: &[
                entry(
                    0,
                    vf,
                    wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: true,
                        min_binding_size: wgpu::BufferSize::new(VIEWS_SIZE),
                    },
                ),
                // Lights and light lists: the vertex stage reads them in per-vertex pipelines.
                entry(1, vf, storage(LIGHTS_MIN_SIZE)),
                entry(2, vf, storage(INSTANCE_SIZE)),
                // (Binding 3, the draw-order list, is gone: placements are vertex attributes.)
                entry(4, vf, storage(4)),
                // The frame's first lights and the ambient term, where every pipeline reads
                // the ambient and a specialised one its lights (one load each, not a gather).
                entry(
                    5,
                    vf,
                    wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(FRAME_LIGHTS_SIZE),
                    },
                ),
                // A shared-material draw's material numbers, at the draw's offset.
                entry(
                    6,
                    vf,
                    wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: true,
                        min_binding_size: wgpu::BufferSize::new(DRAW_MATERIAL_SIZE),
                    },
                ),
            ],
        });
        let texture = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("eyelet base colour texture"),
            entries: &[
                entry(
                    0,
                    wgpu::ShaderStages::FRAGMENT,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                ),
                entry(
                    1,
                    wgpu::ShaderStages::FRAGMENT,
                    wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                ),
            ],
        });
        let texture_entry = |binding: u32| {
            entry(
                binding,
                wgpu::ShaderStages::FRAGMENT,
                wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
            )
        };
        let sampler_entry = |binding: u32| {
            entry(
                binding,
                wgpu::ShaderStages::FRAGMENT,
                wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            )
        };
        let maps = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("eyelet material maps"),
            entries: &[
                texture_entry(0),
                sampler_entry(1),
                texture_entry(2),
                sampler_entry(3),
                texture_entry(4),
                sampler_entry(5),
            ],
        });
        let layout = |groups: &[Option<&wgpu::BindGroupLayout>]| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("eyelet mesh"),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let untextured = layout(&[Some(&frame)]);
        let textured = layout(&[Some(&frame), Some(&texture)]);
        let mapped = layout(&[Some(&frame), None, Some(&maps)]);
        let textured_mapped = layout(&[Some(&frame), Some(&texture), Some(&maps)]);
        Self {
            frame,
            texture,
            maps,
            untextured,
            textured,
            mapped,
            textured_mapped,
        }
    }

    /// The pipeline layout of a key with or without the base-colour texture (group 1) and
    /// the surface maps (group 2).
    pub fn pipeline(&self, textured: bool, mapped: bool) -> &wgpu::PipelineLayout {
        match (textured, mapped) {
            (false, false) => &self.untextured,
            (true, false) => &self.textured,
            (false, true) => &self.mapped,
            (true, true) => &self.textured_mapped,
        }
    }
}
