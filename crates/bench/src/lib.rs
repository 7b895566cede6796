//! A virtual test bench for the paper's soft actuator, and the bench-log format.
//!
//! The paper's measurements were never published. This crate provides what the rest of
//! softleg trains and tests against instead:
//!
//! * [`actuator`]: a physically consistent surrogate of the six-airbag fabric actuator, with its
//!   chamber volume `V(theta, P)` and torque derived from it by virtual work;
//! * [`calibration`]: its six parameters fitted to the paper's static operating points;
//! * [`bench`]: the bench protocol (lever held by a winch, stepwise inflation, sensors sampled
//!   every 0.05 s) that produces a data set shaped like the paper's;
//! * [`log`]: the CSV schema of a bench log, which a lab with a real bench can fill in too;
//! * [`solve`]: the one monotone root finder, for the surrogate's inversions and the plant's.

pub mod actuator;
pub mod bench;
pub mod calibration;
pub mod log;
pub mod rng;
pub mod sensors;
pub mod solve;

pub use actuator::{Actuator, ActuatorParams, ActuatorState, GasConditions};
pub use bench::{BenchConfig, BenchRun, run_bench};
pub use log::{BenchLog, BenchRow};

/// Errors of the surrogate, the bench and the log format.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A state outside what the surrogate model describes.
    #[error("outside the actuator model: {0}")]
    OutOfDomain(String),
    /// The calibration fit could not proceed.
    #[error("calibration: {0}")]
    Calibration(String),
    /// A bench configuration value is impossible.
    #[error("bench configuration: {0}")]
    Config(String),
    /// The bench log could not be read or written.
    #[error("cannot read or write {path}")]
    Io {
        /// File involved.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// The bench log is malformed: the message names the line and the column.
    #[error("{path}: {message}")]
    Log {
        /// File involved.
        path: String,
        /// What is wrong, and where.
        message: String,
    },
    /// The air-mass integration rejected a sample.
    #[error(transparent)]
    Pneumatics(#[from] softleg_pneumatics::PneumaticsError),
}
