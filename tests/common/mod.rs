//! Shared helpers of the binary's tests.

// Helpers outside #[test] functions: a failed set-up step should fail the test loudly.
#![allow(clippy::unwrap_used, clippy::expect_used, dead_code)]

pub mod markdown;

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the softleg binary from the repository root.
pub fn softleg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_softleg"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the softleg binary runs")
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("softleg-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A refusal: non-zero exit, one line on stderr that says what is wrong, no panic.
pub fn assert_refused(args: &[&str], expected: &str) {
    let out = softleg(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(
        stderr.contains(expected),
        "{args:?}: expected '{expected}' in: {stderr}"
    );
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "{args:?}: one line, got: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// A scenario fragment of the guide (a plain `toml` block) made a whole file: the two required
/// top-level keys put in front where it has none, and a knee actuator after it where it has no
/// `[[actuators]]` (a fault or a controller needs one).
pub fn scenario_from_fragment(fragment: &str) -> String {
    let top: Vec<&str> = fragment
        .lines()
        .take_while(|l| !l.trim_start().starts_with('['))
        .collect();
    let has = |key: &str| {
        top.iter().any(|l| {
            let l = l.trim_start();
            l.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
    };
    let mut text = String::new();
    if !has("duration_s") {
        text.push_str("duration_s = 1.0\n");
    }
    if !has("payload_kg") {
        text.push_str("payload_kg = 45.0\n");
    }
    text.push_str(fragment);
    if !fragment.contains("[[actuators]]") {
        text.push_str(
            "\n[[actuators]]\njoint = \"knee\"\nstart_deg = 40.0\ncommand = { kind = \"step\", target_deg = 157.1 }\n",
        );
    }
    text
}
