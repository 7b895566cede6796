//! `softleg coverage` from outside: a run inside a bench log's hull, a run partly beyond it
//! (counted against the run's own columns), and one-line refusals of bad input.

// Helpers outside #[test] functions: a failed set-up step should fail the test loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};

use common::{assert_refused, scratch, softleg};
use serde_json::Value;

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The knee scenario's time series, written into `dir`.
fn knee_run(dir: &Path) -> PathBuf {
    let out = softleg(&[
        "run",
        "scenarios/knee_45kg.toml",
        "--no-rrd",
        "--no-png",
        "--out",
        path(dir),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir.join("knee_45kg.csv")
}

/// A bench log whose training rows are the corners of the rectangle `mass_g` x `pressure_kpa`
/// and of `mass_g` x `angle_deg` (row 4, held out of training, is at their centre).
fn rectangle_log(file: &Path, mass_g: [f64; 2], pressure_kpa: [f64; 2], angle_deg: [f64; 2]) {
    let [m0, m1] = mass_g;
    let ([p0, p1], [a0, a1]) = (pressure_kpa, angle_deg);
    let corners = [
        (m0, p0, a0),
        (m1, p0, a0),
        (m1, p1, a1),
        (m0, p1, a1),
        ((m0 + m1) / 2.0, (p0 + p1) / 2.0, (a0 + a1) / 2.0),
    ];
    let mut text =
        "time_s,flow_dm3_s,p_gauge_kpa,p_atm_kpa,temp_c,angle_deg,torque_nm,mass_g\n".to_string();
    for (k, (m, p, a)) in corners.iter().enumerate() {
        text += &format!(
            "{:.3},0.1,{p},101.325,25.0,{a},{},{m}\n",
            0.05 * k as f64,
            k
        );
    }
    std::fs::write(file, text).unwrap();
}

fn coverage_json(run: &Path, data: &Path) -> Value {
    let out = softleg(&[
        "coverage",
        "--run",
        path(run),
        "--data",
        path(data),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// A column of the run's CSV, read here independently of the command.
fn column(run: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(run).unwrap();
    let mut lines = text.lines();
    let k = lines
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == name)
        .unwrap();
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

fn count(v: &Value) -> (u64, u64) {
    (v["outside"].as_u64().unwrap(), v["total"].as_u64().unwrap())
}

#[test]
fn a_run_inside_the_log_has_nothing_outside() {
    let dir = scratch("coverage-inside");
    let run = knee_run(&dir);
    let wide = dir.join("wide.csv");
    rectangle_log(&wide, [0.0, 10.0], [-60.0, 100.0], [0.0, 200.0]);
    let report = coverage_json(&run, &wide);
    let states = column(&run, "time_s").len() as u64;
    assert_eq!(report["states"].as_u64(), Some(states));
    assert_eq!(report["training_rows"].as_u64(), Some(4));
    let joints = report["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 1);
    assert_eq!(joints[0]["joint"], "knee");
    for test in [
        "estimator_mass_pressure",
        "plant_mass_angle",
        "plant_mass_pressure",
    ] {
        let c = &joints[0][test];
        assert_eq!(count(c), (0, states), "{test}: {c}");
        assert_eq!(c["outside_span"], Value::Array(vec![]), "{test}");
    }
}

#[test]
fn states_beyond_the_log_are_counted_and_spanned() {
    let dir = scratch("coverage-outside");
    let run = knee_run(&dir);
    // Every pressure and angle of the run, but air masses only up to 2 g.
    let narrow = dir.join("narrow.csv");
    let limit_g = 2.0;
    rectangle_log(&narrow, [0.0, limit_g], [-60.0, 100.0], [0.0, 200.0]);
    let report = coverage_json(&run, &narrow);
    let knee = &report["joints"][0];
    for (test, mass_column) in [
        ("estimator_mass_pressure", "knee_mass_estimate_g"),
        ("plant_mass_angle", "knee_mass_g"),
        ("plant_mass_pressure", "knee_mass_g"),
    ] {
        let mass = column(&run, mass_column);
        assert!(
            mass.iter().all(|m| (m - limit_g).abs() > 1e-6),
            "a state on the edge"
        );
        let beyond: Vec<f64> = mass.iter().copied().filter(|m| *m > limit_g).collect();
        assert!(
            !beyond.is_empty() && beyond.len() < mass.len(),
            "the knee run crosses 2 g"
        );
        let c = &knee[test];
        assert_eq!(count(c), (beyond.len() as u64, mass.len() as u64), "{test}");
        let percent = 100.0 * beyond.len() as f64 / mass.len() as f64;
        assert!((c["percent_outside"].as_f64().unwrap() - percent).abs() < 1e-9);
        let span = &c["outside_span"][0];
        assert_eq!(span["name"], "mass_g");
        let max = beyond.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = beyond.iter().copied().fold(f64::INFINITY, f64::min);
        // (serde_json may read a number back an ulp away.)
        let near = |key: &str, v: f64| (span[key].as_f64().unwrap() - v).abs() < 1e-12;
        assert!(near("min", min) && near("max", max), "{test}: {span}");
    }

    // A real bench session: the table names each test, and the knee's extension past the
    // bench's hold angles at low mass is outside its hull.
    let bench = dir.join("bench.csv");
    assert!(softleg(&["bench", "--out", path(&bench)]).status.success());
    let out = softleg(&["coverage", "--run", path(&run), "--data", path(&bench)]);
    assert!(out.status.success());
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("103 training rows"), "{table}");
    let row = table
        .lines()
        .find(|l| l.starts_with("| knee | plant: mass_g, angle_deg | mass_g, angle_deg |"))
        .unwrap_or_else(|| panic!("{table}"));
    let outside: u64 = row.split('|').nth(4).unwrap().trim().parse().unwrap();
    assert!(outside > 0, "{row}");
}

#[test]
fn bad_input_is_refused_on_one_line() {
    let dir = scratch("coverage-bad");
    let run = knee_run(&dir);
    let bench = dir.join("bench.csv");
    assert!(softleg(&["bench", "--out", path(&bench)]).status.success());
    let refuse = |run: &Path, data: &Path, expected: &str| {
        assert_refused(
            &["coverage", "--run", path(run), "--data", path(data)],
            expected,
        );
    };
    refuse(Path::new("/no/run.csv"), &bench, "cannot read /no/run.csv");
    refuse(
        &run,
        Path::new("/no/bench.csv"),
        "/no/bench.csv: No such file",
    );
    // A bench log is no run, and a run is no bench log.
    refuse(&bench, &bench, "no actuator columns (JOINT_mass_g, ...)");
    refuse(&run, &run, "missing column flow_dm3_s");
    // A run without the estimator's mass.
    let text = std::fs::read_to_string(&run).unwrap();
    let cut = dir.join("cut.csv");
    std::fs::write(
        &cut,
        text.replacen("knee_mass_estimate_g", "knee_mass_guess_g", 1),
    )
    .unwrap();
    refuse(&cut, &bench, "cut.csv: missing column knee_mass_estimate_g");
    // Two rows of a bench log span no area.
    let short = dir.join("short.csv");
    let log = std::fs::read_to_string(&bench).unwrap();
    std::fs::write(&short, log.lines().take(3).collect::<Vec<_>>().join("\n")).unwrap();
    refuse(
        &run,
        &short,
        "short.csv: its training rows: training data: the inputs [\"mass_g\", \"pressure_kpa\"] have no convex hull: 2 points",
    );
    // A cell that is not a number: the first row's knee_mass_g.
    let garbled = dir.join("garbled.csv");
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let column = lines[0]
        .split(',')
        .position(|c| c == "knee_mass_g")
        .unwrap();
    let mut cells: Vec<&str> = lines[1].split(',').collect();
    cells[column] = "zero";
    lines[1] = cells.join(",");
    std::fs::write(&garbled, lines.join("\n") + "\n").unwrap();
    refuse(
        &garbled,
        &bench,
        "garbled.csv: line 2, column knee_mass_g: 'zero' is not a number",
    );
}

/// The shipped bench protocol covers what the shipped torque-assist scenarios do with the bags
/// on the leg: with the physical surrogate as the plant (the nets only estimate, as on a real
/// controller), at most 1 % of each joint's estimator states (estimated mass, measured
/// pressure) and of its true states lie outside the shipped log's hulls.
#[test]
fn the_shipped_bench_log_covers_the_shipped_scenarios_on_the_leg() {
    let dir = scratch("coverage-shipped");
    let data = PathBuf::from("assets/bench/bench.csv");
    for name in ["squat_to_stand_45kg", "squat_cycles_45kg"] {
        let out = softleg(&[
            "run",
            name,
            "--plant",
            "bench",
            "--no-rrd",
            "--no-png",
            "--out",
            path(&dir),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report = coverage_json(&dir.join(format!("{name}.csv")), &data);
        let joints = report["joints"].as_array().unwrap();
        assert_eq!(joints.len(), 2, "{name}: knee and ankle");
        for joint in joints {
            for of in [
                "estimator_mass_pressure",
                "plant_mass_angle",
                "plant_mass_pressure",
            ] {
                let (outside, total) = count(&joint[of]);
                assert!(total > 200, "{name} {}: {total} states", joint["joint"]);
                assert!(
                    outside * 100 <= total,
                    "{name} {} {of}: {outside} of {total} outside the shipped log's hull",
                    joint["joint"]
                );
            }
        }
    }
}
