//! The side-by-side speed check's workloads (examples/speed/workloads.rs) do the work they
//! claim: every leg run starts again from the squat at rest, and the torque pattern reaches the
//! joints. The timings themselves are for the bench and the script, never for a test.

#[path = "../examples/speed/workloads.rs"]
#[allow(dead_code)]
mod workloads;

use std::path::PathBuf;

use workloads::{LegAlone, START_Q_RAD, torque_pattern_nm};

fn leg() -> LegAlone {
    let urdf = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/leg.urdf");
    match LegAlone::new(&urdf) {
        Ok(leg) => leg,
        Err(e) => panic!("{e:#}"),
    }
}

fn run(leg: &mut LegAlone, driven: bool, steps: usize) -> [f64; 3] {
    match leg.run_steps(driven, steps) {
        Ok(q) => q,
        Err(e) => panic!("{e:#}"),
    }
}

#[test]
fn each_leg_run_starts_again_from_the_squat_at_rest() {
    let mut leg = leg();
    // No steps: the start posture itself.
    let start = run(&mut leg, false, 0);
    for (q, (joint, want)) in start.iter().zip(START_Q_RAD) {
        assert!((q - want).abs() < 1e-6, "{joint}: {q} rad, not {want}");
    }
    let first = run(&mut leg, false, 200);
    let _ = run(&mut leg, true, 200);
    let again = run(&mut leg, false, 200);
    // A run that started with the last run's velocities would be far off. Not bit for bit:
    // `Leg::set_posture` moves each joint by the difference to its target in Rapier's f32, so
    // the posture it reaches depends on the one it left by a rounding (8e-7 rad seen).
    for ((a, b), (joint, _)) in first.iter().zip(again).zip(START_Q_RAD) {
        assert!((a - b).abs() < 1e-5, "{joint}: {a} rad, then {b} rad");
    }
    assert!(
        first.iter().zip(start).any(|(q, q0)| (q - q0).abs() > 0.05),
        "the passive leg did not move in 0.4 s: {first:?} from {start:?}"
    );
}

#[test]
fn the_torque_pattern_reaches_the_joints() {
    let mut leg = leg();
    let steps = 25;
    let passive = run(&mut leg, false, steps);
    let driven = run(&mut leg, true, steps);
    // Over 50 ms the pattern's torques hardly change, and the knee's (about 170 N m, extending)
    // and the ankle's (about -20 N m, toward plantarflexion) are large against the chain's
    // inertia: the driven joints must have moved that way from where gravity alone took them.
    let tau0 = torque_pattern_nm(0.0);
    assert!(
        tau0[1] > 150.0 && tau0[0] < 0.0,
        "the pattern changed: {tau0:?}"
    );
    assert!(
        driven[1] > passive[1] + 0.02,
        "knee: driven {} rad, passive {} rad",
        driven[1],
        passive[1]
    );
    assert!(
        driven[0] < passive[0] - 0.005,
        "ankle: driven {} rad, passive {} rad",
        driven[0],
        passive[0]
    );
}
