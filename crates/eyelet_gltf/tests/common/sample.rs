//! A hand-made glTF document using most of what the loader reads (see `features.rs`), for
//! the feature and mutation tests.

use base64::Engine as _;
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

pub fn document() -> serde_json::Value {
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
