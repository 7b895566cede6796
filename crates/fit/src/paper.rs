//! The paper's four networks (Shi & Wijesundara 2026, Table 1), fitted to a bench log.

use serde::Serialize;
use softleg_bench::BenchLog;

use crate::FitError;
use crate::evaluate::{Metrics, Monotonicity, check_trends, metrics};
pub use crate::quantity::{Quantity, Trend};
use crate::trainbr::{Dataset, Fit, TrainConfig, train};

/// One of the paper's nets.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NetSpec {
    /// File stem, e.g. `net_a`.
    pub name: &'static str,
    /// What it computes.
    pub description: &'static str,
    /// Inputs (temperature is appended when the data's temperature range calls for it).
    pub inputs: &'static [Quantity],
    /// Outputs.
    pub outputs: &'static [Quantity],
    /// Hidden layer sizes, from the paper's Table 1.
    pub hidden: &'static [usize],
    /// Expected monotonic trends.
    pub trends: &'static [Trend],
}

const fn trend(output: Quantity, input: Quantity, sign: i8) -> Trend {
    Trend {
        output,
        input,
        sign,
    }
}

use Quantity::{Angle, Mass, Pressure, Torque};

/// The four nets, with the hidden sizes of the paper's Table 1 (its text gives Net_A and Net_C
/// swapped: 11 and 10).
pub const PAPER_NETS: [NetSpec; 4] = [
    NetSpec {
        name: "net_a",
        description: "Net_A: gauge pressure from air mass and bending angle (the plant's pressure, Eq. 9)",
        inputs: &[Mass, Angle],
        outputs: &[Pressure],
        hidden: &[10],
        trends: &[trend(Pressure, Mass, 1), trend(Pressure, Angle, -1)],
    },
    NetSpec {
        name: "net_b",
        description: "Net_B: torque from air mass and gauge pressure (the plant's torque, Eq. 11)",
        inputs: &[Mass, Pressure],
        outputs: &[Torque],
        hidden: &[9],
        trends: &[trend(Torque, Mass, -1), trend(Torque, Pressure, 1)],
    },
    NetSpec {
        name: "net_c",
        description: "Net_C: bending angle from air mass and gauge pressure (the sensorless estimator, Eq. 8)",
        inputs: &[Mass, Pressure],
        outputs: &[Angle],
        hidden: &[11],
        trends: &[trend(Angle, Mass, 1), trend(Angle, Pressure, -1)],
    },
    NetSpec {
        name: "net_d",
        description: "Net_D: bending angle and torque from air mass and gauge pressure (Eq. 12)",
        inputs: &[Mass, Pressure],
        outputs: &[Angle, Torque],
        hidden: &[20, 20],
        trends: &[
            trend(Angle, Mass, 1),
            trend(Angle, Pressure, -1),
            trend(Torque, Mass, -1),
            trend(Torque, Pressure, 1),
        ],
    },
];

/// Settings of [`fit_all`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitAllConfig {
    /// Training settings shared by the four nets (their hidden sizes come from `hidden`).
    pub train: TrainConfig,
    /// Hidden sizes per net, in [`PAPER_NETS`] order; defaults to Table 1.
    pub hidden: [Vec<usize>; 4],
    /// Every `holdout_every`-th sample (the 5th, 10th, ...) is held out of training and used
    /// only for evaluation.
    pub holdout_every: usize,
    /// Folds of the k-fold cross-validation (0 or 1: none).
    pub folds: usize,
    /// Cross-validate Net_D too (it costs `folds` more of the slowest training).
    pub cross_validate_net_d: bool,
    /// Temperature becomes an input when the data's temperature range exceeds this (K).
    pub temperature_input_above_k: f64,
    /// The most training rows Net_D gets (`None`: all). Its 522 weights make each
    /// Levenberg-Marquardt epoch cost the cube of its error terms: on a long bench log it
    /// trains on every k-th training row, the smallest k that keeps it within this budget
    /// (held-out and cross-validation metrics still use every held-out row). The other three
    /// nets always get every training row.
    pub net_d_rows: Option<usize>,
}

impl Default for FitAllConfig {
    fn default() -> Self {
        FitAllConfig {
            train: TrainConfig::default(),
            hidden: PAPER_NETS.map(|s| s.hidden.to_vec()),
            holdout_every: 5,
            folds: 5,
            cross_validate_net_d: true,
            temperature_input_above_k: 2.0,
            net_d_rows: Some(NET_D_ROWS),
        }
    }
}

/// Net_D's default row budget ([`FitAllConfig::net_d_rows`]): it keeps Net_D's training under
/// a minute on two cores.
pub const NET_D_ROWS: usize = 150;

impl FitAllConfig {
    /// The training rows a net gets from `set`: all of them, or for Net_D every k-th within its
    /// budget ([`FitAllConfig::net_d_rows`]).
    pub fn within_budget(&self, spec: &NetSpec, set: Dataset) -> Dataset {
        match self.net_d_rows {
            Some(budget) if spec.name == "net_d" && budget > 0 && set.rows() > budget => {
                let k = set.rows().div_ceil(budget);
                set.select(|r| r % k == 0)
            }
            _ => set,
        }
    }

    /// Whether row `row` of a bench log is held out of training (every `holdout_every`-th, the
    /// 5th, 10th, ...): the other rows are the ones each net's box and hull are the span of.
    pub fn holds_out(&self, row: usize) -> bool {
        self.holdout_every
            .checked_sub(1)
            .is_some_and(|last| row % self.holdout_every == last)
    }
}

/// Cross-validation results: the mean over folds of each fold's held-out metrics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrossValidation {
    /// Folds.
    pub folds: usize,
    /// Mean held-out MSE over the folds.
    pub mse: f64,
    /// Mean held-out R-squared over the folds.
    pub r2: f64,
}

/// One fitted net and its evaluation.
#[derive(Debug, Clone)]
pub struct FittedNet {
    /// Which net.
    pub spec: NetSpec,
    /// Its inputs as trained (with temperature if it was added).
    pub inputs: Vec<Quantity>,
    /// The trained net and its training record.
    pub fit: Fit,
    /// Training rows used.
    pub training_rows: usize,
    /// On the training rows.
    pub training: Metrics,
    /// On the held-out rows.
    pub held_out: Metrics,
    /// k-fold cross-validation, where run.
    pub cross_validation: Option<CrossValidation>,
    /// Trend check over the feasible box.
    pub monotonicity: Monotonicity,
}

/// The rows of `log` as a dataset for a net with these inputs and outputs.
pub fn dataset(log: &BenchLog, inputs: &[Quantity], outputs: &[Quantity]) -> Dataset {
    let names = |qs: &[Quantity]| {
        qs.iter()
            .map(|q| q.name_unit())
            .map(|(n, u)| (n.to_string(), u.to_string()))
            .collect()
    };
    let mut x = Vec::with_capacity(log.rows.len() * inputs.len());
    let mut t = Vec::with_capacity(log.rows.len() * outputs.len());
    for row in &log.rows {
        x.extend(inputs.iter().map(|q| q.of(row)));
        t.extend(outputs.iter().map(|q| q.of(row)));
    }
    Dataset {
        inputs: names(inputs),
        targets: names(outputs),
        x,
        t,
    }
}

/// The inputs a net gets for this log: its own, plus temperature when the log's temperature
/// range exceeds the threshold.
pub fn inputs_for(spec: &NetSpec, log: &BenchLog, threshold_k: f64) -> Vec<Quantity> {
    let (lo, hi) = log
        .rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r.temp_c), hi.max(r.temp_c))
        });
    let mut inputs = spec.inputs.to_vec();
    if hi - lo > threshold_k {
        inputs.push(Quantity::Temperature);
    }
    inputs
}

/// How far [`fit_all_observed`] has come, reported as it goes (the library prints nothing).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitProgress<'a> {
    /// A net's kept fit is trained (it is then evaluated and, if asked, cross-validated).
    Trained {
        /// The net's name (`net_a` ...).
        net: &'a str,
        /// Its place in [`PAPER_NETS`], from 0.
        index: usize,
        /// How many nets there are.
        of: usize,
        /// Levenberg-Marquardt epochs of the kept restart.
        epochs: usize,
    },
    /// One fold of a net's cross-validation is trained.
    Fold {
        /// The net's name.
        net: &'a str,
        /// The fold, from 1.
        fold: usize,
        /// How many folds there are.
        folds: usize,
    },
}

/// Fits the four nets to a bench log, each on the same training rows, and evaluates them.
pub fn fit_all(log: &BenchLog, config: &FitAllConfig) -> Result<Vec<FittedNet>, FitError> {
    fit_all_observed(log, config, &mut |_| {})
}

/// [`fit_all`], telling `progress` as each net and each cross-validation fold is trained. The
/// observer does not change what is computed.
pub fn fit_all_observed(
    log: &BenchLog,
    config: &FitAllConfig,
    progress: &mut dyn FnMut(FitProgress<'_>),
) -> Result<Vec<FittedNet>, FitError> {
    if config.holdout_every < 2 {
        return Err(FitError::Holdout {
            holdout_every: config.holdout_every,
        });
    }
    let held_out = |r: usize| config.holds_out(r);
    PAPER_NETS
        .iter()
        .zip(&config.hidden)
        .enumerate()
        .map(|(index, (spec, hidden))| {
            let inputs = inputs_for(spec, log, config.temperature_input_above_k);
            let all = dataset(log, &inputs, spec.outputs);
            let train_set = config.within_budget(spec, all.select(|r| !held_out(r)));
            let test_set = all.select(held_out);
            let train_config = TrainConfig {
                hidden: hidden.clone(),
                ..config.train.clone()
            };
            let fit = train(&train_set, &train_config)?;
            progress(FitProgress::Trained {
                net: spec.name,
                index,
                of: PAPER_NETS.len(),
                epochs: fit.kept.epochs,
            });
            let training = metrics(&fit.net, &train_set)?;
            let held = metrics(&fit.net, &test_set)?;
            let cross_validation =
                if config.folds >= 2 && (spec.name != "net_d" || config.cross_validate_net_d) {
                    Some(cross_validate(
                        &all,
                        &|set| config.within_budget(spec, set),
                        &train_config,
                        config.folds,
                        &mut |fold| {
                            progress(FitProgress::Fold {
                                net: spec.name,
                                fold,
                                folds: config.folds,
                            });
                        },
                    )?)
                } else {
                    None
                };
            let monotonicity = check_trends(&fit.net, &inputs, spec.outputs, spec.trends)?;
            Ok(FittedNet {
                spec: spec.clone(),
                inputs,
                training_rows: train_set.rows(),
                fit,
                training,
                held_out: held,
                cross_validation,
                monotonicity,
            })
        })
        .collect()
}

fn cross_validate(
    all: &Dataset,
    budget: &dyn Fn(Dataset) -> Dataset,
    config: &TrainConfig,
    folds: usize,
    trained: &mut dyn FnMut(usize),
) -> Result<CrossValidation, FitError> {
    let (mut mse, mut r2) = (0.0, 0.0);
    for fold in 0..folds {
        let fit = train(&budget(all.select(|r| r % folds != fold)), config)?;
        trained(fold + 1);
        let m = metrics(&fit.net, &all.select(|r| r % folds == fold))?;
        mse += m.mse / folds as f64;
        r2 += m.r2 / folds as f64;
    }
    Ok(CrossValidation { folds, mse, r2 })
}

/// The paper's Table 2 for one net: training iterations, MSE and R-squared.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperTable2 {
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
    /// Training MSE.
    pub mse: f64,
    /// Training R-squared.
    pub r2: f64,
}

/// Table 2 of Shi & Wijesundara (2026), in [`PAPER_NETS`] order.
pub const PAPER_TABLE_2: [PaperTable2; 4] = [
    PaperTable2 {
        iterations: 2541,
        mse: 0.07142,
        r2: 0.99989,
    },
    PaperTable2 {
        iterations: 1342,
        mse: 0.04925,
        r2: 0.99971,
    },
    PaperTable2 {
        iterations: 1086,
        mse: 0.09631,
        r2: 0.99998,
    },
    PaperTable2 {
        iterations: 857,
        mse: 0.058873,
        r2: 0.99982,
    },
];

/// One row of the fit report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportRow {
    /// Net name.
    pub name: &'static str,
    /// Inputs as trained.
    pub inputs: Vec<Quantity>,
    /// Outputs.
    pub outputs: Vec<Quantity>,
    /// Hidden sizes.
    pub hidden: Vec<usize>,
    /// Weights and biases.
    pub parameters: usize,
    /// Effective number of parameters of the kept restart.
    pub gamma: f64,
    /// Epochs of the kept restart.
    pub epochs: usize,
    /// Why it stopped.
    pub stop: crate::StopReason,
    /// Training rows.
    pub training_rows: usize,
    /// Metrics on the training rows.
    pub training: Metrics,
    /// Metrics on the held-out rows.
    pub held_out: Metrics,
    /// k-fold cross-validation.
    pub cross_validation: Option<CrossValidation>,
    /// Trend check.
    pub monotonicity: Monotonicity,
    /// Every restart.
    pub restarts: Vec<crate::trainbr::RestartSummary>,
    /// The paper's Table 2 for this net.
    pub paper: PaperTable2,
}

impl FittedNet {
    /// The report row of this net.
    pub fn report_row(&self) -> ReportRow {
        let index = PAPER_NETS
            .iter()
            .position(|s| s.name == self.spec.name)
            .unwrap_or(0);
        ReportRow {
            name: self.spec.name,
            inputs: self.inputs.clone(),
            outputs: self.spec.outputs.to_vec(),
            hidden: self
                .fit
                .net
                .layers()
                .iter()
                .take(self.fit.net.layers().len() - 1)
                .map(|l| l.outputs)
                .collect(),
            parameters: self.fit.parameters,
            gamma: self.fit.kept.gamma,
            epochs: self.fit.kept.epochs,
            stop: self.fit.kept.stop,
            training_rows: self.training_rows,
            training: self.training.clone(),
            held_out: self.held_out.clone(),
            cross_validation: self.cross_validation.clone(),
            monotonicity: self.monotonicity.clone(),
            restarts: self.fit.restarts.clone(),
            paper: PAPER_TABLE_2[index],
        }
    }

    /// The model file of this net, with its provenance.
    pub fn to_file(&self, data_sha256: &str, seed: u64) -> softleg_nets::NetFile {
        let training = softleg_nets::TrainingInfo {
            data_sha256: data_sha256.to_string(),
            training_rows: self.training_rows,
            seed,
            softleg_version: env!("CARGO_PKG_VERSION").to_string(),
            algorithm: self.fit.regularization.matlab_name().to_string(),
            epochs: self.fit.kept.epochs,
            stop_reason: self.fit.kept.stop.as_str().to_string(),
            effective_parameters: self.fit.kept.gamma,
            restarts: self.fit.restarts.len(),
            selection: self.fit.selection.to_string(),
        };
        softleg_nets::NetFile::new(
            self.spec.name,
            self.spec.description,
            &self.fit.net,
            Some(training),
        )
    }
}
