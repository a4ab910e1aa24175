//! The loader's features on one hand-made file: triangle strips and fans, u8 indices,
//! normalized colours, TEXCOORD_1 chosen by a texture, `KHR_texture_transform`,
//! `KHR_materials_unlit`, `KHR_materials_emissive_strength`, alpha modes, double-sided,
//! metallic-roughness mapping, a mirroring matrix, names, and scene selection.

mod common;

use bevy_ecs::name::Name;
use bevy_ecs::schedule::Schedule;
use bevy_ecs::world::World;
use common::sample::document;
use eyelet_gltf::{GltfScene, blinn_phong_from_pbr};
use eyelet_scene::*;
use glam::{Vec2, Vec3, Vec4};

fn load() -> GltfScene {
    eyelet_gltf::load_slice(document().to_string().as_bytes(), "features.gltf".as_ref())
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn strips_and_fans_become_counter_clockwise_triangle_lists() {
    let s = load();
    let strip = &s.meshes[0].primitives[0].mesh;
    let fan = &s.meshes[1].primitives[0].mesh;
    assert_eq!(strip.triangle_count(), 2);
    assert_eq!(fan.triangle_count(), 2);
    // Flat normals (no NORMAL): every triangle faces +Z, so both wind counter-clockwise.
    assert!(
        strip
            .normals()
            .iter()
            .chain(fan.normals())
            .all(|n| *n == Vec3::Z),
        "{:?} {:?}",
        strip.normals(),
        fan.normals()
    );
}

#[test]
fn normalized_colours_and_the_chosen_uv_set_with_its_transform() {
    let s = load();
    let strip = &s.meshes[0].primitives[0].mesh;
    let colors = strip.colors().unwrap();
    assert!(colors.contains(&Vec4::new(1.0, 0.0, 0.0, 1.0)));
    assert!(colors.iter().any(|c| (c.w - 128.0 / 255.0).abs() < 1e-6));
    // The texture transform's texCoord (0) overrides the texture's (1); then scale 2, offset (0.5, 0).
    let uvs = strip.uvs().unwrap();
    assert!(uvs.contains(&Vec2::new(2.5, 2.0)), "{uvs:?}");
    // The fan's material has no texture: TEXCOORD_0 as it is.
    assert!(
        s.meshes[1].primitives[0]
            .mesh
            .uvs()
            .unwrap()
            .contains(&Vec2::new(1.0, 1.0))
    );
}

#[test]
fn materials_map_unlit_emissive_strength_alpha_modes_and_pbr() {
    let s = load();
    let unlit = &s.materials[0].material;
    assert_eq!(unlit.model, ShadingModel::Unlit);
    assert_eq!(unlit.alpha_mode, AlphaMode::Mask(0.3));
    assert!(!unlit.double_sided);
    assert_eq!(s.materials[0].base_color_texture, Some(0));
    let glow = &s.materials[1].material;
    assert_eq!(glow.model, ShadingModel::BlinnPhong);
    assert_eq!(glow.emissive, Vec3::new(4.0, 2.0, 0.0));
    assert_eq!(glow.alpha_mode, AlphaMode::Blend);
    assert!(glow.double_sided);
    let (kd, ks, ns) = blinn_phong_from_pbr(Vec4::new(0.2, 0.4, 0.6, 0.5), 1.0, 0.5);
    assert_eq!((glow.base_color, glow.ks, glow.ns), (kd, ks, ns));
    assert_eq!(
        glow.base_color,
        Vec4::new(0.0, 0.0, 0.0, 0.5),
        "a metal has no diffuse"
    );
    let sampler = s.textures[0].sampler;
    assert_eq!(
        (sampler.wrap_u, sampler.wrap_v),
        (WrapMode::ClampToEdge, WrapMode::MirroredRepeat)
    );
    assert_eq!(
        (sampler.mag_filter, sampler.min_filter),
        (FilterMode::Nearest, FilterMode::Nearest)
    );
}

#[test]
fn the_default_scene_spawns_named_nodes_and_the_mirroring_matrix_flips_winding() {
    let s = load();
    assert_eq!(s.default_scene, 1);
    assert_eq!(s.scenes[1].name.as_deref(), Some("second"));
    let mut world = World::new();
    init_scene(&mut world);
    let spawned = s.spawn(&mut world).unwrap();
    assert!(
        spawned.nodes[0].is_none(),
        "node 0 is only in the first scene"
    );
    let mirror = spawned.nodes[2].unwrap();
    assert_eq!(
        world.get::<Name>(mirror).map(|n| n.as_str()),
        Some("mirror")
    );
    world
        .entity_mut(spawned.root)
        .insert(Transform::from_xyz(-2.5, 0.0, -8.0));
    let mut schedule = Schedule::default();
    add_scene_systems(&mut schedule);
    schedule.run(&mut world);
    assert!(world.get::<GlobalTransform>(mirror).unwrap().is_mirrored());
    let fan = spawned.nodes[1].unwrap();
    assert!(!world.get::<GlobalTransform>(fan).unwrap().is_mirrored());
    assert_eq!(
        world.get::<GlobalTransform>(fan).unwrap().translation(),
        glam::DVec3::new(-2.5, 2.0, -8.0)
    );
    // The mirrored instance is gathered as mirrored, so both renderers flip its winding.
    let frame = world.resource::<GatheredFrame>();
    let prim = spawned.primitives[1];
    let item = frame
        .items
        .iter()
        .find(|i| i.entity == prim)
        .expect("the mirrored square is in view");
    assert!(item.features.mirrored);
    // The other scene spawns too.
    let first = s.spawn_scene(&mut world, 0).unwrap();
    assert!(first.nodes[0].is_some() && first.nodes[1].is_none());
}

/// The sample with maps added: the "glow" material (no base colour texture, on the fan,
/// which has no NORMAL and no TANGENT) gets a normal, an occlusion and an emissive texture,
/// all glTF texture 0; the "unlit" material (base colour texture 0 through a transform) gets
/// an occlusion map reading TEXCOORD_1 without that transform, which cannot be drawn.
fn load_with_maps() -> (GltfScene, Vec<String>) {
    let mut doc = document();
    doc["materials"][1]["normalTexture"] = serde_json::json!({"index": 0, "scale": 0.5});
    doc["materials"][1]["occlusionTexture"] = serde_json::json!({"index": 0, "strength": 0.25});
    doc["materials"][1]["emissiveTexture"] = serde_json::json!({"index": 0});
    doc["materials"][0]["occlusionTexture"] = serde_json::json!({"index": 0, "texCoord": 1});
    common::warnings_during(|| {
        eyelet_gltf::load_slice(doc.to_string().as_bytes(), "maps.gltf".as_ref())
            .unwrap_or_else(|e| panic!("{e}"))
    })
}

#[test]
fn normal_occlusion_and_emissive_maps_load_with_their_encodings_and_numbers() {
    let (s, warnings) = load_with_maps();
    let glow = &s.materials[1];
    let (n, o, e) = (
        glow.normal_texture.expect("normal map"),
        glow.occlusion_texture.expect("occlusion map"),
        glow.emissive_texture.expect("emissive texture"),
    );
    assert_eq!(s.textures[n].encoding(), TextureEncoding::Linear);
    assert_eq!(s.textures[o].encoding(), TextureEncoding::Linear);
    assert_eq!(s.textures[e].encoding(), TextureEncoding::Srgb);
    assert_eq!(n, o, "one linear decode of texture 0 serves both data maps");
    assert_eq!(
        Some(e),
        s.materials[0].base_color_texture,
        "one sRGB decode of texture 0 serves base colour and emissive"
    );
    assert_eq!(s.textures.len(), 2, "texture 0 decoded once per encoding");
    assert_eq!(glow.material.normal_scale, 0.5);
    assert_eq!(glow.material.occlusion_strength, 0.25);
    // The unlit material's occlusion map reads other UVs than its base colour texture.
    assert_eq!(s.materials[0].occlusion_texture, None);
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("occlusion textures reading other UVs")),
        "expected a warning about the skipped occlusion map, got {warnings:?}"
    );
    assert!(
        !warnings.iter().any(|w| w.contains("normal textures")),
        "the drawn normal map is not warned about: {warnings:?}"
    );
}

#[test]
fn tangents_are_computed_for_a_normal_mapped_primitive_without_them() {
    let (s, _) = load_with_maps();
    let fan = &s.meshes[1].primitives[0].mesh;
    let tangents = fan.tangents().expect("the normal-mapped fan gets tangents");
    // u runs along +X and v along +Y on the square while the map's +Y is "up the image"
    // (v decreasing): N × T = +Y points against it, so the frame is left-handed.
    for (i, t) in tangents.iter().enumerate() {
        assert!(
            (*t - Vec4::new(1.0, 0.0, 0.0, -1.0)).abs().max_element() < 1e-6,
            "vertex {i}: expected (1, 0, 0, -1), got {t}"
        );
    }
    assert!(
        s.meshes[0].primitives[0].mesh.tangents().is_none(),
        "a primitive whose material has no normal map gets no tangents"
    );
}
