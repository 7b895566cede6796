//! The controller seam: what a controller sees once per control period, and what it answers.
//!
//! A [`Controller`] is called once per control period for its actuator with a
//! [`ControlContext`]: every actuator's signals (its sensor readings and the estimator's
//! output, its set-point, the angle its loop closes on, the flow it can take now), and a statics
//! model of the leg ([`ControlContext::gravity_load_nm`]). It returns the flow to command; the
//! valve saturates it and delivers it after its delay. It owns its state, and may add figures to
//! the run's summary ([`Controller::summary`]).
//!
//! [`PidController`] is the paper's loop: a PID from the angle error to the flow, with the
//! fed-back angle projected over the valve's dead time when compensation is on.

use std::cell::RefCell;

use crate::{ActuatorError, Estimate, Pid, PidGains};

/// One actuator's signals at a control sample, as its controller sees them. Angles are
/// bending angles, rad; flows m^3/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorSignals {
    /// The command's set-point now.
    pub setpoint_rad: f64,
    /// The angle the loop closes on: the estimate (sensorless) or, with measured feedback, the
    /// true angle.
    pub feedback_rad: f64,
    /// The sensor readings of this sample and the estimator's mass, angle and torque.
    pub estimate: Estimate,
    /// The air already on its way through the valve's delay (commanded, not yet delivered),
    /// as mass at the measured pressure, kg: `estimate.mass_kg + in_flight_kg` is the mass the
    /// bag will hold once it has arrived. Counted under [`ActuatorSignals::dead_time_s`].
    pub in_flight_kg: f64,
    /// The valve's dead time the controller's predictor uses this period, s: the box's assumed
    /// one, its identified one or the true one (the scenario's `compensation`), or 0 when
    /// compensation is off (no prediction, no air counted in flight).
    pub dead_time_s: f64,
    /// The estimated angle's rate, rad/s: its change over the control period, low-passed
    /// (0.1 s), so a controller can project the posture over the valve's dead time.
    pub estimate_rate_rad_s: f64,
    /// The lowest flow the actuator can take now (0 when the bag is empty, else unbounded).
    pub flow_min_m3_s: f64,
    /// The highest flow the actuator can take now: 0 when the bag is full, and no more than
    /// brings the estimated mass plus the air in flight to the nets' top by the end of the
    /// control period.
    pub flow_max_m3_s: f64,
}

/// The gravity load on the actuated joints at a posture: what a controller may know of the leg
/// (a model of the body, not a sensor).
pub trait Statics {
    /// Fills `load_nm[i]` with the quasi-static gravity load on actuated joint `i` (bending
    /// sense, N m: the torque that would hold it still) with the actuated joints at
    /// `bending_rad` (one per actuator, in the run's order).
    fn gravity_load_nm(
        &self,
        bending_rad: &[f64],
        load_nm: &mut [f64],
    ) -> Result<(), ActuatorError>;
}

impl<S: Statics + ?Sized> Statics for &S {
    fn gravity_load_nm(
        &self,
        bending_rad: &[f64],
        load_nm: &mut [f64],
    ) -> Result<(), ActuatorError> {
        (**self).gravity_load_nm(bending_rad, load_nm)
    }
}

/// Everything a controller sees at one control sample.
pub struct ControlContext<'a> {
    /// Simulated time of the sample, s.
    pub time_s: f64,
    /// The control period, s.
    pub period_s: f64,
    /// Every actuator's signals, in the run's order.
    pub actuators: &'a [ActuatorSignals],
    statics: &'a dyn Statics,
    /// The postures asked this period and their loads: each distinct posture is evaluated once.
    cache: RefCell<Vec<(Vec<f64>, Vec<f64>)>>,
}

impl std::fmt::Debug for ControlContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControlContext")
            .field("time_s", &self.time_s)
            .field("actuators", &self.actuators)
            .finish_non_exhaustive()
    }
}

impl<'a> ControlContext<'a> {
    /// The context of one sample.
    pub fn new(
        time_s: f64,
        period_s: f64,
        actuators: &'a [ActuatorSignals],
        statics: &'a dyn Statics,
    ) -> ControlContext<'a> {
        ControlContext {
            time_s,
            period_s,
            actuators,
            statics,
            cache: RefCell::new(Vec::new()),
        }
    }

    /// Actuator `index`'s signals, or [`ActuatorError::NoActuator`] if the context has none
    /// there.
    pub fn signals(&self, index: usize) -> Result<&ActuatorSignals, ActuatorError> {
        self.actuators.get(index).ok_or(ActuatorError::NoActuator {
            index,
            actuators: self.actuators.len(),
        })
    }

    /// The gravity load on every actuated joint (bending sense, N m) with the actuated joints at
    /// `bending_rad`. Each distinct posture is evaluated at most once per control period, however
    /// many controllers ask.
    pub fn gravity_load_nm(&self, bending_rad: &[f64]) -> Result<Vec<f64>, ActuatorError> {
        if bending_rad.len() != self.actuators.len() || bending_rad.iter().any(|t| !t.is_finite()) {
            return Err(ActuatorError::Posture {
                actuators: self.actuators.len(),
                posture_rad: bending_rad.to_vec(),
            });
        }
        if let Some((_, load)) = self
            .cache
            .borrow()
            .iter()
            .find(|(posture, _)| posture == bending_rad)
        {
            return Ok(load.clone());
        }
        let mut load = vec![0.0; self.actuators.len()];
        self.statics.gravity_load_nm(bending_rad, &mut load)?;
        self.cache
            .borrow_mut()
            .push((bending_rad.to_vec(), load.clone()));
        Ok(load)
    }

    /// The gravity load at the posture the estimator sees (every actuator's estimated angle).
    pub fn gravity_load_at_estimate_nm(&self) -> Result<Vec<f64>, ActuatorError> {
        let posture: Vec<f64> = self
            .actuators
            .iter()
            .map(|a| a.estimate.theta_rad)
            .collect();
        self.gravity_load_nm(&posture)
    }

    /// How many postures the statics model has evaluated this period.
    pub fn statics_evaluations(&self) -> usize {
        self.cache.borrow().len()
    }
}

/// A controller of one actuator, called once per control period.
pub trait Controller {
    /// Its name, as scenario files select it (`[actuators.control] kind = "..."`).
    fn kind(&self) -> &str;

    /// The flow to command now for actuator `index` of `ctx.actuators`, m^3/s (positive
    /// inflates); it must be finite. The run keeps it within that actuator's
    /// `flow_min_m3_s..=flow_max_m3_s`, and the valve within its own limits.
    fn update(&mut self, ctx: &ControlContext, index: usize) -> Result<f64, ActuatorError>;

    /// Figures it adds to its actuator's summary, by name with the unit in the name (none by
    /// default).
    fn summary(&self) -> Vec<(String, f64)> {
        Vec::new()
    }

    /// The torque it is aiming the bag at after this period's [`Controller::update`], N m, for
    /// a controller that commands a torque (none by default: the PID commands an angle).
    fn torque_command_nm(&self) -> Option<f64> {
        None
    }

    /// A warning for the run's events, taken once after the period's [`Controller::update`]
    /// that raised it (none by default): something a reader of the results must know, such as
    /// a command the actuator cannot give.
    fn take_warning(&mut self) -> Option<String> {
        None
    }
}

/// The paper's loop: a [`Pid`] from the angle error (set-point minus fed-back angle) to the
/// flow, with its output limits narrowed to what the actuator can take. With a dead time in
/// its signals ([`ActuatorSignals::dead_time_s`] above zero) the fed-back angle is first
/// projected over it along the estimate's rate: a phase lead that closes the loop on where the
/// joint will be when this period's air arrives. With none it is the paper's PID.
#[derive(Debug, Clone, PartialEq)]
pub struct PidController {
    pid: Pid,
}

impl PidController {
    /// A PID at rest with these gains (rad in, m^3/s out).
    pub fn new(gains: PidGains) -> PidController {
        PidController {
            pid: Pid::new(gains),
        }
    }

    /// The PID inside.
    pub fn pid(&self) -> &Pid {
        &self.pid
    }
}

impl Controller for PidController {
    fn kind(&self) -> &str {
        "pid"
    }

    fn update(&mut self, ctx: &ControlContext, index: usize) -> Result<f64, ActuatorError> {
        let a = ctx.signals(index)?;
        let feedback_rad = if a.dead_time_s > 0.0 {
            a.feedback_rad + a.dead_time_s * a.estimate_rate_rad_s
        } else {
            a.feedback_rad
        };
        Ok(self.pid.update_within(
            a.setpoint_rad,
            feedback_rad,
            ctx.period_s,
            a.flow_min_m3_s,
            a.flow_max_m3_s,
        ))
    }
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use super::*;

    /// A statics model that counts its evaluations: load = 10 N m per rad of each angle.
    struct Counting(Cell<usize>);

    impl Statics for Counting {
        fn gravity_load_nm(
            &self,
            bending_rad: &[f64],
            load_nm: &mut [f64],
        ) -> Result<(), ActuatorError> {
            self.0.set(self.0.get() + 1);
            for (l, t) in load_nm.iter_mut().zip(bending_rad) {
                *l = 10.0 * t;
            }
            Ok(())
        }
    }

    fn signals(theta_rad: f64) -> ActuatorSignals {
        ActuatorSignals {
            setpoint_rad: 1.0,
            feedback_rad: 0.5,
            estimate: Estimate {
                theta_rad,
                ..Estimate::default()
            },
            in_flight_kg: 0.0,
            dead_time_s: 0.0,
            estimate_rate_rad_s: 0.0,
            flow_min_m3_s: f64::NEG_INFINITY,
            flow_max_m3_s: f64::INFINITY,
        }
    }

    #[test]
    fn each_posture_is_evaluated_once_per_period_however_often_it_is_asked() {
        let statics = Counting(Cell::new(0));
        let actuators = [signals(0.1), signals(0.2)];
        let ctx = ControlContext::new(0.0, 0.05, &actuators, &statics);
        for _ in 0..3 {
            let load = ctx.gravity_load_at_estimate_nm().unwrap();
            assert_eq!(load, vec![1.0, 2.0]);
        }
        assert_eq!(ctx.gravity_load_nm(&[0.3, 0.3]).unwrap(), vec![3.0, 3.0]);
        assert!(
            ctx.gravity_load_nm(&[0.3]).is_err(),
            "one angle for two actuators"
        );
        assert!(ctx.gravity_load_nm(&[0.3, f64::NAN]).is_err());
        assert_eq!(statics.0.get(), 2);
        assert_eq!(ctx.statics_evaluations(), 2);
    }

    use softleg_units::{NonNegative, NonPositive, Positive};

    #[test]
    fn the_pid_controller_is_the_pid_within_the_actuators_limits() {
        let gains = PidGains {
            kp: NonNegative::constant(2.0),
            ki: NonNegative::constant(1.0),
            kd: NonNegative::ZERO,
            derivative_filter_s: NonNegative::ZERO,
            out_min: NonPositive::constant(-10.0),
            out_max: Positive::constant(10.0),
        };
        let statics = Counting(Cell::new(0));
        let mut controller = PidController::new(gains);
        let mut pid = Pid::new(gains);
        // A full bag: nothing more may go in, so the output is capped at 0.
        let mut a = signals(0.5);
        a.flow_max_m3_s = 0.0;
        let actuators = [a];
        let ctx = ControlContext::new(0.0, 0.1, &actuators, &statics);
        let u = controller.update(&ctx, 0).unwrap();
        assert_eq!(u, 0.0);
        assert_eq!(u, pid.update_within(1.0, 0.5, 0.1, f64::NEG_INFINITY, 0.0));
        // By hand, without the cap: e = 0.5, u = 2 * 0.5 + 1 * 0.5 * 0.1 = 1.05.
        let actuators = [signals(0.5)];
        let ctx = ControlContext::new(0.1, 0.1, &actuators, &statics);
        let mut fresh = PidController::new(gains);
        assert!((fresh.update(&ctx, 0).unwrap() - 1.05).abs() < 1e-12);
        assert!(controller.update(&ctx, 3).is_err());
        assert_eq!(statics.0.get(), 0, "a PID never asks for the load");
        // With a dead time of 0.1 s and the angle rising at 1 rad/s, it closes on 0.6 rad:
        // e = 0.4, u = 2 * 0.4 + 1 * 0.4 * 0.1 = 0.84.
        let mut a = signals(0.5);
        a.dead_time_s = 0.1;
        a.estimate_rate_rad_s = 1.0;
        let actuators = [a];
        let ctx = ControlContext::new(0.1, 0.1, &actuators, &statics);
        let mut leading = PidController::new(gains);
        assert!((leading.update(&ctx, 0).unwrap() - 0.84).abs() < 1e-12);
    }
}
