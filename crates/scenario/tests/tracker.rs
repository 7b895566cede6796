//! The alpha-beta tracker on the estimated angle (`[control.tracker]`), side by side with the
//! estimator without it on the same movement and seed: it takes the gauge's noise off the angle
//! near standing, and gains it cannot run with are refused naming the key.
#![allow(clippy::unwrap_used)]

use softleg_scenario::file::TrackerSpec;
use softleg_scenario::{Scenario, Summary};

/// One trial of the main job's assisted squat (no practice: the estimate is the point here).
fn main_job(tracker: Option<TrackerSpec>) -> Summary {
    let mut s = Scenario::shipped("squat_to_stand_45kg").unwrap();
    s.edit(|f| f.control.tracker = tracker).unwrap();
    s.run().unwrap().summary
}

#[test]
fn the_tracker_takes_the_gauge_noise_off_the_standing_knee() {
    let without = main_job(None);
    let with = main_job(Some(TrackerSpec {
        alpha: 0.5,
        beta: 0.1,
    }));
    for joint in ["knee", "ankle"] {
        let (a, b) = (&without.actuators[joint], &with.actuators[joint]);
        println!(
            "{joint}: RMS {:.2} -> {:.2} deg, worst {:.2} -> {:.2} deg",
            a.rms_estimate_error_deg,
            b.rms_estimate_error_deg,
            a.max_estimate_error_deg,
            b.max_estimate_error_deg
        );
        // Held white noise keeps 0.38 of its variance (0.62 of its sd) through these gains;
        // the estimate's error is more than noise, so ask for a tenth off its RMS.
        assert!(
            b.rms_estimate_error_deg < 0.9 * a.rms_estimate_error_deg,
            "{joint}: {b:?} against {a:?}"
        );
    }
    // The knee's worst sample is a noise spike at standing, where a kPa is 7 deg.
    let (a, b) = (&without.actuators["knee"], &with.actuators["knee"]);
    assert!(b.max_estimate_error_deg < a.max_estimate_error_deg - 1.0);
}

#[test]
fn gains_the_tracker_cannot_run_with_are_refused_naming_the_key() {
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/knee_45kg.toml"),
    )
    .unwrap();
    for (table, key) in [
        ("alpha = 1.5\nbeta = 0.1", "control.tracker.alpha"),
        ("alpha = 0.5\nbeta = 2.0", "control.tracker.beta"),
    ] {
        let text = format!("{base}\n[control.tracker]\n{table}\n");
        let e = Scenario::from_text(&text, "k", None, "k.toml").unwrap_err();
        let line = softleg_units::toml_file::one_line(&e);
        assert!(line.contains(key), "{line}");
    }
}
