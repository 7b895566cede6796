//! Practice before a protocol's condition is recorded: the human wearer repeats the movement
//! in the condition, learning from each trial for the next (`softleg_wearer::adaptation`),
//! as exoskeleton studies habituate their participants before they measure them.

use std::sync::Arc;

use softleg_wearer::Adaptation;

use crate::assets::Assets;
pub use crate::condition::{Habituation, TrialFigures, TrialJoint};
use crate::file::Condition;
use crate::run::RunOutput;
use crate::run::Trial;
use crate::scenario::Scenario;
use crate::{ScenarioError, Simulation, Unobserved};

/// One condition's practice: what the person knows after it, each trial's figures, and the
/// first trial's run (the naive trial of the assisted practice).
#[derive(Debug, Clone)]
pub(crate) struct Practice {
    /// The condition practised.
    pub condition: Condition,
    /// What the person has learned after the practice.
    pub learned: Option<Adaptation>,
    /// Each practice trial's figures, in order.
    pub curve: Vec<TrialFigures>,
    /// The first trial's run, kept until it is taken as the naive trial.
    pub first: Option<RunOutput>,
}

impl TrialFigures {
    fn of(trial: u32, out: &RunOutput) -> Option<TrialFigures> {
        let c = out.summary.condition.as_ref()?;
        Some(TrialFigures {
            trial,
            completed: c.completed,
            rms_tracking_error_deg: c.rms_tracking_error_deg.clone(),
            joints: c
                .joints
                .iter()
                .map(|(name, j)| {
                    (
                        name.clone(),
                        TrialJoint {
                            peak_extension_nm: j.peak_extension_nm,
                        },
                    )
                })
                .collect(),
        })
    }
}

impl Habituation {
    /// The summary's habituation block (`None` without practice).
    pub(crate) fn of(
        trials: u32,
        practice: &[Practice],
        runs: &[(Condition, RunOutput)],
    ) -> Option<Habituation> {
        if trials == 0 {
            return None;
        }
        let recorded = trials + 1;
        let curves = practice
            .iter()
            .map(|p| {
                let mut curve = p.curve.clone();
                let run = runs.iter().find(|(c, _)| *c == p.condition);
                curve.extend(run.and_then(|(_, out)| TrialFigures::of(recorded, out)));
                (p.condition.key().to_string(), curve)
            })
            .collect();
        Some(Habituation { trials, curves })
    }
}

/// The sensor seed of practice trial `trial` (from 1): the first draws the run's own seed (so
/// the naive trial is the run a person without practice would make), later ones a seed of
/// their own (SplitMix64 of the seed and the trial).
pub fn practice_seed(seed: u64, trial: u32) -> u64 {
    if trial <= 1 {
        return seed;
    }
    let mut z = seed.wrapping_add(u64::from(trial).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `trials` practice trials of `condition`, each from what the last taught.
fn practise(
    scenario: &Scenario,
    assets: &Assets,
    condition: Condition,
    trials: u32,
) -> Result<Practice, ScenarioError> {
    let mut learned = None;
    let mut curve = Vec::with_capacity(trials as usize);
    let mut first = None;
    for trial in 1..=trials {
        let out = Simulation::trial(
            scenario,
            assets,
            Trial {
                condition,
                learned: learned.take(),
                seed: practice_seed(scenario.file.seed, trial),
                with_faults: false,
            },
        )?
        .run(&mut Unobserved)?;
        learned = out.learned.clone();
        curve.extend(TrialFigures::of(trial, &out));
        if trial == 1 {
            first = Some(out);
        }
    }
    Ok(Practice {
        condition,
        learned,
        curve,
        first,
    })
}

/// Practice already run, for runs that differ only in what practice never meets: the faults
/// injected into the recorded trials (a fault sweep's points of one payload practise the same
/// healthy device). Keyed by the scenario file with its faults left out; a practice is a pure
/// function of that file, so a cached one is the one the run would have made.
#[derive(Debug, Default)]
pub struct PracticeCache {
    done: std::sync::Mutex<PracticeMap>,
}

type PracticeMap =
    std::collections::HashMap<String, Arc<std::sync::OnceLock<Result<Vec<Practice>, String>>>>;

impl PracticeCache {
    /// An empty cache.
    pub fn new() -> PracticeCache {
        PracticeCache::default()
    }

    /// The practice of `scenario`'s conditions, run once per distinct key (a second caller of
    /// the same key waits for the first).
    pub(crate) fn practice(
        &self,
        scenario: &Scenario,
        assets: &Assets,
        conditions: &[Condition],
        threads: usize,
    ) -> Result<Vec<Practice>, ScenarioError> {
        let mut file = scenario.file.clone();
        file.faults.clear();
        // The key: the file but for its faults, the conditions, the name and where its assets
        // are read from. A file that cannot be keyed is practised afresh.
        let Ok(key) =
            serde_json::to_string(&(&file, conditions, &scenario.name, &scenario.base_dir))
        else {
            return practise_all(scenario, assets, conditions, threads);
        };
        let slot = match self.done.lock() {
            Ok(mut map) => Arc::clone(map.entry(key).or_default()),
            Err(_) => return practise_all(scenario, assets, conditions, threads),
        };
        // The practice's error, if any, keeps its text for later callers; the first caller
        // gets it as the error it is.
        let mut first_error = None;
        let result = slot.get_or_init(|| {
            practise_all(scenario, assets, conditions, threads).map_err(|e| {
                let text = softleg_units::toml_file::one_line(&e);
                first_error = Some(e);
                text
            })
        });
        match (result, first_error) {
            (Ok(p), _) => Ok(p.clone()),
            (Err(_), Some(e)) => Err(e),
            (Err(text), None) => Err(ScenarioError::Invalid {
                field: "protocol".into(),
                message: format!("the practice failed: {text}"),
            }),
        }
    }
}

/// The practice of every condition that needs one (no-exo, zero-torque and assist among
/// `conditions`; assist-naive is the first trial of the assisted practice), on up to
/// `threads` threads, in a fixed order.
pub(crate) fn practise_all(
    scenario: &Scenario,
    assets: &Assets,
    conditions: &[Condition],
    threads: usize,
) -> Result<Vec<Practice>, ScenarioError> {
    let trials = scenario.file.habituation_trials();
    if trials == 0 {
        return Ok(Vec::new());
    }
    let chains: Vec<Condition> = [Condition::NoExo, Condition::ZeroTorque, Condition::Assist]
        .into_iter()
        .filter(|c| conditions.contains(c))
        .collect();
    // The longest (assisted) practice first, so that two threads finish together.
    let mut order = chains.clone();
    order.reverse();
    let results: Vec<Result<Practice, ScenarioError>> = if threads <= 1 || order.len() <= 1 {
        order
            .iter()
            .map(|c| practise(scenario, assets, *c, trials))
            .collect()
    } else {
        let workers = threads.min(order.len());
        let next = std::sync::atomic::AtomicUsize::new(0);
        let done = std::sync::Mutex::new(Vec::new());
        std::thread::scope(|s| {
            for _ in 0..workers {
                s.spawn(|| {
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(c) = order.get(k) else { break };
                        let result = practise(scenario, assets, *c, trials);
                        if let Ok(mut d) = done.lock() {
                            d.push((k, result));
                        }
                    }
                });
            }
        });
        let mut done = done.into_inner().unwrap_or_default();
        done.sort_by_key(|(k, _)| *k);
        done.into_iter().map(|(_, r)| r).collect()
    };
    let mut practice = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    practice.sort_by_key(|p| chains.iter().position(|c| *c == p.condition));
    Ok(practice)
}
