//! The workloads of the side-by-side speed check, shared by the `speed` example (which
//! `scripts/speed_vs_mujoco.py` runs beside MuJoCo) and the root crate's `side_by_side` criterion
//! bench, so that both time the same work.
//!
//! Every workload is 8,000 physics steps of 2 ms (16 s simulated) of `assets/leg.urdf` with a
//! 45 kg payload; MuJoCo's side of the script loads the same file and uses the same posture,
//! step, count and torque pattern.

use std::path::Path;

use anyhow::{Context, Result};
use softleg_leg::{JointId, Leg, LegConfig};
use softleg_scenario::{Condition, Scenario, Unobserved};
use softleg_units::Positive;

/// Physics steps per workload.
pub const STEPS: usize = 8_000;
/// The physics step, s (the shipped scenarios' `dt_s`).
pub const DT_S: f64 = 0.002;
/// The posture every leg-alone workload starts from (ankle, knee, hip), rad: a squat.
pub const START_Q_RAD: [(&str, f64); 3] = [("ankle", 0.35), ("knee", -1.6), ("hip", 1.4)];

/// The joint-torque pattern of the driven workloads, N m, at time `t_s`, for ankle, knee and
/// hip: three sines of different periods about the squat's holding torques (the script's
/// `torque_pattern` is the same function).
pub fn torque_pattern_nm(t_s: f64) -> [f64; 3] {
    let w = std::f64::consts::TAU;
    [
        -20.0 + 30.0 * (w * 0.5 * t_s).sin(),
        120.0 + 60.0 * (w * 0.7 * t_s + 1.0).sin(),
        -40.0 + 40.0 * (w * 0.3 * t_s + 2.0).sin(),
    ]
}

/// The leg alone: the multibody of `urdf`, built at the start posture.
pub struct LegAlone {
    leg: Leg,
    joints: [JointId; 3],
}

impl LegAlone {
    /// Builds the leg (once: the timed part is [`LegAlone::run`]).
    pub fn new(urdf: &Path) -> Result<LegAlone> {
        let config = LegConfig {
            initial_q: START_Q_RAD
                .iter()
                .map(|(n, q)| (n.to_string(), *q))
                .collect(),
            dt_s: Positive::new(DT_S).context("dt")?,
            payload_kg: Some(Positive::new(45.0).context("payload")?),
            ..LegConfig::default()
        };
        let leg = Leg::from_urdf_file(urdf, &config)
            .with_context(|| format!("building the leg of {}", urdf.display()))?;
        let mut joints = [JointId(0); 3];
        for (slot, (name, _)) in joints.iter_mut().zip(START_Q_RAD) {
            *slot = leg.joint(name)?;
        }
        Ok(LegAlone { leg, joints })
    }

    /// Back to the start posture, at rest, then [`STEPS`] steps, passive (`driven` false) or
    /// under [`torque_pattern_nm`]. Returns the final joint angles, rad.
    pub fn run(&mut self, driven: bool) -> Result<[f64; 3]> {
        self.run_steps(driven, STEPS)
    }

    /// As [`LegAlone::run`], for `steps` steps.
    pub fn run_steps(&mut self, driven: bool, steps: usize) -> Result<[f64; 3]> {
        let start: Vec<(JointId, f64)> = self
            .joints
            .iter()
            .zip(START_Q_RAD)
            .map(|(j, (_, q))| (*j, q))
            .collect();
        self.leg.set_posture(&start)?;
        let mut torques = [(JointId(0), 0.0); 3];
        for k in 0..steps {
            if driven {
                let tau = torque_pattern_nm(k as f64 * DT_S);
                for ((slot, j), t) in torques.iter_mut().zip(self.joints).zip(tau) {
                    *slot = (j, t);
                }
                self.leg.step(&torques);
            } else {
                self.leg.step(&[]);
            }
        }
        Ok(self.joints.map(|j| self.leg.q(j)))
    }
}

/// One recorded condition of a shipped scenario, 16 s, without practice trials: the person
/// meets the device (or its absence) for the first time, so the run is one run's work.
pub fn one_condition(name: &str, condition: Condition) -> Result<Scenario> {
    let mut scenario = Scenario::shipped(name)?;
    scenario.edit(|f| {
        f.duration_s = Positive::constant(STEPS as f64 * DT_S);
        f.physics.dt_s = Positive::constant(DT_S);
        f.protocol.conditions = vec![condition];
        f.protocol.habituation_trials = Some(0);
    })?;
    Ok(scenario)
}

/// Runs a scenario built by [`one_condition`] (its recorded trial only).
pub fn run_condition(scenario: &Scenario) -> Result<()> {
    scenario.run_protocol(&mut Unobserved)?;
    Ok(())
}

/// The named workloads, in the order the check runs them.
pub const WORKLOADS: [&str; 6] = [
    "leg_passive",
    "leg_torque",
    "run_no_exo",
    "run_zero_torque",
    "run_assist",
    "run_knee_45kg",
];
