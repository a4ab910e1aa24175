//! The `eyelet accuracy` command as a user runs it: its last line, and its exit status
//! against `--min-psnr` (on whichever adapter `WGPU_BACKEND` selects).

use std::process::Command;

fn accuracy(min_psnr: &str) -> std::process::Output {
    let out = std::env::temp_dir().join(format!(
        "eyelet_accuracy_cli_{}_{min_psnr}",
        std::process::id()
    ));
    Command::new(env!("CARGO_BIN_EXE_eyelet"))
        .args(["accuracy", "--size", "48", "--min-psnr", min_psnr, "--out"])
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
