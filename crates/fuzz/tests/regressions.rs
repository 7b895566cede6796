//! Every input the fuzzer ever crashed a reader with, kept under `regressions/TARGET/`, read
//! again: each must now end in a result or an error, never a panic. And a short fuzzing pass
//! of every target (one second each), so that a new panic on the seeds' near neighbours fails
//! the tests too.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::time::Duration;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn every_kept_crash_reads_without_a_panic() {
    let targets = softleg_fuzz::targets(&root());
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("regressions");
    let mut replayed = 0;
    for t in &targets {
        let Ok(entries) = std::fs::read_dir(dir.join(t.name)) else {
            continue;
        };
        for e in entries.flatten() {
            let bytes = std::fs::read(e.path()).unwrap();
            let input = String::from_utf8_lossy(&bytes);
            if let Err(m) = softleg_fuzz::feed(t, &input) {
                panic!("{} still panics on {}: {m}", t.name, e.path().display());
            }
            replayed += 1;
        }
    }
    println!("{replayed} kept inputs read without a panic");
}

#[test]
fn a_second_of_fuzzing_per_target_finds_no_panic() {
    let targets = softleg_fuzz::targets(&root());
    assert!(
        targets.iter().all(|t| !t.seeds.is_empty()),
        "a target lost its seeds"
    );
    for t in &targets {
        match softleg_fuzz::fuzz(t, Duration::from_secs(1), 7) {
            Ok(s) => assert!(s.executions > 0, "{} ran nothing", t.name),
            Err(c) => panic!("{} panics: {}\ninput:\n{}", c.target, c.message, c.input),
        }
    }
}
