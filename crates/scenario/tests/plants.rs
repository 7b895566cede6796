//! The plant options: the calibrated surrogate as the plant (the nets then only estimate) and
//! the paper's backward-difference form.
#![allow(clippy::unwrap_used)]

use softleg_actuator::Prediction;
use softleg_scenario::{Feedback, LoadMode, PlantKind, Scenario};

fn ankle_closed_form() -> Scenario {
    let mut s = Scenario::shipped("ankle_45kg").unwrap();
    s.edit(|f| f.load = LoadMode::ClosedForm).unwrap();
    s
}

#[test]
fn the_surrogate_as_plant_still_reaches_the_ankle_target_on_estimated_feedback() {
    let mut s = ankle_closed_form();
    s.edit(|f| f.plant = Some(PlantKind::Bench)).unwrap();
    let out = s.run().unwrap();
    let a = &out.summary.actuators["ankle"];
    assert!(out.summary.completed);
    // The loop holds the estimate on 86 deg; the true angle is off by Net_C's own error there
    // (its held-out RMS is 1.2 deg, its worst 2.8 deg).
    assert!((a.final_angle_deg - 86.0).abs() < 2.0, "{a:?}");
    // The nets estimate a plant they were fitted to, read through the bench's own gauge and
    // flow meter: over the run the estimate stays within a degree RMS.
    assert!(a.rms_estimate_error_deg < 1.0, "{a:?}");
}

#[test]
fn the_backward_difference_form_changes_the_ankle_run_by_little() {
    // At a 2 ms physics step the one-step extrapolation of Eq. 14-15 is a small correction.
    let direct = ankle_closed_form().run().unwrap();
    let mut s = ankle_closed_form();
    s.edit(|f| f.nets.prediction = Prediction::BackwardDifference)
        .unwrap();
    let bd = s.run().unwrap();
    let (a, b) = (
        &direct.summary.actuators["ankle"],
        &bd.summary.actuators["ankle"],
    );
    assert!(
        (a.final_angle_deg - b.final_angle_deg).abs() < 0.5,
        "{a:?} {b:?}"
    );
    assert!((a.peak_pressure_kpa - b.peak_pressure_kpa).abs() < 0.5);
    assert_ne!(
        direct.series.to_csv(),
        bd.series.to_csv(),
        "the option must do something"
    );
}

#[test]
fn on_the_leg_the_surrogate_plant_stands_up_with_either_feedback() {
    // The harder test: the physical surrogate on the Rapier leg, the nets only estimating,
    // through the bench's own flow meter and gauge (the default sensors, seed 0).
    let mut s = Scenario::shipped("squat_to_stand_pid_45kg").unwrap();
    s.edit(|f| f.plant = Some(PlantKind::Bench)).unwrap();
    s.edit(|f| f.feedback = Feedback::Measured).unwrap();
    let out = s.run().unwrap();
    assert!(out.summary.completed, "{:?}", out.summary.events);
    // On the estimate too, with the estimator's states inside the nets' training hull for all
    // but 5 % of its samples at each joint: the run's limits keep the valve inside the data.
    s.edit(|f| f.feedback = Feedback::Estimated).unwrap();
    let est = s.run().unwrap();
    assert!(est.summary.completed, "{:?}", est.summary.events);
    for (joint, a) in &est.summary.actuators {
        let outside = a.estimator_outside_hull_pct.unwrap();
        assert!(outside <= 5.0, "{joint}: {outside} % outside the hull");
        assert!(a.rms_estimate_error_deg < 3.0, "{joint}: {a:?}");
    }
}

#[test]
fn no_shipped_scenario_errors_with_either_plant_feedback_or_load() {
    // Every shipped scenario in every combination runs to its end: the surrogate is held inside
    // its domain at the joint stops (the knee once ran past 180 deg at 8.21 s on the bench
    // plant), and the valve inside the nets' data.
    for name in softleg_scenario::shipped::SCENARIOS.map(|s| s.0) {
        for load in [LoadMode::Multibody, LoadMode::ClosedForm] {
            for plant in [PlantKind::Nn, PlantKind::Bench] {
                for feedback in [Feedback::Estimated, Feedback::Measured] {
                    let mut s = Scenario::shipped(name).unwrap();
                    let edited = s.edit(|f| {
                        f.load = load;
                        f.plant = Some(plant);
                        f.feedback = feedback;
                    });
                    // The human wearer lives on the leg: no closed-form variant.
                    if load == LoadMode::ClosedForm && edited.is_err() {
                        continue;
                    }
                    edited.unwrap();
                    if let Err(e) = s.run() {
                        panic!(
                            "{name} {load:?} {plant:?} {feedback:?}: {}",
                            softleg_units::toml_file::one_line(&e)
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn a_file_that_names_no_plant_gets_the_surrogate_on_the_leg_and_the_nets_in_closed_form() {
    // The shipped files name no plant: what plays the bag follows the load mode, and a file's
    // (or the command line's) `plant` wins over it.
    let text = "duration_s = 0.2\npayload_kg = 45.0\n[[actuators]]\njoint = \"knee\"\n\
                start_deg = 40.0\ncommand = { kind = \"step\", target_deg = 157.1 }\n";
    let plant_of = |extra: &str, load: LoadMode| {
        let mut s = Scenario::from_text(&format!("{extra}{text}"), "p", None, "p.toml").unwrap();
        s.edit(|f| f.load = load).unwrap();
        let out = s.run().unwrap();
        // The summary reports the plant that ran, and only the nets' plant counts evaluations.
        let evals = out.summary.actuators["knee"].plant_evals;
        (out.summary.plant, evals > 0)
    };
    assert_eq!(plant_of("", LoadMode::Multibody), (PlantKind::Bench, false));
    assert_eq!(plant_of("", LoadMode::ClosedForm), (PlantKind::Nn, true));
    assert_eq!(
        plant_of("plant = \"nn\"\n", LoadMode::Multibody),
        (PlantKind::Nn, true)
    );
    assert_eq!(
        plant_of("plant = \"bench\"\n", LoadMode::ClosedForm),
        (PlantKind::Bench, false)
    );
}
