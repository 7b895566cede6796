//! The command line's rough edges: a closed stdout, `--version`, and a merged sweep's heat maps.

// Set-up steps outside the assertions: a failed one should fail the test loudly.
#![allow(clippy::expect_used)]

mod common;

use std::io::Read;
use std::process::{Command, Stdio};

use common::{scratch, softleg};

/// Runs softleg with stdout a pipe whose reading end is closed before anything is written;
/// returns (status, stderr).
fn with_stdout_closed(args: &[&str]) -> (std::process::ExitStatus, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_softleg"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the softleg binary runs");
    drop(child.stdout.take());
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .expect("stderr is piped")
        .read_to_string(&mut stderr)
        .expect("stderr is read");
    (child.wait().expect("softleg ends"), stderr)
}

#[test]
fn a_closed_stdout_ends_every_command_quietly() {
    let out = scratch("closed-pipe");
    let dir = out.display().to_string();
    for args in [
        vec!["run", "--no-rrd", "--no-png", "--out", dir.as_str()],
        vec!["bench", "calibration"],
        vec!["statics", "--knee-deg", "90", "--ankle-deg", "80"],
        vec!["--help"],
    ] {
        let (status, stderr) = with_stdout_closed(&args);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(stderr.is_empty(), "{args:?}: no error line, got: {stderr}");
        assert!(status.success(), "{args:?}: exit status 0, got {status}");
    }
    // The run wrote its files before it printed.
    assert!(out.join("squat_to_stand_45kg.summary.json").exists());
}

#[test]
fn version_names_the_revision() {
    let out = softleg(&["--version"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.trim_end();
    let rest = line
        .strip_prefix(&format!("softleg {} (", env!("CARGO_PKG_VERSION")))
        .and_then(|r| r.strip_suffix(')'))
        .unwrap_or_else(|| panic!("expected 'softleg VERSION (REV)', got '{line}'"));
    assert!(
        rest == "unknown" || (rest.len() >= 4 && rest.chars().all(|c| c.is_ascii_hexdigit())),
        "the revision is a short hash or 'unknown', got '{rest}'"
    );
}

#[test]
fn a_merged_sweep_draws_every_heat_map_of_the_file() {
    let dir = scratch("merge-heatmaps");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let file = dir.join("small.toml");
    std::fs::write(
        &file,
        r#"base = "knee_45kg"
heatmaps = ["completed", "peak_pressure_kpa"]
[axes]
load = ["closed-form"]
payload_kg = [10.0, 45.0]
cap_kpa = [40.0, 72.0]
"#,
    )
    .expect("sweep file");
    let file = file.display().to_string();
    let mut shards = Vec::new();
    for i in 0..2 {
        let shard = dir.join(format!("shard_{i}")).display().to_string();
        let out = softleg(&[
            "sweep",
            &file,
            "--out",
            &shard,
            "--shard",
            &format!("{i}/2"),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        shards.push(shard);
    }
    let all = dir.join("all");
    let mut args = vec!["sweep-merge"];
    args.extend(shards.iter().map(String::as_str));
    let all_text = all.display().to_string();
    args.extend(["--out", all_text.as_str()]);
    let out = softleg(&args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for metric in ["completed", "peak_pressure_kpa"] {
        assert!(
            all.join(format!("heatmap_{metric}.png")).exists(),
            "heatmap_{metric}.png after the merge; it printed: {stdout}"
        );
    }
    // Numbers as a person writes them: "cap 40 kPa", not "cap 40.000000 kPa".
    assert!(stdout.contains("  cap 40 kPa: "), "{stdout}");
    assert!(!stdout.contains(".000000"), "{stdout}");
}
