//! Fitting the paper's pneumatic networks: Bayesian-regularized Levenberg-Marquardt (MATLAB's
//! `trainbr`) in Rust, the four nets of Shi & Wijesundara (2026, Table 1), and their evaluation.
//!
//! * [`trainbr`]: the training algorithm, for any small tansig/linear net.
//! * [`paper`]: the four nets (Net_A [M, theta] -> P, Net_B [M, P] -> tau, Net_C [M, P] -> theta,
//!   Net_D [M, P] -> [theta, tau]), built from a bench log and trained with a held-out split and
//!   k-fold cross-validation.
//! * [`evaluate`]: error metrics on any data set, and a monotonicity check of each fitted
//!   function over the feasible part of the confidence box.

pub mod evaluate;
mod init;
mod normal;
pub mod paper;
mod problem;
pub mod trainbr;

pub use paper::{FitAllConfig, FittedNet, NetSpec, PAPER_NETS, fit_all};
pub use trainbr::{Dataset, Fit, Regularization, StopReason, TrainConfig, train};

/// What can go wrong while fitting.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// The data cannot be trained on; the message says why.
    #[error("training data: {0}")]
    Data(String),
    /// Training failed numerically.
    #[error("training: {0}")]
    Training(String),
    /// A configuration value is impossible.
    #[error("fit configuration: {0}")]
    Config(String),
    /// A net could not be evaluated.
    #[error(transparent)]
    Net(#[from] softleg_nets::NetError),
}
