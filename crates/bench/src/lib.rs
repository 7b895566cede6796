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
//! * [`protocol`]: segment protocols (holds at any flow up to the relief cap, sweeps at held
//!   mass, rests, replays of a run) that cover what a leg does with the bag;
//! * [`log`]: the CSV schema of a bench log, which a lab with a real bench can fill in too;
//! * [`solve`]: the one monotone root finder, for the surrogate's inversions and the plant's;
//! * [`unit`]: a unit's calibration file (its flow meter's and gauge's factors).

pub mod actuator;
pub mod bench;
pub mod calibration;
pub mod log;
pub mod protocol;
pub mod rng;
pub mod sensors;
pub mod solve;
pub mod unit;

pub use actuator::{Actuator, ActuatorParams, ActuatorState, GasConditions};
pub use bench::{BenchConfig, BenchRun, run_bench};
pub use log::{BenchLog, BenchRow};

/// Errors of the surrogate, the bench and the log format.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A state outside what the surrogate model describes.
    #[error("outside the actuator model")]
    OutOfDomain(#[from] DomainError),
    /// The calibration's starting parameters have no equilibrium at some static point.
    #[error("calibration: the starting parameters have no equilibrium at some point")]
    NoStartingEquilibrium,
    /// A bench protocol without hold angles.
    #[error("bench configuration: hold_angles_deg is empty")]
    NoHoldAngles,
    /// A hold angle at 0 deg (the model has no chamber there).
    #[error("bench configuration: hold_angles_deg: {angle_deg} is outside (0, 180] deg")]
    HoldAngle {
        /// The angle, deg.
        angle_deg: f64,
    },
    /// Too few samples for the hold angles.
    #[error(
        "bench configuration: samples = {samples} is too few for {hold_angles} hold angles: each needs at least 4"
    )]
    TooFewSamples {
        /// Samples asked for.
        samples: usize,
        /// Hold angles.
        hold_angles: usize,
    },
    /// A surrogate parameter a protocol set outside what the model takes.
    #[error("bench configuration: actuator.{name} must be {rule}, got {value}")]
    ActuatorParam {
        /// The parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Its rule.
        rule: &'static str,
    },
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
    /// A session's sensors file (`NAME.sensors.json`) that does not parse.
    #[error("{path}: not a bench session's sensors file")]
    SessionSensors {
        /// File involved.
        path: String,
        /// What the JSON reader said.
        source: serde_json::Error,
    },
    /// A session's sensors file of another layout version.
    #[error("{path}: sensors file format_version {found}, this build reads {expected}")]
    SessionSensorsVersion {
        /// File involved.
        path: String,
        /// The file's version.
        found: u32,
        /// The version this build reads.
        expected: u32,
    },
    /// A segment protocol that would make more rows than the bench takes.
    #[error("bench protocol: more than {limit} rows (a rate too slow for its segment?)")]
    TooManyRows {
        /// The limit.
        limit: usize,
    },
    /// A replay segment's run CSV that cannot be replayed.
    #[error("replay {path}: {message}")]
    Replay {
        /// The CSV.
        path: String,
        /// What is wrong, and where.
        message: String,
    },
    /// A protocol file that does not parse (the message names the field and the line).
    #[error(transparent)]
    Protocol(#[from] softleg_units::toml_file::TomlError),
}

/// Where a state leaves what the surrogate describes.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DomainError {
    /// A bending angle outside the model's (0, 180] deg.
    #[error("bending angle must be in (0, 180] deg, got {angle_deg:.3} deg")]
    Angle {
        /// The angle, deg.
        angle_deg: f64,
    },
    /// An air mass at or below zero, or not a number.
    #[error("air mass must be positive, got {mass_kg} kg")]
    Mass {
        /// The mass, kg.
        mass_kg: f64,
    },
    /// A torque that is not a number.
    #[error("torque must be finite, got {torque_nm}")]
    Torque {
        /// The torque, N m.
        torque_nm: f64,
    },
    /// A temperature at or below absolute zero.
    #[error("temperature must be positive, got {temp_k} K")]
    Temperature {
        /// The temperature, K.
        temp_k: f64,
    },
    /// An atmospheric pressure at or below zero.
    #[error("atmospheric pressure must be positive, got {p_atm_pa} Pa")]
    Atmosphere {
        /// The pressure, Pa.
        p_atm_pa: f64,
    },
    /// A mass that needs more pressure than the model covers.
    #[error(
        "{mass_g:.3} g of air at {angle_deg:.1} deg needs more than {max_kpa:.0} kPa gauge, beyond the model"
    )]
    PressureAbove {
        /// The mass, g.
        mass_g: f64,
        /// The angle, deg.
        angle_deg: f64,
        /// The model's top, kPa gauge.
        max_kpa: f64,
    },
    /// A torque the model cannot deliver at an angle within its pressures.
    #[error(
        "{torque_nm:.2} N m at {angle_deg:.1} deg needs a pressure outside {lo_kpa:.0}..{hi_kpa:.0} kPa gauge"
    )]
    NoEquilibrium {
        /// The torque, N m.
        torque_nm: f64,
        /// The angle, deg.
        angle_deg: f64,
        /// Lowest pressure, kPa gauge.
        lo_kpa: f64,
        /// Highest pressure, kPa gauge.
        hi_kpa: f64,
    },
    /// The pressure solve failed.
    #[error("pressure solve: {0}")]
    Solve(solve::SolveError<std::convert::Infallible>),
}
