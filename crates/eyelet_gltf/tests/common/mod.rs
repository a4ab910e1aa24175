//! What the glTF tests share: the assets' path, the files in it, the counts and bounds a
//! file's JSON promises (computed here independently of the loader), and warning capture.
#![allow(dead_code)]

pub mod sample;
#[path = "../../../eyelet_scene/tests/common/warnings.rs"]
mod warnings;

use std::path::{Path, PathBuf};

use glam::{DMat4, DQuat, DVec3};
use serde_json::Value;
// Not every test binary captures warnings.
#[allow(unused_imports)]
pub use warnings::warnings_during;

/// `$EYELET_ASSETS/gltf`, or `None` (with the message CI never prints) when it is unset.
pub fn assets() -> Option<PathBuf> {
    match std::env::var_os("EYELET_ASSETS") {
        Some(dir) => {
            let gltf = PathBuf::from(dir).join("gltf");
            assert!(
                gltf.is_dir(),
                "EYELET_ASSETS is set but {} is not a directory",
                gltf.display()
            );
            Some(gltf)
        }
        None => {
            eprintln!("EYELET_ASSETS not set: glTF asset tests did not run");
            None
        }
    }
}

/// Every `.gltf` and `.glb` under `dir`, sorted.
pub fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("readable assets dir") {
            let p = entry.expect("dir entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "gltf" || e == "glb") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The models: every file outside `invalid/` and `edge/`.
pub fn model_files(root: &Path) -> Vec<PathBuf> {
    files_under(root)
        .into_iter()
        .filter(|p| !p.starts_with(root.join("invalid")) && !p.starts_with(root.join("edge")))
        .collect()
}

/// The JSON of a `.gltf` or `.glb`.
pub fn json_of(path: &Path) -> Value {
    let bytes = std::fs::read(path).expect("readable model");
    let json = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        &bytes[20..20 + len]
    } else {
        &bytes[..]
    };
    serde_json::from_slice(json).expect("model JSON")
}

/// What a file's JSON says its default scene holds.
#[derive(Debug, Default)]
pub struct Expected {
    pub nodes: usize,
    pub meshes: usize,
    pub primitives: usize,
    pub triangles: usize,
    pub lights: usize,
    /// From the POSITION accessors' min/max, placed by the node matrices.
    pub bounds: Option<(DVec3, DVec3)>,
}

fn vec3(v: &Value) -> DVec3 {
    DVec3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

fn node_matrix(n: &Value) -> DMat4 {
    if let Some(m) = n.get("matrix") {
        let a: Vec<f64> = m
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        return DMat4::from_cols_slice(&a);
    }
    let t = n.get("translation").map_or(DVec3::ZERO, vec3);
    let s = n.get("scale").map_or(DVec3::ONE, vec3);
    let r = n.get("rotation").map_or(DQuat::IDENTITY, |r| {
        let f = |i: usize| r[i].as_f64().unwrap();
        DQuat::from_xyzw(f(0), f(1), f(2), f(3)).normalize()
    });
    DMat4::from_scale_rotation_translation(s, r, t)
}

pub fn expected(path: &Path) -> Expected {
    let j = json_of(path);
    let empty = vec![];
    let nodes = j["nodes"].as_array().unwrap_or(&empty);
    let scene = j.get("scene").and_then(Value::as_u64).unwrap_or(0) as usize;
    let roots: Vec<usize> = j["scenes"][scene]["nodes"]
        .as_array()
        .map(|a| a.iter().map(|v| v.as_u64().unwrap() as usize).collect())
        .unwrap_or_default();
    let mut e = Expected::default();
    let mut meshes = std::collections::HashSet::new();
    let mut stack: Vec<(usize, DMat4)> = roots.iter().map(|&r| (r, DMat4::IDENTITY)).collect();
    while let Some((i, parent)) = stack.pop() {
        let n = &nodes[i];
        let m = parent * node_matrix(n);
        e.nodes += 1;
        if n.pointer("/extensions/KHR_lights_punctual/light").is_some() {
            e.lights += 1;
        }
        if let Some(mesh) = n.get("mesh").and_then(Value::as_u64) {
            meshes.insert(mesh);
            for p in j["meshes"][mesh as usize]["primitives"].as_array().unwrap() {
                let Some(pos) = p.pointer("/attributes/POSITION").and_then(Value::as_u64) else {
                    continue;
                };
                let acc = &j["accessors"][pos as usize];
                e.primitives += 1;
                let count = match p.get("indices").and_then(Value::as_u64) {
                    Some(ix) => j["accessors"][ix as usize]["count"].as_u64().unwrap(),
                    None => acc["count"].as_u64().unwrap(),
                } as usize;
                e.triangles += match p.get("mode").and_then(Value::as_u64).unwrap_or(4) {
                    4 => count / 3,
                    5 | 6 => count.saturating_sub(2),
                    other => panic!("mode {other} in a model"),
                };
                let (lo, hi) = (vec3(&acc["min"]), vec3(&acc["max"]));
                for k in 0..8 {
                    let c = DVec3::new(
                        if k & 1 == 0 { lo.x } else { hi.x },
                        if k & 2 == 0 { lo.y } else { hi.y },
                        if k & 4 == 0 { lo.z } else { hi.z },
                    );
                    let w = m.transform_point3(c);
                    e.bounds = Some(match e.bounds {
                        Some((a, b)) => (a.min(w), b.max(w)),
                        None => (w, w),
                    });
                }
            }
        }
        if let Some(children) = n.get("children").and_then(Value::as_array) {
            stack.extend(children.iter().map(|c| (c.as_u64().unwrap() as usize, m)));
        }
    }
    e.meshes = meshes.len();
    e
}
