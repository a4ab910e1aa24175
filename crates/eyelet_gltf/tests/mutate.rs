//! A bounded mutation pass over valid files, as CI runs it: byte flips, truncation and JSON
//! field changes of the hand-made sample (always) and of real models (with
//! `EYELET_ASSETS`); every mutant gives a scene or an error, never a panic, and a scene
//! that loads also spawns.

mod common;

use bevy_ecs::world::World;
use proptest::prelude::*;
use serde_json::Value;

/// Loads `bytes` as `name` and, when that works, spawns it into a fresh World.
fn load_and_spawn(bytes: &[u8], name: &str) {
    if let Ok(scene) = eyelet_gltf::load_slice(bytes, name.as_ref()) {
        let mut world = World::new();
        eyelet_scene::init_scene(&mut world);
        let _ = scene.spawn(&mut world);
    }
}

/// Every path to a scalar or container inside `v`, as JSON pointers.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => m
            .iter()
            .for_each(|(k, c)| pointers(c, format!("{at}/{k}"), out)),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, c)| pointers(c, format!("{at}/{i}"), out)),
        _ => {}
    }
}

/// Values a careless or hostile writer puts in a field.
fn odd_value(k: usize) -> Value {
    match k % 10 {
        0 => Value::Null,
        1 => serde_json::json!(-1),
        2 => serde_json::json!(0),
        3 => serde_json::json!(4_294_967_295u64),
        4 => serde_json::json!(1e300),
        5 => serde_json::json!("x"),
        6 => serde_json::json!([]),
        7 => serde_json::json!({}),
        8 => serde_json::json!(1_000_000_000u64),
        _ => serde_json::json!(3),
    }
}

fn sample() -> Vec<u8> {
    common::sample::document().to_string().into_bytes()
}

proptest! {
    // A fixed seed, so CI never refuses a landing for a case no change of its own made fail;
    // PROPTEST_RNG_SEED (and PROPTEST_CASES) search further.
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x61_7F01), ..ProptestConfig::default() })]

    #[test]
    fn flipped_bytes_never_panic(flips in proptest::collection::vec((any::<prop::sample::Index>(), 1u8..=255), 1..8)) {
        let mut bytes = sample();
        for (at, xor) in flips {
            let i = at.index(bytes.len());
            bytes[i] ^= xor;
        }
        load_and_spawn(&bytes, "flipped.gltf");
    }

    #[test]
    fn truncated_files_never_panic(keep in any::<prop::sample::Index>()) {
        let bytes = sample();
        let n = keep.index(bytes.len());
        load_and_spawn(&bytes[..n], "truncated.gltf");
    }

    #[test]
    fn changed_fields_never_panic(changes in proptest::collection::vec((any::<prop::sample::Index>(), 0usize..10), 1..4)) {
        let mut doc = common::sample::document();
        for (at, value) in changes {
            let mut all = Vec::new();
            pointers(&doc, String::new(), &mut all);
            let target = &all[at.index(all.len())];
            if target.is_empty() {
                continue;
            }
            if let Some(slot) = doc.pointer_mut(target) {
                *slot = odd_value(value);
            }
        }
        load_and_spawn(doc.to_string().as_bytes(), "changed.gltf");
    }
}

proptest! {
    // A fixed seed, so CI never refuses a landing for a case no change of its own made fail;
    // PROPTEST_RNG_SEED (and PROPTEST_CASES) search further.
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x61_7F02), ..ProptestConfig::default() })]

    /// The real `.glb` files, byte-flipped (their JSON chunk and binary data alike).
    #[test]
    fn flipped_models_never_panic(file in 0usize..4, flips in proptest::collection::vec((any::<prop::sample::Index>(), 1u8..=255), 1..6)) {
        let Some(root) = common::assets() else { return Ok(()) };
        let rel = ["Box/glTF-Binary/Box.glb", "BoxTextured/glTF-Binary/BoxTextured.glb", "Duck/glTF-Binary/Duck.glb", "CesiumMilkTruck/glTF/CesiumMilkTruck.gltf"][file];
        let path = root.join(rel);
        let mut bytes = std::fs::read(&path).unwrap();
        for (at, xor) in flips {
            let i = at.index(bytes.len());
            bytes[i] ^= xor;
        }
        load_and_spawn(&bytes, path.to_str().unwrap());
    }
}
