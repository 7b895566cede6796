//! The leg in the postures the wearer's balance rule sets, against independent answers: the
//! paper's closed-form loads (the centre of mass over its line of gravity), the holding torques
//! held open loop in Rapier, and the analytic gravity compensation.

// Fixtures (the shipped URDF, fixed postures) are valid: failing to load one fails the test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use softleg_units::{Finite, Positive};
use std::path::PathBuf;

use softleg_leg::{JointId, Leg, LegConfig, ThetaMap, paper, statics};
use softleg_wearer::Balance;

fn urdf_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/leg.urdf")
}

/// The squat-to-stand range at the paper's coupling, up to the knee's zero-load angle.
fn squat_to_stand() -> Vec<(f64, f64)> {
    (0..=12)
        .map(|k| 40.0 + (157.1 - 40.0) * k as f64 / 12.0)
        .map(|knee| (knee, paper::coupled_ankle_deg(knee)))
        .collect()
}

/// Balanced posture and the holding torques [ankle, knee, hip] there.
fn statics_at(
    config: &LegConfig,
    knee_deg: f64,
    ankle_deg: f64,
) -> (Leg, [(JointId, f64); 3], Vec<f64>) {
    let mut leg = Leg::from_urdf_file(&urdf_path(), config).unwrap();
    let (a, k, h) = (
        leg.joint("ankle").unwrap(),
        leg.joint("knee").unwrap(),
        leg.joint("hip").unwrap(),
    );
    let (qa, qk) = (
        ThetaMap::ANKLE.q_from_deg(ankle_deg),
        ThetaMap::KNEE.q_from_deg(knee_deg),
    );
    leg.set_posture(&[(a, qa), (k, qk)]).unwrap();
    let qh = Balance::for_leg(&leg).unwrap().hip_q(&leg).unwrap();
    let posture = [(a, qa), (k, qk), (h, qh)];
    let tau = statics::holding_torques(&mut leg, &posture).unwrap();
    (leg, posture, tau)
}

#[test]
fn with_near_massless_segments_the_multibody_gives_the_papers_closed_form_loads() {
    // (a) Segments of 1e-3 of the payload, the paper's g, the centre of mass over x1.
    let config = LegConfig {
        limits: false,
        gravity_m_s2: Finite::constant(paper::PAPER_G_M_S2),
        segment_mass_fraction_of_payload: Some(Positive::constant(1e-3)),
        ..LegConfig::default()
    };
    for (knee, ankle) in squat_to_stand() {
        let (leg, _, tau) = statics_at(&config, knee, ankle);
        let (_, com) = leg.moving_com();
        assert!(
            (com[0] - paper::GRAVITY_LINE_X1_M).abs() < 1e-4,
            "centre of mass at {} m",
            com[0]
        );
        let knee_closed = paper::knee_load_nm(45.0, ankle);
        let ankle_closed = -paper::ankle_load_nm(45.0);
        println!(
            "knee {knee:6.1} ankle {ankle:5.2}: knee {:8.3} vs {knee_closed:8.3}, ankle {:8.3} vs {ankle_closed:8.3}",
            tau[1], tau[0]
        );
        assert!(
            (tau[1] - knee_closed).abs() < 0.55,
            "knee at {knee} deg: {} vs {knee_closed}",
            tau[1]
        );
        assert!(
            (tau[0] - ankle_closed).abs() < 0.55,
            "ankle at {knee} deg: {} vs {ankle_closed}",
            tau[0]
        );
    }
}

#[test]
fn realistic_segments_add_to_the_load_and_the_difference_is_reported() {
    // (b) The URDF's segment masses: reported, not asserted away.
    let config = LegConfig {
        limits: false,
        gravity_m_s2: Finite::constant(paper::PAPER_G_M_S2),
        ..LegConfig::default()
    };
    println!(
        "| knee (deg) | ankle (deg) | knee multibody | knee closed form | ankle multibody | ankle closed form |"
    );
    let mut deep_squat_extra = 0.0;
    for (knee, ankle) in squat_to_stand() {
        let (_, _, tau) = statics_at(&config, knee, ankle);
        let (kc, ac) = (
            paper::knee_load_nm(45.0, ankle),
            -paper::ankle_load_nm(45.0),
        );
        println!(
            "| {knee:.1} | {ankle:.2} | {:.2} | {kc:.2} | {:.2} | {ac:.2} |",
            tau[1], tau[0]
        );
        if knee == 40.0 {
            deep_squat_extra = tau[1] - kc;
        }
    }
    // The thigh and shank weigh 11 kg: in the deep squat they add load at the knee.
    assert!(deep_squat_extra > 2.0, "{deep_squat_extra}");
}

/// Largest joint drift (deg) while the holding torques are applied open loop for `seconds`.
fn hold_drift_deg(knee: f64, seconds: f64) -> f64 {
    let config = LegConfig {
        limits: false,
        ..LegConfig::default()
    };
    let (mut leg, posture, tau) = statics_at(&config, knee, paper::coupled_ankle_deg(knee));
    let torques: Vec<(JointId, f64)> = posture
        .iter()
        .zip(&tau)
        .map(|((j, _), t)| (*j, *t))
        .collect();
    for _ in 0..(seconds / leg.dt_s()).round() as usize {
        leg.step(&torques);
    }
    posture
        .iter()
        .map(|(j, q0)| (leg.q(*j) - q0).to_degrees().abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_holding_torques_hold_the_posture_in_rapier() {
    // Every posture with the payload balanced over the ankle is an inverted pendulum: an open
    // loop hold only lasts until single-precision rounding has grown. In the squat it lasts
    // well over a second; near the knee's zero-load angle (157.1 deg) the equilibrium is far
    // more sensitive, and the drift is reported rather than asserted.
    for knee in [40.0, 60.0, 80.0, 100.0, 120.0, 140.0] {
        let drift = hold_drift_deg(knee, 1.0);
        println!("knee {knee} deg: drift {drift:.2e} deg after 1 s");
        assert!(
            drift < 0.05,
            "knee {knee} deg: a joint drifted {drift} deg in 1 s"
        );
    }
    {
        let knee = 157.1;
        println!(
            "knee {knee} deg: drift {:.4} deg after 0.5 s, {:.3} deg after 1 s",
            hold_drift_deg(knee, 0.5),
            hold_drift_deg(knee, 1.0)
        );
    }
}

#[test]
fn gravity_compensation_equals_the_probed_holding_torques() {
    // The analytic moment of the links' weights about each joint against the holding torques
    // the statics probe gets out of the multibody's own step.
    let config = LegConfig {
        limits: false,
        ..LegConfig::default()
    };
    for (knee, ankle) in [(40.0, 60.0), (98.5, 71.0), (150.0, 80.7)] {
        let (leg, posture, tau) = statics_at(&config, knee, ankle);
        for (k, (joint, _)) in posture.iter().enumerate() {
            let compensation = -leg.gravity_torque_nm(*joint);
            assert!(
                (compensation - tau[k]).abs() < 0.02 * tau[k].abs().max(5.0),
                "knee {knee}, joint {k}: {compensation} vs probed {}",
                tau[k]
            );
        }
    }
}
