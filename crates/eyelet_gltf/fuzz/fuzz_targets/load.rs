//! Any bytes, as a `.glb` and as a `.gltf`: the loader returns a scene or an error, never
//! panics, and never allocates past its limits.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for name in ["fuzz.glb", "fuzz.gltf"] {
        let _ = eyelet_gltf::load_slice(data, std::path::Path::new(name));
    }
});
