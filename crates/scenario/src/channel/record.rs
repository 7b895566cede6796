//! What a channel keeps for its summary: its statistics over the physics steps, its control
//! samples, and the record its summary figures are computed from.

use serde::Serialize;
use softleg_actuator::{ActuatorEvent, AirLedger};
use softleg_bench::sensors::SensorErrors;
use softleg_bench::unit::SensorFactors;
use softleg_nets::OutOfBoxCount;
use std::collections::BTreeMap;

/// Statistics over physics steps.
#[derive(Debug, Clone, Copy)]
pub(crate) struct JointStats {
    pub peak_p_pa: f64,
    pub max_flow_m3_s: f64,
    pub min_flow_m3_s: f64,
    /// Work of the actuator on its joint, J.
    pub work_j: f64,
    /// Work of the wearer on the same joint, J.
    pub wearer_work_j: f64,
    /// The actuator's and the wearer's |torque| impulses on the joint, N m s.
    pub actuator_impulse_nm_s: f64,
    pub wearer_impulse_nm_s: f64,
    /// Time the inflow was held back at the nets' top with the pressure at least 1 kPa under
    /// the cap (the bag's data end binding before its cap), s.
    pub at_nets_top_s: f64,
}

impl Default for JointStats {
    fn default() -> Self {
        JointStats {
            peak_p_pa: f64::NEG_INFINITY,
            max_flow_m3_s: 0.0,
            min_flow_m3_s: 0.0,
            work_j: 0.0,
            wearer_work_j: 0.0,
            actuator_impulse_nm_s: 0.0,
            wearer_impulse_nm_s: 0.0,
            at_nets_top_s: 0.0,
        }
    }
}

impl JointStats {
    /// The actuator's part of the joint's torque (1 when the wearer gives none).
    pub fn actuator_share(&self) -> f64 {
        let total = self.actuator_impulse_nm_s + self.wearer_impulse_nm_s;
        if total > 0.0 {
            self.actuator_impulse_nm_s / total
        } else {
            1.0
        }
    }
}

/// One control sample of the trajectory.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tick {
    pub time_s: f64,
    pub theta_rad: f64,
    pub estimate_rad: f64,
    pub mass_kg: f64,
    pub p_pa: f64,
    /// The bag's true torque (floored at zero), N m.
    pub torque_nm: f64,
    /// The controller's torque command after this sample, N m (NaN for one without).
    pub command_nm: f64,
    /// The set-point of this sample (the command the loop tracks), rad.
    pub setpoint_rad: f64,
}

/// An actuator's run, as its summary figures are computed from it.
pub(crate) struct ActuatorRecord<'a> {
    pub start_rad: f64,
    pub target_rad: f64,
    /// The completion band, rad.
    pub tol_rad: f64,
    /// When the wearer starts the movement (0 without a movement of its own), s.
    pub movement_start_s: f64,
    pub ticks: &'a [Tick],
    pub stats: JointStats,
    pub ledger: AirLedger,
    pub events: &'a [ActuatorEvent],
    pub end_mass_kg: f64,
    pub controller: Vec<(String, f64)>,
    /// The identification of the valve's dead time.
    pub delay: super::DelayFigures,
    /// The plant's guarded net evaluations (none for the surrogate).
    pub plant_count: OutOfBoxCount,
    /// The estimator's (Net_C and Net_B, each sample).
    pub estimator_count: OutOfBoxCount,
    /// The estimator's sensors' drawn errors, by column (empty: exact readings).
    pub sensors: BTreeMap<String, SensorErrors>,
    /// The unit calibration's factors on those readings (`None`: none applied).
    pub calibration: Option<SensorFactors>,
    /// The flow meter's re-zeroing, if on.
    pub rezero: Option<RezeroFigures>,
}

impl ActuatorRecord<'_> {
    /// The last control sample (the start, with no samples).
    pub fn last(&self) -> Tick {
        self.ticks.last().copied().unwrap_or(Tick {
            time_s: 0.0,
            theta_rad: self.start_rad,
            estimate_rad: self.start_rad,
            mass_kg: self.end_mass_kg,
            p_pa: 0.0,
            torque_nm: 0.0,
            command_nm: f64::NAN,
            setpoint_rad: self.start_rad,
        })
    }

    /// RMS of the true angle minus the set-point over the control samples, deg: how well the
    /// loop (the angle PID; with torque assistance, the person and the bag) tracks its command.
    pub fn rms_tracking_error_deg(&self) -> f64 {
        let sum: f64 = self
            .ticks
            .iter()
            .map(|t| (t.theta_rad - t.setpoint_rad).to_degrees().powi(2))
            .sum();
        (sum / self.ticks.len().max(1) as f64).sqrt()
    }

    /// RMS of the controller's torque command minus the bag's true torque over the control
    /// samples from `from_s`, N m (`None` for a controller without a torque command).
    pub fn rms_command_minus_torque_nm(&self, from_s: f64) -> Option<f64> {
        let (sum, n) = self
            .ticks
            .iter()
            .filter(|t| t.time_s >= from_s - 1e-9 && t.command_nm.is_finite())
            .fold((0.0, 0u64), |(s, n), t| {
                let e = t.command_nm - t.torque_nm;
                (s + e * e, n + 1)
            });
        (n > 0).then(|| (sum / n as f64).sqrt())
    }

    fn span_rad(&self) -> f64 {
        self.target_rad - self.start_rad
    }

    /// +1 or -1 along the movement; 0 for a command under 1 deg.
    fn direction(&self) -> f64 {
        let span = self.span_rad();
        if span.abs() < 1f64.to_radians() {
            0.0
        } else {
            span.signum()
        }
    }

    pub fn time_to_95_s(&self) -> Option<f64> {
        let span = self.span_rad();
        (self.direction() != 0.0)
            .then(|| {
                self.ticks
                    .iter()
                    .find(|t| (t.theta_rad - self.start_rad) / span >= 0.95)
                    .map(|t| t.time_s)
            })
            .flatten()
    }

    pub fn overshoot_rad(&self) -> f64 {
        let direction = self.direction();
        self.ticks
            .iter()
            .map(|t| (t.theta_rad - self.target_rad) * direction)
            .fold(0.0f64, f64::max)
    }

    fn errors_deg(&self) -> impl Iterator<Item = f64> + '_ {
        self.ticks
            .iter()
            .map(|t| (t.estimate_rad - t.theta_rad).to_degrees())
    }

    pub fn rms_estimate_error_deg(&self) -> f64 {
        let errors: Vec<f64> = self.errors_deg().collect();
        (errors.iter().map(|e| e * e).sum::<f64>() / errors.len().max(1) as f64).sqrt()
    }

    pub fn max_estimate_error_deg(&self) -> f64 {
        self.errors_deg().fold(0.0f64, |m, e| m.max(e.abs()))
    }

    /// Stage 1: the leg rests on its stop until the torque has grown to the load; its last
    /// sample before the joint leaves the start by 0.5 deg.
    pub fn stage1(&self) -> Option<Tick> {
        let direction = self.direction();
        let leaves = self
            .ticks
            .iter()
            .position(|t| (t.theta_rad - self.start_rad) * direction > 0.5f64.to_radians());
        leaves.map(|k| self.ticks[k.saturating_sub(1)])
    }

    /// The first sample within the band of the target or past it.
    pub fn at_target(&self) -> Option<Tick> {
        let direction = self.direction();
        self.ticks
            .iter()
            .find(|t| {
                (t.theta_rad - self.target_rad).abs() <= self.tol_rad
                    || (direction != 0.0 && (t.theta_rad - self.target_rad) * direction > 0.0)
            })
            .copied()
    }

    /// From this sample on the angle stays within the band of the target.
    pub fn settle_s(&self) -> Option<f64> {
        let mut settle = None;
        for t in self.ticks.iter().rev() {
            if (t.theta_rad - self.target_rad).abs() <= self.tol_rad {
                settle = Some(t.time_s);
            } else {
                break;
            }
        }
        settle
    }
}

/// What re-zeroing the flow meter did in a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RezeroFigures {
    /// Pauses with the valve shut for it.
    pub pauses: usize,
    /// Readings taken as the meter's zero.
    pub zero_readings: usize,
    /// Readings with the valve shut refused as the zero (too far from it for a healthy meter).
    pub zero_rejected: usize,
    /// The zero tracked at the end, dm^3/min.
    pub zero_dm3_min: f64,
    /// The standard deviation of that zero, dm^3/min.
    pub zero_sd_dm3_min: f64,
}
