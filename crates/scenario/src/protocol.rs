//! The exoskeleton field's protocol: the same intended movement without the device (No-Exo),
//! with it worn and vented (Zero-Torque) and with it assisting, and the wearer's effort in
//! each, per joint; the device judged by the reduction.

use std::collections::BTreeMap;

use crate::assets::Assets;
pub use crate::condition::{
    ConditionSummary, JointEffort, MIN_BASE_PEAK_NM, MIN_BASE_WORK_J, Reduction, reductions,
};
use crate::file::Condition;
use crate::practice;
use crate::run::RunOutput;
use crate::run::Trial;
use crate::scenario::Scenario;
use crate::{ScenarioError, Simulation, observe::Observer};
pub use softleg_wearer::Failure;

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
