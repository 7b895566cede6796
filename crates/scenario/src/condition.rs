//! What one condition of the protocol reports of the wearer: the effort on each joint, the
//! condition's result, what the device took off against no-exo, and the learning curves of
//! the practice before it. Plain data, with the rules that compute it from the run's
//! statistics; the running is in `protocol.rs` and `practice.rs`.

use std::collections::BTreeMap;

use serde::Serialize;
use softleg_wearer::Failure;

use crate::mechanics::EffortStats;

/// The wearer's effort on one joint over one condition's movement (from when the human wearer
/// starts it; the whole run for the cooperative wearer). Torques are the wearer's own
/// (muscle plus tissue), in N m; extension and flexion as docs/06-wearer.md's signs define
/// them per joint (at the ankle: plantarflexion and dorsiflexion).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointEffort {
    /// Largest extension moment, N m (>= 0).
    pub peak_extension_nm: f64,
    /// Largest flexion moment, N m (>= 0).
    pub peak_flexion_nm: f64,
    /// RMS of the moment over the movement, N m.
    pub rms_torque_nm: f64,
    /// Work done while the joint moved with the moment, J (>= 0).
    pub positive_work_j: f64,
    /// Work done while it moved against it, J (<= 0).
    pub negative_work_j: f64,
    /// Time the muscles were at their strength, s.
    pub saturated_s: f64,
    /// The RMS of the wearer's torque above 2 Hz over the movement, N m: a smooth squat to
    /// stand has under 1 N m, a delayed feedback that limit-cycles tens.
    pub oscillation_rms_nm: Option<f64>,
    /// The smallest ratio of strength to the muscle torque the wearer wanted along the movement
    /// (`null` for a wearer without a strength model); under 1 means it wanted more than it
    /// had, and got its strength.
    pub strength_margin: Option<f64>,
}

impl JointEffort {
    pub(crate) fn of(s: &EffortStats) -> JointEffort {
        JointEffort {
            peak_extension_nm: s.peak_extension_nm,
            peak_flexion_nm: s.peak_flexion_nm,
            rms_torque_nm: s.rms_torque_nm(),
            positive_work_j: s.positive_work_j,
            negative_work_j: s.negative_work_j,
            saturated_s: s.saturated_s,
            oscillation_rms_nm: s.oscillation_rms_nm(),
            strength_margin: s.strength_margin,
        }
    }
}

/// One condition's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConditionSummary {
    /// Whether the movement was completed (the run's completion rule).
    pub completed: bool,
    /// When the held band was entered, s.
    pub completed_at_s: Option<f64>,
    /// RMS of the joint angle minus the wearer's intent over the physics steps of the movement
    /// (from the wearer's `movement_start_s`), deg, per joint.
    pub rms_tracking_error_deg: BTreeMap<String, Option<f64>>,
    /// The wearer's effort per joint.
    pub joints: BTreeMap<String, JointEffort>,
    /// The joint with the smallest strength margin (`null` without a strength model).
    pub limiting_joint: Option<String>,
    /// Why the movement does not count as completed: which joint, when, what (`null` when it
    /// does).
    pub failure: Option<Failure>,
}

impl ConditionSummary {
    pub(crate) fn of(
        names: &[String],
        stats: &[EffortStats],
        completed_at_s: Option<f64>,
    ) -> ConditionSummary {
        let joints: BTreeMap<String, JointEffort> = names
            .iter()
            .zip(stats)
            .map(|(n, s)| (n.clone(), JointEffort::of(s)))
            .collect();
        let limiting_joint = joints
            .iter()
            .filter_map(|(n, j)| j.strength_margin.map(|m| (n, m)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(n, _)| n.clone());
        ConditionSummary {
            completed: completed_at_s.is_some(),
            completed_at_s,
            rms_tracking_error_deg: names
                .iter()
                .zip(stats)
                .map(|(n, s)| (n.clone(), s.rms_tracking_error_deg()))
                .collect(),
            joints,
            limiting_joint,
            failure: None,
        }
    }
}

/// What the device took off the wearer on one joint: assist against no-exo, percent of the
/// no-exo figure (positive: less effort with the device).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reduction {
    /// Of the peak extension moment, percent.
    pub peak_extension_pct: Option<f64>,
    /// Of the positive work, percent.
    pub positive_work_pct: Option<f64>,
}

/// A no-exo peak moment under this (N m) is no effort to reduce: its reduction is left out
/// (at 0 kg the ankle's peak extension is a few mN m, and any push of the bag would read as
/// thousands of percent more).
pub const MIN_BASE_PEAK_NM: f64 = 1.0;

/// A no-exo positive work under this (J) is left out in the same way.
pub const MIN_BASE_WORK_J: f64 = 0.5;

/// The reductions, joint by joint, of `assist` against `no_exo`; a figure whose no-exo base is
/// under [`MIN_BASE_PEAK_NM`] or [`MIN_BASE_WORK_J`] is `None`.
pub fn reductions(
    no_exo: &ConditionSummary,
    assist: &ConditionSummary,
) -> BTreeMap<String, Reduction> {
    let pct =
        |base: f64, with: f64, least: f64| (base >= least).then(|| 100.0 * (base - with) / base);
    no_exo
        .joints
        .iter()
        .filter_map(|(name, base)| {
            let with = assist.joints.get(name)?;
            Some((
                name.clone(),
                Reduction {
                    peak_extension_pct: pct(
                        base.peak_extension_nm,
                        with.peak_extension_nm,
                        MIN_BASE_PEAK_NM,
                    ),
                    positive_work_pct: pct(
                        base.positive_work_j,
                        with.positive_work_j,
                        MIN_BASE_WORK_J,
                    ),
                },
            ))
        })
        .collect()
}

/// One trial's figures on the learning curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialFigures {
    /// The trial, from 1; the recorded trial is `habituation_trials + 1`.
    pub trial: u32,
    /// Whether it completed the movement.
    pub completed: bool,
    /// RMS of the joint angle minus the intent over the movement, deg, per joint.
    pub rms_tracking_error_deg: BTreeMap<String, Option<f64>>,
    /// Per joint, its peak extension moment, N m.
    #[serde(flatten)]
    pub joints: BTreeMap<String, TrialJoint>,
}

/// One joint's figure on the learning curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrialJoint {
    /// Largest extension moment of the wearer, N m.
    pub peak_extension_nm: f64,
}

/// The protocol's practice in the summary: how many trials, and per condition practised the
/// learning curve (each practice trial, then the recorded one).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Habituation {
    /// Practice trials before each recorded condition.
    pub trials: u32,
    /// Per condition practised (`no_exo`, `zero_torque`, `assist`), its curve.
    pub curves: BTreeMap<String, Vec<TrialFigures>>,
}
