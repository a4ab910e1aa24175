//! `eyelet view PATH` as a user runs it on the Box sample (headless, on whichever adapter
//! `WGPU_BACKEND` selects), and the framing it does: every primitive of a model is in view.
//! The models come from `$EYELET_ASSETS/gltf` (CI sets it).

use std::path::PathBuf;
use std::process::Command;

use eyelet::prelude::*;
use eyelet::render::GpuContext;

fn gltf_assets() -> Option<PathBuf> {
    match std::env::var_os("EYELET_ASSETS") {
        Some(dir) => Some(PathBuf::from(dir).join("gltf")),
        None => {
            eprintln!("EYELET_ASSETS not set: glTF asset tests did not run");
            None
        }
    }
}

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eyelet_view_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn view_command_prints_what_box_holds_and_writes_eye_images_and_stats() {
    let Some(root) = gltf_assets() else { return };
    let out = out_dir("cli");
    let got = Command::new(env!("CARGO_BIN_EXE_eyelet"))
        .arg("view")
        .arg(root.join("Box/glTF-Binary/Box.glb"))
        .args([
            "--mode", "headless", "--frames", "2", "--size", "48", "--out",
        ])
        .arg(&out)
        .output()
        .expect("the eyelet binary runs");
    let stdout = String::from_utf8_lossy(&got.stdout);
    assert!(
        got.status.success(),
        "status {:?}\nstdout:\n{stdout}\nstderr:\n{}",
        got.status,
        String::from_utf8_lossy(&got.stderr)
    );
    for want in [
        "2 nodes",
        "1 mesh,",
        "1 primitive,",
        "12 triangles",
        "1 material,",
        "0 textures",
        "0 lights",
        "extensions: none",
        "default rig",
    ] {
        assert!(stdout.contains(want), "{want:?} missing from:\n{stdout}");
    }
    assert!(
        stdout
            .lines()
            .last()
            .unwrap_or_default()
            .starts_with("2 frames to "),
        "{stdout}"
    );
    for f in ["frame_0001_left.png", "frame_0001_right.png", "stats.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn view_command_refuses_a_broken_file_naming_it() {
    let Some(root) = gltf_assets() else { return };
    let file = root.join("invalid/glTF-Validator/node/node_loop.gltf");
    let got = Command::new(env!("CARGO_BIN_EXE_eyelet"))
        .arg("view")
        .arg(&file)
        .args(["--mode", "headless", "--frames", "1", "--out"])
        .arg(out_dir("broken"))
        .output()
        .expect("the eyelet binary runs");
    let stderr = String::from_utf8_lossy(&got.stderr);
    assert!(!got.status.success());
    assert!(
        stderr.contains("node_loop.gltf") && stderr.contains("node loop"),
        "{stderr}"
    );
}

#[test]
fn view_frames_every_model_so_nothing_is_culled() {
    let Some(root) = gltf_assets() else { return };
    let gpu =
        GpuContext::headless().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    for rel in [
        "Box/glTF/Box.gltf",
        "CesiumMilkTruck/glTF/CesiumMilkTruck.gltf",
        "DracoSphereLights/sphere_lights.gltf",
        "Duck/glTF-Binary/Duck.glb",
    ] {
        let mut app = App::new();
        let loaded = eyelet::view::load_into(&mut app, &root.join(rel), None).unwrap();
        let stats = app
            .run_headless_on(&gpu, 1, (32, 32), &out_dir("frame"))
            .unwrap();
        assert_eq!(stats[0].culled, 0, "{rel}: {:?}", stats[0]);
        assert_eq!(
            stats[0].instances as usize, loaded.summary.primitives,
            "{rel}"
        );
        assert_eq!(loaded.default_lights, loaded.summary.lights == 0, "{rel}");
    }
}

#[test]
fn app_spawns_a_gltf_scene_in_one_call_and_a_broken_file_changes_nothing() {
    let Some(root) = gltf_assets() else { return };
    let mut app = App::new();
    let truck = app
        .spawn_gltf(root.join("CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb"))
        .unwrap();
    assert_eq!(truck.primitives.len(), 5, "the truck's five primitives");
    let entities = app.world().entities().len();
    for broken in ["mesh/accessor_unequal_count.gltf", "node/node_loop.gltf"] {
        let path = root.join("invalid/glTF-Validator").join(broken);
        let err = app.spawn_gltf(&path).unwrap_err();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            err.to_string().contains(&name),
            "the error names the file: {err}"
        );
        assert_eq!(
            app.world().entities().len(),
            entities,
            "{broken}: nothing spawned"
        );
    }
}
