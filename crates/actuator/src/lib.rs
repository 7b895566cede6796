//! The soft actuator of Shi & Wijesundara (2026) as a plugin that pushes on a joint, and the
//! angle-sensorless control around it.
//!
//! The data path of one actuator, in the order a control period sees it:
//!
//! - a [`Controller`] (the paper's: [`PidController`], a [`Pid`] on the angle error, true or
//!   estimated) turns what it sees each control period ([`ControlContext`]) into a commanded
//!   volumetric flow;
//! - [`Valve`] saturates it and delivers it after a dead time that may vary with the flow's
//!   direction, the bag's pressure or a schedule ([`DeadTimeModel`]), with an optional lag;
//! - [`SoftActuator`] integrates its air mass from the delivered flow (Eq. 32), asks its
//!   [`Plant`] for the pressure and torque at that mass and the joint's bending angle, vents
//!   through a relief valve above a pressure cap, keeps the air ledger, and returns a push-only
//!   torque; it implements [`softleg_plugin::JointTorque`], so it plugs into the Rapier leg or the
//!   closed-form joint;
//! - [`Estimator`] is the controller's side: it samples the flow and pressure sensors once per
//!   control period, integrates its own air mass and maps (mass, pressure) to angle and torque
//!   with Net_C and Net_B; [`DelayIdentifier`] finds the valve's dead time from the commands
//!   and the flow meter's readings.
//!
//! SI units throughout (kg, Pa, m^3/s, rad, N m); the nets' own units (g, kPa, deg) stay inside
//! [`Plant`] and [`Estimator`].
#![warn(missing_docs)]

pub mod assist;
mod command;
pub mod control;
mod estimator;
pub mod fault;
pub mod identify;
pub mod monitor;
mod pid;
mod plant;
mod soft;
pub mod tracker;
mod valve;
pub mod zero;

pub use assist::{TorqueAssist, TorqueAssistConfig};
pub use command::{Command, WaypointError, Waypoints};
pub use control::{ActuatorSignals, ControlContext, Controller, PidController, Statics};
pub use estimator::{Estimate, Estimator, LineInstruments};
pub use identify::{DelayIdentifier, IdentifierConfig};
pub use pid::{Pid, PidGains};
pub use plant::{Plant, PlantModel, Prediction};
pub use soft::{
    ActuatorEvent, AirLedger, Readout, SoftActuator, SoftActuatorConfig, Stops, TorqueSign,
};
pub use tracker::{AngleTracker, TrackerError};
pub use valve::{DeadTimeModel, DeadTimes, FlowDirection, Valve, ValveConfig};
pub use zero::{MeterZero, ValveHold, ZeroConfig, ZeroSchedule};

/// Errors of the actuator, its plant, the estimator and the controller: one variant per kind of
/// failure, with its data and, where there is one, its cause as `source()`.
#[derive(Debug, thiserror::Error)]
pub enum ActuatorError {
    /// A net refused its input (policy `error`) or is malformed (the net's error says which).
    #[error(transparent)]
    Net(#[from] softleg_nets::NetError),
    /// The surrogate plant was driven outside its domain.
    #[error("the surrogate plant")]
    Surrogate(#[from] softleg_bench::BenchError),
    /// The air-mass integration got an impossible sample.
    #[error("the air-mass integration")]
    Pneumatics(#[from] softleg_pneumatics::PneumaticsError),
    /// A posture given to the statics model has the wrong number of angles or a non-finite one.
    #[error(
        "a posture for the statics model needs one finite bending angle per actuator ({actuators}), got {posture_rad:?}"
    )]
    Posture {
        /// Actuators in the run.
        actuators: usize,
        /// The posture given, rad.
        posture_rad: Vec<f64>,
    },
    /// A controller asked for an actuator the context does not have.
    #[error("no actuator {index} in a control context of {actuators}")]
    NoActuator {
        /// The index asked for.
        index: usize,
        /// Actuators in the context.
        actuators: usize,
    },
    /// The statics model could not evaluate a posture (its own error is the cause).
    #[error("the statics model")]
    Statics(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// The plant has no free (zero-torque) state at this angle inside its nets' mass range.
    #[error(
        "the plant has no free (zero-torque) state at {angle_deg:.1} deg inside the nets' mass range {mass_min_g:.3}..{mass_max_g:.3} g; give the initial mass"
    )]
    NoFreeState {
        /// The bending angle, deg.
        angle_deg: f64,
        /// The nets' smallest mass, g.
        mass_min_g: f64,
        /// The nets' largest mass, g.
        mass_max_g: f64,
    },
    /// A root the plant's solve could not find.
    #[error("the plant's solve")]
    Solve(#[source] softleg_bench::solve::SolveError<std::convert::Infallible>),
    /// The gas conditions are not positive.
    #[error("gas conditions must be positive, got {temp_k} K and {p_atm_pa} Pa")]
    GasConditions {
        /// Temperature, K.
        temp_k: f64,
        /// Atmospheric pressure, Pa.
        p_atm_pa: f64,
    },
    /// A simulated estimator was asked to use a measured temperature that its sensors do not
    /// read.
    #[error(
        "the simulated sensors read no temperature: an estimator with a measured temperature takes logged rows (Estimator::sample_logged)"
    )]
    NoTemperatureReading,
}

/// A root the plant's solve could not find: the function's own error, or the bracket's data.
impl From<softleg_bench::solve::SolveError<ActuatorError>> for ActuatorError {
    fn from(e: softleg_bench::solve::SolveError<ActuatorError>) -> Self {
        use softleg_bench::solve::SolveError as S;
        ActuatorError::Solve(match e {
            S::Function(e) => return e,
            S::RootBelow { lo, f_lo } => S::RootBelow { lo, f_lo },
            S::RootAbove { hi, f_hi } => S::RootAbove { hi, f_hi },
            S::Decreasing { lo, f_lo, hi, f_hi } => S::Decreasing { lo, f_lo, hi, f_hi },
            S::NoConvergence { lo, hi, iterations } => S::NoConvergence { lo, hi, iterations },
        })
    }
}
