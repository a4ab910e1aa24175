//! With the OpenXR loader installed and no runtime behind it, creating the headset fails with
//! one clear line saying so. The loader reads `XR_RUNTIME_JSON` when it starts, so the probe
//! runs in a child process (this test binary again) pointed at a manifest that does not exist.

use std::process::Command;

use eyelet_xr::XrError;
use eyelet_xr::openxr::{OpenXrHeadset, OpenXrSettings};

const CHILD: &str = "EYELET_XR_NO_RUNTIME_CHILD";
const NO_RUNTIME: &str = "no OpenXR runtime: set XR_RUNTIME_JSON or install one";
const NO_LOADER: &str = "no OpenXR loader: install libopenxr-loader1";

/// Runs only in the child: prints what creating the headset gave.
#[test]
fn probe() {
    if std::env::var_os(CHILD).is_none() {
        return;
    }
    match OpenXrHeadset::new(&OpenXrSettings::default()) {
        Ok(h) => println!("PROBE: opened {}", eyelet_xr::Headset::name(&h)),
        Err(e @ (XrError::NoOpenXrRuntime | XrError::NoOpenXrLoader)) => println!("PROBE: {e}"),
        Err(e) => println!("PROBE: other error: {e}"),
    }
}

#[test]
fn without_a_runtime_creation_fails_with_one_clear_line() {
    if std::env::var_os(CHILD).is_some() {
        return;
    }
    let exe = std::env::current_exe().expect("the test binary");
    let out = Command::new(exe)
        .args(["probe", "--exact", "--nocapture", "--test-threads=1"])
        .env(CHILD, "1")
        .env("XR_RUNTIME_JSON", "/nonexistent/eyelet/openxr_runtime.json")
        .env("XR_LOADER_DEBUG", "none")
        .output()
        .expect("running the probe");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line = stdout
        .lines()
        .find_map(|l| l.split_once("PROBE: ").map(|(_, m)| m.trim()))
        .unwrap_or_else(|| panic!("the probe printed nothing: {stdout}"));
    if line == NO_LOADER {
        eprintln!("no OpenXR loader installed here: the no-runtime case did not run ({line})");
        return;
    }
    assert_eq!(line, NO_RUNTIME, "child output: {stdout}");
}

#[test]
fn the_messages_are_one_line_naming_the_fix() {
    assert_eq!(XrError::NoOpenXrRuntime.to_string(), NO_RUNTIME);
    assert_eq!(XrError::NoOpenXrLoader.to_string(), NO_LOADER);
}
