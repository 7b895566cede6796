//! Scenario files and their runs.
//!
//! A scenario (TOML, see `scenarios/` and [`file::ScenarioFile`]) puts soft actuators (none,
//! one or two) on the knee and ankle of the leg, gives each a command and a controller, and says
//! what they push on: the Rapier multibody leg with its wearer (`load = "multibody"`), or the
//! paper's closed-form loads (`load = "closed-form"`). [`Scenario::run`] runs it and returns the
//! time series and the [`Summary`]; [`Simulation`] is the run itself, for replacing a controller
//! first.
//!
//! - [`series`]: the one declaration of what a run records (CSV, recording, figure);
//! - [`summary`]: the summary and the one declaration of its metrics (JSON, sweep table);
//! - [`mechanics`]: the leg with its wearer, or the paper's closed-form joints.
//!
//! ```
//! use softleg_units::Positive;
//!
//! let mut short = softleg_scenario::Scenario::shipped("knee_45kg")?;
//! short.edit(|f| f.duration_s = Positive::constant(0.5))?;
//! let out = short.run()?;
//! assert_eq!(out.summary.steps, 250);
//! # Ok::<(), softleg_scenario::ScenarioError>(())
//! ```
#![warn(missing_docs)]

mod assets;
mod channel;
mod condition;
pub mod file;
pub mod mechanics;
pub mod observe;
pub mod practice;
pub mod protocol;
mod run;
mod scenario;
pub mod series;
pub mod shipped;
pub mod summary;

pub use assets::{Assets, NetAsset, sha256_hex};
pub use condition::{ConditionSummary, JointEffort, Reduction};
pub use file::{Condition, Feedback, LoadMode, PlantKind, ScenarioFile};
pub use mechanics::HoldDemand;
pub use observe::{ActuatorFrame, Frame, Observer, Start, Unobserved};
pub use protocol::ProtocolOutput;
pub use run::{RunOutput, Simulation, Trial};
pub use scenario::{NEAR_STRENGTH, Scenario};
pub use series::{Series, SeriesError};
pub use softleg_actuator::{ActuatorSignals, ControlContext, Controller};
pub use summary::{
    ActuatorSummary, Event, Level, Provenance, RezeroFigures, Summary, SupplySummary,
};

use softleg_leg::ThetaMap;

/// The README's Rust examples, run as doctests.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

/// The guide's Rust examples (a controller of your own), run as doctests.
#[doc = include_str!("../../../docs/07-controllers.md")]
#[cfg(doctest)]
pub struct GuideControllersDoctests;

/// The bending-angle map of a joint of the shipped leg.
pub fn theta_map(joint: &str) -> Option<ThetaMap> {
    match joint {
        "knee" => Some(ThetaMap::KNEE),
        "ankle" => Some(ThetaMap::ANKLE),
        "hip" => Some(ThetaMap::HIP),
        _ => None,
    }
}

/// What can go wrong loading or running a scenario. Each variant's message says what and where;
/// its cause, when there is one, is its `source()` (print the chain, as `{:#}` with anyhow does,
/// for the whole story on one line).
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// A file cannot be read.
    #[error("cannot read {path}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The scenario is not valid TOML, does not match the schema, or has a value its field's
    /// type refuses (the message names the field and the line).
    #[error(transparent)]
    Parse(Box<file::TomlError>),
    /// Fields that contradict each other, or a value the run's set-up refuses (an angle outside
    /// the joint's range, a joint the leg does not have).
    #[error("{field}: {message}")]
    Invalid {
        /// Dotted path of the field.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A file's fields break a rule (the cause says which); `file` names the file. The message
    /// is the file's name and the cause's, on one line.
    #[error("{file}: {cause}")]
    InFile {
        /// The file (its path, or what it is).
        file: String,
        /// What is wrong.
        cause: Box<ScenarioError>,
    },
    /// A typed quantity outside its physical or rated range (a unit slip, most often: a
    /// pressure typed in Pa in a kPa field); the [`file::RangeError`] carries the field, the
    /// value, the range and the unit it would fit in.
    #[error(transparent)]
    OutOfRange(Box<file::RangeError>),
    /// The actuator refused its set-up from a field (its nets do not fit the plant, no free
    /// state at the start angle, ...); the actuator's error is the cause.
    #[error("{field}")]
    Setup {
        /// Dotted path of the field.
        field: String,
        /// Cause.
        source: Box<softleg_actuator::ActuatorError>,
    },
    /// The scenario cannot be written as TOML.
    #[error("scenario as TOML")]
    Serialize(#[source] toml::ser::Error),
    /// The leg's description is unusable, or the leg refused its set-up.
    #[error("leg")]
    Leg(#[source] Box<softleg_leg::LegError>),
    /// A net's file is unusable (the net's error names the file).
    #[error(transparent)]
    Net(Box<softleg_nets::NetError>),
    /// The nets' bench-session sensors file is unusable (the error names the file).
    #[error(transparent)]
    SessionSensors(Box<softleg_bench::BenchError>),
    /// An actuator (its plant or its estimator) failed partway through the run.
    #[error("at t = {time_s:.3} s: the {part} of the actuator on '{joint}'")]
    Actuator {
        /// Simulated time, s.
        time_s: f64,
        /// The joint.
        joint: String,
        /// `plant` or `estimator`.
        part: &'static str,
        /// Cause.
        source: Box<softleg_actuator::ActuatorError>,
    },
    /// A controller failed.
    #[error("at t = {time_s:.3} s: controller '{controller}' of '{joint}'")]
    Controller {
        /// Simulated time, s.
        time_s: f64,
        /// The joint.
        joint: String,
        /// The controller's kind.
        controller: String,
        /// Cause.
        source: Box<softleg_actuator::ActuatorError>,
    },
    /// A controller asked for a flow that is not a number.
    #[error(
        "at t = {time_s:.3} s: controller '{controller}' of '{joint}': asked for a flow of {flow_m3_s} m3/s"
    )]
    NonFiniteFlow {
        /// Simulated time, s.
        time_s: f64,
        /// The joint.
        joint: String,
        /// The controller's kind.
        controller: String,
        /// What it asked for.
        flow_m3_s: f64,
    },
    /// The simulation produced a value that is not a number, or a row that does not fit the
    /// series' declaration.
    #[error("at t = {time_s:.3} s: {message}")]
    Diverged {
        /// Simulated time, s.
        time_s: f64,
        /// What happened.
        message: String,
    },
    /// The observer (a recorder) failed.
    #[error("at t = {time_s:.3} s: the observer")]
    Observer {
        /// Simulated time, s.
        time_s: f64,
        /// Cause: the observer's own error type.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl From<file::TomlError> for ScenarioError {
    fn from(e: file::TomlError) -> Self {
        ScenarioError::Parse(Box::new(e))
    }
}

impl From<file::RangeError> for ScenarioError {
    fn from(e: file::RangeError) -> Self {
        ScenarioError::OutOfRange(Box::new(e))
    }
}

impl From<softleg_leg::LegError> for ScenarioError {
    fn from(e: softleg_leg::LegError) -> Self {
        ScenarioError::Leg(Box::new(e))
    }
}

impl From<softleg_bench::BenchError> for ScenarioError {
    fn from(e: softleg_bench::BenchError) -> Self {
        ScenarioError::SessionSensors(Box::new(e))
    }
}

impl From<softleg_nets::NetError> for ScenarioError {
    fn from(e: softleg_nets::NetError) -> Self {
        ScenarioError::Net(Box::new(e))
    }
}
