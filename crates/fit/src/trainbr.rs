//! Levenberg-Marquardt with Bayesian regularization, as MATLAB's `trainbr`
//! (MacKay 1992; Foresee & Hagan 1997).
//!
//! On scaled data (inputs and targets through `mapminmax`), with residuals `e = y - t`, sum of
//! squared errors `E_D` and sum of squared weights `E_W`, it minimises `F = beta E_D + alpha E_W`
//! with steps
//!
//! ```text
//! dx = -(beta J'J + (mu + alpha) I)^-1 (beta J'e + alpha x)
//! ```
//!
//! `mu` starts at 0.005, is multiplied by 0.1 after an accepted step and by 10 after a rejected
//! one. After each accepted step, with `H = beta J'J + alpha I`, the effective number of
//! parameters is `gamma = N_p - alpha tr(H^-1)`, and `alpha = gamma / (2 E_W)`,
//! `beta = (N_e - gamma) / (2 E_D)`. Training stops at `mu > mu_max`, the epoch limit, a
//! gradient below `min_grad`, or `F <= goal`.
//!
//! When there are fewer error terms than parameters (Net_D: 2 outputs x ~100 samples against
//! ~520 weights) the `N_p x N_p` systems are solved through the `N_e x N_e` Gram matrix `J J'`
//! instead (Woodbury's identity; `gamma` from the same eigenvalues), which is several times
//! cheaper and gives the same step.

use nalgebra::DVector;
use serde::Serialize;
use softleg_nets::{Hull, Net, Signal};

use crate::FitError;
use crate::normal::Normal;
use crate::problem::{Problem, Shape, initial_parameters};

/// Training data: rows of physical inputs and targets.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Input signals (name, unit); their ranges are taken from the data.
    pub inputs: Vec<(String, String)>,
    /// Target signals (name, unit).
    pub targets: Vec<(String, String)>,
    /// Inputs, row-major: `rows x inputs.len()`.
    pub x: Vec<f64>,
    /// Targets, row-major: `rows x targets.len()`.
    pub t: Vec<f64>,
}

impl Dataset {
    /// Number of samples.
    pub fn rows(&self) -> usize {
        self.x.len() / self.inputs.len().max(1)
    }

    /// The convex hull of the inputs of a 2-input dataset (every row, in input order); `None`
    /// for another number of inputs. An error names the inputs whose rows span no area.
    pub fn input_hull(&self) -> Result<Option<Hull>, FitError> {
        if self.inputs.len() != 2 {
            return Ok(None);
        }
        let points: Vec<[f64; 2]> = self.x.chunks_exact(2).map(|row| [row[0], row[1]]).collect();
        Hull::from_points(&points)
            .map(Some)
            .map_err(|source| FitError::Hull {
                inputs: self.inputs.iter().map(|(name, _)| name.clone()).collect(),
                source,
            })
    }

    /// The rows for which `keep(index)` holds.
    pub fn select(&self, keep: impl Fn(usize) -> bool) -> Dataset {
        let (ni, no) = (self.inputs.len(), self.targets.len());
        let mut out = Dataset {
            inputs: self.inputs.clone(),
            targets: self.targets.clone(),
            x: vec![],
            t: vec![],
        };
        for r in (0..self.rows()).filter(|&r| keep(r)) {
            out.x.extend_from_slice(&self.x[r * ni..(r + 1) * ni]);
            out.t.extend_from_slice(&self.t[r * no..(r + 1) * no]);
        }
        out
    }
}

/// Regularization of the objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Regularization {
    /// MacKay's evidence framework, as `trainbr`.
    Bayesian,
    /// None: plain Levenberg-Marquardt on the squared errors (as `trainlm` without early stopping).
    None,
}

/// Training settings. [`Default`] is `trainbr`'s, with the epoch limit at 3000 (the paper's nets
/// took up to 2541 iterations).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrainConfig {
    /// Hidden layer sizes (tansig); empty for a linear model.
    pub hidden: Vec<usize>,
    /// Epoch limit.
    pub epochs: usize,
    /// Initial `mu`.
    pub mu_initial: f64,
    /// Factor on `mu` after an accepted step.
    pub mu_decrease: f64,
    /// Factor on `mu` after a rejected step.
    pub mu_increase: f64,
    /// Stop when `mu` exceeds this.
    pub mu_max: f64,
    /// Stop when the gradient norm falls below this.
    pub min_grad: f64,
    /// Stop when the objective falls to this.
    pub goal: f64,
    /// Bayesian (trainbr) or none (trainlm).
    pub regularization: Regularization,
    /// Independent initialisations tried; the best is kept (see [`train`]).
    pub restarts: usize,
    /// Seed of the first restart; restart `k` uses `seed + k`.
    pub seed: u64,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            hidden: vec![10],
            epochs: 3000,
            mu_initial: 0.005,
            mu_decrease: 0.1,
            mu_increase: 10.0,
            mu_max: 1e10,
            min_grad: 1e-7,
            goal: 0.0,
            regularization: Regularization::Bayesian,
            restarts: 3,
            seed: 0,
        }
    }
}

/// Why training stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The epoch limit.
    EpochLimit,
    /// `mu` grew past `mu_max`: no step lowers the objective any more.
    MuMax,
    /// The gradient fell below `min_grad`.
    MinGrad,
    /// The objective reached the goal.
    Goal,
}

impl Regularization {
    /// The MATLAB training function this corresponds to.
    pub fn matlab_name(self) -> &'static str {
        match self {
            Regularization::Bayesian => "trainbr",
            Regularization::None => "trainlm",
        }
    }
}

impl StopReason {
    /// A short name.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::EpochLimit => "epoch_limit",
            StopReason::MuMax => "mu_max",
            StopReason::MinGrad => "min_grad",
            StopReason::Goal => "goal",
        }
    }
}

/// How one restart ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RestartSummary {
    /// Seed of its initialisation.
    pub seed: u64,
    /// Epochs run.
    pub epochs: usize,
    /// Why it stopped.
    pub stop: StopReason,
    /// Sum of squared errors on scaled targets.
    pub sse_scaled: f64,
    /// Effective number of parameters.
    pub gamma: f64,
    /// Log evidence `ln p(D | alpha, beta)` (Bayesian only; without the constant that is the
    /// same for every restart of one architecture).
    pub log_evidence: f64,
}

/// A trained net and how training went.
#[derive(Debug, Clone)]
pub struct Fit {
    /// The kept net.
    pub net: Net,
    /// The kept restart.
    pub kept: RestartSummary,
    /// Every restart, in order.
    pub restarts: Vec<RestartSummary>,
    /// Number of weights and biases.
    pub parameters: usize,
    /// The rule that chose `kept`.
    pub selection: &'static str,
    /// The objective's regularization.
    pub regularization: Regularization,
}

/// Trains a net on `data`: `config.restarts` initialisations, each trained to a stop. With
/// Bayesian regularization the restart with the largest log evidence is kept (MacKay's rule for
/// choosing among local optima of one architecture); without it, the one with the smallest
/// training error.
///
/// The net's confidence box is the span of `data`'s inputs; a 2-input net also carries the
/// convex hull of the same rows ([`Dataset::input_hull`]).
pub fn train(data: &Dataset, config: &TrainConfig) -> Result<Fit, FitError> {
    check_data(data, config)?;
    let (ni, no) = (data.inputs.len(), data.targets.len());
    let input_signals = column_signals(&data.inputs, &data.x, ni)?;
    let target_signals = column_signals(&data.targets, &data.t, no)?;
    // Before training: inputs on one line are refused without the cost of a fit.
    let hull = data.input_hull()?;
    let shape = Shape::new(ni, &config.hidden, no);
    let problem = Problem {
        shape: &shape,
        x: scaled(&data.x, &input_signals),
        t: scaled(&data.t, &target_signals),
        rows: data.rows(),
    };
    let results = run_restarts(&problem, config);
    let (theta, kept, summaries) = keep_best(results, config)?;
    let net = Net::new(input_signals, target_signals, shape.to_layers(&theta))?;
    let net = match hull {
        Some(hull) => net.with_hull(hull)?,
        None => net,
    };
    Ok(Fit {
        parameters: shape.parameters(),
        net,
        kept,
        restarts: summaries,
        regularization: config.regularization,
        selection: selection_rule(config.regularization),
    })
}

/// Checks that `data` and `config` can be trained on: matching rows, at least two samples, at
/// least one restart and no empty hidden layer.
fn check_data(data: &Dataset, config: &TrainConfig) -> Result<(), FitError> {
    let (ni, no) = (data.inputs.len(), data.targets.len());
    let rows = data.rows();
    if ni == 0 || no == 0 || data.x.len() != rows * ni || data.t.len() != rows * no {
        return Err(FitError::RowMismatch);
    }
    if rows < 2 {
        return Err(FitError::TooFewSamples { rows });
    }
    if config.restarts == 0 || config.hidden.contains(&0) {
        return Err(FitError::EmptyNet);
    }
    Ok(())
}

/// The signals of the columns of row-major `values` (`width` columns, named by `names`), with
/// the ranges of the data; an error names a column that is not finite or is constant.
fn column_signals(
    names: &[(String, String)],
    values: &[f64],
    width: usize,
) -> Result<Vec<Signal>, FitError> {
    names
        .iter()
        .enumerate()
        .map(|(k, (name, unit))| {
            let column = values.iter().skip(k).step_by(width);
            let (lo, hi) = column.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            });
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(FitError::NotFinite {
                    signal: name.to_string(),
                });
            }
            if hi <= lo {
                return Err(FitError::Constant {
                    signal: name.to_string(),
                    value: lo,
                });
            }
            Ok(Signal::new(name, unit, lo, hi))
        })
        .collect()
}

/// Row-major `values` through the `mapminmax` scaling of their column's signal.
fn scaled(values: &[f64], sig: &[Signal]) -> Vec<f64> {
    let scalings: Vec<_> = sig.iter().map(softleg_nets::Scaling::of).collect();
    values
        .iter()
        .enumerate()
        .map(|(k, v)| scalings[k % sig.len()].forward(*v))
        .collect()
}

/// The outcome of one restart: its parameters and summary.
type RestartResult = Result<(Vec<f64>, RestartSummary), FitError>;

/// Trains every restart, in parallel, and returns their outcomes in restart order.
///
/// Restarts are independent: they run on all cores, and the result does not depend on the
/// number of threads.
fn run_restarts(problem: &Problem, config: &TrainConfig) -> Vec<RestartResult> {
    let seeds: Vec<u64> = (0..config.restarts)
        .map(|k| config.seed.wrapping_add(k as u64))
        .collect();
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(seeds.len());
    let chunk = seeds.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let workers: Vec<_> = seeds
            .chunks(chunk)
            .map(|part| {
                scope.spawn(move || {
                    part.iter()
                        .map(|&seed| train_once(problem, config, seed))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| {
                w.join()
                    .unwrap_or_else(|_| vec![Err(FitError::ThreadPanicked)])
            })
            .collect()
    })
}

/// Chooses among the restarts, in restart order, by [`selection_rule`]: the kept parameters,
/// the kept summary and every summary. The first failed restart is the error.
fn keep_best(
    results: Vec<RestartResult>,
    config: &TrainConfig,
) -> Result<(Vec<f64>, RestartSummary, Vec<RestartSummary>), FitError> {
    let mut best: Option<(Vec<f64>, RestartSummary)> = None;
    let mut summaries = Vec::with_capacity(config.restarts);
    for result in results {
        let (theta, summary) = result?;
        summaries.push(summary);
        let better = match &best {
            None => true,
            Some((_, b)) => is_better(&summary, b, config.regularization),
        };
        if better {
            best = Some((theta, summary));
        }
    }
    let Some((theta, kept)) = best else {
        return Err(FitError::EmptyNet);
    };
    Ok((theta, kept, summaries))
}

/// Whether restart `a` beats restart `b`: larger log evidence (Bayesian), smaller training
/// error (none).
fn is_better(a: &RestartSummary, b: &RestartSummary, regularization: Regularization) -> bool {
    match regularization {
        Regularization::Bayesian => a.log_evidence > b.log_evidence,
        Regularization::None => a.sse_scaled < b.sse_scaled,
    }
}

/// The rule that chooses the kept restart.
fn selection_rule(regularization: Regularization) -> &'static str {
    match regularization {
        Regularization::Bayesian => "largest log evidence",
        Regularization::None => "smallest training error",
    }
}

/// Trains one restart, from the initialisation of `seed`, to a stop.
fn train_once(
    problem: &Problem,
    config: &TrainConfig,
    seed: u64,
) -> Result<(Vec<f64>, RestartSummary), FitError> {
    let bayesian = config.regularization == Regularization::Bayesian;
    let n_p = problem.shape.parameters();
    let n_e = problem.errors() as f64;
    let mut x = DVector::from_vec(initial_parameters(problem.shape, seed));
    let (mut r, mut jac) = problem.jacobian(x.as_slice());
    let mut e_d = r.norm_squared();
    let mut e_w = x.norm_squared();
    let mut gamma = n_p as f64;
    let (mut alpha, mut beta) = initial_hyperparameters(bayesian, gamma, e_d, e_w, n_e);
    let mut objective = beta * e_d + alpha * e_w;
    let mut mu = config.mu_initial;
    let mut normal = Normal::new(&jac);
    let mut epochs = 0;
    let stop = loop {
        let gradient = jac.tr_mul(&r) * beta + &x * alpha;
        if let Some(stop) = stop_before_epoch(config, objective, &gradient, mu, epochs) {
            break stop;
        }
        epochs += 1;
        let mut accepted = false;
        while mu <= config.mu_max {
            if let Some(step) = normal.solve(&jac, beta, mu + alpha, &gradient) {
                let candidate = &x - step;
                let rc = problem.residuals(candidate.as_slice());
                let (e_d2, e_w2) = (rc.norm_squared(), candidate.norm_squared());
                let objective2 = beta * e_d2 + alpha * e_w2;
                if objective2 < objective && objective2.is_finite() {
                    x = candidate;
                    (e_d, e_w, objective) = (e_d2, e_w2, objective2);
                    mu = (mu * config.mu_decrease).max(1e-20);
                    accepted = true;
                    break;
                }
            }
            mu *= config.mu_increase;
        }
        if !accepted {
            break StopReason::MuMax;
        }
        (r, jac) = problem.jacobian(x.as_slice());
        normal = Normal::new(&jac);
        if bayesian && let Some((g, _)) = normal.evidence_terms(beta, alpha, n_p) {
            gamma = g;
            (alpha, beta) = evidence_hyperparameters(gamma, e_d, e_w, n_e);
            objective = beta * e_d + alpha * e_w;
        }
    };
    let log_evidence = if bayesian {
        log_evidence(&normal, objective, alpha, beta, n_p, n_e)?
    } else {
        f64::NAN
    };
    if !x.iter().all(|v| v.is_finite()) {
        return Err(FitError::Diverged { seed });
    }
    let summary = RestartSummary {
        seed,
        epochs,
        stop,
        sse_scaled: e_d,
        gamma,
        log_evidence,
    };
    Ok((x.as_slice().to_vec(), summary))
}

/// Why training stops before the next epoch, if it does: the goal, the gradient, `mu` or the
/// epoch limit, checked in that order.
fn stop_before_epoch(
    config: &TrainConfig,
    objective: f64,
    gradient: &DVector<f64>,
    mu: f64,
    epochs: usize,
) -> Option<StopReason> {
    if objective <= config.goal {
        return Some(StopReason::Goal);
    }
    if 2.0 * gradient.norm() < config.min_grad {
        return Some(StopReason::MinGrad);
    }
    if mu > config.mu_max {
        return Some(StopReason::MuMax);
    }
    if epochs >= config.epochs {
        return Some(StopReason::EpochLimit);
    }
    None
}

/// `(alpha, beta)` before the first epoch: the evidence estimates with `gamma = N_p` (and
/// `beta = 1` where that estimate is not positive) with Bayesian regularization, `(0, 1)`
/// without.
fn initial_hyperparameters(bayesian: bool, gamma: f64, e_d: f64, e_w: f64, n_e: f64) -> (f64, f64) {
    if !bayesian {
        return (0.0, 1.0);
    }
    let (alpha, beta) = evidence_hyperparameters(gamma, e_d, e_w, n_e);
    (alpha, if beta <= 0.0 { 1.0 } else { beta })
}

/// MacKay's re-estimates `alpha = gamma / (2 E_W)` and `beta = (N_e - gamma) / (2 E_D)`, each 1
/// where its sum of squares is zero.
fn evidence_hyperparameters(gamma: f64, e_d: f64, e_w: f64, n_e: f64) -> (f64, f64) {
    let alpha = if e_w == 0.0 { 1.0 } else { gamma / (2.0 * e_w) };
    let beta = if e_d == 0.0 {
        1.0
    } else {
        (n_e - gamma) / (2.0 * e_d)
    };
    (alpha, beta)
}

/// The log evidence `ln p(D | alpha, beta)` at the end of training, without the constant
/// shared by every restart of one architecture.
fn log_evidence(
    normal: &Normal,
    objective: f64,
    alpha: f64,
    beta: f64,
    n_p: usize,
    n_e: f64,
) -> Result<f64, FitError> {
    let (_, log_det) = normal
        .evidence_terms(beta, alpha, n_p)
        .ok_or(FitError::Hessian)?;
    Ok(
        -objective - 0.5 * log_det + 0.5 * n_p as f64 * alpha.ln() + 0.5 * n_e * beta.ln()
            - 0.5 * n_e * std::f64::consts::PI.ln(),
    )
}
