//! `softleg calibrate --scenario` from outside: the calibration of a run's own drawn unit
//! against the gains the run drew (which the summary reports), and the run that reads it.

// Helpers outside #[test] functions: a failed set-up step should fail the test loudly.
#![allow(clippy::unwrap_used)]

mod common;

use common::{assert_refused, scratch, softleg};
use serde_json::Value;

fn json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn ok(args: &[&str]) -> String {
    let o = softleg(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn a_drawn_unit_is_calibrated_to_its_gains_and_the_run_reads_its_own_calibration_only() {
    let dir = scratch("calibrate-unit");
    // The angle-PID squat with instruments of its own, every error drawn from the seed.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/squat_to_stand_pid_45kg.toml"
    ))
    .unwrap();
    let scenario = dir.join("drawn.toml");
    std::fs::write(&scenario, format!("{text}\n[sensors]\ngains = \"drawn\"\n")).unwrap();
    let scenario = scenario.to_str().unwrap();
    let units = dir.join("units");
    let printed = ok(&[
        "calibrate",
        "--scenario",
        scenario,
        "--seed",
        "3",
        "--out",
        units.to_str().unwrap(),
    ]);
    assert_eq!(printed.lines().count(), 2, "{printed}");
    let run = dir.join("run");
    ok(&[
        "run",
        scenario,
        "--plant",
        "bench",
        "--seed",
        "3",
        "--calibration",
        units.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    let summary = json(&run.join("drawn.summary.json"));
    // The nets' unit: the bench session's gains.
    let bench = json(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/nets/sensors.json"
    )));
    for joint in ["knee", "ankle"] {
        let unit = json(&units.join(format!("{joint}.json")));
        assert_eq!(unit["unit"]["seed"], 3);
        assert_eq!(unit["unit"]["gains"], "drawn");
        let actuator = &summary["actuators"][joint];
        // The run applied the file's factors, to the bit.
        assert_eq!(actuator["calibration"], unit["factors"], "{joint}");
        for (sensor, factor, tolerance) in [
            ("flow_dm3_s", "flow_factor", 0.01),
            ("p_gauge_kpa", "gauge_factor", 0.015),
        ] {
            let drawn = actuator["sensors"][sensor]["gain"].as_f64().unwrap();
            let reference = bench["sensors"][sensor]["gain"].as_f64().unwrap();
            let expected = (1.0 + reference) / (1.0 + drawn);
            let got = unit["factors"][factor].as_f64().unwrap();
            assert!(
                (got / expected - 1.0).abs() < tolerance,
                "{joint} {factor}: {got} against (1 + {reference}) / (1 + {drawn}) = {expected}"
            );
        }
    }
    // Another seed's unit has other instruments: its calibration is refused, naming both.
    assert_refused(
        &[
            "run",
            scenario,
            "--seed",
            "4",
            "--calibration",
            units.to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
        ],
        "calibrates the 'knee' bag's instruments at seed 3 with gains \"drawn\"; this run's 'knee' bag at seed 4",
    );
    assert_refused(
        &[
            "run",
            scenario,
            "--calibration",
            dir.join("none").to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
        ],
        "cannot read",
    );
}
