//! Today's outputs, kept as fixtures: every shipped scenario in both load modes, as shipped, with
//! the surrogate as the plant and with measured feedback; `softleg statics --json`; and
//! `softleg estimate`. (The bench log and the fitted nets are held byte for byte against
//! `assets/` by `fit_cli.rs`.)
//!
//! A refactoring that must not move results keeps these passing. A change that moves results on
//! purpose regenerates them with `SOFTLEG_BLESS=1 cargo test --release --test outputs` and says
//! so in its commit. On a mismatch the outputs of this build are left in
//! `target/outputs-actual/` for diffing against `tests/fixtures/outputs/`.

// Helpers outside #[test] functions: a failed set-up step should fail the test loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};

use common::{scratch, softleg};
use softleg_scenario::{Feedback, LoadMode, PlantKind, Scenario, sha256_hex, shipped};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/outputs")
}

fn actual_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/outputs-actual")
}

fn blessing() -> bool {
    std::env::var_os("SOFTLEG_BLESS").is_some()
}

/// Compares `text` with the fixture `name`, or writes it when blessing. Returns a mismatch.
fn check(name: &str, text: &str, csv: Option<&str>) -> Option<String> {
    let path = fixtures().join(name);
    if blessing() {
        std::fs::create_dir_all(fixtures()).unwrap();
        std::fs::write(&path, text).unwrap();
        return None;
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with SOFTLEG_BLESS=1)", path.display()));
    if expected == text {
        return None;
    }
    let dir = actual_dir();
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(name), text).unwrap();
    if let Some(csv) = csv {
        std::fs::write(dir.join(name.replace(".json", ".csv")), csv).unwrap();
    }
    Some(name.to_string())
}

/// The summary without its wall time (the one field that differs between identical runs), and
/// the hash of the series' CSV; or the run's error with its causes.
fn run_record(scenario: &Scenario) -> (String, Option<String>) {
    match scenario.run() {
        Ok(out) => {
            let mut summary: serde_json::Value =
                serde_json::from_str(&out.summary.to_json()).unwrap();
            summary["wall_s"] = serde_json::Value::Null;
            let csv = out.series.to_csv();
            let record = serde_json::json!({
                "csv_sha256": sha256_hex(csv.as_bytes()),
                "csv_rows": out.series.rows().len(),
                "summary": summary,
            });
            (
                serde_json::to_string_pretty(&record).unwrap() + "\n",
                Some(csv),
            )
        }
        Err(e) => (
            serde_json::to_string_pretty(
                &serde_json::json!({ "error": softleg_units::toml_file::one_line(&e) }),
            )
            .unwrap()
                + "\n",
            None,
        ),
    }
}

#[test]
fn every_shipped_scenario_gives_todays_outputs() {
    let mut mismatches = Vec::new();
    for (name, _) in shipped::SCENARIOS {
        for (load, load_tag) in [
            (LoadMode::Multibody, "multibody"),
            (LoadMode::ClosedForm, "closed-form"),
        ] {
            // The plant a mode does not default to: the nets on the leg, the surrogate in
            // closed-form mode.
            let (other_plant, other_tag) = match PlantKind::for_load(load) {
                PlantKind::Bench => (PlantKind::Nn, "plant-nn"),
                PlantKind::Nn => (PlantKind::Bench, "plant-bench"),
            };
            for variant in ["as-shipped", other_tag, "feedback-measured"] {
                let mut scenario = Scenario::shipped(name).unwrap();
                let edited = scenario.edit(|f| {
                    f.load = load;
                    if variant == other_tag {
                        f.plant = Some(other_plant);
                    }
                    if variant == "feedback-measured" {
                        f.feedback = Feedback::Measured;
                    }
                });
                // The human wearer lives on the leg: it has no closed-form variant.
                if load == LoadMode::ClosedForm && edited.is_err() {
                    continue;
                }
                edited.unwrap();
                let (record, csv) = run_record(&scenario);
                let file = format!("{name}.{load_tag}.{variant}.json");
                mismatches.extend(check(&file, &record, csv.as_deref()));
            }
        }
    }
    assert!(
        mismatches.is_empty(),
        "outputs differ from tests/fixtures/outputs (this build's are in target/outputs-actual): {mismatches:?}"
    );
}

/// The protocol's summary (every condition, the reductions and the practice's learning
/// curves) without its wall time, and the hash of each condition's CSV.
fn protocol_record(scenario: &Scenario) -> String {
    let out = scenario
        .run_protocol(&mut softleg_scenario::Unobserved)
        .unwrap();
    let mut summary: serde_json::Value =
        serde_json::from_str(&out.main().summary.to_json()).unwrap();
    summary["wall_s"] = serde_json::Value::Null;
    let csv: serde_json::Map<String, serde_json::Value> = out
        .series_by_condition()
        .into_iter()
        .map(|(key, series)| {
            (
                key.to_string(),
                sha256_hex(series.to_csv().as_bytes()).into(),
            )
        })
        .collect();
    let record = serde_json::json!({ "csv_sha256": csv, "summary": summary });
    serde_json::to_string_pretty(&record).unwrap() + "\n"
}

#[test]
fn every_shipped_protocol_gives_todays_outputs() {
    // A single run (above) is one naive trial of the main condition; the protocol adds the
    // practice before each recorded condition, which is where the headline figures come from.
    let mut mismatches = Vec::new();
    for (name, _) in shipped::SCENARIOS {
        let shipped = Scenario::shipped(name).unwrap();
        if shipped.file().wearer.kind != softleg_scenario::file::WearerKind::Human {
            continue;
        }
        // The human wearer lives on the leg, whose default plant is the surrogate.
        for variant in ["as-shipped", "plant-nn"] {
            let mut scenario = shipped.clone();
            if variant == "plant-nn" {
                scenario.edit(|f| f.plant = Some(PlantKind::Nn)).unwrap();
            }
            let file = format!("{name}.protocol.{variant}.json");
            mismatches.extend(check(&file, &protocol_record(&scenario), None));
        }
    }
    assert!(
        mismatches.is_empty(),
        "protocol outputs differ from tests/fixtures/outputs (this build's are in target/outputs-actual): {mismatches:?}"
    );
}

fn stdout_of(args: &[&str]) -> String {
    let out = softleg(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn statics_and_estimate_give_todays_outputs() {
    let mut mismatches = Vec::new();
    for (knee, ankle, payload) in [
        ("40", "60", "45"),
        ("120", "75", "45"),
        ("157.1", "82", "10"),
    ] {
        let text = stdout_of(&[
            "statics",
            "--knee-deg",
            knee,
            "--ankle-deg",
            ankle,
            "--payload-kg",
            payload,
            "--json",
        ]);
        let file = format!("statics.knee{knee}.ankle{ankle}.payload{payload}.json");
        mismatches.extend(check(&file, &text, None));
    }
    let dir = scratch("outputs-estimate");
    let csv = dir.join("estimate.csv");
    let printed = stdout_of(&[
        "estimate",
        "--data",
        "assets/bench/bench.csv",
        "--out",
        path(&csv),
    ]);
    let written = std::fs::read_to_string(&csv).unwrap();
    // The printed path holds the scratch directory, which differs between runs.
    let printed = printed.replace(path(&dir), "DIR");
    let record = serde_json::json!({
        "stdout": printed,
        "csv_sha256": sha256_hex(written.as_bytes()),
    });
    let text = serde_json::to_string_pretty(&record).unwrap() + "\n";
    mismatches.extend(check("estimate.shipped-bench.json", &text, Some(&written)));
    assert!(
        mismatches.is_empty(),
        "outputs differ from tests/fixtures/outputs (this build's are in target/outputs-actual): {mismatches:?}"
    );
}
