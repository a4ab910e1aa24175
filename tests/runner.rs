//! The runner's modes from the command line (`eyelet demo`, a child process per run so each
//! gets its own environment): `--mode auto` falls back to the mock headset with one line per
//! choice, `--mode xr` and `--mode desktop` fail with one clear line where there is no
//! headset or display, and `--record` / `--replay` reproduce a run exactly.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("eyelet_runner_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `eyelet demo ARGS` with no display and an OpenXR runtime that does not exist.
fn demo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eyelet"))
        .arg("demo")
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env("XR_RUNTIME_JSON", "/nonexistent/openxr_runtime.json")
        .output()
        .expect("eyelet runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn png(dir: &Path, frame: u32, eye: &str) -> Vec<u8> {
    let p = dir.join(format!("frame_{frame:04}_{eye}.png"));
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn auto_without_headset_or_display_falls_back_to_the_mock_saying_why_at_each_step() {
    let out = dir("auto");
    let run = demo(&[
        "--frames",
        "2",
        "--size",
        "32",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = stderr(&run);
    assert!(
        run.status.success(),
        "expected status 0, got {}: {err}",
        run.status
    );
    let choices: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("eyelet: mode auto"))
        .collect();
    assert_eq!(choices.len(), 2, "expected two choice lines, got: {err}");
    assert!(choices[0].contains("no OpenXR headset"), "{}", choices[0]);
    assert!(
        choices[1].contains("no display") && choices[1].contains("mock headset"),
        "{}",
        choices[1]
    );
    png(&out, 1, "right");
}

#[test]
fn xr_mode_without_a_runtime_exits_non_zero_with_one_clear_line() {
    let run = demo(&["--mode", "xr", "--frames", "2"]);
    let err = stderr(&run);
    assert!(
        !run.status.success(),
        "expected a failure, got status 0: {err}"
    );
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.contains("XDG_RUNTIME_DIR"))
        .collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {err}");
    assert!(
        lines[0].starts_with("error: no OpenXR headset: "),
        "{}",
        lines[0]
    );
    // With the loader installed (CI installs it) the line names the missing runtime.
    let expected = if loader_installed() {
        "no OpenXR runtime: set XR_RUNTIME_JSON or install one"
    } else {
        "no OpenXR loader"
    };
    assert!(
        lines[0].contains(expected),
        "expected '{expected}' in: {}",
        lines[0]
    );
}

/// Whether Debian's OpenXR loader is on this machine.
fn loader_installed() -> bool {
    [
        "/usr/lib/x86_64-linux-gnu",
        "/usr/lib/aarch64-linux-gnu",
        "/usr/lib",
        "/usr/local/lib",
    ]
    .iter()
    .any(|d| Path::new(d).join("libopenxr_loader.so.1").exists())
}

#[test]
fn xr_mode_on_a_real_runtime_renders_the_frames_asked_and_exits_zero() {
    let Some(runtime) = std::env::var_os("XR_RUNTIME_JSON") else {
        eprintln!("XR_RUNTIME_JSON not set: OpenXR runtime tests did not run");
        return;
    };
    let out = dir("xr");
    let file = out.join("xr.eyrec");
    let run = Command::new(env!("CARGO_BIN_EXE_eyelet"))
        .args([
            "demo",
            "--mode",
            "auto",
            "--frames",
            "30",
            "--record",
            file.to_str().unwrap(),
        ])
        .env("XR_RUNTIME_JSON", runtime)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("eyelet runs");
    let err = stderr(&run);
    assert!(run.status.success(), "expected status 0: {err}");
    assert!(err.contains("eyelet: mode xr: openxr"), "{err}");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("rendered 30 frames"), "{stdout}");
    // The session on the headset, replayed headless, renders every recorded frame.
    let replay = out.join("replay");
    let run = demo(&[
        "--replay",
        file.to_str().unwrap(),
        "--out",
        replay.to_str().unwrap(),
        "--frames",
        "0",
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let frames = std::fs::read_dir(&replay)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with("_left.png")
        })
        .count();
    assert_eq!(frames, 30, "expected the 30 recorded frames replayed");
}

#[test]
fn desktop_mode_without_a_display_exits_non_zero_naming_it() {
    let run = demo(&["--mode", "desktop", "--frames", "2"]);
    let err = stderr(&run);
    assert!(!run.status.success(), "expected a failure: {err}");
    assert!(err.contains("no desktop window: no display"), "{err}");
}

#[test]
fn a_recorded_headless_run_replays_to_the_same_images_and_a_bad_recording_is_refused() {
    let (a, b) = (dir("rec"), dir("replay"));
    let file = a.join("walk.eyrec");
    let run = demo(&[
        "--mode",
        "headless",
        "--frames",
        "3",
        "--size",
        "40x24",
        "--out",
        a.to_str().unwrap(),
        "--record",
        file.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let run = demo(&[
        "--replay",
        file.to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("replaying it headless"),
        "{}",
        stderr(&run)
    );
    for n in 0..3 {
        for eye in ["left", "right"] {
            assert!(
                png(&a, n, eye) == png(&b, n, eye),
                "frame {n} {eye} differs"
            );
        }
    }
    assert!(
        !b.join("frame_0003_left.png").exists(),
        "the replay ends with the recording"
    );

    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() - 7]).unwrap();
    let run = demo(&[
        "--replay",
        file.to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    assert!(
        stderr(&run).contains("truncated: frame 2 has"),
        "{}",
        stderr(&run)
    );
}

/// An Xvfb server for the window tests, stopped when dropped.
struct Xvfb {
    child: std::process::Child,
    display: String,
}

impl Xvfb {
    /// Starts Xvfb on the first free display from :150; fails naming the package if missing.
    /// A display whose lock names no live process (its server was killed) is free: its
    /// stale lock and socket are removed first, so the socket seen below is the new one's.
    fn start() -> Self {
        for n in 150..200 {
            let lock = format!("/tmp/.X{n}-lock");
            let socket = format!("/tmp/.X11-unix/X{n}");
            match std::fs::read_to_string(&lock) {
                Err(_) => {}
                Ok(pid) if Path::new(&format!("/proc/{}", pid.trim())).exists() => continue,
                Ok(_) => {
                    if std::fs::remove_file(&lock).is_err() {
                        continue;
                    }
                    let _ = std::fs::remove_file(&socket);
                }
            }
            let mut child = Command::new("Xvfb")
                .args([
                    format!(":{n}").as_str(),
                    "-screen",
                    "0",
                    "640x480x24",
                    "-nolisten",
                    "tcp",
                ])
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn()
                .expect("the window tests need Xvfb (apt-get install xvfb)");
            for _ in 0..100 {
                if Path::new(&socket).exists() {
                    return Self {
                        child,
                        display: format!(":{n}"),
                    };
                }
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
            let _ = child.kill();
            let _ = child.wait();
            panic!("Xvfb :{n} did not start");
        }
        panic!("no free X display between :150 and :199");
    }
}

impl Drop for Xvfb {
    /// Asks the server to stop (SIGTERM, so it removes its lock and socket; a killed one
    /// leaves them behind), and kills it if it has not stopped within two seconds.
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .arg(self.child.id().to_string())
            .status();
        for _ in 0..40 {
            if matches!(self.child.try_wait(), Ok(Some(_))) {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn with_a_display_auto_opens_the_flatscreen_window_and_desktop_mode_records_a_replayable_run() {
    let x = Xvfb::start();
    let out = dir("desktop");
    let file = out.join("window.eyrec");
    let window = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_eyelet"))
            .arg("demo")
            .args(args)
            .env("DISPLAY", &x.display)
            .env_remove("WAYLAND_DISPLAY")
            .env("XR_RUNTIME_JSON", "/nonexistent/openxr_runtime.json")
            .output()
            .expect("eyelet runs")
    };
    let run = window(&[
        "--frames",
        "3",
        "--size",
        "64x48",
        "--record",
        file.to_str().unwrap(),
    ]);
    let err = stderr(&run);
    assert!(run.status.success(), "expected status 0: {err}");
    assert!(
        err.contains("mode auto: opening a desktop window on DISPLAY="),
        "{err}"
    );
    assert!(err.contains("mode desktop: 3 frames rendered"), "{err}");
    // The window's run replays headless.
    let replay = out.join("replay");
    let run = demo(&[
        "--replay",
        file.to_str().unwrap(),
        "--out",
        replay.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    png(&replay, 2, "left");
}
