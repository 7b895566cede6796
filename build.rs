//! Gives `softleg --version` the git revision it was built from (`SOFTLEG_GIT_REV`), or
//! "unknown" outside git (a source tarball, a crates.io download, no git installed).
//!
//! Only the command line's version string reads it: a run's provenance keeps the crate version,
//! so a commit that changes nothing a run reads changes no run output.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8(out.stdout).ok()?;
    let text = text.trim();
    (!text.is_empty()).then(|| text.to_string())
}

/// Tells cargo to rerun when `path` (from `git rev-parse --git-path`) changes; a path that is
/// not there (a ref kept only in packed-refs) is left out, or cargo would rerun every build.
fn watch(path: Option<String>) {
    if let Some(path) = path
        && std::path::Path::new(&path).exists()
    {
        println!("cargo:rerun-if-changed={path}");
    }
}

fn main() {
    // Rebuild when HEAD moves: HEAD itself (a checkout) and the ref it points to (a commit).
    // In a worktree these live in its own git dir, so ask git where they are.
    watch(git(&["rev-parse", "--git-path", "HEAD"]));
    if let Some(reference) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watch(git(&["rev-parse", "--git-path", &reference]));
    }
    watch(git(&["rev-parse", "--git-path", "packed-refs"]));
    // Without a line of its own, cargo would rerun this on a change to any file of the package.
    println!("cargo:rerun-if-changed=build.rs");
    let rev = git(&["rev-parse", "--short", "HEAD"]).unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=SOFTLEG_GIT_REV={rev}");
}
