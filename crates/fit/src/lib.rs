//! Fitting the paper's pneumatic networks: Bayesian-regularized Levenberg-Marquardt (MATLAB's
//! `trainbr`) in Rust, the four nets of Shi & Wijesundara (2026, Table 1), and their evaluation.
//!
//! * [`trainbr`]: the training algorithm, for any small tansig/linear net.
//! * [`paper`]: the four nets (Net_A [M, theta] -> P, Net_B [M, P] -> tau, Net_C [M, P] -> theta,
//!   Net_D [M, P] -> [theta, tau]), built from a bench log and trained with a held-out split and
//!   k-fold cross-validation.
//! * [`evaluate`]: error metrics on any data set, and a monotonicity check of each fitted
//!   function over the feasible part of the confidence box.
//! * [`unit`]: a unit calibration without an angle sensor (a syringe's known mass step and a
//!   ramp on a stop) that gives a unit's flow-meter and gauge factors against the nets' unit.
//! * [`coverage`]: which states of a run lie outside the convex hull of a bench log's training
//!   inputs (the hull each fitted 2-input net carries).

pub mod coverage;
pub mod evaluate;
mod init;
mod normal;
pub mod paper;
mod problem;
mod quantity;
pub mod trainbr;
pub mod unit;

pub use paper::{
    FitAllConfig, FitProgress, FittedNet, NetSpec, PAPER_NETS, fit_all, fit_all_observed,
};
pub use trainbr::{Dataset, Fit, Regularization, StopReason, TrainConfig, train};

/// What can go wrong while fitting.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// Inputs and targets with different numbers of rows, or no signals.
    #[error("training data: inputs and targets do not have matching rows")]
    RowMismatch,
    /// Too few samples.
    #[error("training data: {rows} samples are too few to train on")]
    TooFewSamples {
        /// Samples given.
        rows: usize,
    },
    /// No samples at all to evaluate on.
    #[error("training data: no samples to evaluate on")]
    NoSamples,
    /// A signal with a value that is not a number.
    #[error("training data: {signal} has a value that is not finite")]
    NotFinite {
        /// The signal.
        signal: String,
    },
    /// A signal that does not vary.
    #[error("training data: {signal} is constant ({value}) in the training data")]
    Constant {
        /// The signal.
        signal: String,
        /// Its one value.
        value: f64,
    },
    /// Zero restarts or a hidden layer of size zero.
    #[error("fit configuration: restarts and every hidden layer size must be at least 1")]
    EmptyNet,
    /// A hold-out stride below 2.
    #[error("fit configuration: holdout_every must be at least 2, got {holdout_every}")]
    Holdout {
        /// The stride given.
        holdout_every: usize,
    },
    /// A restart whose parameters left the numbers.
    #[error("training: restart with seed {seed} diverged")]
    Diverged {
        /// The restart's seed.
        seed: u64,
    },
    /// The Hessian at the end of training is not positive definite.
    #[error("training: the Hessian is not positive definite at the end of training")]
    Hessian,
    /// A training thread panicked.
    #[error("training: a training thread panicked")]
    ThreadPanicked,
    /// The training inputs of a 2-input net span no area (fewer than three rows off one line):
    /// they have no convex hull.
    #[error("training data: the inputs {inputs:?} have no convex hull")]
    Hull {
        /// The inputs' names.
        inputs: Vec<String>,
        /// Why.
        source: softleg_nets::HullError,
    },
    /// A net could not be built or evaluated.
    #[error(transparent)]
    Net(#[from] softleg_nets::NetError),
}
