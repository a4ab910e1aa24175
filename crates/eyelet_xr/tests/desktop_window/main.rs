//! The desktop window on a real X server: what the window shows, read back from the server
//! (`GetImage`), equals the eye image it was given. Runs on whichever software adapter
//! `WGPU_BACKEND` picks (lavapipe with `vulkan`, llvmpipe through EGL with `gl`).
//!
//! winit allows one event loop per process, on the main thread, so this binary has no test
//! harness: `main` runs the checks in turn on one [`Desktop`] and one device, prints what
//! each expected and got when it fails, and ends with a `N passed, N failed` line. Without
//! `DISPLAY` it starts its own `Xvfb` (and stops it at the end); without `Xvfb` it fails
//! with a message saying what to install.

mod fixtures;
mod openxr;
mod runs;
mod shown;
mod support;
mod xserver;

use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use bevy_ecs::prelude::*;
use eyelet_render::{EyeTargets, GpuContext};
use eyelet_scene::*;
use eyelet_xr::desktop::{
    Blit, Desktop, Mirror, ViewMode, dpi::PhysicalSize, letterbox, winit_window::Window,
};
use eyelet_xr::desktop::{
    DesktopOptions, FlatscreenHeadset, FlatscreenSettings, RunEnd, run_flatscreen, run_mirror,
};
use eyelet_xr::{FrameLoop, Hand, MockHeadset, MockRig, Step};
use fixtures::*;
use glam::Vec3;
use openxr::*;
use runs::*;
use shown::*;
use support::*;
use winit::raw_window_handle::{HasWindowHandle, RawWindowHandle};
use x11rb::connection::Connection;
use x11rb::protocol::xproto::{ConnectionExt, ImageFormat, ImageOrder};
use x11rb::rust_connection::RustConnection;
use x11rb::wrapper::ConnectionExt as _;
use xserver::*;

type Check = fn(&mut Desktop, &GpuContext, &X11) -> Result<(), String>;

/// Each check with its name.
macro_rules! checks {
    ($($check:ident),* $(,)?) => {
        &[$((stringify!($check), $check as Check)),*]
    };
}

/// The argument that makes this binary only try to connect to the display it is given and
/// print what [`Desktop::new`] said (see [`no_display_is_refused_in_one_clear_line`]).
pub const PROBE_NO_DISPLAY: &str = "--probe-no-display";

fn main() -> ExitCode {
    if std::env::args().nth(1).as_deref() == Some(PROBE_NO_DISPLAY) {
        return match Desktop::new() {
            Err(e @ eyelet_xr::XrError::NoDisplay(_)) => {
                println!("{e}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                println!("another error: {e}");
                ExitCode::FAILURE
            }
            Ok(_) => {
                println!("connected");
                ExitCode::FAILURE
            }
        };
    }
    let server = match Xvfb::ensure() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("desktop_window: {e}");
            return ExitCode::FAILURE;
        }
    };
    server.watchdog(std::time::Duration::from_secs(300));
    let run = || -> Result<(u32, u32), String> {
        let mut desktop = Desktop::new().map_err(|e| e.to_string())?;
        let gpu = desktop
            .gpu_context()
            .map_err(|e| format!("these tests need a GPU adapter: {e}"))?;
        println!(
            "desktop_window on {} ({})",
            gpu.caps.adapter_name,
            gpu.backend_name()
        );
        let x11 = X11::connect()?;
        let checks: &[(&str, Check)] = checks![
            blit_keeps_bytes_into_srgb_and_unorm_targets,
            mirror_blit_shows_each_mode_exactly,
            resize_letterboxes_and_zero_size_skips,
            flatscreen_window_shows_its_eye_images,
            mirror_of_the_mock_shows_its_eye_images,
            x_keys_and_buttons_move_the_head_and_pull_the_trigger,
            run_flatscreen_renders_frames_then_ends_on_close,
            run_mirror_renders_the_mock_then_ends_on_close,
            run_mirror_steps_on_until_the_session_ends_after_an_exit_request,
            flatscreen_recording_replays_headless_to_what_the_window_showed,
            no_display_is_refused_in_one_clear_line,
            openxr_mirror_shows_what_the_runtime_was_given,
        ];
        let (mut passed, mut failed) = (0, 0);
        // `desktop_window NAME` runs the checks whose names contain NAME; the harness flags
        // cargo passes on (`--nocapture`, `--test-threads=1`) are no filter.
        let filter = std::env::args()
            .skip(1)
            .find(|a| !a.starts_with('-'))
            .unwrap_or_default();
        for (name, check) in checks.iter().filter(|(n, _)| n.contains(filter.as_str())) {
            match check(&mut desktop, &gpu, &x11) {
                Ok(()) => {
                    println!("test {name} ... ok");
                    passed += 1;
                }
                Err(e) => {
                    println!("test {name} ... FAILED\n  {}", e.replace('\n', "\n  "));
                    failed += 1;
                }
            }
        }
        Ok((passed, failed))
    };
    let result = run();
    drop(server);
    match result {
        Ok((passed, failed)) => {
            println!("{passed} passed, {failed} failed");
            if failed == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("desktop_window: {e}");
            println!("0 passed, 1 failed");
            ExitCode::FAILURE
        }
    }
}
