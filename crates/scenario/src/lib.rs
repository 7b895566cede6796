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
//! let scenario = softleg_scenario::Scenario::shipped("knee_45kg").unwrap();
//! let mut short = scenario.clone();
//! short.file.duration_s = 0.5;
//! let out = short.run().unwrap();
//! assert_eq!(out.summary.steps, 250);
//! ```
#![warn(missing_docs)]

mod channel;
pub mod file;
pub mod mechanics;
pub mod observe;
mod run;
mod scenario;
pub mod series;
pub mod shipped;
pub mod summary;

pub use file::{Feedback, LoadMode, PlantKind, ScenarioFile};
pub use observe::{ActuatorFrame, Frame, Observer, Start, Unobserved};
pub use run::Simulation;
pub use scenario::{Assets, NetAsset, RunOutput, Scenario, sha256_hex};
pub use series::Series;
pub use softleg_actuator::{ActuatorSignals, ControlContext, Controller};
pub use summary::{ActuatorSummary, Event, Provenance, Summary};

use softleg_leg::ThetaMap;

/// The README's Rust examples, run as doctests.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

/// The bending-angle map of a joint of the shipped leg.
pub fn theta_map(joint: &str) -> Option<ThetaMap> {
    match joint {
        "knee" => Some(ThetaMap::KNEE),
        "ankle" => Some(ThetaMap::ANKLE),
        _ => None,
    }
}

/// What can go wrong loading or running a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// A file cannot be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The scenario is not valid TOML or does not match the schema.
    #[error("{source_name}{location}: {message}")]
    Parse {
        /// File (or other source) name.
        source_name: String,
        /// " line N", or empty.
        location: String,
        /// The parser's message (names the field).
        message: String,
    },
    /// A field has an impossible value.
    #[error("{field}: {message}")]
    Invalid {
        /// Dotted path of the field.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The leg or a net file is unusable.
    #[error("{0}")]
    Asset(String),
    /// The run failed partway.
    #[error("at t = {time_s:.3} s: {message}")]
    Run {
        /// Simulated time.
        time_s: f64,
        /// What happened.
        message: String,
    },
}
