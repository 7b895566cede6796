//! One actuator of a run with everything around it: its joint, its command, the actuator
//! itself, its estimator, its controller, the state its control loop carries between periods,
//! and what the run records of it.

use softleg_actuator::{Command, Controller, Estimator, SoftActuator, ZeroSchedule};
use softleg_leg::paper::Coupling;
use softleg_leg::{JointId, ThetaMap};

use crate::file::CouplingSource;

mod delay;
pub(crate) mod faults;
mod record;

pub(crate) use delay::{DelayFigures, ValveTiming};
pub(crate) use faults::ChannelFaults;
pub use record::RezeroFigures;
pub(crate) use record::{ActuatorRecord, JointStats, Tick};

/// Where a channel's set-point comes from.
pub(crate) enum Setpoint {
    /// Its own command.
    Own(Command),
    /// Channel `leader`'s, through the paper's coupling.
    Coupled {
        /// Index of the channel followed.
        leader: usize,
        /// What of it is followed.
        source: CouplingSource,
        /// Which of knee and ankle follows, decided once at set-up.
        coupling: Coupling,
    },
}

/// What a channel is, fixed at set-up.
#[derive(Debug, Clone)]
pub(crate) struct ChannelSpec {
    /// The actuator's name in every output (its joint's name unless the file names it).
    pub name: String,
    /// URDF joint name.
    pub joint: String,
    /// From the leg's joint coordinate to the bending angle.
    pub map: ThetaMap,
    /// The joint on the leg (multibody).
    pub joint_id: Option<JointId>,
    /// Start and final target bending angles, rad.
    pub start_rad: f64,
    /// The command's final target, rad.
    pub target_rad: f64,
    /// From when the command holds its target, s.
    pub settled_from_s: f64,
    /// The largest bending angle the joint can reach (its extension stop), rad.
    pub extension_stop_rad: f64,
    /// The run stops inflating when the estimated mass reaches this (just under the nets' top),
    /// kg.
    pub mass_limit_kg: f64,
    /// What sets it, as the run's warning names it: "the nets' top" or the file's air budget.
    pub mass_limit_from: &'static str,
    /// The run stops drawing air out when the measured pressure is under this, Pa.
    pub pressure_floor_pa: f64,
}

/// What the control loop carries from one period to the next.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LoopState {
    /// The set-point of the last period, rad.
    pub setpoint_rad: f64,
    /// The wearer's intent for this joint, rad.
    pub intent_rad: f64,
    /// The angle the loop closed on, rad.
    pub feedback_rad: f64,
    /// The estimated mass is at the nets' top.
    pub at_mass_limit: bool,
    /// Out-of-box evaluations counted up to the last period, and whether they grew then.
    pub outside_before: u64,
    /// Whether they grew in the last period.
    pub outside_active: bool,
    /// The delivered flow's mean over the last period, m^3/s.
    pub mean_flow_m3_s: f64,
    /// The estimated angle of the last period (rad) and its low-passed rate (rad/s).
    pub last_estimate_rad: Option<f64>,
    pub estimate_rate_rad_s: f64,
    /// The controller's torque command of the last period, N m (NaN for one without).
    pub torque_command_nm: f64,
}

impl LoopState {
    /// Takes this period's estimated angle: its change since the last, low-passed with time
    /// constant `filter_s`, is the rate handed to controllers.
    pub fn note_estimate(&mut self, theta_rad: f64, period_s: f64, filter_s: f64) {
        if let Some(last) = self.last_estimate_rad {
            let raw = (theta_rad - last) / period_s;
            let a = period_s / (filter_s + period_s);
            self.estimate_rate_rad_s += a * (raw - self.estimate_rate_rad_s);
        }
        self.last_estimate_rad = Some(theta_rad);
    }

    pub fn at_rest(start_rad: f64) -> LoopState {
        LoopState {
            setpoint_rad: start_rad,
            intent_rad: start_rad,
            feedback_rad: start_rad,
            at_mass_limit: false,
            outside_before: 0,
            outside_active: false,
            mean_flow_m3_s: 0.0,
            last_estimate_rad: None,
            estimate_rate_rad_s: 0.0,
            torque_command_nm: f64::NAN,
        }
    }
}

/// One actuator of a run.
pub(crate) struct Channel {
    pub spec: ChannelSpec,
    pub setpoint: Setpoint,
    /// The wearer's own intent for this joint (the assist's target): the command, with a step
    /// replaced by a minimum-jerk movement of `[wearer] movement_s`. `None` for coupled ones.
    pub intent: Option<Command>,
    pub actuator: SoftActuator,
    pub estimator: Estimator,
    pub controller: Box<dyn Controller>,
    pub state: LoopState,
    pub stats: JointStats,
    pub ticks: Vec<Tick>,
    /// Its injected faults, the control box's monitor, and the account of both.
    pub faults: ChannelFaults,
    /// The valve's dead-time schedule, the box's identification of it, and its account.
    pub timing: ValveTiming,
    /// The pauses that re-zero the flow meter (`[control.rezero] when_held`), if on.
    pub zero: Option<ZeroSchedule>,
}

impl Channel {
    /// After a physics step: the actuator's pressure and flow into the statistics.
    pub fn note_step(&mut self) {
        let r = self.actuator.readout();
        self.stats.peak_p_pa = self.stats.peak_p_pa.max(r.p_gauge_pa);
        self.stats.max_flow_m3_s = self.stats.max_flow_m3_s.max(r.flow_m3_s);
        self.stats.min_flow_m3_s = self.stats.min_flow_m3_s.min(r.flow_m3_s);
    }

    /// What its summary is computed from.
    pub fn record(&self, tol_rad: f64, movement_start_s: f64) -> ActuatorRecord<'_> {
        ActuatorRecord {
            start_rad: self.spec.start_rad,
            target_rad: self.spec.target_rad,
            tol_rad,
            movement_start_s,
            ticks: &self.ticks,
            stats: self.stats,
            ledger: *self.actuator.ledger(),
            events: self.actuator.events(),
            end_mass_kg: self.actuator.mass_kg(),
            controller: self.controller.summary(),
            delay: self.timing.figures(),
            plant_count: self.actuator.out_of_box(),
            estimator_count: self.estimator.out_of_box(),
            sensors: self
                .estimator
                .instruments()
                .map(|line| {
                    [
                        ("flow_dm3_s".to_string(), *line.flow.errors()),
                        ("p_gauge_kpa".to_string(), *line.pressure.errors()),
                    ]
                    .into_iter()
                    .collect()
                })
                .unwrap_or_default(),
            calibration: self.estimator.calibration(),
            rezero: match (&self.zero, self.estimator.meter_zero()) {
                (Some(schedule), Some(zero)) => {
                    let end_s = self.ticks.last().map_or(0.0, |t| t.time_s);
                    Some(RezeroFigures {
                        pauses: schedule.pauses(),
                        zero_readings: zero.updates(),
                        zero_rejected: zero.rejected(),
                        zero_dm3_min: zero.offset_at(end_s) * 60.0,
                        zero_sd_dm3_min: zero.offset_sd_at(end_s) * 60.0,
                    })
                }
                _ => None,
            },
        }
    }
}
