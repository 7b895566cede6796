//! Error metrics of a net on a data set, and the monotonicity check over the feasible box.

use serde::Serialize;
use softleg_bench::{Actuator, GasConditions};
use softleg_nets::Net;
use softleg_units::convert::{kg_to_g, kpa_to_pa};

use crate::FitError;
use crate::quantity::{Quantity, Trend};
use crate::trainbr::Dataset;

/// Errors of one output, in its physical unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputMetrics {
    /// Output name.
    pub name: String,
    /// Mean squared error.
    pub mse: f64,
    /// Coefficient of determination, `1 - SS_res / SS_tot`.
    pub r2: f64,
    /// Largest absolute error.
    pub max_abs_error: f64,
}

/// Errors of a net on a data set. For several outputs, `mse` and `r2` pool all outputs (as
/// MATLAB's regression over a target matrix), and `per_output` splits them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// Samples evaluated.
    pub samples: usize,
    /// Mean squared error over all outputs.
    pub mse: f64,
    /// R-squared over all outputs.
    pub r2: f64,
    /// Largest absolute error over all outputs.
    pub max_abs_error: f64,
    /// Each output on its own.
    pub per_output: Vec<OutputMetrics>,
}

/// Evaluates `net` on `data` (whose inputs and targets must be in the net's order).
pub fn metrics(net: &Net, data: &Dataset) -> Result<Metrics, FitError> {
    let (ni, no) = (data.inputs.len(), data.targets.len());
    let rows = data.rows();
    if rows == 0 {
        return Err(FitError::NoSamples);
    }
    let mut y = vec![0.0; no];
    let mut errors = vec![Vec::with_capacity(rows); no];
    for r in 0..rows {
        net.eval_into(&data.x[r * ni..(r + 1) * ni], &mut y)?;
        for k in 0..no {
            errors[k].push(y[k] - data.t[r * no + k]);
        }
    }
    let targets = |k: usize| data.t.iter().skip(k).step_by(no).copied();
    let ss_tot = |k: usize| {
        let mean = targets(k).sum::<f64>() / rows as f64;
        targets(k).map(|t| (t - mean).powi(2)).sum::<f64>()
    };
    let per_output: Vec<OutputMetrics> = (0..no)
        .map(|k| {
            let ss_res: f64 = errors[k].iter().map(|e| e * e).sum();
            OutputMetrics {
                name: data.targets[k].0.clone(),
                mse: ss_res / rows as f64,
                r2: 1.0 - ss_res / ss_tot(k),
                max_abs_error: errors[k].iter().fold(0.0, |m, e| m.max(e.abs())),
            }
        })
        .collect();
    // Pooled over outputs: all targets about their grand mean.
    let grand_mean = data.t.iter().sum::<f64>() / data.t.len() as f64;
    let ss_tot_pooled: f64 = data.t.iter().map(|t| (t - grand_mean).powi(2)).sum();
    let ss_res_pooled: f64 = errors.iter().flatten().map(|e| e * e).sum();
    Ok(Metrics {
        samples: rows,
        mse: ss_res_pooled / (rows * no) as f64,
        r2: 1.0 - ss_res_pooled / ss_tot_pooled,
        max_abs_error: per_output.iter().fold(0.0, |m, o| m.max(o.max_abs_error)),
        per_output,
    })
}

/// Where a trend failed most.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Violation {
    /// Actuator state: bending angle.
    pub angle_deg: f64,
    /// Actuator state: gauge pressure.
    pub pressure_kpa: f64,
    /// Actuator state: air mass.
    pub mass_g: f64,
    /// The net's derivative there (output unit per input unit), of the wrong sign.
    pub derivative: f64,
}

/// The check of one trend.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrendCheck {
    /// The expected trend.
    pub trend: Trend,
    /// Grid points checked.
    pub checked: usize,
    /// Points where the net's derivative has the wrong sign.
    pub violations: usize,
    /// The worst of them.
    pub worst: Option<Violation>,
}

/// Trend checks of a net over the feasible part of the confidence box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Monotonicity {
    /// Feasible grid points inside the net's confidence box.
    pub points: usize,
    /// One check per expected trend.
    pub trends: Vec<TrendCheck>,
}

impl Monotonicity {
    /// Every trend holds at every point. Monotonic in each input, the fitted function is also
    /// single-valued in each input given the others, so it can be inverted for it.
    pub fn holds(&self) -> bool {
        self.points > 0 && self.trends.iter().all(|t| t.violations == 0)
    }
}

/// Checks the net's trends on a dense grid of actuator states: angle 20-180 deg by 1 deg, gauge
/// pressure 0-72 kPa by 0.5 kPa (the paper's claim is for its box; below the atmosphere the
/// surrogate's own torque rises with mass at a fixed pressure wherever `A''(theta) G(P)`
/// exceeds the elastic slope, so that trend is not a physical one there), at 25 °C, kept where the net's inputs lie in its
/// confidence box and, for a net with a hull, inside the hull of its training inputs (where it
/// was fitted; a paper-protocol net's box leaves the states above 4 g and 80 N m out). At each
/// point the derivative along each trend's input is taken by central differences.
pub fn check_trends(
    net: &Net,
    inputs: &[Quantity],
    outputs: &[Quantity],
    trends: &[Trend],
) -> Result<Monotonicity, FitError> {
    let actuator = Actuator::default_calibrated();
    let gas = GasConditions::default();
    let limits: Vec<(f64, f64)> = net.inputs().iter().map(|s| (s.min, s.max)).collect();
    let mut checks: Vec<TrendCheck> = trends
        .iter()
        .map(|&trend| TrendCheck {
            trend,
            checked: 0,
            violations: 0,
            worst: None,
        })
        .collect();
    let mut points = 0;
    let mut x = vec![0.0; inputs.len()];
    let mut y = vec![0.0; outputs.len()];
    for angle_step in 0..=160 {
        let angle_deg = 20.0 + angle_step as f64;
        for p_step in 0..=144 {
            let pressure_kpa = 0.5 * p_step as f64;
            let (th, p) = (angle_deg.to_radians(), kpa_to_pa(pressure_kpa));
            let torque = actuator.torque_nm(th, p);
            let mass_g = kg_to_g(actuator.mass_kg(th, p, gas));
            for (v, q) in x.iter_mut().zip(inputs) {
                *v = match q {
                    Quantity::Mass => mass_g,
                    Quantity::Angle => angle_deg,
                    Quantity::Pressure => pressure_kpa,
                    Quantity::Torque => torque,
                    Quantity::Temperature => 25.0,
                };
            }
            let in_box = x
                .iter()
                .zip(&limits)
                .all(|(v, (lo, hi))| (lo..=hi).contains(&v));
            if !in_box || net.hull().is_some_and(|h| !h.contains(&x)) {
                continue;
            }
            points += 1;
            for check in &mut checks {
                let (Some(i), Some(o)) = (
                    inputs.iter().position(|q| *q == check.trend.input),
                    outputs.iter().position(|q| *q == check.trend.output),
                ) else {
                    continue;
                };
                let (lo, hi) = limits[i];
                let h = 1e-3 * (hi - lo);
                let (a, b) = ((x[i] - h).max(lo), (x[i] + h).min(hi));
                let mut probe = x.clone();
                probe[i] = b;
                net.eval_into(&probe, &mut y)?;
                let up = y[o];
                probe[i] = a;
                net.eval_into(&probe, &mut y)?;
                let derivative = (up - y[o]) / (b - a);
                check.checked += 1;
                if derivative * f64::from(check.trend.sign) < 0.0 {
                    check.violations += 1;
                    let worse = check
                        .worst
                        .is_none_or(|w| derivative.abs() > w.derivative.abs());
                    if worse {
                        check.worst = Some(Violation {
                            angle_deg,
                            pressure_kpa,
                            mass_g,
                            derivative,
                        });
                    }
                }
            }
        }
    }
    Ok(Monotonicity {
        points,
        trends: checks,
    })
}
