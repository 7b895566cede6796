//! A protocol sweep: points run with the device, each measured against a no-exo run of the
//! same person and payload, made once per payload whatever the number of caps.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use softleg_scenario::{Condition, Unobserved};
use softleg_sweep::{Shard, Sweep, Table, cap_summaries, device_only, run_sweep};

// The main job's squat to stand at two payloads, under a cap below the knee's pre-load, at the
// bottom of the shipped sweep's range and at its top.
const PROTOCOL: &str = r#"
base = "squat_to_stand_45kg"
[axes]
payload_kg = [20.0, 45.0]
cap_kpa = [10.0, 30.0, 72.0]
"#;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softleg-protocol-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn cell(table: &Table, index: usize, column: &str) -> String {
    table.rows[index]
        .get(&table.columns, column)
        .unwrap_or_else(|| panic!("no column {column}"))
        .to_string()
}

#[test]
fn the_no_exo_baseline_runs_once_per_payload_and_the_rows_match_the_protocol_run_alone() {
    let sweep = Sweep::from_text(PROTOCOL, None, "protocol.toml").unwrap();
    assert_eq!(sweep.protocol, Some(Condition::Assist));
    // Two payloads, three caps: two baselines, each shared by its payload's three points.
    assert_eq!(sweep.baselines.len(), 2);
    let of: Vec<Option<usize>> = sweep.points.iter().map(|p| p.baseline).collect();
    assert_eq!(of, [0, 0, 0, 1, 1, 1].map(Some));
    for b in &sweep.baselines {
        assert_eq!(b.scenario.file().protocol.conditions, [Condition::NoExo]);
        assert!(b.params.iter().all(|(axis, _)| !device_only(axis)));
    }
    let dir = scratch("once");
    let report = run_sweep(&sweep, &dir, Shard::ALL, 2, false, &|_, _| {}).unwrap();
    assert_eq!((report.ran, report.baselines_ran), (6, 2));
    let table = &report.table;
    // Independently: the 45 kg point at 30 kPa through the whole protocol in one call, which
    // runs its own no-exo and computes the reductions itself.
    let point = &sweep.points[4];
    let mut scenario = point.scenario.clone();
    scenario
        .edit(|f| f.protocol.conditions = vec![Condition::NoExo, Condition::Assist])
        .unwrap();
    let whole = scenario.run_protocol(&mut Unobserved).unwrap();
    let summary = &whole.main().summary;
    for joint in ["ankle", "knee", "hip"] {
        let r = summary.reductions[joint];
        let expected = format!("{:.6}", r.peak_extension_pct.unwrap());
        assert_eq!(
            cell(table, 4, &format!("{joint}_peak_reduction_pct")),
            expected
        );
        let expected = format!("{:.6}", r.positive_work_pct.unwrap());
        assert_eq!(
            cell(table, 4, &format!("{joint}_work_reduction_pct")),
            expected
        );
        let no_exo = &summary.conditions["no_exo"].joints[joint];
        // Every cap of a payload reads the same baseline.
        for k in 3..6 {
            assert_eq!(
                cell(table, k, &format!("no_exo_{joint}_wearer_peak_nm")),
                format!("{:.6}", no_exo.peak_extension_nm)
            );
        }
    }
    // The cap bites: under the knee's pre-load (10 kPa) the knee keeps less of its reduction.
    let knee = |k: usize| {
        cell(table, k, "knee_peak_reduction_pct")
            .parse::<f64>()
            .unwrap()
    };
    assert!(
        knee(3) + 10.0 < knee(5),
        "10 kPa {} against 72 kPa {}",
        knee(3),
        knee(5)
    );
    // Cut at 4 s, before the person stands, no-exo has not completed: no reductions.
    let cut = PROTOCOL.to_string() + "duration_s = [4.0]\n";
    let sweep = Sweep::from_text(&cut, None, "cut.toml").unwrap();
    let short = run_sweep(&sweep, &scratch("cut"), Shard::ALL, 2, false, &|_, _| {}).unwrap();
    assert_eq!(cell(&short.table, 4, "no_exo_completed"), "false");
    assert_eq!(cell(&short.table, 4, "knee_peak_reduction_pct"), "");
    assert_ne!(cell(&short.table, 4, "knee_wearer_peak_nm"), "");
    // The per-cap summary reads the same table.
    let caps = cap_summaries(table);
    assert_eq!(caps.len(), 3);
    assert_eq!(caps[0].cap_kpa, cell(table, 0, "cap_kpa"));
}

#[test]
fn device_only_axes_are_the_device_s() {
    for axis in [
        "cap_kpa",
        "actuators.0.cap_kpa",
        "actuators.1.control.assist_ratio",
        "feedback",
        "plant",
        "seed",
        "sensors.gains",
        "nets.dir",
    ] {
        assert!(device_only(axis), "{axis}");
    }
    for axis in [
        "payload_kg",
        "wearer.human.strength_scale",
        "duration_s",
        "physics.dt_s",
    ] {
        assert!(!device_only(axis), "{axis}");
    }
}

#[test]
fn a_base_without_no_exo_has_no_baselines_and_the_protocol_is_not_an_axis() {
    let text = PROTOCOL.replace("squat_to_stand_45kg", "knee_45kg");
    let sweep = Sweep::from_text(&text, None, "knee.toml").unwrap();
    assert_eq!(sweep.protocol, None);
    assert!(sweep.baselines.is_empty());
    assert!(sweep.points.iter().all(|p| p.baseline.is_none()));
    assert!(
        !Table::columns(&sweep)
            .iter()
            .any(|c| c == "no_exo_completed")
    );
    let text = PROTOCOL.to_string() + "\"protocol.conditions\" = [[\"assist\"]]\n";
    let err = Sweep::from_text(&text, None, "conditions.toml").unwrap_err();
    let message = softleg_units::toml_file::one_line(&err);
    assert!(
        message.contains("axes.protocol.conditions") && message.contains("base scenario's"),
        "{message}"
    );
}
