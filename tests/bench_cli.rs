//! `softleg bench` from the outside: the files it writes, the calibration it reports, and how
//! it refuses bad input.

// Helpers outside #[test] functions: a failed set-up step should fail the test loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{assert_refused, scratch, softleg};

#[test]
fn same_seed_gives_the_same_bytes() {
    let dir = scratch("seed");
    let (a, b, c) = (dir.join("a.csv"), dir.join("b.csv"), dir.join("c.csv"));
    for (path, seed) in [(&a, "7"), (&b, "7"), (&c, "8")] {
        let out = softleg(&["bench", "--out", path.to_str().unwrap(), "--seed", seed]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let (a, b, c) = (
        std::fs::read(a).unwrap(),
        std::fs::read(b).unwrap(),
        std::fs::read(c).unwrap(),
    );
    assert_eq!(a, b);
    assert_ne!(a, c);
    let text = String::from_utf8(a).unwrap();
    assert!(text.starts_with(
        "time_s,flow_dm3_s,p_gauge_kpa,p_atm_kpa,temp_c,angle_deg,torque_nm,mass_g\n"
    ));
    assert_eq!(
        text.lines().count(),
        129,
        "header and the paper's 128 samples"
    );
    // What it wrote passes its own check.
    let dir_csv = dir.join("a.csv");
    let out = softleg(&["bench", "check", "--data", dir_csv.to_str().unwrap()]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("128 samples"));
}

#[test]
fn point_reports_the_calibration_as_json() {
    // The paper's knee at the end of stage 1: 40 deg, 60 N m -> 2.23 g, 51 kPa (Sec. 4.4).
    let out = softleg(&[
        "bench",
        "point",
        "--angle-deg",
        "40",
        "--torque-nm",
        "60",
        "--json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (m, p) = (
        v["mass_g"].as_f64().unwrap(),
        v["pressure_kpa"].as_f64().unwrap(),
    );
    assert!((m - 2.23).abs() < 0.223, "mass {m} g");
    assert!((p - 51.0).abs() < 5.1, "pressure {p} kPa");
}

#[test]
fn bad_input_is_refused_on_one_line() {
    let dir = scratch("bad");
    let csv = dir.join("x.csv");
    let csv = csv.to_str().unwrap();
    assert_refused(&["bench", "--frobnicate"], "--frobnicate");
    assert_refused(&["bench", "--out", csv, "--samples", "-5"], "--samples");
    assert_refused(&["bench", "--out", csv, "--samples", "many"], "many");
    assert_refused(&["bench", "--out", csv, "--samples", "3"], "samples");
    assert_refused(
        &["bench", "--out", csv, "--noise-scale", "-1"],
        "--noise-scale",
    );
    assert_refused(&["bench"], "--out");
    // A directory where the file should go: the path is named.
    let blocked = dir.join("plain-file");
    std::fs::write(&blocked, "x").unwrap();
    let under = blocked.join("log.csv");
    assert_refused(&["bench", "--out", under.to_str().unwrap()], "plain-file");
    assert_refused(
        &["bench", "point", "--angle-deg", "500", "--torque-nm", "1"],
        "bending angle",
    );
    assert_refused(
        &["bench", "check", "--data", "/definitely/not/here.csv"],
        "/definitely/not/here.csv",
    );
    let broken = dir.join("broken.csv");
    std::fs::write(&broken, "time_s,flow_dm3_s,p_gauge_kpa,p_atm_kpa,temp_c,angle_deg,torque_nm,mass_g\n0,0,1,101,25,60,0,x\n")
        .unwrap();
    assert_refused(
        &["bench", "check", "--data", broken.to_str().unwrap()],
        "line 2, column mass_g",
    );
}
