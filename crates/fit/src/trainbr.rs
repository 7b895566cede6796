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

use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use softleg_bench::rng::SeededRng;
use softleg_nets::{Activation, Layer, Net, Signal};

use crate::FitError;
use crate::init::{nguyen_widrow, uniform};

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

/// The architecture, with the flat parameter layout: per layer, weights row-major then biases.
struct Shape {
    sizes: Vec<usize>, // inputs, hidden..., outputs
}

impl Shape {
    fn layers(&self) -> usize {
        self.sizes.len() - 1
    }
    fn parameters(&self) -> usize {
        self.sizes.windows(2).map(|w| w[1] * (w[0] + 1)).sum()
    }
    fn activation(&self, l: usize) -> Activation {
        if l + 1 == self.layers() {
            Activation::Linear
        } else {
            Activation::Tansig
        }
    }
    fn to_layers(&self, theta: &[f64]) -> Vec<Layer> {
        let mut at = 0;
        (0..self.layers())
            .map(|l| {
                let (i, o) = (self.sizes[l], self.sizes[l + 1]);
                let weights = theta[at..at + i * o].to_vec();
                let biases = theta[at + i * o..at + i * o + o].to_vec();
                at += i * o + o;
                Layer {
                    inputs: i,
                    outputs: o,
                    weights,
                    biases,
                    activation: self.activation(l),
                }
            })
            .collect()
    }
}

/// Scaled data and the work buffers of forward and backward passes.
struct Problem<'a> {
    shape: &'a Shape,
    x: Vec<f64>, // scaled, rows x n_in
    t: Vec<f64>, // scaled, rows x n_out
    rows: usize,
}

impl Problem<'_> {
    fn errors(&self) -> usize {
        self.rows * self.shape.sizes[self.shape.layers()]
    }

    /// Forward pass of one sample; `acts[l]` gets layer `l`'s input (acts[0] = x).
    fn forward(&self, theta: &[f64], row: usize, acts: &mut [Vec<f64>]) {
        let s = &self.shape.sizes;
        acts[0].copy_from_slice(&self.x[row * s[0]..(row + 1) * s[0]]);
        let mut at = 0;
        for l in 0..self.shape.layers() {
            let (i, o) = (s[l], s[l + 1]);
            let (w, b) = (&theta[at..at + i * o], &theta[at + i * o..at + i * o + o]);
            at += i * o + o;
            let act = self.shape.activation(l);
            let (before, after) = acts.split_at_mut(l + 1);
            let input = &before[l];
            for j in 0..o {
                let n = w[j * i..(j + 1) * i]
                    .iter()
                    .zip(input)
                    .fold(b[j], |acc, (w, x)| acc + w * x);
                after[0][j] = act.apply(n);
            }
        }
    }

    fn buffers(&self) -> Vec<Vec<f64>> {
        self.shape.sizes.iter().map(|&n| vec![0.0; n]).collect()
    }

    /// Residuals y - t on scaled data.
    fn residuals(&self, theta: &[f64]) -> DVector<f64> {
        let no = self.shape.sizes[self.shape.layers()];
        let mut acts = self.buffers();
        let mut r = DVector::zeros(self.errors());
        for row in 0..self.rows {
            self.forward(theta, row, &mut acts);
            for k in 0..no {
                r[row * no + k] = acts[self.shape.layers()][k] - self.t[row * no + k];
            }
        }
        r
    }

    /// Residuals and their Jacobian d(y)/d(theta), by backpropagation per sample and output.
    fn jacobian(&self, theta: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
        let s = &self.shape.sizes;
        let layers = self.shape.layers();
        let no = s[layers];
        let mut acts = self.buffers();
        let mut r = DVector::zeros(self.errors());
        let mut jac = DMatrix::zeros(self.errors(), self.shape.parameters());
        let mut offsets = Vec::with_capacity(layers);
        let mut at = 0;
        for l in 0..layers {
            offsets.push(at);
            at += s[l + 1] * (s[l] + 1);
        }
        let widest = *s.iter().max().unwrap_or(&1);
        let (mut delta, mut next) = (vec![0.0; widest], vec![0.0; widest]);
        for row in 0..self.rows {
            self.forward(theta, row, &mut acts);
            for k in 0..no {
                let e = row * no + k;
                r[e] = acts[layers][k] - self.t[e];
                delta[..no].iter_mut().for_each(|d| *d = 0.0);
                delta[k] = 1.0; // linear output layer
                for l in (0..layers).rev() {
                    let (i, o) = (s[l], s[l + 1]);
                    let base = offsets[l];
                    for j in 0..o {
                        for m in 0..i {
                            jac[(e, base + j * i + m)] = delta[j] * acts[l][m];
                        }
                        jac[(e, base + i * o + j)] = delta[j];
                    }
                    if l > 0 {
                        let w = &theta[base..base + i * o];
                        for m in 0..i {
                            let back: f64 = (0..o).map(|j| w[j * i + m] * delta[j]).sum();
                            let a = acts[l][m];
                            next[m] = back * (1.0 - a * a); // tansig' = 1 - a^2
                        }
                        delta[..i].copy_from_slice(&next[..i]);
                    }
                }
            }
        }
        (r, jac)
    }
}

/// The linear algebra of one epoch, on whichever side is smaller.
enum Normal {
    /// `J'J`, `N_p x N_p`.
    Parameters(DMatrix<f64>),
    /// `J J'`, `N_e x N_e`, with J kept for the Woodbury products.
    Errors(DMatrix<f64>),
}

impl Normal {
    fn new(jac: &DMatrix<f64>) -> Self {
        if jac.nrows() >= jac.ncols() {
            Normal::Parameters(jac.tr_mul(jac))
        } else {
            Normal::Errors(jac * jac.transpose())
        }
    }

    /// `(c I + beta J'J)^-1 v`, or None if the system is not positive definite.
    fn solve(
        &self,
        jac: &DMatrix<f64>,
        beta: f64,
        c: f64,
        v: &DVector<f64>,
    ) -> Option<DVector<f64>> {
        match self {
            Normal::Parameters(jtj) => {
                let a = jtj * beta + DMatrix::identity(jtj.nrows(), jtj.ncols()) * c;
                a.cholesky().map(|ch| ch.solve(v))
            }
            Normal::Errors(g) => {
                // (cI + beta J'J)^-1 = (1/c) (I - beta J' (cI + beta J J')^-1 J)
                let k = g * beta + DMatrix::identity(g.nrows(), g.ncols()) * c;
                let ch = k.cholesky()?;
                let inner = ch.solve(&(jac * v));
                Some((v - jac.tr_mul(&inner) * beta) / c)
            }
        }
    }

    /// `(gamma, ln det H)` for `H = beta J'J + alpha I`.
    fn evidence_terms(&self, beta: f64, alpha: f64, parameters: usize) -> Option<(f64, f64)> {
        let (k, extra) = match self {
            Normal::Parameters(jtj) => (
                jtj * beta + DMatrix::identity(jtj.nrows(), jtj.ncols()) * alpha,
                0,
            ),
            Normal::Errors(g) => (
                g * beta + DMatrix::identity(g.nrows(), g.ncols()) * alpha,
                parameters - g.nrows(),
            ),
        };
        let ch = k.clone().cholesky()?;
        let trace_inv = ch.inverse().trace();
        let log_det = 2.0 * ch.l_dirty().diagonal().iter().map(|d| d.ln()).sum::<f64>()
            + extra as f64 * alpha.ln();
        // Direct: gamma = N_p - alpha tr(H^-1). Gram side: gamma = N_e - alpha tr((alpha I + beta J J')^-1).
        let n = k.nrows() as f64;
        Some((n - alpha * trace_inv, log_det))
    }
}

/// Trains a net on `data`: `config.restarts` initialisations, each trained to a stop. With
/// Bayesian regularization the restart with the largest log evidence is kept (MacKay's rule for
/// choosing among local optima of one architecture); without it, the one with the smallest
/// training error.
pub fn train(data: &Dataset, config: &TrainConfig) -> Result<Fit, FitError> {
    let (ni, no) = (data.inputs.len(), data.targets.len());
    let rows = data.rows();
    if ni == 0 || no == 0 || data.x.len() != rows * ni || data.t.len() != rows * no {
        return Err(FitError::Data(
            "inputs and targets do not have matching rows".into(),
        ));
    }
    if rows < 2 {
        return Err(FitError::Data(format!(
            "{rows} samples are too few to train on"
        )));
    }
    if config.restarts == 0 || config.hidden.contains(&0) {
        return Err(FitError::Data(
            "restarts and every hidden layer size must be at least 1".into(),
        ));
    }
    let signals = |names: &[(String, String)],
                   values: &[f64],
                   width: usize|
     -> Result<Vec<Signal>, FitError> {
        names
            .iter()
            .enumerate()
            .map(|(k, (name, unit))| {
                let column = values.iter().skip(k).step_by(width);
                let (lo, hi) = column.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(*v), hi.max(*v))
                });
                if !(lo.is_finite() && hi.is_finite()) {
                    return Err(FitError::Data(format!(
                        "{name} has a value that is not finite"
                    )));
                }
                if hi <= lo {
                    return Err(FitError::Data(format!(
                        "{name} is constant ({lo}) in the training data"
                    )));
                }
                Ok(Signal::new(name, unit, lo, hi))
            })
            .collect()
    };
    let input_signals = signals(&data.inputs, &data.x, ni)?;
    let target_signals = signals(&data.targets, &data.t, no)?;
    let scale = |values: &[f64], sig: &[Signal]| -> Vec<f64> {
        let scalings: Vec<_> = sig.iter().map(softleg_nets::Scaling::of).collect();
        values
            .iter()
            .enumerate()
            .map(|(k, v)| scalings[k % sig.len()].forward(*v))
            .collect()
    };
    let mut sizes = vec![ni];
    sizes.extend(&config.hidden);
    sizes.push(no);
    let shape = Shape { sizes };
    let problem = Problem {
        shape: &shape,
        x: scale(&data.x, &input_signals),
        t: scale(&data.t, &target_signals),
        rows,
    };

    // Restarts are independent: run them on all cores, then choose in restart order, so the
    // result does not depend on the number of threads.
    let seeds: Vec<u64> = (0..config.restarts)
        .map(|k| config.seed.wrapping_add(k as u64))
        .collect();
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(seeds.len());
    let chunk = seeds.len().div_ceil(threads);
    let results: Vec<Result<(Vec<f64>, RestartSummary), FitError>> = std::thread::scope(|scope| {
        let workers: Vec<_> = seeds
            .chunks(chunk)
            .map(|part| {
                let problem = &problem;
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
                w.join().unwrap_or_else(|_| {
                    vec![Err(FitError::Training("a training thread panicked".into()))]
                })
            })
            .collect()
    });
    let mut best: Option<(Vec<f64>, RestartSummary)> = None;
    let mut summaries = Vec::with_capacity(config.restarts);
    for result in results {
        let (theta, summary) = result?;
        summaries.push(summary);
        let better = match &best {
            None => true,
            Some((_, b)) => match config.regularization {
                Regularization::Bayesian => summary.log_evidence > b.log_evidence,
                Regularization::None => summary.sse_scaled < b.sse_scaled,
            },
        };
        if better {
            best = Some((theta, summary));
        }
    }
    let Some((theta, kept)) = best else {
        return Err(FitError::Data("no restart was run".into()));
    };
    let net = Net::new(input_signals, target_signals, shape.to_layers(&theta))
        .map_err(|e| FitError::Training(e.to_string()))?;
    Ok(Fit {
        parameters: shape.parameters(),
        net,
        kept,
        restarts: summaries,
        regularization: config.regularization,
        selection: match config.regularization {
            Regularization::Bayesian => "largest log evidence",
            Regularization::None => "smallest training error",
        },
    })
}

fn initial_parameters(shape: &Shape, seed: u64) -> Vec<f64> {
    let mut rng = SeededRng::new(seed);
    let mut theta = Vec::with_capacity(shape.parameters());
    for l in 0..shape.layers() {
        let (i, o) = (shape.sizes[l], shape.sizes[l + 1]);
        let (w, b) = match shape.activation(l) {
            Activation::Tansig => nguyen_widrow(o, i, &mut rng),
            Activation::Linear => uniform(o, i, &mut rng),
        };
        theta.extend(w);
        theta.extend(b);
    }
    theta
}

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
    let (mut alpha, mut beta) = if bayesian {
        let beta = if e_d == 0.0 {
            1.0
        } else {
            (n_e - gamma) / (2.0 * e_d)
        };
        (
            if e_w == 0.0 { 1.0 } else { gamma / (2.0 * e_w) },
            if beta <= 0.0 { 1.0 } else { beta },
        )
    } else {
        (0.0, 1.0)
    };
    let mut objective = beta * e_d + alpha * e_w;
    let mut mu = config.mu_initial;
    let mut normal = Normal::new(&jac);
    let mut epochs = 0;
    let stop = loop {
        let gradient = jac.tr_mul(&r) * beta + &x * alpha;
        if objective <= config.goal {
            break StopReason::Goal;
        }
        if 2.0 * gradient.norm() < config.min_grad {
            break StopReason::MinGrad;
        }
        if mu > config.mu_max {
            break StopReason::MuMax;
        }
        if epochs >= config.epochs {
            break StopReason::EpochLimit;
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
            alpha = if e_w == 0.0 { 1.0 } else { gamma / (2.0 * e_w) };
            beta = if e_d == 0.0 {
                1.0
            } else {
                (n_e - gamma) / (2.0 * e_d)
            };
            objective = beta * e_d + alpha * e_w;
        }
    };
    let log_evidence = if bayesian {
        let (_, log_det) = normal.evidence_terms(beta, alpha, n_p).ok_or_else(|| {
            FitError::Training("the Hessian is not positive definite at the end of training".into())
        })?;
        -objective - 0.5 * log_det + 0.5 * n_p as f64 * alpha.ln() + 0.5 * n_e * beta.ln()
            - 0.5 * n_e * std::f64::consts::PI.ln()
    } else {
        f64::NAN
    };
    if !x.iter().all(|v| v.is_finite()) {
        return Err(FitError::Training(format!(
            "restart with seed {seed} diverged"
        )));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn toy_problem() -> (Shape, Vec<f64>, Vec<f64>) {
        let shape = Shape {
            sizes: vec![2, 4, 3, 2],
        };
        let mut rng = SeededRng::new(3);
        let x: Vec<f64> = (0..10).map(|_| rng.symmetric(1.0)).collect();
        let t: Vec<f64> = (0..10).map(|_| rng.symmetric(1.0)).collect();
        (shape, x, t)
    }

    #[test]
    fn backpropagated_jacobian_matches_finite_differences() {
        let (shape, x, t) = toy_problem();
        let problem = Problem {
            shape: &shape,
            x,
            t,
            rows: 5,
        };
        let theta = initial_parameters(&shape, 11);
        let (_, jac) = problem.jacobian(&theta);
        let h = 1e-6;
        for p in 0..shape.parameters() {
            let (mut up, mut down) = (theta.clone(), theta.clone());
            up[p] += h;
            down[p] -= h;
            let fd = (problem.residuals(&up) - problem.residuals(&down)) / (2.0 * h);
            for e in 0..problem.errors() {
                assert!(
                    (fd[e] - jac[(e, p)]).abs() < 1e-8,
                    "param {p}, error {e}: {} vs {}",
                    fd[e],
                    jac[(e, p)]
                );
            }
        }
    }

    #[test]
    fn both_sides_of_woodbury_give_the_same_step_and_gamma() {
        let (shape, x, t) = toy_problem();
        let problem = Problem {
            shape: &shape,
            x,
            t,
            rows: 5,
        };
        let theta = initial_parameters(&shape, 5);
        let (r, jac) = problem.jacobian(&theta); // 10 errors, 33 parameters
        assert!(jac.nrows() < jac.ncols());
        let v = jac.tr_mul(&r);
        let direct = Normal::Parameters(jac.tr_mul(&jac));
        let gram = Normal::Errors(&jac * jac.transpose());
        let (a, b) = (
            direct.solve(&jac, 2.0, 0.3, &v).unwrap(),
            gram.solve(&jac, 2.0, 0.3, &v).unwrap(),
        );
        assert!((a - b).amax() < 1e-10);
        let (ga, la) = direct.evidence_terms(2.0, 0.3, shape.parameters()).unwrap();
        let (gb, lb) = gram.evidence_terms(2.0, 0.3, shape.parameters()).unwrap();
        assert!(
            (ga - gb).abs() < 1e-9 && (la - lb).abs() < 1e-9,
            "gamma {ga} vs {gb}, ln det {la} vs {lb}"
        );
        assert!(
            ga > 0.0 && ga < 10.0,
            "gamma cannot exceed the number of errors: {ga}"
        );
    }
}
