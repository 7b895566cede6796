//! The soft actuator of Shi & Wijesundara (2026) as a plugin that pushes on a joint, and the
//! angle-sensorless control around it.
//!
//! The data path of one actuator, in the order a control period sees it:
//!
//! - a [`Controller`] (the paper's: [`PidController`], a [`Pid`] on the angle error, true or
//!   estimated) turns what it sees each control period ([`ControlContext`]) into a commanded
//!   volumetric flow;
//! - [`Valve`] saturates it and delivers it after a transport delay;
//! - [`SoftActuator`] integrates its air mass from the delivered flow (Eq. 32), asks its
//!   [`Plant`] for the pressure and torque at that mass and the joint's bending angle, vents
//!   through a relief valve above a pressure cap, keeps the air ledger, and returns a push-only
//!   torque; it implements [`softleg_plugin::JointTorque`], so it plugs into the Rapier leg or the
//!   closed-form joint;
//! - [`Estimator`] is the controller's side: it samples the flow and pressure sensors once per
//!   control period, integrates its own air mass and maps (mass, pressure) to angle and torque
//!   with Net_C and Net_B.
//!
//! SI units throughout (kg, Pa, m^3/s, rad, N m); the nets' own units (g, kPa, deg) stay inside
//! [`Plant`] and [`Estimator`].
#![warn(missing_docs)]

mod command;
pub mod control;
mod estimator;
mod pid;
mod plant;
mod soft;
mod valve;

pub use command::Command;
pub use control::{ActuatorSignals, ControlContext, Controller, PidController, Statics};
pub use estimator::{Estimate, Estimator, SensorErrors};
pub use pid::{Pid, PidGains};
pub use plant::{Plant, PlantModel, Prediction};
pub use soft::{ActuatorEvent, AirLedger, Readout, SoftActuator, SoftActuatorConfig};
pub use valve::{Valve, ValveConfig};

/// Errors of the actuator, its plant, the estimator and the controller.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ActuatorError {
    /// A configuration value is impossible; the message names it.
    #[error("{0}")]
    Config(String),
    /// A net refused its input (policy `error`) or is malformed.
    #[error("{0}")]
    Net(String),
    /// The surrogate plant was driven outside its domain.
    #[error("{0}")]
    Surrogate(String),
    /// The air-mass integration got an impossible sample.
    #[error("{0}")]
    Pneumatics(String),
}

impl From<softleg_nets::NetError> for ActuatorError {
    fn from(e: softleg_nets::NetError) -> Self {
        ActuatorError::Net(e.to_string())
    }
}

impl From<softleg_bench::BenchError> for ActuatorError {
    fn from(e: softleg_bench::BenchError) -> Self {
        ActuatorError::Surrogate(e.to_string())
    }
}

/// A root the plant's solve could not find: the function's own error, or the bracket's words.
impl From<softleg_bench::solve::SolveError<ActuatorError>> for ActuatorError {
    fn from(e: softleg_bench::solve::SolveError<ActuatorError>) -> Self {
        match e {
            softleg_bench::solve::SolveError::Function(e) => e,
            e => ActuatorError::Config(e.to_string()),
        }
    }
}

impl From<softleg_pneumatics::PneumaticsError> for ActuatorError {
    fn from(e: softleg_pneumatics::PneumaticsError) -> Self {
        ActuatorError::Pneumatics(e.to_string())
    }
}

/// Converts dm^3/min (the paper's flow unit) to m^3/s.
pub fn dm3_min_to_m3_s(flow_dm3_min: f64) -> f64 {
    softleg_pneumatics::units::dm3_min_to_m3_s(flow_dm3_min)
}
