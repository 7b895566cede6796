//! `softleg statics` from the outside.

// Helpers outside #[test] functions: a failed set-up step should fail the test loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{assert_refused, softleg};

#[test]
fn statics_json_gives_each_joint_beside_the_closed_form() {
    let out = softleg(&[
        "statics",
        "--knee-deg",
        "40",
        "--ankle-deg",
        "60",
        "--massless-segments",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let joints = &v["joints"];
    for name in ["ankle", "knee", "hip"] {
        assert!(
            joints[name]["q_rad"].is_f64() && joints[name]["tau_nm"].is_f64(),
            "{name}: {joints}"
        );
    }
    // The paper's deepest squat with 45 kg: knee 54.7 N m (Sec. 4.4), ankle 21.2 N m (Eq. 30).
    let knee = joints["knee"]["tau_nm"].as_f64().unwrap();
    let ankle = joints["ankle"]["tau_nm"].as_f64().unwrap();
    assert!((knee - 54.7).abs() < 0.55, "knee {knee}");
    assert!((ankle + 21.2).abs() < 0.55, "ankle {ankle}");
    assert!((joints["knee"]["q_rad"].as_f64().unwrap() + 140f64.to_radians()).abs() < 1e-9);
    assert_eq!(v["centre_of_pressure_on_foot"], true);
    // A heavier payload scales the load.
    let out = softleg(&[
        "statics",
        "--knee-deg",
        "40",
        "--ankle-deg",
        "60",
        "--massless-segments",
        "--payload-kg",
        "90",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let knee90 = v["joints"]["knee"]["tau_nm"].as_f64().unwrap();
    assert!((knee90 / knee - 2.0).abs() < 0.01, "{knee90} vs {knee}");
}

#[test]
fn statics_refuses_bad_input_on_one_line() {
    for (args, expected) in [
        (
            vec!["statics", "--knee-deg", "20", "--ankle-deg", "60"],
            "--knee-deg 20",
        ),
        (
            vec!["statics", "--knee-deg", "90", "--ankle-deg", "130"],
            "--ankle-deg 130",
        ),
        (
            vec![
                "statics",
                "--knee-deg",
                "90",
                "--ankle-deg",
                "70",
                "--payload-kg",
                "-3",
            ],
            "--payload-kg",
        ),
        (
            vec![
                "statics",
                "--knee-deg",
                "90",
                "--ankle-deg",
                "70",
                "--urdf",
                "/no/leg.urdf",
            ],
            "/no/leg.urdf",
        ),
        (vec!["statics", "--ankle-deg", "70"], "--knee-deg"),
    ] {
        assert_refused(&args, expected);
    }
}
