//! The exoskeleton field's protocol: the same intended movement without the device (No-Exo),
//! with it worn and vented (Zero-Torque) and with it assisting, and the wearer's effort in
//! each, per joint; the device judged by the reduction.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::file::Condition;
use crate::mechanics::EffortStats;
use crate::practice;
use crate::run::Trial;
use crate::scenario::{Assets, RunOutput, Scenario};
use crate::{ScenarioError, Simulation, observe::Observer};
pub use softleg_wearer::Failure;

/// The wearer's effort on one joint over one condition's movement (from when the human wearer
/// starts it; the whole run for the cooperative wearer). Torques are the wearer's own
/// (muscle plus tissue), in N m; extension and flexion as the README's table of signs defines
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

/// Every condition's run, in the file's order, and the summary of the last assisting run (or
/// the last run) with every condition's figures and the reductions in it.
#[derive(Debug, Clone)]
pub struct ProtocolOutput {
    /// Each condition and its run.
    pub runs: Vec<(Condition, RunOutput)>,
    /// Index into `runs` of the main run (the assisting one, if it was run).
    pub main: usize,
}

impl ProtocolOutput {
    /// The main run.
    pub fn main(&self) -> &RunOutput {
        &self.runs[self.main].1
    }

    /// Each condition's key (`no_exo`, ...) and its run's series, in the order run.
    pub fn series_by_condition(&self) -> Vec<(&'static str, &crate::Series)> {
        self.runs
            .iter()
            .map(|(c, r)| (c.key(), &r.series))
            .collect()
    }
}

impl Scenario {
    /// Runs each of the file's `[protocol]` conditions on the same movement and seed, after
    /// the person's practice in each (`habituation_trials`; the practice of different
    /// conditions runs on up to two threads); the observer watches the main (assisting) run
    /// only.
    pub fn run_protocol<O: Observer + ?Sized>(
        &self,
        observer: &mut O,
    ) -> Result<ProtocolOutput, ScenarioError> {
        self.run_protocol_on(observer, 2)
    }

    /// [`Scenario::run_protocol`] with the practice on at most `threads` threads (1: all on
    /// this one, for callers that run many scenarios in parallel themselves).
    pub fn run_protocol_on<O: Observer + ?Sized>(
        &self,
        observer: &mut O,
        threads: usize,
    ) -> Result<ProtocolOutput, ScenarioError> {
        self.run_protocol_with(observer, threads, None)
    }

    /// [`Scenario::run_protocol_on`] taking the practice from `cache` when a run with the same
    /// file but for its faults has practised already (a fault sweep's points).
    pub fn run_protocol_with<O: Observer + ?Sized>(
        &self,
        observer: &mut O,
        threads: usize,
        cache: Option<&practice::PracticeCache>,
    ) -> Result<ProtocolOutput, ScenarioError> {
        let assets: Assets = self.assets()?;
        let conditions = self.file.protocol.conditions.clone();
        let main = [Condition::Assist, Condition::AssistNaive]
            .iter()
            .find_map(|m| conditions.iter().position(|c| c == m))
            .unwrap_or(conditions.len().saturating_sub(1));
        let mut practice = match cache {
            Some(c) => c.practice(self, &assets, &conditions, threads)?,
            None => practice::practise_all(self, &assets, &conditions, threads)?,
        };
        let seed = self.file.seed;
        let mut runs = Vec::with_capacity(conditions.len());
        for (k, c) in conditions.iter().enumerate() {
            // The naive trial is the first of the assisted practice, when there is one.
            // With faults the naive trial is run again: practice is healthy, the record not.
            let naive = (*c == Condition::AssistNaive && k != main && self.file.faults.is_empty())
                .then(|| {
                    practice
                        .iter_mut()
                        .find(|p| p.condition == c.practised_as())
                })
                .flatten()
                .and_then(|p| p.first.take());
            let out = match naive {
                Some(out) => out,
                None => {
                    let learned = match c {
                        Condition::AssistNaive => None,
                        _ => practice
                            .iter()
                            .find(|p| p.condition == *c)
                            .and_then(|p| p.learned.clone()),
                    };
                    let sim = Simulation::trial(
                        self,
                        &assets,
                        Trial {
                            condition: *c,
                            learned,
                            seed,
                            with_faults: true,
                        },
                    )?;
                    if k == main {
                        sim.run(observer)?
                    } else {
                        sim.run(&mut crate::Unobserved)?
                    }
                }
            };
            runs.push((*c, out));
        }
        let figures: BTreeMap<String, ConditionSummary> = runs
            .iter()
            .filter_map(|(c, o)| {
                o.summary
                    .condition
                    .clone()
                    .map(|s| (c.key().to_string(), s))
            })
            .collect();
        let against = |key: &str| match (figures.get("no_exo"), figures.get(key)) {
            (Some(n), Some(a)) => reductions(n, a),
            _ => BTreeMap::new(),
        };
        let (reductions, reductions_naive) = (against("assist"), against("assist_naive"));
        let habituation =
            practice::Habituation::of(self.file.habituation_trials(), &practice, &runs);
        let before_run = self.physical_warnings(&assets)?;
        if let Some((_, out)) = runs.get_mut(main) {
            // Said before the run by `preflight`; kept with the run's own warnings.
            out.summary.warnings += before_run.len();
            out.summary.events.splice(
                0..0,
                before_run.into_iter().map(|what| crate::Event {
                    time_s: 0.0,
                    joint: String::new(),
                    level: crate::Level::Warning,
                    what,
                }),
            );
            out.summary.conditions = figures;
            out.summary.reductions = reductions;
            out.summary.reductions_naive = reductions_naive;
            out.summary.habituation = habituation;
        }
        Ok(ProtocolOutput { runs, main })
    }
}
