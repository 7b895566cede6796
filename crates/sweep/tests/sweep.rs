//! A small sweep end to end: rows, resumption, shards and merge, thread counts, refusals.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use softleg_sweep::{Shard, Sweep, merge, run_sweep};

const SMALL: &str = r#"
base = "ankle_45kg"
[axes]
load = ["closed-form"]
payload_kg = [20.0, 45.0, 60.0]
cap_kpa = { from = 30.0, to = 72.0, steps = 2 }
"#;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softleg-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn small() -> Sweep {
    Sweep::from_text(SMALL, None, "small.toml").unwrap()
}

fn run(sweep: &Sweep, dir: &Path, shard: Shard, threads: usize) -> softleg_sweep::Report {
    run_sweep(sweep, dir, shard, threads, false, &|_, _| {}).unwrap()
}

#[test]
fn the_grid_runs_in_order_with_its_parameters() {
    let sweep = small();
    assert_eq!(sweep.points.len(), 6);
    let dir = scratch("rows");
    let report = run(&sweep, &dir, Shard::ALL, 2);
    assert_eq!(report.ran, 6);
    let t = &report.table;
    let c = &t.columns;
    let got: Vec<(String, String)> = t
        .rows
        .iter()
        .map(|r| {
            (
                r.get(c, "payload_kg").unwrap().into(),
                r.get(c, "cap_kpa").unwrap().into(),
            )
        })
        .collect();
    let want: Vec<(String, String)> = [
        ("20", "30"),
        ("20", "72"),
        ("45", "30"),
        ("45", "72"),
        ("60", "30"),
        ("60", "72"),
    ]
    .iter()
    .map(|(p, k)| (format!("{p}.000000"), format!("{k}.000000")))
    .collect();
    assert_eq!(got, want);
    // The 45 kg ankle run in closed-form mode is the paper's: it completes at either cap.
    for r in &t.rows[2..4] {
        assert_eq!(r.get(c, "completed"), Some("true"), "{r:?}");
        let final_deg: f64 = r.get(c, "ankle_final_angle_deg").unwrap().parse().unwrap();
        assert!((final_deg - 86.0).abs() < 1.0);
    }
    // A cap below what the load needs stops the lift: 60 kg at 30 kPa does not stand.
    assert_eq!(t.rows[4].get(c, "completed"), Some("false"));
}

#[test]
fn a_rerun_skips_what_is_done_and_fills_in_deleted_rows() {
    let sweep = small();
    let dir = scratch("resume");
    let full = run(&sweep, &dir, Shard::ALL, 2).table;
    // Delete two rows, and leave a half-written line as a kill would.
    let path = dir.join("results.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut cut = [lines[0], lines[1], lines[3], lines[4], lines[6]].join("\n");
    cut.push('\n');
    cut.push_str(&lines[2][..10]);
    std::fs::write(&path, cut).unwrap();
    let again = run(&sweep, &dir, Shard::ALL, 2);
    assert_eq!((again.ran, again.skipped), (2, 4));
    assert_eq!(again.table.without_timing(), full.without_timing());
    let third = run(&sweep, &dir, Shard::ALL, 2);
    assert_eq!(third.ran, 0);
}

#[test]
fn shards_merged_equal_the_whole_and_the_thread_count_changes_nothing() {
    let sweep = small();
    let whole = run(&sweep, &scratch("whole"), Shard::ALL, 1).table;
    let two = run(&sweep, &scratch("two-threads"), Shard::ALL, 2).table;
    assert_eq!(whole.without_timing(), two.without_timing());
    let shards: Vec<PathBuf> = (0..3).map(|i| scratch(&format!("shard{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        let r = run(&sweep, d, Shard { index: i, count: 3 }, 1);
        assert_eq!(r.ran, 2);
    }
    let merged = merge(&shards, &scratch("merged")).unwrap();
    assert_eq!(merged.without_timing(), whole.without_timing());
    // A missing shard is named.
    let err = merge(&shards[..2], &scratch("merged-short"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing"), "{err}");
    // The same shard twice: a point twice.
    let twice = vec![
        shards[0].clone(),
        shards[0].clone(),
        shards[1].clone(),
        shards[2].clone(),
    ];
    let err = merge(&twice, &scratch("merged-twice"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("twice"), "{err}");
}

#[test]
fn a_changed_sweep_file_is_refused_for_the_same_directory() {
    let dir = scratch("changed");
    run(&small(), &dir, Shard::ALL, 2);
    let other = Sweep::from_text(&SMALL.replace("60.0", "70.0"), None, "small.toml").unwrap();
    let err = run_sweep(&other, &dir, Shard::ALL, 2, false, &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(err.contains("another sweep"), "{err}");
}

#[test]
fn bad_sweep_files_are_refused_naming_what_is_wrong() {
    for (text, expected) in [
        (SMALL.replace("[axes]", "colour = 1\n[axes]"), "colour"),
        (SMALL.replace("[20.0, 45.0, 60.0]", "[]"), "axes.payload_kg"),
        (
            SMALL.replace("[20.0, 45.0, 60.0]", "[20.0, -5.0]"),
            "payload_kg",
        ),
        (
            SMALL.replace("load = [\"closed-form\"]", "warp = [1]"),
            "warp",
        ),
        (SMALL.replace("steps = 2", "steps = 0"), "axes.cap_kpa"),
        (
            SMALL.replace("ankle_45kg", "no_such_scenario.toml"),
            "no_such_scenario.toml",
        ),
    ] {
        let err = softleg_units::toml_file::one_line(
            &Sweep::from_text(&text, None, "bad.toml").unwrap_err(),
        );
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
    }
    assert!(Shard::parse("3/3").is_err() && Shard::parse("x").is_err());
}

#[test]
fn gain_paths_work_in_the_form_the_base_scenario_uses_and_the_other_is_refused_with_the_new_one() {
    // The shipped scenarios give their gains as `pid = {...}`: that path still sweeps.
    let old = SMALL.replace(
        "load = [\"closed-form\"]",
        "load = [\"closed-form\"]\n\"actuators.0.pid.kp_dm3_min_per_deg\" = [1.0, 2.0]",
    );
    let sweep = Sweep::from_text(&old, None, "old.toml").unwrap();
    assert_eq!(sweep.points.len(), 12);
    // The new path sweeps it too: its gains move into a control table, the others unchanged.
    let upgraded = SMALL.replace(
        "load = [\"closed-form\"]",
        "load = [\"closed-form\"]\n\"actuators.0.control.kp_dm3_min_per_deg\" = [1.0, 2.0]",
    );
    let sweep_new = Sweep::from_text(&upgraded, None, "upgraded.toml").unwrap();
    assert_eq!(sweep_new.points.len(), 12);
    for (a, b) in sweep.points.iter().zip(&sweep_new.points) {
        assert_eq!(
            a.scenario.file().actuators[0].control(),
            b.scenario.file().actuators[0].control()
        );
    }
    // A base in the [actuators.control] form sweeps its control path, and refuses the old one
    // with the path to use instead.
    let dir = scratch("control-form");
    std::fs::create_dir_all(&dir).unwrap();
    let base: String = softleg_scenario::shipped::scenario("ankle_45kg")
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("pid_multibody"))
        .map(|l| l.replace("pid = {", "control = { kind = \"pid\",") + "\n")
        .collect();
    std::fs::write(dir.join("ankle_control.toml"), base).unwrap();
    let new = |axis: &str| {
        SMALL.replace("ankle_45kg", "ankle_control.toml").replace(
            "load = [\"closed-form\"]",
            &format!("load = [\"closed-form\"]\n\"{axis}\" = [1.0, 2.0]"),
        )
    };
    let text = new("actuators.0.control.kp_dm3_min_per_deg");
    let sweep = Sweep::from_text(&text, Some(&dir), "new.toml").unwrap();
    assert_eq!(sweep.points.len(), 12);
    let text = new("actuators.0.pid.kp_dm3_min_per_deg");
    let err = softleg_units::toml_file::one_line(
        &Sweep::from_text(&text, Some(&dir), "new.toml").unwrap_err(),
    );
    assert!(err.contains("control.kp_dm3_min_per_deg"), "{err}");
}

#[test]
fn a_failed_run_keeps_its_error_and_every_cause_in_its_row() {
    // The ankle with the surrogate as the plant, its nets refusing any input outside their
    // box, and the bag allowed past the data: a 95 kPa cap and an air budget at the nets' top.
    // At 1.9 s the gauge reads more than Net_C was fitted on. The row must say where, and
    // why, down to the net's own words.
    let text = r#"
base = "ankle_45kg"
[axes]
plant = ["bench"]
"nets.outside_policy" = ["error"]
cap_kpa = [95.0]
"actuators.0.max_air_g" = [9.9]
"#;
    let sweep = Sweep::from_text(text, None, "fail.toml").unwrap();
    let dir = scratch("failed-row");
    let report = run_sweep(&sweep, &dir, Shard::ALL, 1, false, &|_, _| {}).unwrap();
    let row = report.table.rows[0].cells.join(",");
    for part in [
        "error",
        "at t = 1.900 s",
        "the estimator of the actuator on 'ankle'",
        "input pressure_kpa = ",
        "is outside the net's confidence box",
    ] {
        assert!(row.contains(part), "expected '{part}' in: {row}");
    }
}
