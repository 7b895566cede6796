//! Sensorless torque assistance: the bag supplies a fraction of the joint's gravity load at the
//! estimated posture, and the wearer the rest.
//!
//! Each control period, for its actuator:
//!
//! 1. **Command.** The posture is projected over the valve's dead time as the box knows it
//!    ([`ActuatorSignals::dead_time_s`]: assumed, identified or known; each estimated angle plus
//!    that time times its filtered rate, [`ActuatorSignals::estimate_rate_rad_s`]); the torque
//!    command is `assist_ratio` times the gravity load there (one statics evaluation per period,
//!    shared by every controller), never below zero: a bag only pushes.
//! 2. **Prediction.** The valve's dead time hides the air already commanded; the mass the bag
//!    will hold once it has arrived is the estimate plus that air
//!    ([`ActuatorSignals::in_flight_kg`]). The torque predicted there, at the projected angle,
//!    comes from the nets (`Net_B(M, Net_A(M, theta))`): the controller's model of its own bag,
//!    as on a real controller (with the surrogate as the plant, the nets are only this model).
//! 3. **Flow.** `gain (command - predicted) + feed-forward`, the feed-forward the change of the
//!    holding mass (the mass at which the nets give the command at the projected angle) over
//!    the period, as volume at the measured pressure. Before the rise the command is the load on
//!    the stop, so the bag pre-loads there; there is no integrator to wind up.
//!
//! The run keeps the flow within what the bag can take (its top, counting the air in flight;
//! the data's pressure floor) and the valve within its limits; the relief valve caps the
//! pressure. The controller reports how long its command was out of reach: above the torque
//! its model gives at the nets' top or at the relief cap, whichever is lower
//! (`command_out_of_reach_s`).

use std::sync::Arc;

use softleg_bench::GasConditions;
use softleg_bench::solve::{self, Ends, Method};
use softleg_nets::{Net, OutOfBoxCount, OutsidePolicy};
use softleg_pneumatics::gas::{AIR_MOLAR_MASS_KG_PER_MOL, GAS_CONSTANT_J_PER_MOL_K};

use crate::control::{ActuatorSignals, ControlContext, Controller};
use crate::{ActuatorError, Plant, PlantModel, Prediction};

/// The torque-assist controller's settings, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueAssistConfig {
    /// The fraction of the gravity load the bag is to carry.
    pub assist_ratio: f64,
    /// Flow per N m of torque error, m^3/s per N m.
    pub gain_m3_s_per_nm: f64,
    /// The relief valve's cap, gauge Pa: a command the bag cannot give under it is reported.
    pub relief_gauge_pa: f64,
}

/// The controller; see the module docs.
#[derive(Debug, Clone)]
pub struct TorqueAssist {
    config: TorqueAssistConfig,
    /// The nets as the controller's model of its bag.
    model: Plant,
    gas: GasConditions,
    /// The holding mass of the last period, kg.
    last_holding_kg: Option<f64>,
    /// Sum of squared (command - estimated torque), N^2 m^2, and samples.
    square_error: f64,
    samples: u64,
    /// Control periods the command was above what the model gives at the bag's top, s.
    out_of_reach_s: f64,
    /// Largest command, N m.
    peak_command_nm: f64,
    /// This period's command, N m.
    command_nm: Option<f64>,
    /// The smallest, over the periods with a real load, of what the bag can give over the
    /// gravity load: the largest assist ratio it could have carried all along.
    holdable_ratio: Option<f64>,
    /// Whether the out-of-reach warning was raised (once a run; the time out of reach counts
    /// the rest).
    warned: bool,
    /// The warning raised this period, for the run's events.
    warning: Option<String>,
    /// The mass range the nets know, kg.
    mass_range_kg: [f64; 2],
}

/// The holding mass to 5 micrograms (a thousandth of the estimator's noise), by regula falsi:
/// the nets are smooth in the mass, so it takes a few evaluations where bisection took 20 (and
/// 40, to 1e-14 kg, had cost a sixth of a run).
const HOLD_SOLVE: Method = Method::illinois(5e-9, 60);

/// Loads below this (N m) are left out of the holdable ratio: near the knee's zero-load angle
/// any bag holds any ratio of nothing.
const MIN_LOAD_FOR_RATIO_NM: f64 = 1.0;

/// The low-pass time constant of the holding mass before its change feeds forward, s.
const HOLDING_FILTER_S: f64 = 0.3;

impl TorqueAssist {
    /// The controller with the nets `net_a` (mass, angle -> pressure) and `net_b` (mass,
    /// pressure -> torque) as its model of the bag.
    pub fn new(
        config: TorqueAssistConfig,
        net_a: Arc<Net>,
        net_b: Arc<Net>,
        gas: GasConditions,
    ) -> Result<TorqueAssist, ActuatorError> {
        // The plant checks the nets' shapes first: Net_A then has its mass input.
        let model = Plant::new(
            PlantModel::Nets {
                net_a: Arc::clone(&net_a),
                net_b,
            },
            gas,
            OutsidePolicy::Clamp,
            Prediction::Direct,
        )?;
        let mass_range_kg = net_a
            .inputs()
            .first()
            .map_or([0.0, 0.0], |m| [m.min * 1e-3, m.max * 1e-3]);
        Ok(TorqueAssist {
            config,
            model,
            gas,
            last_holding_kg: None,
            square_error: 0.0,
            samples: 0,
            out_of_reach_s: 0.0,
            peak_command_nm: 0.0,
            command_nm: None,
            holdable_ratio: None,
            warned: false,
            warning: None,
            mass_range_kg,
        })
    }

    /// Its settings.
    pub fn config(&self) -> &TorqueAssistConfig {
        &self.config
    }

    /// The model's torque; its evaluations are the controller's model, not the plant's or the
    /// estimator's, so they are not counted in the run's out-of-box figures.
    fn torque_nm(&self, mass_kg: f64, theta_rad: f64) -> Result<f64, ActuatorError> {
        let mut uncounted = OutOfBoxCount::default();
        Ok(self.model.evaluate(mass_kg, theta_rad, &mut uncounted)?.1)
    }

    /// The mass at which the model gives `torque_nm` at `theta_rad`, within the nets' range.
    fn holding_mass_kg(&mut self, torque_nm: f64, theta_rad: f64) -> Result<f64, ActuatorError> {
        let model = &self.model;
        let mut count = OutOfBoxCount::default();
        let excess = |m_kg: f64| -> Result<f64, ActuatorError> {
            Ok(model.evaluate(m_kg, theta_rad, &mut count)?.1 - torque_nm)
        };
        // Within the masses the nets' data cover at this angle.
        let range = model.mass_span_kg(theta_rad).unwrap_or(self.mass_range_kg);
        Ok(solve::increasing_root(
            excess,
            range,
            Ends::Clamp,
            HOLD_SOLVE,
        )?)
    }

    /// Keeps the time out of reach and the holdable ratio, and raises a warning the first time
    /// the command is out of reach.
    fn note_reach(&mut self, command: f64, reach: f64, load: f64, theta: f64, period_s: f64) {
        if load > MIN_LOAD_FOR_RATIO_NM {
            let ratio = reach.max(0.0) / load;
            self.holdable_ratio = Some(self.holdable_ratio.map_or(ratio, |r| r.min(ratio)));
        }
        if command > reach {
            self.out_of_reach_s += period_s;
            if !self.warned {
                self.warned = true;
                self.warning = Some(format!(
                    "assist_ratio {} asks {command:.1} N m at {:.1} deg; the bag gives at most \
                     {reach:.1} N m there (cap {:.1} kPa, or the nets' top): it holds a \
                     ratio of {:.2} of the load there",
                    self.config.assist_ratio,
                    theta.to_degrees(),
                    self.config.relief_gauge_pa / 1000.0,
                    reach.max(0.0) / load.max(f64::MIN_POSITIVE),
                ));
            }
        }
    }

    /// Air density at a gauge pressure (isothermal), kg/m^3.
    fn density_kg_m3(&self, p_gauge_pa: f64) -> f64 {
        let p_abs = (p_gauge_pa + self.gas.p_atm_pa).max(1.0);
        p_abs * AIR_MOLAR_MASS_KG_PER_MOL / (GAS_CONSTANT_J_PER_MOL_K * self.gas.temp_k)
    }
}

/// Each actuator's estimated angle, projected `horizon_s` ahead.
fn projected(actuators: &[ActuatorSignals], horizon_s: f64) -> Vec<f64> {
    actuators
        .iter()
        .map(|a| a.estimate.theta_rad + horizon_s * a.estimate_rate_rad_s)
        .collect()
}

impl Controller for TorqueAssist {
    fn kind(&self) -> &str {
        "torque-assist"
    }

    fn update(&mut self, ctx: &ControlContext, index: usize) -> Result<f64, ActuatorError> {
        let a = *ctx.signals(index)?;
        let posture = projected(ctx.actuators, a.dead_time_s);
        let load = ctx.gravity_load_nm(&posture)?;
        let command = (self.config.assist_ratio * load[index]).max(0.0);
        let theta = posture[index];
        let predicted = self.torque_nm(a.estimate.mass_kg + a.in_flight_kg, theta)?;
        let holding = self.holding_mass_kg(command, theta)?;
        // What the bag can give here: at the nets' top, or at the relief valve's cap, whichever
        // comes first.
        let capped_kg = self.model.mass_at_pressure_kg(
            theta,
            self.config.relief_gauge_pa,
            self.mass_range_kg[1],
        )?;
        let reach = self.torque_nm(capped_kg.min(self.mass_range_kg[1]), theta)?;
        self.note_reach(command, reach, load[index], theta, ctx.period_s);
        // The holding mass follows the estimated posture, whose noise its difference would
        // turn into flow: the feed-forward is the change of its low-passed value.
        let last = self.last_holding_kg.unwrap_or(holding);
        let smoothed = last + ctx.period_s / (HOLDING_FILTER_S + ctx.period_s) * (holding - last);
        let feed_forward_kg = smoothed - last;
        self.last_holding_kg = Some(smoothed);
        let per_kg = 1.0 / (self.density_kg_m3(a.estimate.p_gauge_pa) * ctx.period_s);
        let flow = self.config.gain_m3_s_per_nm * (command - predicted) + feed_forward_kg * per_kg;
        let e = command - a.estimate.torque_nm;
        self.square_error += e * e;
        self.samples += 1;
        self.peak_command_nm = self.peak_command_nm.max(command);
        self.command_nm = Some(command);
        Ok(flow.clamp(a.flow_min_m3_s, a.flow_max_m3_s))
    }

    fn summary(&self) -> Vec<(String, f64)> {
        let rms = if self.samples > 0 {
            (self.square_error / self.samples as f64).sqrt()
        } else {
            0.0
        };
        vec![
            ("assist_ratio".into(), self.config.assist_ratio),
            ("peak_command_nm".into(), self.peak_command_nm),
            ("rms_command_minus_estimate_nm".into(), rms),
            ("command_out_of_reach_s".into(), self.out_of_reach_s),
        ]
        .into_iter()
        .chain(
            self.holdable_ratio
                .map(|r| ("holdable_assist_ratio".to_string(), r)),
        )
        .collect()
    }

    fn take_warning(&mut self) -> Option<String> {
        self.warning.take()
    }

    fn torque_command_nm(&self) -> Option<f64> {
        self.command_nm
    }
}
