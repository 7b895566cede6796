//! Coverage of a run by a bench log: which of the run's states lie outside the convex hull of
//! the log's training inputs, where the nets fitted to it extrapolate.
//!
//! The hulls are those [`crate::fit_all`] stores in the nets: of the rows that set each net's
//! confidence box (the log's rows less the held-out ones, [`FitAllConfig::holds_out`]), with the
//! log's mass column as fit reads it. Net_B, Net_C and Net_D take (mass, pressure), Net_A
//! takes (mass, angle).

use serde::Serialize;
use softleg_bench::BenchLog;
use softleg_nets::Hull;

use crate::FitError;
use crate::paper::{FitAllConfig, Quantity, dataset};

/// The hulls of a bench log's training inputs, in the inputs' units.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainingHulls {
    /// Of `[mass_g, pressure_kpa]`: the inputs of Net_B, Net_C and Net_D.
    pub mass_pressure: Hull,
    /// Of `[mass_g, angle_deg]`: the inputs of Net_A.
    pub mass_angle: Hull,
    /// The training rows they are the hulls of.
    pub training_rows: usize,
}

impl TrainingHulls {
    /// The hulls of the rows of `log` that [`crate::fit_all`] trains on under `config`. A log
    /// whose training rows span no area (too few rows, or all on one line) is
    /// [`FitError::Hull`].
    pub fn of_log(log: &BenchLog, config: &FitAllConfig) -> Result<Self, FitError> {
        let hull = |inputs: &[Quantity]| -> Result<(Hull, usize), FitError> {
            let training = dataset(log, inputs, &[]).select(|r| !config.holds_out(r));
            let hull = training.input_hull()?.ok_or(FitError::RowMismatch)?;
            Ok((hull, training.rows()))
        };
        let (mass_pressure, training_rows) = hull(&[Quantity::Mass, Quantity::Pressure])?;
        let (mass_angle, _) = hull(&[Quantity::Mass, Quantity::Angle])?;
        Ok(TrainingHulls {
            mass_pressure,
            mass_angle,
            training_rows,
        })
    }
}

/// The span of one coordinate over some states.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Span {
    /// The coordinate's name, with unit (`mass_g`).
    pub name: &'static str,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

/// How many of a series of 2-D states lie outside a hull, and where.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coverage {
    /// The coordinates' names, with units, in the hull's order.
    pub inputs: [&'static str; 2],
    /// States tested (every state with both values; a value that does not apply, NaN, is left
    /// out and counted in `skipped`).
    pub total: usize,
    /// Of those, outside the hull.
    pub outside: usize,
    /// `outside` as a percentage of `total` (0 when there is none).
    pub percent_outside: f64,
    /// The span of each coordinate over the states outside; empty when none is.
    pub outside_span: Vec<Span>,
    /// States left out for a value that does not apply.
    pub skipped: usize,
}

impl Coverage {
    /// Tests the states `(first[k], second[k])` against `hull`; `inputs` names the coordinates.
    /// The two series are paired up to the shorter one.
    pub fn of(hull: &Hull, inputs: [&'static str; 2], first: &[f64], second: &[f64]) -> Self {
        let (mut total, mut skipped) = (0, 0);
        let mut outside: Vec<[f64; 2]> = Vec::new();
        for (&a, &b) in first.iter().zip(second) {
            if a.is_nan() || b.is_nan() {
                skipped += 1;
                continue;
            }
            total += 1;
            if !hull.contains(&[a, b]) {
                outside.push([a, b]);
            }
        }
        let outside_span = if outside.is_empty() {
            Vec::new()
        } else {
            (0..2)
                .map(|k| Span {
                    name: inputs[k],
                    min: outside.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min),
                    max: outside
                        .iter()
                        .map(|p| p[k])
                        .fold(f64::NEG_INFINITY, f64::max),
                })
                .collect()
        };
        let percent_outside = if total == 0 {
            0.0
        } else {
            100.0 * outside.len() as f64 / total as f64
        };
        Coverage {
            inputs,
            total,
            outside: outside.len(),
            percent_outside,
            outside_span,
            skipped,
        }
    }
}

/// One actuator's states over a run, as the run's CSV records them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointStates {
    /// The plant's true air mass, g.
    pub mass_g: Vec<f64>,
    /// The plant's true bending angle, deg.
    pub angle_deg: Vec<f64>,
    /// The plant's true gauge pressure, kPa.
    pub pressure_kpa: Vec<f64>,
    /// The estimator's air mass (integrated from the measured flow), g.
    pub mass_estimate_g: Vec<f64>,
    /// The estimator's measured gauge pressure, kPa.
    pub pressure_measured_kpa: Vec<f64>,
}

/// One actuator's coverage by the bench log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointCoverage {
    /// The joint.
    pub joint: String,
    /// The estimator's inputs (estimated mass, measured pressure) against the (mass, pressure)
    /// hull: where Net_C and Net_D, the sensorless estimate, extrapolate.
    pub estimator_mass_pressure: Coverage,
    /// The plant's (mass, angle) against the (mass, angle) hull: where Net_A, the plant's
    /// pressure, extrapolates.
    pub plant_mass_angle: Coverage,
    /// The plant's (mass, pressure) against the (mass, pressure) hull: where Net_B, the
    /// plant's torque, extrapolates.
    pub plant_mass_pressure: Coverage,
}

impl JointCoverage {
    /// The coverage of one joint's states by `hulls`.
    pub fn of(hulls: &TrainingHulls, joint: &str, states: &JointStates) -> Self {
        let name = |q: Quantity| q.name_unit().0;
        let mass_pressure = [name(Quantity::Mass), name(Quantity::Pressure)];
        JointCoverage {
            joint: joint.to_string(),
            estimator_mass_pressure: Coverage::of(
                &hulls.mass_pressure,
                mass_pressure,
                &states.mass_estimate_g,
                &states.pressure_measured_kpa,
            ),
            plant_mass_angle: Coverage::of(
                &hulls.mass_angle,
                [name(Quantity::Mass), name(Quantity::Angle)],
                &states.mass_g,
                &states.angle_deg,
            ),
            plant_mass_pressure: Coverage::of(
                &hulls.mass_pressure,
                mass_pressure,
                &states.mass_g,
                &states.pressure_kpa,
            ),
        }
    }
}
