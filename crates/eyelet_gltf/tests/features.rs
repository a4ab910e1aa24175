//! The loader's features on one hand-made file: triangle strips and fans, u8 indices,
//! normalized colours, TEXCOORD_1 chosen by a texture, `KHR_texture_transform`,
//! `KHR_materials_unlit`, `KHR_materials_emissive_strength`, alpha modes, double-sided,
//! metallic-roughness mapping, a mirroring matrix, names, and scene selection.

use base64::Engine as _;
use bevy_ecs::name::Name;
use bevy_ecs::schedule::Schedule;
use bevy_ecs::world::World;
use eyelet_gltf::{GltfScene, blinn_phong_from_pbr};
use eyelet_scene::*;
use glam::{Vec2, Vec3, Vec4};
use serde_json::json;

/// Four vertices of a unit square in the XY plane, as bytes, then u8 strip indices, colours
/// (normalized u8 RGBA), two UV sets and u8 fan indices.
fn buffer() -> Vec<u8> {
    let mut b = Vec::new();
    for p in [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ] {
        b.extend(p.iter().flat_map(|f| f.to_le_bytes())); // 0..48
    }
    b.extend([0u8, 1, 2, 3]); // 48..52: strip order
    for c in [
        [255u8, 0, 0, 255],
        [0, 255, 0, 255],
        [0, 0, 255, 255],
        [255, 255, 255, 128],
    ] {
        b.extend(c); // 52..68
    }
    for uv in [[0.0f32, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]] {
        b.extend(uv.iter().flat_map(|f| f.to_le_bytes())); // 68..100: TEXCOORD_0
    }
    for uv in [[0.5f32, 0.5], [0.5, 0.5], [0.5, 0.5], [0.5, 0.5]] {
        b.extend(uv.iter().flat_map(|f| f.to_le_bytes())); // 100..132: TEXCOORD_1
    }
    b.extend([0u8, 1, 3, 2]); // 132..136: fan order
    b
}

/// A 1×1 white PNG.
fn png() -> Vec<u8> {
    let mut out = Vec::new();
    let img = image::RgbaImage::from_raw(1, 1, vec![255, 255, 255, 255]).unwrap();
    img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .unwrap();
    out
}

fn b64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn document() -> serde_json::Value {
    let data = buffer();
    let attrs = json!({"POSITION": 0, "COLOR_0": 2, "TEXCOORD_0": 3, "TEXCOORD_1": 4});
    json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_unlit", "KHR_materials_emissive_strength", "KHR_texture_transform"],
        "scene": 1,
        "scenes": [{"name": "first", "nodes": [0]}, {"name": "second", "nodes": [1, 2]}],
        "nodes": [
            {"name": "strip", "mesh": 0},
            {"name": "fan", "mesh": 1, "translation": [0.0, 2.0, 0.0]},
            {"name": "mirror", "mesh": 0, "matrix": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 5,0,0,1]}
        ],
        "meshes": [
            {"name": "strips", "primitives": [{"attributes": attrs, "indices": 1, "mode": 5, "material": 0}]},
            {"name": "fans", "primitives": [{"attributes": attrs, "indices": 5, "mode": 6, "material": 1}]}
        ],
        "materials": [
            {"name": "unlit", "extensions": {"KHR_materials_unlit": {}}, "alphaMode": "MASK", "alphaCutoff": 0.3,
             "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.5, 0.25, 1.0],
                "baseColorTexture": {"index": 0, "texCoord": 1,
                    "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.0], "scale": [2.0, 2.0], "texCoord": 0}}}}},
            {"name": "glow", "doubleSided": true, "alphaMode": "BLEND", "emissiveFactor": [1.0, 0.5, 0.0],
             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}},
             "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 0.5], "metallicFactor": 1.0, "roughnessFactor": 0.5}}
        ],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"wrapS": 33071, "wrapT": 33648, "magFilter": 9728, "minFilter": 9984}],
        "images": [{"uri": format!("data:image/png;base64,{}", b64(&png()))}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
            {"bufferView": 1, "componentType": 5121, "count": 4, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5121, "normalized": true, "count": 4, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 4, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 5, "componentType": 5121, "count": 4, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 4},
            {"buffer": 0, "byteOffset": 52, "byteLength": 16},
            {"buffer": 0, "byteOffset": 68, "byteLength": 32},
            {"buffer": 0, "byteOffset": 100, "byteLength": 32},
            {"buffer": 0, "byteOffset": 132, "byteLength": 4}
        ],
        "buffers": [{"byteLength": data.len(), "uri": format!("data:application/octet-stream;base64,{}", b64(&data))}]
    })
}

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
