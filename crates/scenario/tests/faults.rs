//! Faults injected into a run: the run stays the healthy one up to the onset, bit for bit; the
//! box finds what changed the device and says so in the summary, the events and the CSV; a
//! fault it cannot find is reported as missed; a hole's air is in the ledger; bad fault entries
//! are refused with the field named. (The per-kind detection figures are the fault sweep's,
//! `scenarios/sweep_faults.toml`; the monitor's own cases are in `softleg_actuator::monitor`.)
#![allow(clippy::unwrap_used, clippy::expect_used)]

use softleg_scenario::file::{FaultKind, FaultSpec, Phase};
use softleg_scenario::{Condition, Level, RunOutput, Scenario, ScenarioFile};

/// The shipped fault scenario, the person naive (no practice, to keep the test short), the
/// device's run only, with its fault replaced by `fault` (none: healthy).
fn scenario(fault: Option<FaultSpec>) -> Scenario {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/faults_squat_45kg.toml"),
    )
    .unwrap();
    let mut s = Scenario::from_text(&text, "faults", None, "faults_squat_45kg.toml").unwrap();
    s.edit(|f: &mut ScenarioFile| {
        f.protocol.conditions = vec![Condition::Assist];
        f.protocol.habituation_trials = Some(0);
        f.faults = fault.into_iter().collect();
    })
    .unwrap();
    s
}

fn fault(kind: FaultKind, onset: Phase) -> FaultSpec {
    let mut spec: FaultSpec = toml::from_str(&format!(
        "joint = \"knee\"\nkind = \"{}\"\nonset = \"{}\"\n",
        kind.name(),
        onset.name()
    ))
    .unwrap();
    spec.joint = "knee".into();
    spec
}

fn run(s: &Scenario) -> RunOutput {
    s.run_protocol(&mut softleg_scenario::Unobserved)
        .unwrap()
        .runs
        .pop()
        .unwrap()
        .1
}

#[test]
fn before_its_onset_a_faulty_run_is_the_healthy_run_to_the_bit() {
    let healthy = run(&scenario(None));
    let faulty = run(&scenario(Some(fault(FaultKind::FlowStuck, Phase::MidRise))));
    let onset_s = 4.0;
    let t = healthy.series.column("time_s").unwrap();
    let before = t.iter().take_while(|x| **x < onset_s - 1e-9).count();
    assert!(before > 10);
    let n = healthy.series.columns().len();
    // The faulty run has the same columns first, then its fault columns.
    assert_eq!(&faulty.series.columns()[..n], healthy.series.columns());
    for (k, (a, b)) in healthy
        .series
        .rows()
        .iter()
        .zip(faulty.series.rows())
        .take(before)
        .enumerate()
    {
        assert_eq!(
            a[..],
            b[..n],
            "row {k} (t = {} s) differs before the onset",
            t[k]
        );
    }
    // And after it the run is another one.
    assert_ne!(healthy.series.rows().last(), faulty.series.rows().last());
}

#[test]
fn a_stuck_flow_meter_is_found_named_marked_and_answered() {
    let out = run(&scenario(Some(fault(FaultKind::FlowStuck, Phase::MidRise))));
    let safety = out.summary.safety.as_ref().unwrap();
    let r = &safety.faults["knee"];
    assert_eq!(r.kind.as_deref(), Some("flow-stuck"));
    assert_eq!(r.onset_s, Some(4.0));
    let latency = r.latency_s.unwrap();
    assert!((0.0..=0.5).contains(&latency), "latency {latency} s");
    assert_eq!(r.kind_guess.as_deref(), Some("flow-stuck"));
    assert_eq!(r.guessed_right, Some(true));
    assert!(!r.missed && !r.false_alarm);
    assert_eq!(r.response, "hold");
    // No false alarm on the healthy ankle.
    assert!(!safety.faults.contains_key("ankle"));
    // The timeline: the onset (the simulation's mark) and the detection (the box's, ERROR).
    let events = &out.summary.events;
    assert!(events.iter().any(|e| e.level == Level::Warning
        && e.what.starts_with("fault injected: flow-stuck")
        && (e.time_s - 4.0).abs() < 1e-9));
    let found = events
        .iter()
        .find(|e| e.level == Level::Error && e.what.starts_with("fault detected"))
        .unwrap();
    assert_eq!(found.joint, "knee");
    assert!((found.time_s - r.detected_s.unwrap()).abs() < 1e-9);
    // The CSV marks both; the response holds the valve: no command from the detection on.
    let injected = out.series.column("knee_fault_injected").unwrap();
    let detected = out.series.column("knee_fault_detected").unwrap();
    let command = out.series.column("knee_flow_command_dm3_min").unwrap();
    let t = out.series.column("time_s").unwrap();
    for k in 0..t.len() {
        assert_eq!(injected[k] == 1.0, t[k] >= 4.0 - 1e-9, "t = {}", t[k]);
        let found_by_now = t[k] >= r.detected_s.unwrap() - 1e-9;
        assert_eq!(detected[k] == 1.0, found_by_now, "t = {}", t[k]);
        if found_by_now {
            assert_eq!(command[k], 0.0, "hold: the valve is shut at t = {}", t[k]);
        }
    }
}

#[test]
fn a_box_that_never_comes_back_is_reported_as_missed() {
    let mut f = fault(FaultKind::BoxRestart, Phase::MidRise);
    f.outage_s = Some(softleg_units::NonNegative::new(100.0).unwrap());
    let out = run(&scenario(Some(f)));
    let r = &out.summary.safety.as_ref().unwrap().faults["knee"];
    assert_eq!(r.effective_s, Some(4.0));
    assert_eq!(r.detected_s, None);
    assert!(r.missed);
    assert!(out.summary.events.iter().any(|e| e.level == Level::Error
        && e.joint == "knee"
        && e.what.starts_with("fault missed: box-restart")));
}

#[test]
fn the_air_a_puncture_lets_out_is_in_the_ledger() {
    let out = run(&scenario(Some(fault(FaultKind::Puncture, Phase::Hold))));
    let knee = &out.summary.actuators["knee"];
    let safety = out.summary.safety.as_ref().unwrap();
    assert!(knee.air_leaked_g > 0.5, "leaked {} g", knee.air_leaked_g);
    // Two sums of the same leak, kept by the bag's ledger and by the safety report.
    assert!((knee.air_leaked_g - safety.leaked_g["knee"]).abs() < 1e-12);
    assert_eq!(safety.leaked_g["ankle"], 0.0);
    // initial + supplied - drawn - vented - leaked = what the bag holds at the end.
    let balance = knee.air_initial_g + knee.air_supplied_g
        - knee.air_drawn_g
        - knee.air_vented_g
        - knee.air_leaked_g;
    assert!(
        (balance - knee.final_mass_g).abs() < 1e-9,
        "ledger {balance} g against {} g in the bag",
        knee.final_mass_g
    );
}

#[test]
fn a_faulty_run_repeats_to_the_bit() {
    let s = scenario(Some(fault(FaultKind::GaugeSpikes, Phase::MidRise)));
    let (a, b) = (run(&s), run(&s));
    assert_eq!(a.series.to_csv(), b.series.to_csv());
    let strip = |out: &RunOutput| {
        let mut v: serde_json::Value = serde_json::from_str(&out.summary.to_json()).unwrap();
        v["wall_s"] = serde_json::Value::Null;
        v
    };
    assert_eq!(strip(&a), strip(&b));
}

#[test]
fn bad_fault_entries_are_refused_with_their_field() {
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/faults_squat_45kg.toml"),
    )
    .unwrap();
    let with = |entry: &str| {
        let head = base.split("[[faults]]").next().unwrap();
        format!("{head}[[faults]]\n{entry}\n")
    };
    for (entry, field, says) in [
        (
            "joint = \"hip\"\nkind = \"leak\"\nonset_s = 2.0",
            "faults[0].joint",
            "no actuator on joint 'hip'",
        ),
        (
            "joint = \"knee\"\nkind = \"leak\"\ngain = 0.3\nonset_s = 2.0",
            "faults[0].gain",
            "takes area_mm2",
        ),
        (
            "joint = \"knee\"\nkind = \"leak\"",
            "faults[0].onset_s",
            "needs onset_s",
        ),
        (
            "joint = \"knee\"\nkind = \"leak\"\nonset_s = 2.0\nonset = \"hold\"",
            "faults[0].onset",
            "not both",
        ),
        (
            "joint = \"knee\"\nkind = \"leak\"\nonset_s = 20.0",
            "faults[0].onset_s",
            "before the run's end",
        ),
        (
            "joint = \"knee\"\nkind = \"gauge-offset\"\noffset_kpa = -1e300\nonset_s = 2.0",
            "faults[0].offset_kpa",
            "outside",
        ),
        (
            "joint = \"knee\"\nkind = \"flow-spikes\"\nevery_s = 0.001\nonset_s = 2.0",
            "faults[0].every_s",
            "control period",
        ),
        (
            "joint = \"knee\"\nkind = \"supply-drop\"\ninflow_fraction = 2.0\nonset_s = 2.0",
            "faults[0].inflow_fraction",
            "at most 1",
        ),
        (
            "joint = \"knee\"\nkind = \"leak\"\nonset_s = 2.0\n[[faults]]\njoint = \"knee\"\nkind = \"flow-stuck\"\nonset_s = 3.0",
            "faults[1].joint",
            "has a fault already",
        ),
    ] {
        let err = Scenario::from_text(&with(entry), "bad", None, "bad.toml").unwrap_err();
        let text = softleg_units::toml_file::one_line(&err);
        assert!(
            text.contains(field) && text.contains(says),
            "{entry:?}: {text}"
        );
    }
    // A phase needs a movement: the knee's own PID run has none of the human wearer's.
    let knee = Scenario::shipped("knee_45kg").unwrap();
    let mut s = knee.clone();
    let err = s.edit(|f| {
        f.faults = vec![fault(FaultKind::Leak, Phase::Standing)];
    });
    // The knee's step command makes a movement, so the phase resolves; a fault on the ankle
    // of a knee-only file is refused.
    assert!(err.is_ok());
    let err = s
        .edit(|f| {
            f.faults = vec![FaultSpec {
                joint: "ankle".into(),
                ..fault(FaultKind::Leak, Phase::Standing)
            }]
        })
        .unwrap_err();
    assert!(softleg_units::toml_file::one_line(&err).contains("faults[0].joint"));
}
