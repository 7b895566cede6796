//! `softleg fit` and `softleg eval` from the outside, and the reproduction of the shipped nets.

// Helpers outside #[test] functions: a failed set-up step should fail the test loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{assert_refused, scratch, softleg};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The README's recipe for assets/: the bench data set from the shipped protocol, then the four
/// nets, byte for byte. This is the test suite's one training of Net_D (on its 150-row budget).
#[test]
fn the_shipped_data_and_nets_are_reproduced_by_the_documented_commands() {
    let dir = scratch("reproduce");
    let csv = dir.join("bench.csv");
    let protocol = repo().join("assets/bench/protocol.toml");
    let out = softleg(&["bench", "--protocol", path(&protocol), "--out", path(&csv)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let shipped_csv = repo().join("assets/bench/bench.csv");
    assert_eq!(
        std::fs::read(&csv).unwrap(),
        std::fs::read(&shipped_csv).unwrap(),
        "assets/bench/bench.csv"
    );
    // The session's sensor errors travel with the log, and from there with the nets.
    let sensors = std::fs::read(dir.join("bench.sensors.json")).unwrap();
    assert_eq!(
        sensors,
        std::fs::read(repo().join("assets/bench/bench.sensors.json")).unwrap(),
        "assets/bench/bench.sensors.json"
    );
    // Cross-validation only adds to report.json; it does not change the nets.
    let nets = dir.join("nets");
    let out = softleg(&[
        "fit",
        "--data",
        path(&shipped_csv),
        "--out",
        path(&nets),
        "--folds",
        "0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in ["net_a", "net_b", "net_c", "net_d"] {
        let file = format!("{name}.json");
        let (made, shipped) = (
            std::fs::read(nets.join(&file)).unwrap(),
            std::fs::read(repo().join("assets/nets").join(&file)).unwrap(),
        );
        assert!(made == shipped, "{file} differs from the shipped one");
    }
    assert_eq!(
        std::fs::read(nets.join("sensors.json")).unwrap(),
        sensors,
        "softleg fit copies the log's sensors file beside the nets"
    );
    assert_eq!(
        std::fs::read(repo().join("assets/nets/sensors.json")).unwrap(),
        sensors,
        "assets/nets/sensors.json"
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(nets.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["nets"].as_array().unwrap().len(), 4);
}

#[test]
fn the_shipped_nets_name_the_data_they_were_fitted_to() {
    let bytes = std::fs::read(repo().join("assets/bench/bench.csv")).unwrap();
    let text = std::fs::read_to_string(repo().join("assets/nets/net_c.json")).unwrap();
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    let recorded = file["training"]["data_sha256"].as_str().unwrap();
    // An independent hash: sha256sum, where the machine has it.
    if let Ok(out) = Command::new("sha256sum")
        .arg(repo().join("assets/bench/bench.csv"))
        .output()
    {
        let line = String::from_utf8_lossy(&out.stdout);
        assert_eq!(line.split_whitespace().next().unwrap(), recorded);
    }
    assert_eq!(recorded.len(), 64);
    assert!(!bytes.is_empty());
}

#[test]
fn eval_reports_every_net_on_any_bench_log() {
    let dir = scratch("eval");
    let csv = dir.join("fresh.csv");
    assert!(
        softleg(&["bench", "--out", path(&csv), "--seed", "11"])
            .status
            .success()
    );
    let out = softleg(&[
        "eval",
        "--nets",
        path(&repo().join("assets/nets")),
        "--data",
        path(&csv),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for row in rows {
        let r2 = row["metrics"]["r2"].as_f64().unwrap();
        // A fresh session has its own sensor biases; the nets still explain nearly everything.
        assert!(r2 > 0.99, "{}: R2 {r2} on a fresh session", row["name"]);
        assert_eq!(row["metrics"]["samples"].as_u64().unwrap(), 128);
    }
}

#[test]
fn bad_input_to_fit_and_eval_is_refused_on_one_line() {
    let dir = scratch("bad");
    let shipped_csv = repo().join("assets/bench/bench.csv");
    let out_dir = dir.join("out");
    assert_refused(
        &["fit", "--data", "/no/such.csv", "--out", path(&out_dir)],
        "/no/such.csv",
    );
    assert_refused(
        &[
            "fit",
            "--data",
            path(&shipped_csv),
            "--out",
            path(&out_dir),
            "--restarts",
            "0",
        ],
        "--restarts",
    );
    assert_refused(
        &[
            "fit",
            "--data",
            path(&shipped_csv),
            "--out",
            path(&out_dir),
            "--folds",
            "1",
        ],
        "--folds",
    );
    assert_refused(
        &[
            "fit",
            "--data",
            path(&shipped_csv),
            "--out",
            path(&out_dir),
            "--epochs",
            "-3",
        ],
        "--epochs",
    );
    assert_refused(
        &["eval", "--nets", "/no/nets", "--data", path(&shipped_csv)],
        "/no/nets/net_a.json",
    );
    let broken = dir.join("nets");
    std::fs::create_dir_all(&broken).unwrap();
    for name in ["net_a", "net_b", "net_c", "net_d"] {
        std::fs::copy(
            repo().join("assets/nets").join(format!("{name}.json")),
            broken.join(format!("{name}.json")),
        )
        .unwrap();
    }
    let text = std::fs::read_to_string(broken.join("net_b.json")).unwrap();
    std::fs::write(
        broken.join("net_b.json"),
        text.replacen("\"outputs\": 9", "\"outputs\": 8", 1),
    )
    .unwrap();
    assert_refused(
        &[
            "eval",
            "--nets",
            path(&broken),
            "--data",
            path(&shipped_csv),
        ],
        "net_b.json",
    );
}
