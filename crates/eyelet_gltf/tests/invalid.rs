//! Bad input: every file of `invalid/` is refused with an error naming the problem its
//! glTF-Validator report names, without a panic and leaving a World that holds a model
//! untouched; every file of `edge/` loads with a warning; hand-made bad files (required
//! Draco, absurd sizes, NaN, lines) are refused by name; truncated and byte-flipped copies
//! of a real file never panic.

mod common;

use std::path::{Path, PathBuf};

use base64::Engine as _;
use bevy_ecs::world::World;
use common::*;
use eyelet_gltf::{ErrorKind, GltfError};
use eyelet_scene::*;
use serde_json::{Value, json};

/// The report's errors: (code, JSON pointer).
fn report_errors(file: &Path) -> Vec<(String, String)> {
    let report: Value =
        serde_json::from_slice(&std::fs::read(format!("{}.report.json", file.display())).unwrap())
            .unwrap();
    report["issues"]["messages"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["severity"] == 0)
        .map(|m| {
            (
                m["code"].as_str().unwrap().to_string(),
                m["pointer"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect()
}

/// Whether `err` names the problem a report error `(code, pointer)` names: the kind the
/// code implies, the pointer where the report gives one (a prefix for sub-objects), and a
/// key phrase of the code in the message.
fn names(err: &GltfError, code: &str, pointer: &str) -> bool {
    let msg = err.message.to_lowercase();
    let (kind, phrase, check_pointer) = match code {
        "UNRESOLVED_REFERENCE" => (ErrorKind::Reference, "index out of bounds", true),
        "IO_ERROR" => (ErrorKind::Io, "cannot read", true),
        "INVALID_JSON" => (ErrorKind::Json, "invalid json", false),
        "UNKNOWN_ASSET_MAJOR_VERSION" => (ErrorKind::Version, "major version", true),
        "GLB_INVALID_MAGIC" => (ErrorKind::Glb, "magic", false),
        "GLB_LENGTH_MISMATCH" => (ErrorKind::Glb, "length mismatch", false),
        "GLB_CHUNK_TOO_BIG" => (ErrorKind::Glb, "chunk", false),
        "GLB_UNEXPECTED_END_OF_CHUNK_DATA" => (ErrorKind::Glb, "end of chunk data", false),
        "ACCESSOR_SMALL_BYTESTRIDE" => (ErrorKind::Accessor, "stride", true),
        "BUFFER_BYTE_LENGTH_MISMATCH" => (ErrorKind::Buffer, "length mismatch", true),
        "BUFFER_VIEW_TOO_LONG" => (ErrorKind::BufferView, "too long", true),
        "MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT" => {
            (ErrorKind::Mesh, "unequal accessor counts", true)
        }
        "ACCESSOR_INDEX_OOB" => (ErrorKind::Mesh, "index out of range", true),
        "NODE_LOOP" => (ErrorKind::Node, "node loop", true),
        "KHR_LIGHTS_PUNCTUAL_LIGHT_SPOT_ANGLES" => (ErrorKind::Light, "spot angles", true),
        other => panic!("no rule for validator code {other}: add one"),
    };
    err.kind == kind && msg.contains(phrase) && (!check_pointer || err.pointer.starts_with(pointer))
}

/// What a World holds, to see that a failed load or spawn changed nothing.
fn census(world: &mut World) -> (usize, usize, usize, usize, u64, u64, u64) {
    let entities = world.query::<()>().iter(world).count();
    let a = SceneAssets::from_world(world).unwrap();
    (
        entities,
        a.meshes.len(),
        a.materials.len(),
        a.textures.len(),
        a.meshes.stamp(),
        a.materials.stamp(),
        a.textures.stamp(),
    )
}

fn world_with_a_model(root: &Path) -> World {
    let mut world = World::new();
    init_scene(&mut world);
    eyelet_gltf::load(root.join("BoxTextured/glTF-Binary/BoxTextured.glb"))
        .unwrap()
        .spawn(&mut world)
        .unwrap();
    world
}

#[test]
fn every_invalid_file_is_refused_naming_its_problem_and_the_world_stays_as_it_was() {
    let Some(root) = assets() else { return };
    let mut world = world_with_a_model(&root);
    let before = census(&mut world);
    let files = files_under(&root.join("invalid"));
    assert!(files.len() >= 18, "{files:?}");
    let mut failures = Vec::new();
    for file in files {
        let rel = file.strip_prefix(&root).unwrap().display().to_string();
        let result = std::panic::catch_unwind(|| eyelet_gltf::load(&file));
        let err = match result {
            Err(_) => {
                failures.push(format!("{rel}: panicked"));
                continue;
            }
            Ok(Ok(_)) => {
                failures.push(format!("{rel}: loaded"));
                continue;
            }
            Ok(Err(e)) => e,
        };
        eprintln!("{err}");
        let expected = report_errors(&file);
        assert!(!expected.is_empty(), "{rel}: the report lists no error");
        if !expected.iter().any(|(code, ptr)| names(&err, code, ptr)) {
            failures.push(format!(
                "{rel}: {err} ({:?} {:?}) names none of {expected:?}",
                err.kind, err.pointer
            ));
        }
        if !err.to_string().contains(&file.display().to_string()) {
            failures.push(format!("{rel}: the message does not name the file: {err}"));
        }
    }
    assert_eq!(
        census(&mut world),
        before,
        "a failed load changed the World"
    );
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn every_edge_file_loads_skipping_what_is_unusable_with_a_warning() {
    let Some(root) = assets() else { return };
    let files = files_under(&root.join("edge"));
    assert!(!files.is_empty());
    for file in files {
        let (result, warnings) = warnings_during(|| eyelet_gltf::load(&file));
        let scene = result.unwrap_or_else(|e| panic!("{e}"));
        assert!(!warnings.is_empty(), "{}: no warning", file.display());
        eprintln!("{}: {warnings:?}", file.display());
        let mut world = World::new();
        init_scene(&mut world);
        scene.spawn(&mut world).unwrap();
    }
    let scene = eyelet_gltf::load(root.join("edge/primitive_no_position.gltf")).unwrap();
    assert!(
        scene.meshes[0].primitives.is_empty(),
        "the primitive without POSITION is skipped"
    );
}

#[test]
fn a_failed_spawn_leaves_the_world_as_it_was() {
    let Some(root) = assets() else { return };
    let mut world = world_with_a_model(&root);
    let before = census(&mut world);
    let scene = eyelet_gltf::load(root.join("Duck/glTF-Binary/Duck.glb")).unwrap();
    let err = scene.spawn_scene(&mut world, 7).unwrap_err();
    assert_eq!(err.kind, ErrorKind::Scene, "{err}");
    assert_eq!(census(&mut world), before);
    let mut bare = World::new();
    let n = bare.query::<()>().iter(&bare).count();
    assert_eq!(scene.spawn(&mut bare).unwrap_err().kind, ErrorKind::World);
    assert_eq!(bare.query::<()>().iter(&bare).count(), n);
}

// Hand-made files -------------------------------------------------------------------------

fn tmp(name: &str, contents: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eyelet_gltf_invalid_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

fn data_uri(bytes: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

/// One triangle, positions `p`, as a `.gltf` document.
fn triangle(p: [[f32; 3]; 3]) -> Value {
    let bytes: Vec<u8> = p.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36, "uri": data_uri(&bytes)}]
    })
}

const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

fn load_json(name: &str, doc: &Value) -> Result<eyelet_gltf::GltfScene, GltfError> {
    eyelet_gltf::load(tmp(name, doc.to_string().as_bytes()))
}

#[test]
fn the_hand_made_triangle_loads_with_flat_normals() {
    let s = load_json("triangle.gltf", &triangle(TRI)).unwrap();
    let mesh = &s.meshes[0].primitives[0].mesh;
    assert_eq!(mesh.normals(), &[glam::Vec3::Z; 3]);
}

#[test]
fn a_required_draco_extension_is_refused_by_name_and_an_optional_unknown_one_warns_once() {
    let mut doc = triangle(TRI);
    doc["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    doc["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let err = load_json("draco.gltf", &doc).unwrap_err();
    assert_eq!(err.kind, ErrorKind::Extension);
    assert!(
        err.message.contains("KHR_draco_mesh_compression") && err.message.contains("Draco"),
        "{err}"
    );
    let mut doc = triangle(TRI);
    doc["extensionsUsed"] = json!(["EXT_made_up", "KHR_materials_unlit"]);
    let (result, warnings) = warnings_during(|| load_json("optional.gltf", &doc));
    result.unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("EXT_made_up") && !warnings[0].contains("unlit"),
        "{warnings:?}"
    );
}

/// A PNG claiming `w × h` RGBA8 in its IHDR chunk, with no pixel data.
fn png_header(w: u32, h: u32) -> Vec<u8> {
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(w.to_be_bytes());
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    let crc = crc32(&ihdr);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(13u32.to_be_bytes());
    png.extend(ihdr);
    png.extend(crc.to_be_bytes());
    for chunk in [&b"IDAT"[..], &b"IEND"[..]] {
        png.extend(0u32.to_be_bytes());
        png.extend(chunk);
        png.extend(crc32(chunk).to_be_bytes());
    }
    png
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn a_huge_image_header_in_a_small_file_is_refused_before_decoding() {
    let mut doc = triangle(TRI);
    // 30000 × 30000 RGBA8 would be 3.6 GB.
    doc["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(png_header(30000, 30000)))}]);
    doc["textures"] = json!([{"source": 0}]);
    doc["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
    doc["meshes"][0]["primitives"][0]["material"] = json!(0);
    let text = doc.to_string();
    assert!(text.len() < 1024, "a small file: {} bytes", text.len());
    let err = load_json("huge_image.gltf", &doc).unwrap_err();
    assert_eq!(err.kind, ErrorKind::Limit, "{err}");
    assert_eq!(err.pointer, "/images/0");
}

#[test]
fn absurd_counts_and_lengths_are_refused_before_allocating() {
    let mut doc = triangle(TRI);
    doc["accessors"][0] = json!({"componentType": 5126, "count": 2_000_000_000u64, "type": "VEC3"});
    let err = load_json("absurd_count.gltf", &doc).unwrap_err();
    assert_eq!(
        (err.kind, err.pointer.as_str()),
        (ErrorKind::Limit, "/accessors/0"),
        "{err}"
    );
    // Many primitives sharing one large accessor without a buffer view: no bytes in the
    // file, gigabytes read.
    let mut doc = triangle(TRI);
    doc["accessors"][0] = json!({"componentType": 5126, "count": 10_000_000u64, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 0]});
    doc["meshes"][0]["primitives"] = json!(vec![json!({"attributes": {"POSITION": 0}}); 20]);
    let err = load_json("shared_accessor.gltf", &doc).unwrap_err();
    assert_eq!(
        (err.kind, err.pointer.as_str()),
        (ErrorKind::Limit, "/meshes"),
        "{err}"
    );
    let mut doc = triangle(TRI);
    doc["buffers"][0]["byteLength"] = json!(1u64 << 40);
    let err = load_json("absurd_buffer.gltf", &doc).unwrap_err();
    assert_eq!(
        (err.kind, err.pointer.as_str()),
        (ErrorKind::Limit, "/buffers/0"),
        "{err}"
    );
}

#[test]
fn nan_positions_out_of_range_offsets_and_lines_are_refused_by_name() {
    let err = load_json(
        "nan.gltf",
        &triangle([[0.0, f32::NAN, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
    )
    .unwrap_err();
    assert_eq!(
        (err.kind, err.pointer.as_str()),
        (ErrorKind::Accessor, "/accessors/0"),
        "{err}"
    );
    assert!(err.message.contains("non-finite"), "{err}");
    let mut doc = triangle(TRI);
    doc["accessors"][0]["byteOffset"] = json!(4);
    let err = load_json("offset.gltf", &doc).unwrap_err();
    assert_eq!(
        (err.kind, err.pointer.as_str()),
        (ErrorKind::Accessor, "/accessors/0"),
        "{err}"
    );
    let mut doc = triangle(TRI);
    doc["meshes"][0]["primitives"][0]["mode"] = json!(1);
    let err = load_json("lines.gltf", &doc).unwrap_err();
    assert_eq!(err.kind, ErrorKind::Mesh);
    assert!(err.message.contains("LINES"), "{err}");
    let mut doc = triangle(TRI);
    doc["accessors"][0]["type"] = json!("VEC2");
    doc["accessors"][0]["count"] = json!(4);
    let err = load_json("vec2_position.gltf", &doc).unwrap_err();
    assert_eq!(
        err.pointer, "/meshes/0/primitives/0/attributes/POSITION",
        "{err}"
    );
    let mut doc = triangle(TRI);
    doc["nodes"] = json!([{"mesh": 0, "children": [1]}, {"children": [1]}]);
    let err = load_json("self_child.gltf", &doc).unwrap_err();
    assert_eq!(err.kind, ErrorKind::Node, "{err}");
}

/// Every truncation and a spread of byte flips of a real `.glb` give an error or a scene,
/// never a panic (a bounded mutation pass; `cargo fuzz` would go further).
#[test]
fn truncated_and_byte_flipped_files_never_panic() {
    let Some(root) = assets() else { return };
    for rel in [
        "Box/glTF-Binary/Box.glb",
        "BoxTextured/glTF-Embedded/BoxTextured.gltf",
    ] {
        let path = root.join(rel);
        let bytes = std::fs::read(&path).unwrap();
        let step = (bytes.len() / 2000).max(1);
        for len in (0..bytes.len()).step_by(step) {
            let r = std::panic::catch_unwind(|| eyelet_gltf::load_slice(&bytes[..len], &path));
            assert!(
                matches!(r, Ok(Err(_))),
                "{rel} truncated to {len} bytes: {:?}",
                r.map(|r| r.map(|_| ()))
            );
        }
        for at in (0..bytes.len()).step_by(step) {
            for flip in [0x01u8, 0x80, 0xFF] {
                let mut m = bytes.clone();
                m[at] ^= flip;
                let r = std::panic::catch_unwind(|| eyelet_gltf::load_slice(&m, &path).map(|_| ()));
                assert!(r.is_ok(), "{rel} with byte {at} xor {flip:#x} panicked");
            }
        }
    }
}
