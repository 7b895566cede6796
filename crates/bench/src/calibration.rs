//! Fitting the surrogate's six parameters to the paper's static operating points.
//!
//! The paper reports six (angle, torque) -> (mass, pressure) states of its actuator (its
//! Sec. 4.3-4.4; listed in [`PAPER_STATIC_POINTS`]). [`calibrate`] fits [`ActuatorParams`] to
//! them by Levenberg-Marquardt, each residual scaled by its tolerance (10 % of the paper's
//! value; 0.3 kPa for pressures under 5 kPa), from a generic start that knows nothing of the
//! answer. The result is shipped as [`CALIBRATED`] and is what `ActuatorParams::default()`
//! returns.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use softleg_units::convert::{kg_to_g, pa_to_kpa};

use crate::BenchError;
use crate::actuator::{Actuator, ActuatorParams, GasConditions};

/// The calibrated parameters, as [`calibrate`] finds them: the actuator's defaults, kept with
/// it (`crate::actuator`) so that the actuator needs nothing of its calibration.
pub use crate::actuator::CALIBRATED;

/// One static operating point reported by Shi & Wijesundara (2026), Sec. 4.3-4.4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StaticPoint {
    /// Where in the paper it comes from.
    pub what: &'static str,
    /// Bending angle.
    pub angle_deg: f64,
    /// Output torque.
    pub torque_nm: f64,
    /// Air mass the paper gives for it.
    pub mass_g: f64,
    /// Gauge pressure the paper gives for it.
    pub pressure_kpa: f64,
}

/// The paper's six static operating points (doi:10.3390/act15030146, Sec. 4.3 and 4.4; the
/// free states come from its Fig. 6D and Net_A). All at 25 °C.
pub const PAPER_STATIC_POINTS: [StaticPoint; 6] = [
    StaticPoint {
        what: "ankle start, free",
        angle_deg: 60.0,
        torque_nm: 0.0,
        mass_g: 1.2,
        pressure_kpa: 1.6,
    },
    StaticPoint {
        what: "knee start, free",
        angle_deg: 40.0,
        torque_nm: 0.0,
        mass_g: 0.77,
        pressure_kpa: 1.1,
    },
    StaticPoint {
        what: "ankle end of stage 1",
        angle_deg: 60.0,
        torque_nm: 21.2,
        mass_g: 2.1,
        pressure_kpa: 23.7,
    },
    StaticPoint {
        what: "ankle final",
        angle_deg: 86.0,
        torque_nm: 21.2,
        mass_g: 2.8,
        pressure_kpa: 27.1,
    },
    StaticPoint {
        what: "knee end of stage 1",
        angle_deg: 40.0,
        torque_nm: 60.0,
        mass_g: 2.23,
        pressure_kpa: 51.0,
    },
    StaticPoint {
        what: "knee final, zero load",
        angle_deg: 157.1,
        torque_nm: 0.0,
        mass_g: 2.73,
        pressure_kpa: 4.37,
    },
];

/// Allowed mass error: 10 % of the paper's value.
pub fn mass_tolerance_g(paper_mass_g: f64) -> f64 {
    0.1 * paper_mass_g
}

/// Allowed pressure error: 10 % of the paper's value, or 0.3 kPa below 5 kPa.
pub fn pressure_tolerance_kpa(paper_pressure_kpa: f64) -> f64 {
    if paper_pressure_kpa < 5.0 {
        0.3
    } else {
        0.1 * paper_pressure_kpa
    }
}

/// The model beside the paper at one static point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CalibrationRow {
    /// The paper's point.
    pub point: StaticPoint,
    /// The model's equilibrium mass at the point's angle and torque.
    pub model_mass_g: f64,
    /// The model's equilibrium gauge pressure there.
    pub model_pressure_kpa: f64,
}

impl CalibrationRow {
    /// Mass error over its tolerance (|value| <= 1 passes).
    pub fn mass_error_in_tolerances(&self) -> f64 {
        (self.model_mass_g - self.point.mass_g) / mass_tolerance_g(self.point.mass_g)
    }
    /// Pressure error over its tolerance (|value| <= 1 passes).
    pub fn pressure_error_in_tolerances(&self) -> f64 {
        (self.model_pressure_kpa - self.point.pressure_kpa)
            / pressure_tolerance_kpa(self.point.pressure_kpa)
    }
    /// Both errors within tolerance.
    pub fn passes(&self) -> bool {
        self.mass_error_in_tolerances().abs() <= 1.0
            && self.pressure_error_in_tolerances().abs() <= 1.0
    }
}

/// The model's equilibria at each of the paper's points, at 25 °C and 101.325 kPa.
pub fn calibration_table(actuator: &Actuator) -> Result<Vec<CalibrationRow>, BenchError> {
    let gas = GasConditions::default();
    PAPER_STATIC_POINTS
        .iter()
        .map(|&point| {
            let s = actuator.equilibrium(point.angle_deg.to_radians(), point.torque_nm, gas)?;
            Ok(CalibrationRow {
                point,
                model_mass_g: kg_to_g(s.mass_kg),
                model_pressure_kpa: pa_to_kpa(s.p_gauge_pa),
            })
        })
        .collect()
}

/// The generic starting guess of the fit: a one-litre chamber growing linearly with angle,
/// 1 % more volume per kPa fading over 100 kPa, and a 1 N m/rad fabric spring.
pub const INITIAL_GUESS: ActuatorParams = ActuatorParams {
    volume_at_1_rad_m3: 1.0e-3,
    volume_exponent: 1.0,
    compliance_per_pa: 1.0e-5,
    compliance_fade_pa: 100e3,
    elastic_torque_nm: 0.0,
    elastic_stiffness_nm_per_rad: 1.0,
};

/// The result of [`calibrate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// Fitted parameters.
    pub params: ActuatorParams,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
    /// Sum of squared residuals (each in units of its tolerance) at the end.
    pub cost: f64,
}

// The fit works on x = [ln V_ref, ln n, ln kappa, ln P0, k0, k1] so the positive ones stay so.
fn to_vector(p: &ActuatorParams) -> DVector<f64> {
    DVector::from_vec(vec![
        p.volume_at_1_rad_m3.ln(),
        p.volume_exponent.ln(),
        p.compliance_per_pa.ln(),
        p.compliance_fade_pa.ln(),
        p.elastic_torque_nm,
        p.elastic_stiffness_nm_per_rad,
    ])
}

fn from_vector(x: &DVector<f64>) -> ActuatorParams {
    ActuatorParams {
        volume_at_1_rad_m3: x[0].exp(),
        volume_exponent: x[1].exp(),
        compliance_per_pa: x[2].exp(),
        compliance_fade_pa: x[3].exp(),
        elastic_torque_nm: x[4],
        elastic_stiffness_nm_per_rad: x[5],
    }
}

/// Residuals in units of their tolerances; `None` where the model has no equilibrium.
fn residuals(x: &DVector<f64>) -> Option<DVector<f64>> {
    let rows = calibration_table(&Actuator::new(from_vector(x))).ok()?;
    let r: Vec<f64> = rows
        .iter()
        .flat_map(|row| {
            [
                row.mass_error_in_tolerances(),
                row.pressure_error_in_tolerances(),
            ]
        })
        .collect();
    r.iter()
        .all(|v| v.is_finite())
        .then(|| DVector::from_vec(r))
}

/// Fits the six parameters to [`PAPER_STATIC_POINTS`] from `start` (Levenberg-Marquardt,
/// central-difference Jacobian).
pub fn calibrate_from(start: &ActuatorParams) -> Result<Calibration, BenchError> {
    let no_equilibrium = || BenchError::NoStartingEquilibrium;
    let mut x = to_vector(start);
    let mut r = residuals(&x).ok_or_else(no_equilibrium)?;
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    let mut iterations = 0;
    while iterations < 1000 && lambda < 1e12 {
        iterations += 1;
        let n = x.len();
        let mut jac = DMatrix::zeros(r.len(), n);
        for k in 0..n {
            let h = 1e-6 * (1.0 + x[k].abs());
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let (rp, rm) = (
                residuals(&xp).ok_or_else(no_equilibrium)?,
                residuals(&xm).ok_or_else(no_equilibrium)?,
            );
            jac.set_column(k, &((rp - rm) / (2.0 * h)));
        }
        let jtj = jac.transpose() * &jac;
        let gradient = jac.transpose() * &r;
        if gradient.amax() < 1e-12 {
            break;
        }
        let mut damped = jtj.clone();
        for k in 0..n {
            damped[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
        }
        let Some(step) = damped.cholesky().map(|c| c.solve(&(-&gradient))) else {
            lambda *= 10.0;
            continue;
        };
        let candidate = &x + &step;
        match residuals(&candidate) {
            Some(rc) if rc.norm_squared() < cost => {
                let improvement = cost - rc.norm_squared();
                x = candidate;
                r = rc;
                cost = r.norm_squared();
                lambda = (lambda * 0.3).max(1e-12);
                if improvement < 1e-14 * (1.0 + cost) {
                    break;
                }
            }
            _ => lambda *= 10.0,
        }
    }
    Ok(Calibration {
        params: from_vector(&x),
        iterations,
        cost,
    })
}

/// Fits the surrogate to the paper from [`INITIAL_GUESS`].
pub fn calibrate() -> Result<Calibration, BenchError> {
    calibrate_from(&INITIAL_GUESS)
}
