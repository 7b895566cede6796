//! Re-zeroing the flow meter while the posture is held, against the same squat cycles without
//! it, side by side on one seed: a flow meter at the edge of its class (3 % gain, a drift of
//! 1e-4 dm3/s each second) on the surrogate plant. The figure is the estimate's error against
//! the true joint angle, which the estimator never sees.
#![allow(clippy::unwrap_used)]

use softleg_scenario::{PlantKind, Scenario, Summary};
use softleg_units::Finite;

fn cycles(rezero: Option<bool>, sign: f64) -> Summary {
    let mut s = Scenario::shipped("squat_cycles_45kg").unwrap();
    s.edit(|f| {
        f.plant = Some(PlantKind::Bench);
        f.sensors.flow_dm3_s.gain = Finite::new(sign * 0.03).ok();
        f.sensors.flow_dm3_s.drift_per_s = Finite::new(sign * 1e-4).ok();
        f.control.rezero.when_held = rezero;
    })
    .unwrap();
    let out = s.run_protocol(&mut softleg_scenario::Unobserved).unwrap();
    out.main().summary.clone()
}

fn rms(s: &Summary, joint: &str) -> f64 {
    s.actuators[joint].rms_estimate_error_deg
}

#[test]
fn a_drifting_flow_meter_rezeroed_while_the_posture_is_held_keeps_the_estimate_within_3_deg() {
    // Both edges of the class: reading high and drifting up, reading low and drifting down.
    for sign in [1.0, -1.0] {
        let (on, off) = (cycles(None, sign), cycles(Some(false), sign));
        let mut worst_without: f64 = 0.0;
        for joint in ["knee", "ankle"] {
            let (with, without) = (rms(&on, joint), rms(&off, joint));
            println!("{sign:+} {joint}: {with:.2} deg RMS re-zeroed, {without:.2} without");
            assert!(with <= 3.0, "{sign:+} {joint}: {with:.2} deg RMS");
            assert!(
                with < without,
                "{sign:+} {joint}: {with:.2} against {without:.2}"
            );
            worst_without = worst_without.max(without);
            let figures = on.actuators[joint].rezero.unwrap();
            // A pause at each hold it can see (the start, three tops, three bottoms).
            assert!(figures.pauses >= 6, "{joint}: {figures:?}");
            assert_eq!(figures.zero_rejected, 0, "{joint}: {figures:?}");
            // The zero it ends with is the meter's own: the tare took the offset, and 40 s of
            // drift at 1e-4 dm3/s per s is 0.24 dm3/min; within three of its own deviations.
            let off_by = (figures.zero_dm3_min - sign * 0.24).abs();
            assert!(
                off_by < 3.0 * figures.zero_sd_dm3_min,
                "{joint}: {figures:?}"
            );
            assert!(off.actuators[joint].rezero.is_none());
        }
        assert!(on.conditions["assist"].completed);
        // Without it the integrated mass drifts past the target at one joint or the other.
        assert!(worst_without > 3.0, "{sign:+}: {worst_without:.2}");
    }
}

#[test]
fn the_angle_pid_and_closed_form_mode_keep_the_papers_estimator() {
    for (name, closed_form) in [("squat_to_stand_pid_45kg", false), ("knee_45kg", true)] {
        let mut s = Scenario::shipped(name).unwrap();
        if closed_form {
            s.edit(|f| f.load = softleg_scenario::LoadMode::ClosedForm)
                .unwrap();
        }
        let out = s.run().unwrap();
        for (joint, a) in &out.summary.actuators {
            assert!(a.rezero.is_none(), "{name} {joint}");
        }
    }
}
