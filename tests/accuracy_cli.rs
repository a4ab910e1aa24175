//! The `eyelet accuracy` command as a user runs it: its last line, and its exit status
//! against `--min-psnr` (on whichever adapter `WGPU_BACKEND` selects).

use std::process::Command;

fn accuracy(min_psnr: &str) -> std::process::Output {
    accuracy_at("48", min_psnr)
}

fn accuracy_at(size: &str, min_psnr: &str) -> std::process::Output {
    let out = std::env::temp_dir().join(format!(
        "eyelet_accuracy_cli_{}_{size}_{min_psnr}",
        std::process::id()
    ));
    Command::new(env!("CARGO_BIN_EXE_eyelet"))
        .args(["accuracy", "--size", size, "--min-psnr", min_psnr, "--out"])
        .arg(&out)
        .output()
        .expect("the eyelet binary runs")
}

#[test]
fn accuracy_command_exits_zero_above_the_threshold_and_one_below_it() {
    let pass = accuracy("40");
    let stdout = String::from_utf8_lossy(&pass.stdout);
    assert!(
        pass.status.success(),
        "min PSNR 40 dB should pass; status {:?}, stderr:\n{}",
        pass.status,
        String::from_utf8_lossy(&pass.stderr)
    );
    let last = stdout.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("min PSNR: ") && last.ends_with(" dB"),
        "last line: {last:?}"
    );

    let fail = accuracy("1000");
    assert_eq!(
        fail.status.code(),
        Some(1),
        "1000 dB cannot be met: {:?}",
        fail.status
    );
    let stderr = String::from_utf8_lossy(&fail.stderr);
    assert!(
        stderr.contains("below the 1000 dB asked"),
        "stderr: {stderr}"
    );
}

#[test]
fn accuracy_command_fails_naming_a_scene_where_no_pixel_was_compared() {
    // At 2×2 pixels every covered pixel is next to a coverage edge or the image border's
    // neighbour: nothing is compared, and an infinite PSNR must not pass as a match.
    let got = accuracy_at("2", "1");
    let stderr = String::from_utf8_lossy(&got.stderr);
    assert!(
        !got.status.success(),
        "expected a failure when no pixel is compared, got {:?}; stdout:\n{}",
        got.status,
        String::from_utf8_lossy(&got.stdout)
    );
    assert!(
        stderr.contains("no pixel of scene"),
        "expected stderr to say no pixel was compared, got:\n{stderr}"
    );
    let names = eyelet_testkit::scenes::accuracy_scenes();
    assert!(
        names
            .iter()
            .any(|s| stderr.contains(&format!("'{}'", s.name))),
        "expected stderr to name a scene, got:\n{stderr}"
    );
}
