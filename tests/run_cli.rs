//! `softleg run` from outside: the paper's closed-form scenarios against the paper's numbers,
//! byte-identical reruns, and one-line refusals of bad scenario files.

// Helpers outside #[test] functions: a failed set-up step should fail the test loudly.
#![allow(clippy::unwrap_used)]

mod common;

use common::{assert_refused, scratch, softleg};
use serde_json::Value;

fn run(args: &[&str], name: &str, tag: &str) -> Value {
    let dir = scratch(tag);
    let out = dir.to_str().unwrap();
    let mut all = vec!["run"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", out]);
    let o = softleg(&all);
    assert!(
        o.status.success(),
        "{all:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(dir.join(format!("{name}.summary.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing or null in {v}"))
}

fn within(got: f64, paper: f64, rel: f64, what: &str) {
    assert!(
        (got - paper).abs() <= rel * paper.abs(),
        "{what}: {got:.3} vs the paper's {paper} (tolerance {:.0} %)",
        rel * 100.0
    );
}

#[test]
fn closed_form_ankle_reproduces_the_papers_operating_points() {
    // Paper, Sec. 4.3: blocked at 60 deg until 1.6 s with 2.1 g and 23.7 kPa; 86 deg with
    // 2.8 g and 27.1 kPa at the end.
    let s = run(
        &["scenarios/ankle_45kg.toml", "--load", "closed-form"],
        "ankle_45kg",
        "ankle-cf",
    );
    let a = &s["actuators"]["ankle"];
    assert!((num(a, "final_angle_deg") - 86.0).abs() <= 1.0, "{a}");
    within(num(a, "final_mass_g"), 2.8, 0.15, "final mass");
    within(num(a, "final_pressure_kpa"), 27.1, 0.15, "final pressure");
    within(num(a, "stage1_mass_g"), 2.1, 0.20, "end-of-stage-1 mass");
    within(
        num(a, "stage1_pressure_kpa"),
        23.7,
        0.20,
        "end-of-stage-1 pressure",
    );
    assert_eq!(s["completed"], Value::Bool(true));
    assert_eq!(s["load"], "closed-form");
    assert!(s["provenance"]["nets_sha256"]["net_a.json"].is_string());
}

#[test]
fn closed_form_knee_matches_stage_one_then_runs_on_to_its_extension_stop() {
    // Paper, Sec. 4.4: blocked at 40 deg until 1.3 s with 2.23 g and 51 kPa, pressure never above
    // 60 kPa. Past 157.1 deg the load pulls the knee open and a push-only actuator cannot pull it
    // back: the knee ends on the 180 deg stop (see the README), not at 157.1 deg.
    let s = run(
        &["scenarios/knee_45kg.toml", "--load", "closed-form"],
        "knee_45kg",
        "knee-cf",
    );
    let a = &s["actuators"]["knee"];
    within(num(a, "stage1_mass_g"), 2.23, 0.20, "end-of-stage-1 mass");
    within(
        num(a, "stage1_pressure_kpa"),
        51.0,
        0.20,
        "end-of-stage-1 pressure",
    );
    assert!(num(a, "peak_pressure_kpa") < 60.0, "{a}");
    assert!(num(a, "time_to_95_s") < 5.0, "{a}");
    assert!(num(a, "final_angle_deg") > 179.0, "{a}");
    assert_eq!(s["completed"], Value::Bool(true));
}

#[test]
fn estimated_and_measured_feedback_end_within_two_degrees() {
    let est = run(
        &[
            "scenarios/ankle_45kg.toml",
            "--load",
            "closed-form",
            "--feedback",
            "estimated",
        ],
        "ankle_45kg",
        "fb-est",
    );
    let meas = run(
        &[
            "scenarios/ankle_45kg.toml",
            "--load",
            "closed-form",
            "--feedback",
            "measured",
        ],
        "ankle_45kg",
        "fb-meas",
    );
    let f = |s: &Value| num(&s["actuators"]["ankle"], "final_angle_deg");
    assert!(
        (f(&est) - f(&meas)).abs() < 2.0,
        "{} vs {}",
        f(&est),
        f(&meas)
    );
    assert_eq!(meas["feedback"], "measured");
}

#[test]
fn the_same_scenario_gives_byte_identical_series_and_summaries() {
    let dirs = [scratch("det-1"), scratch("det-2")];
    for d in &dirs {
        let o = softleg(&[
            "run",
            "scenarios/squat_to_stand_pid_45kg.toml",
            "--load",
            "closed-form",
            "--out",
            d.to_str().unwrap(),
        ]);
        assert!(o.status.success());
    }
    let read = |d: &std::path::Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    let csv = "squat_to_stand_pid_45kg.csv";
    assert_eq!(read(&dirs[0], csv), read(&dirs[1], csv));
    // The summaries differ only in the wall time.
    let strip = |d: &std::path::Path| {
        let mut v: Value =
            serde_json::from_str(&read(d, "squat_to_stand_pid_45kg.summary.json")).unwrap();
        v["wall_s"] = Value::Null;
        v
    };
    assert_eq!(strip(&dirs[0]), strip(&dirs[1]));
}

#[test]
fn bad_scenarios_are_refused_with_the_field_named() {
    let dir = scratch("bad-scenarios");
    let base = std::fs::read_to_string("scenarios/knee_45kg.toml").unwrap();
    let cases = [
        (
            base.replace("payload_kg = 45.0", "payload_kg = 45.0\nwarp = 1"),
            "line 11: warp: unknown field `warp`",
        ),
        (
            base.replace("duration_s = 16.0\n", ""),
            "missing field `duration_s`",
        ),
        // A value its field's type refuses: the parser names the field and its line.
        (
            base.replace("payload_kg = 45.0", "payload_kg = -3.0"),
            "line 10: payload_kg: must be >= 0, got -3",
        ),
        (
            base.replace(
                "payload_kg = 45.0",
                "payload_kg = 45.0\n[physics]\ndt_s = 0.0",
            ),
            "line 12: physics.dt_s: must be > 0, got 0",
        ),
        (
            base.replace("start_deg = 40.0", "start_deg = 240.0"),
            "line 26: actuators[0].start_deg: must be a bending angle within 0..=180 deg, got 240",
        ),
        (
            base.replace(
                "kd_dm3_min_s_per_deg = 0.1 }",
                "kd_dm3_min_s_per_deg = -0.1 }",
            ),
            "line 29: actuators[0].pid.kd_dm3_min_s_per_deg: must be >= 0, got -0.1",
        ),
        (
            base.replace("error_scale = 0.0", "error_scale = -1.0"),
            "line 17: sensors.error_scale: must be >= 0, got -1",
        ),
        (
            base.replace(
                "error_scale = 0.0",
                "[sensors.flow_dm3_s]\ngain_bound = 0.03\noffset_bound = 0.01\nnoise_sd = 0.005",
            ),
            "sensors.flow_dm3_s: missing field `resolution`",
        ),
        // Between fields: the control period and the time step.
        (
            base.replace(
                "payload_kg = 45.0",
                "payload_kg = 45.0\n[physics]\ndt_s = 0.03",
            ),
            "control.period_s: 0.05 s is not a whole number of physics steps of 0.03 s",
        ),
        (
            base.replace("target_deg = 157.1", "target_deg = 200.0"),
            "actuators[0].command.target_deg",
        ),
        (base.replace("\"step\"", "\"jump\""), "jump"),
        // The paper-mode readings: a stop above the lower one, a range that is one, a sign
        // the actuator knows.
        (
            format!("{base}[actuators.closed_form]\nupper_stop_deg = 30.0\n"),
            "actuators[0].closed_form.upper_stop_deg: 30 deg is not above the start angle and the lower stop (40 deg)",
        ),
        (
            format!("{base}[actuators.closed_form]\nload_range_deg = [157.1, 40.0]\n"),
            "actuators[0].closed_form.load_range_deg: [157.1, 40] deg is not a range",
        ),
        (
            format!("{base}[actuators.closed_form]\ntorque = \"pull\"\n"),
            "actuators[0].closed_form.torque: unknown variant `pull`, expected `push-only` or `signed`",
        ),
        // The older gain keys beside a control table: the message names the new key.
        (
            base.replace("pid = {", "control = { kind = \"pid\" }\npid = {"),
            "set control.kp_dm3_min_per_deg (and the other gains) instead of pid",
        ),
        (
            base.replace("pid = {", "control = { kind = \"fuzzy\" }\npid = {"),
            "fuzzy",
        ),
    ];
    assert_files_refused(&dir, "bad", &cases);
    assert_refused(&["run", "no/such/file.toml"], "no/such/file.toml");
    // A flag's value is refused by its type, naming the flag.
    assert_refused(
        &["run", "scenarios/knee_45kg.toml", "--dt-s", "-1"],
        "'--dt-s <DT_S>': must be > 0, got -1",
    );
}

/// Writes each scenario text into `dir` and runs it: each must be refused with its message.
fn assert_files_refused(dir: &std::path::Path, stem: &str, cases: &[(String, &str)]) {
    for (k, (text, expected)) in cases.iter().enumerate() {
        let path = dir.join(format!("{stem}{k}.toml"));
        std::fs::write(&path, text).unwrap();
        assert_refused(
            &[
                "run",
                path.to_str().unwrap(),
                "--out",
                dir.to_str().unwrap(),
            ],
            expected,
        );
    }
}

#[test]
fn the_protocols_conditions_are_refused_with_the_field_named() {
    let dir = scratch("bad-protocol");
    // The protocol: a condition twice, none, or one without the device for a wearer who does
    // not move by itself.
    let human = std::fs::read_to_string("scenarios/squat_human_45kg.toml").unwrap();
    let cases = [
        (
            human.replace(
                "conditions = [\"no-exo\", \"zero-torque\", \"assist\"]",
                "conditions = [\"no-exo\", \"no-exo\"]",
            ),
            "protocol.conditions[1]: \"no-exo\" is listed twice",
        ),
        (
            human.replace(
                "conditions = [\"no-exo\", \"zero-torque\", \"assist\"]",
                "conditions = []",
            ),
            "protocol.conditions: no condition to run",
        ),
        (
            human.replace("kind = \"human\"", "kind = \"cooperative\""),
            "protocol.conditions: no-exo and zero-torque need the leg",
        ),
    ];
    assert_files_refused(&dir, "protocol", &cases);
    // The practice: rates the two-state model cannot have, a pacing that stops before it slows,
    // and practice for a wearer who does not learn.
    let with = |table: &str| format!("{human}\n{table}\n");
    let cases = [
        (
            with("[wearer.human.learning]\nslow_retention = 1.5"),
            "wearer.human.learning.slow_retention: a retention is the part kept from one trial to the next, at most 1; got 1.5",
        ),
        (
            with("[wearer.human.learning]\nfast_rate = -0.1"),
            "wearer.human.learning.fast_rate",
        ),
        (
            with("[wearer.human.learning]\ncompression = 200.0"),
            "wearer.human.learning.compression: 200 times the slow process's forgetting (0.008 per trial) leaves a retention of -0.600",
        ),
        (
            with("[wearer.human.pacing]\nslow_lag_deg = 12.0\nstop_lag_deg = 5.0"),
            "wearer.human.pacing.stop_lag_deg: the lag at which the person stops (5 deg) must exceed",
        ),
        (
            human
                .replace("kind = \"human\"", "kind = \"cooperative\"")
                .replace(
                    "conditions = [\"no-exo\", \"zero-torque\", \"assist\"]",
                    "conditions = [\"assist\"]\nhabituation_trials = 5",
                ),
            "protocol.habituation_trials: practice and a naive trial need a wearer who learns",
        ),
    ];
    assert_files_refused(&dir, "practice", &cases);
    assert_refused(
        &["run", "--habituation-trials", "many"],
        "invalid value 'many' for '--habituation-trials <HABITUATION_TRIALS>'",
    );
    assert_refused(
        &[
            "run",
            "scenarios/squat_to_stand_pid_45kg.toml",
            "--conditions",
            "no-exo",
        ],
        "no-exo and zero-torque need the leg",
    );
    assert_refused(
        &["run", "--conditions", "fast"],
        "invalid value 'fast' for '--conditions <CONDITIONS>'",
    );
}

#[test]
fn estimate_replays_a_bench_log_through_the_estimator() {
    let dir = scratch("estimate");
    let out = dir.join("est.csv");
    // A short session of the paper's protocol (128 rows, 6.4 s): the replay integrates the mass
    // from the flow column alone, with no re-anchoring, as a controller would.
    let data = dir.join("paper.csv");
    let o = softleg(&["bench", "--out", data.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = softleg(&[
        "estimate",
        "--data",
        data.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("time_s,mass_estimate_g,angle_estimate_deg")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 128);
    // Net_C's held-out RMS on its own session is near 1.1 deg; this session's sensors are the
    // shipped session's (the same seed), so the replay lands close to that.
    let rms = (rows.iter().map(|r| r[6] * r[6]).sum::<f64>() / rows.len() as f64).sqrt();
    assert!(rms < 1.5, "angle error RMS {rms}");
    assert_refused(
        &[
            "estimate",
            "--data",
            "no_such.csv",
            "--out",
            out.to_str().unwrap(),
        ],
        "no_such.csv",
    );
}

#[test]
fn multibody_squat_to_stand_completes_with_the_45_kg_payload() {
    // On the Rapier leg, both actuators under estimated feedback, the wearer balancing at the
    // hip and assisting on the actuated joints.
    let s = run(
        &["scenarios/squat_to_stand_pid_45kg.toml"],
        "squat_to_stand_pid_45kg",
        "sts-mb",
    );
    assert_eq!(s["load"], "multibody");
    assert_eq!(s["feedback"], "estimated");
    assert_eq!(s["payload_kg"].as_f64(), Some(45.0));
    assert_eq!(s["completed"], Value::Bool(true), "{s}");
    for (joint, target) in [("knee", 157.1), ("ankle", 82.01)] {
        let a = &s["actuators"][joint];
        // Held within the 2 deg band at completion; by the end the sensors' drawn errors may
        // have carried a joint a little further (over seeds 0-19 the ankle ends at 77.5 to 82.6 deg).
        assert!(
            (num(a, "final_angle_deg") - target).abs() <= 2.5,
            "{joint}: {a}"
        );
        // The actuators lift: positive work, and a real part of the joint torque.
        assert!(num(a, "actuator_work_j") > 5.0, "{joint}: {a}");
        assert!(num(a, "actuator_share") > 0.3, "{joint}: {a}");
    }
    // The same with the true angle fed back ends within 2 deg.
    let m = run(
        &[
            "scenarios/squat_to_stand_pid_45kg.toml",
            "--feedback",
            "measured",
        ],
        "squat_to_stand_pid_45kg",
        "sts-mb-meas",
    );
    assert_eq!(m["completed"], Value::Bool(true));
    for joint in ["knee", "ankle"] {
        let (e, t) = (
            num(&s["actuators"][joint], "final_angle_deg"),
            num(&m["actuators"][joint], "final_angle_deg"),
        );
        assert!((e - t).abs() < 2.0, "{joint}: {e} vs {t}");
    }
}

#[test]
fn a_run_writes_its_recording_unless_told_not_to() {
    let dir = scratch("rrd");
    let out = dir.to_str().unwrap();
    let rrd = dir.join("ankle_45kg.rrd");
    let o = softleg(&[
        "run",
        "scenarios/ankle_45kg.toml",
        "--load",
        "closed-form",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let contents = softleg_record::Contents::read(&rrd).unwrap();
    assert_eq!(contents.scalars["plots/ankle/angle/true"].len(), 1601);
    // Closed-form mode has the load and no leg.
    assert!(contents.scalars.contains_key("plots/ankle/torque/load"));
    assert!(!contents.entities.contains_key("world/foot/tibia"));
    assert!(dir.join("ankle_45kg.png").exists());
    std::fs::remove_file(&rrd).unwrap();
    let o = softleg(&[
        "run",
        "scenarios/ankle_45kg.toml",
        "--load",
        "closed-form",
        "--no-rrd",
        "--out",
        out,
    ]);
    assert!(o.status.success());
    assert!(!rrd.exists());
    assert_refused(
        &[
            "run",
            "scenarios/ankle_45kg.toml",
            "--rrd-period-ms",
            "0",
            "--out",
            out,
        ],
        "--rrd-period-ms",
    );
}

#[test]
fn streaming_to_an_absent_viewer_gives_up_within_its_bounded_wait() {
    // Nothing listens on port 9: the run still writes its files, then reports that no viewer
    // took the data, after at most about twice the timeout, and never hangs.
    let dir = scratch("connect");
    let start = std::time::Instant::now();
    let args = [
        "run",
        "scenarios/ankle_45kg.toml",
        "--load",
        "closed-form",
        "--connect",
        "rerun+http://127.0.0.1:9/proxy",
        "--connect-timeout-s",
        "0.5",
        "--out",
        dir.to_str().unwrap(),
    ];
    assert_refused(&args, "no Rerun viewer took the data");
    let elapsed = start.elapsed().as_secs_f64();
    println!("gave up after {elapsed:.2} s");
    assert!(elapsed < 10.0, "{elapsed} s");
    assert!(dir.join("ankle_45kg.summary.json").exists());
    assert!(!dir.join("ankle_45kg.rrd").exists());
    assert_refused(
        &[
            "run",
            "--connect-timeout-s",
            "-1",
            "--out",
            dir.to_str().unwrap(),
        ],
        "--connect-timeout-s",
    );
}

#[test]
fn sweep_runs_a_small_grid_and_refuses_a_bad_file() {
    let dir = scratch("sweep");
    let file = dir.join("small.toml");
    std::fs::write(
        &file,
        "base = \"ankle_45kg\"\n[axes]\nload = [\"closed-form\"]\npayload_kg = [20.0, 45.0]\ncap_kpa = [30.0, 72.0]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = softleg(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("4 points; ran 4"), "{stdout}");
    assert!(stdout.contains("cap 72 kPa: 45 kg"), "{stdout}");
    assert!(out.join("heatmap_completed.png").exists());
    let rows = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(rows.lines().count(), 5);
    // Not a terminal: no progress bar on stderr.
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::write(&file, "base = \"ankle_45kg\"\n[axes]\npayload_kg = []\n").unwrap();
    assert_refused(
        &[
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        "axes.payload_kg",
    );
    assert_refused(
        &[
            "sweep",
            "scenarios/sweep_payload_pressure.toml",
            "--out",
            out.to_str().unwrap(),
            "--shard",
            "2/2",
        ],
        "0 <= I < N",
    );
}
