//! The generated WGSL of every key: valid, and holding what the key asks and nothing else.

use super::*;
use eyelet_scene::{DrawFeatures, LightingRate, ShadingModel};
use eyelet_shading::LightKind;

/// The WGSL of `key`'s pipeline, parsed and validated by naga (a panic names the key and
/// the error).
fn validated_source(key: &PipelineKey) -> String {
    let src = shader_source(key);
    validate_wgsl(&src, &format!("{key:?}"));
    src
}

/// Every structural variant's WGSL parses and validates (no GPU needed), and declares
/// exactly the textures and attributes its key has.
#[test]
fn every_shader_variant_validates() {
    let models = [
        ShadingModel::Unlit,
        ShadingModel::Lambert,
        ShadingModel::Phong,
        ShadingModel::BlinnPhong,
    ];
    let mut count = 0;
    for model in models {
        for pass in [DrawPass::Opaque, DrawPass::Mask, DrawPass::Blend] {
            for bits in 0..1024u32 {
                let features = DrawFeatures {
                    pass,
                    model,
                    textured: bits & 1 != 0,
                    vertex_colors: bits & 2 != 0,
                    double_sided: bits & 4 != 0,
                    mirrored: bits & 32 != 0,
                    normal_mapped: bits & 64 != 0,
                    occlusion_mapped: bits & 128 != 0,
                    emissive_mapped: bits & 256 != 0,
                };
                let multiview = bits & 8 != 0;
                let key =
                    PipelineKey::new(&features, multiview, 1, wgpu::TextureFormat::Rgba8UnormSrgb)
                        .with_fragment_depth(bits & 16 != 0)
                        .with_lighting(if bits & 512 != 0 {
                            LightingRate::PerVertex
                        } else {
                            LightingRate::PerPixel
                        })
                        // Half the variants, with and without each other bit: one material per
                        // draw (a bit of its own would double the variants to validate).
                        .with_shared_material(bits.count_ones() % 2 == 1)
                        // A third of them clip to the hidden area's octagon.
                        .with_hidden_clip(bits % 3 == 0);
                let src = validated_source(&key);
                assert_eq!(
                    src.contains("var<uniform> draw_material"),
                    key.shared_material
                );
                assert_eq!(src.contains("return instances[slot]"), !key.shared_material);
                // The flat varyings only where the fragment stage reads them.
                assert_eq!(src.contains("@interpolate(flat) eye"), key.multiview);
                assert_eq!(
                    src.contains("@interpolate(flat) instance"),
                    !key.shared_material || (!key.vertex_lighting && model != ShadingModel::Unlit),
                    "{key:?}"
                );
                assert_eq!(src.contains("base_color_texture: texture_2d"), key.textured);
                assert_eq!(
                    src.contains("normal_map_texture: texture_2d"),
                    key.normal_mapped
                );
                assert_eq!(src.contains("@location(4) tangent"), key.normal_mapped);
                // The attribute and the varying, or neither.
                // (A clipping pipeline's vertex output repeats the varyings.)
                let both = |present: bool| {
                    if present {
                        2 + usize::from(key.hidden_clip)
                    } else {
                        0
                    }
                };
                assert_eq!(src.contains("@builtin(clip_distances)"), key.hidden_clip);
                assert_eq!(src.starts_with("enable clip_distances;"), key.hidden_clip);
                assert_eq!(src.matches("@location(2) uv").count(), both(key.uses_uvs()));
                assert_eq!(
                    src.matches("@location(3) color").count(),
                    both(key.vertex_colors)
                );
                assert_eq!(src.contains("@location(6) tangent"), key.normal_mapped);
                assert_eq!(src.contains("occlusion_map_texture"), key.occlusion_mapped);
                assert_eq!(src.contains("emissive_map_texture"), key.emissive_mapped);
                assert_eq!(src.contains("@group(2)"), key.has_maps());
                assert_eq!(src.contains("@builtin(frag_depth)"), key.fragment_depth);
                assert_eq!(src.contains("lit_diffuse"), key.vertex_lighting);
                assert_eq!(
                    key.vertex_lighting,
                    bits & 512 != 0 && model != ShadingModel::Unlit,
                    "unlit pipelines are the same at either rate"
                );
                count += 1;
            }
        }
    }
    assert_eq!(count, 4 * 3 * 1024);
}

/// The body of the generated `fn name` in `src`.
fn function<'a>(src: &'a str, name: &str) -> &'a str {
    let start = src
        .find(&format!("fn {name}("))
        .unwrap_or_else(|| panic!("expected fn {name} in the WGSL"));
    let len = src[start..].find("\n}\n").expect("the function's end");
    &src[start..start + len]
}

/// A pipeline specialised for a light set validates at either lighting rate, reads no
/// light list, and adds exactly its lights in order with their kinds as constants; the
/// general one walks the slot's list with the light's own kind.
#[test]
fn light_set_variants_validate_and_unroll_their_lights() {
    use LightKind::{Directional, Point, Spot};
    let sets: [&[LightKind]; 5] = [
        &[],
        &[Directional],
        &[Directional, Point, Spot],
        &[Spot, Point],
        &[
            Directional,
            Directional,
            Point,
            Point,
            Point,
            Spot,
            Spot,
            Spot,
        ],
    ];
    for model in [
        ShadingModel::Lambert,
        ShadingModel::Phong,
        ShadingModel::BlinnPhong,
    ] {
        for rate in [LightingRate::PerPixel, LightingRate::PerVertex] {
            let features = DrawFeatures {
                model,
                double_sided: true,
                ..DrawFeatures::default()
            };
            let general =
                PipelineKey::new(&features, false, 1, wgpu::TextureFormat::Rgba8UnormSrgb)
                    .with_lighting(rate);
            for kinds in sets
                .iter()
                .map(|k| Some(LightSet::new(k).expect("at most 8")))
                .chain([None])
            {
                let key = general.with_light_set(kinds);
                assert_eq!(key.light_set, kinds, "a lit model keeps its light set");
                let src = validated_source(&key);
                // Sharing one material, a specialised pipeline reads no slot at all.
                let shared = validated_source(&key.with_shared_material(true));
                assert_eq!(
                    shared.contains("@interpolate(flat) instance"),
                    kinds.is_none() && rate == LightingRate::PerPixel,
                    "{key:?}, shared"
                );
                let mut names = vec!["instance_lights"];
                if rate == LightingRate::PerVertex {
                    names.push("instance_vertex_lights");
                }
                for name in names {
                    let body = function(&src, name);
                    match kinds {
                        None => {
                            assert!(body.contains("light_lists[base + 1u + k]"), "{body}");
                            assert!(body.contains("light, light.kind.x)"), "{body}");
                        }
                        Some(set) => {
                            assert!(
                                !body.contains("light_lists"),
                                "{key:?} reads a list: {body}"
                            );
                            let added: Vec<_> = body
                                .lines()
                                .filter(|l| l.contains("frame_lights.first["))
                                .collect();
                            assert_eq!(added.len(), set.len(), "{body}");
                            for (k, (line, kind)) in added.iter().zip(set.kinds()).enumerate() {
                                let constant = ["LIGHT_DIRECTIONAL", "LIGHT_POINT", "LIGHT_SPOT"]
                                    [kind.index() as usize];
                                assert!(
                                    line.contains(&format!("frame_lights.first[{k}], {constant})")),
                                    "light {k} should be added as a {kind:?}: {line}"
                                );
                            }
                        }
                    }
                }
            }
        }
    }
    let unlit = PipelineKey::new(
        &DrawFeatures {
            model: ShadingModel::Unlit,
            ..DrawFeatures::default()
        },
        false,
        1,
        wgpu::TextureFormat::Rgba8UnormSrgb,
    )
    .with_light_set(LightSet::new(&[Directional]));
    assert_eq!(unlit.light_set, None, "an unlit pipeline reads no lights");
}
