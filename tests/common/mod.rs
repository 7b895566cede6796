//! Shared helpers of the binary's tests.

// Helpers outside #[test] functions: a failed set-up step should fail the test loudly.
#![allow(clippy::unwrap_used, clippy::expect_used, dead_code)]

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
