//! `[[actuators]]`: one soft actuator, its command, its controller, its valve.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use softleg_actuator::{TorqueSign, Waypoints};
use softleg_units::{BendingDeg, Finite, NonNegative, NonPositive, Positive};

use super::LoadMode;

/// `[[actuators]]`: one soft actuator on a joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// URDF joint name (`knee`, `ankle` or `hip` for the shipped leg).
    pub joint: String,
    /// The actuator's name in the outputs (summary, CSV columns, recording, events) and in
    /// `faults[].joint`; default its joint's. A second bag on a joint (stacked: torques add, each
    /// with its own valve and estimator) needs a name of its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Whether the person wears it (default). `false`: the file describes the bag but nothing of
    /// it runs (no mass, no torque, no valve, no outputs); its command still sets the human
    /// wearer's movement, and a bag coupled to it follows its command (a placement study
    /// leaves bags off this way).
    #[serde(default = "worn_by_default", skip_serializing_if = "is_worn")]
    pub worn: bool,
    /// Bending angle at the start, deg (the paper: knee 40, ankle 60).
    pub start_deg: BendingDeg,
    /// Air mass at the start, g; default: the plant's free (zero-torque) state at the start
    /// angle, the paper's pre-inflated start.
    pub initial_mass_g: Option<Positive>,
    /// The air budget, g: the run stops inflating when the estimated mass and the air on its
    /// way reach it (default: just under the nets' largest training mass, 9.75 g for the
    /// shipped nets). A limit the control box keeps, as it keeps the nets' top.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_air_g: Option<Positive>,
    /// This bag's unit calibration (a file `softleg calibrate --scenario` writes, one per
    /// actuator), relative to the scenario file: the estimator multiplies its flow meter's and
    /// gauge's readings by the file's factors. Default: none, the readings as they come.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<PathBuf>,
    /// The set-point profile.
    pub command: CommandSpec,
    /// The controller: `[actuators.control]` with its `kind` and its settings (default: the
    /// PID with [`PidSpec`]'s default gains).
    pub control: Option<ControlSpec>,
    /// The older form of `control = { kind = "pid", ... }`: the PID's gains. Still accepted;
    /// not together with `control`.
    pub pid: Option<PidSpec>,
    /// The older form of `control.multibody`: the PID's gains in multibody mode. Still
    /// accepted; not together with `control`.
    pub pid_multibody: Option<PidSpec>,
    /// The valve.
    #[serde(default)]
    pub valve: ValveSpec,
    /// The identification of the valve's dead time.
    #[serde(default)]
    pub identify: IdentifySpec,
    /// The bag's pressure cap (its relief valve), gauge kPa, 2 to 100 (default 72, the top of
    /// the nets' confidence range). The same name as a sweep's cap axis and `softleg run
    /// --cap-kpa`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cap_kpa: Option<Positive>,
    /// The older name of `cap_kpa`: still read, with a warning; not together with it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relief_kpa: Option<Positive>,
    /// Leak to atmosphere that the flow sensor does not see, dm^3/min per kPa gauge.
    #[serde(default)]
    pub leak_dm3_min_per_kpa: NonNegative,
    /// Closed-form (paper-mode) mechanics of this joint.
    #[serde(default)]
    pub closed_form: ClosedFormSpec,
    /// The actuator's mass when worn, kg, half on each segment it spans, 0.08 m from the
    /// joint (multibody). Default 0.35: six 140 x 130 mm airbags of TPU-coated fabric, two
    /// faces each at about 0.25 kg/m^2 (55 g), two strap plates and straps (about 250 g) and
    /// fittings (about 50 g); an estimate, not a weighed device.
    #[serde(default = "default_worn_mass_kg")]
    pub mass_kg: NonNegative,
}

fn worn_by_default() -> bool {
    true
}

fn is_worn(worn: &bool) -> bool {
    *worn
}

fn default_worn_mass_kg() -> NonNegative {
    NonNegative::constant(0.35)
}

/// The cap when a file gives none, gauge kPa: the top of the shipped nets' confidence range.
pub const DEFAULT_CAP_KPA: f64 = 72.0;

/// `command = { kind = ... }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum CommandSpec {
    /// Jump to the target at t = 0 (the paper).
    Step {
        /// Target bending angle, deg.
        target_deg: Finite,
    },
    /// A minimum-jerk ramp from the start angle.
    Ramp {
        /// Target bending angle, deg.
        target_deg: Finite,
        /// When the ramp starts, s.
        #[serde(default)]
        start_s: NonNegative,
        /// How long it takes, s.
        duration_s: Positive,
    },
    /// Minimum-jerk segments through `[time_s, angle_deg]` points.
    Waypoints {
        /// The points.
        points: Waypoints,
    },
    /// The command follows the other actuator's joint through the paper's coupling
    /// `beta = S (alpha - 40 deg) + 60 deg` (Eq. 25): an ankle follows the knee, a knee the
    /// ankle.
    Coupled {
        /// The joint followed: `knee` or `ankle`; it must have an actuator with a command of
        /// its own.
        to: String,
        /// Follow that joint's command (`command`, default) or the angle its controller feeds
        /// back (`feedback`: true or estimated, as the scenario's `feedback` says; taken one
        /// control period late).
        #[serde(default)]
        follows: CouplingSource,
    },
}

impl CommandSpec {
    /// The same command with every angle passed through `f` (`None` for a coupled one, or an
    /// angle `f` takes out of range): what a bag coupled to an unworn one follows. The paper's
    /// coupling is linear, so a minimum-jerk ramp through it is the ramp of the mapped ends.
    pub(crate) fn mapped(&self, f: impl Fn(f64) -> f64) -> Option<CommandSpec> {
        let angle = |deg: &Finite| Finite::new(f(deg.get())).ok();
        Some(match self {
            CommandSpec::Step { target_deg } => CommandSpec::Step {
                target_deg: angle(target_deg)?,
            },
            CommandSpec::Ramp {
                target_deg,
                start_s,
                duration_s,
            } => CommandSpec::Ramp {
                target_deg: angle(target_deg)?,
                start_s: *start_s,
                duration_s: *duration_s,
            },
            CommandSpec::Waypoints { points } => CommandSpec::Waypoints {
                points: points.map_values(f).ok()?,
            },
            CommandSpec::Coupled { .. } => return None,
        })
    }
}

/// What a coupled command follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CouplingSource {
    /// The other joint's set-point.
    #[default]
    Command,
    /// The other joint's fed-back angle.
    Feedback,
}

/// `[actuators.control]`: the actuator's controller, selected by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ControlSpec {
    /// The paper's PID on the angle error (`kind = "pid"`).
    Pid(PidControlSpec),
    /// Sensorless torque assistance (`kind = "torque-assist"`): a fraction of the gravity load
    /// at the estimated posture, through a predictor of the valve's dead time.
    TorqueAssist(TorqueAssistSpec),
}

/// `[actuators.control]` with `kind = "torque-assist"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TorqueAssistSpec {
    /// The fraction of the joint's gravity load the bag carries.
    pub assist_ratio: NonNegative,
    /// Flow per N m of torque error, dm^3/min per N m.
    pub gain_dm3_min_per_nm: NonNegative,
    /// How far ahead the posture and the bag's mass are predicted under `compensation =
    /// "fixed"`, s: the dead time the box assumes.
    pub horizon_s: NonNegative,
    /// What the predictor takes for the dead time; default `fixed`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compensation: Option<Compensation>,
}

impl Default for TorqueAssistSpec {
    fn default() -> Self {
        TorqueAssistSpec {
            assist_ratio: NonNegative::constant(0.8),
            gain_dm3_min_per_nm: NonNegative::constant(10.0),
            horizon_s: NonNegative::constant(0.2),
            compensation: None,
        }
    }
}

/// `[actuators.control]` with `kind = "pid"`: the gains, and other gains for multibody mode if
/// they differ (the closed-form joint, a small inertia with the paper's damping, and the Rapier
/// leg, the body's inertia with the wearer's damping, are different plants).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PidControlSpec {
    /// dm^3/min per deg of error.
    pub kp_dm3_min_per_deg: NonNegative,
    /// dm^3/min per deg s of integrated error.
    pub ki_dm3_min_per_deg_s: NonNegative,
    /// dm^3/min per deg/s of the measurement's rate.
    pub kd_dm3_min_s_per_deg: NonNegative,
    /// Low-pass time constant of the derivative, s.
    pub derivative_filter_s: NonNegative,
    /// The gains in multibody mode, if given (a gain left out of it takes [`PidSpec`]'s
    /// default, as in the older `pid_multibody`); default: the ones above.
    pub multibody: Option<PidSpec>,
    /// The dead time the fed-back angle is projected over; default `off` (the paper's PID).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compensation: Option<Compensation>,
    /// The dead time the box assumes (`compensation = "fixed"`, and the identifier's prior),
    /// s; default: the valve's `delay_s`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub horizon_s: Option<NonNegative>,
}

impl Default for PidControlSpec {
    fn default() -> Self {
        PidControlSpec::from_gains(&PidSpec::default(), None)
    }
}

impl PidControlSpec {
    /// The new form of the older `pid` and `pid_multibody` keys.
    pub fn from_gains(gains: &PidSpec, multibody: Option<&PidSpec>) -> PidControlSpec {
        PidControlSpec {
            kp_dm3_min_per_deg: gains.kp_dm3_min_per_deg,
            ki_dm3_min_per_deg_s: gains.ki_dm3_min_per_deg_s,
            kd_dm3_min_s_per_deg: gains.kd_dm3_min_s_per_deg,
            derivative_filter_s: gains.derivative_filter_s,
            multibody: multibody.cloned(),
            compensation: None,
            horizon_s: None,
        }
    }

    /// The gains for a load mode.
    pub fn gains(&self, load: LoadMode) -> PidSpec {
        match (load, &self.multibody) {
            (LoadMode::Multibody, Some(g)) => g.clone(),
            _ => PidSpec {
                kp_dm3_min_per_deg: self.kp_dm3_min_per_deg,
                ki_dm3_min_per_deg_s: self.ki_dm3_min_per_deg_s,
                kd_dm3_min_s_per_deg: self.kd_dm3_min_s_per_deg,
                derivative_filter_s: self.derivative_filter_s,
            },
        }
    }
}

impl ActuatorSpec {
    /// Its name in the outputs: `name`, or its joint's.
    pub fn name(&self) -> &str {
        self.name.as_deref().unwrap_or(&self.joint)
    }

    /// The bag's pressure cap, gauge kPa: `cap_kpa`, its older name `relief_kpa`, or the
    /// default.
    pub fn cap_kpa(&self) -> Positive {
        self.cap_kpa
            .or(self.relief_kpa)
            .unwrap_or(Positive::constant(DEFAULT_CAP_KPA))
    }

    /// Sets the cap under its current name (dropping the older one).
    pub fn set_cap_kpa(&mut self, cap: Positive) {
        self.cap_kpa = Some(cap);
        self.relief_kpa = None;
    }

    /// What the controller's predictor takes for the valve's dead time, and the dead time the
    /// box assumes (`fixed`), s.
    pub fn compensation(&self) -> (Compensation, f64) {
        match self.control() {
            ControlSpec::TorqueAssist(t) => (
                t.compensation.unwrap_or(Compensation::Fixed),
                t.horizon_s.get(),
            ),
            ControlSpec::Pid(p) => (
                p.compensation.unwrap_or(Compensation::Off),
                p.horizon_s.unwrap_or(self.valve.delay_s).get(),
            ),
        }
    }

    /// The controller, whichever form the file gave it in.
    pub fn control(&self) -> ControlSpec {
        match &self.control {
            Some(c) => c.clone(),
            None => ControlSpec::Pid(PidControlSpec::from_gains(
                self.pid.as_ref().unwrap_or(&PidSpec::default()),
                self.pid_multibody.as_ref(),
            )),
        }
    }
}

/// The PID's gains in flow per angle (`pid = {...}`, `control.multibody = {...}`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PidSpec {
    /// dm^3/min per deg of error.
    pub kp_dm3_min_per_deg: NonNegative,
    /// dm^3/min per deg s of integrated error.
    pub ki_dm3_min_per_deg_s: NonNegative,
    /// dm^3/min per deg/s of the measurement's rate.
    pub kd_dm3_min_s_per_deg: NonNegative,
    /// Low-pass time constant of the derivative, s.
    pub derivative_filter_s: NonNegative,
}

impl Default for PidSpec {
    fn default() -> Self {
        PidSpec {
            kp_dm3_min_per_deg: NonNegative::constant(1.0),
            ki_dm3_min_per_deg_s: NonNegative::constant(0.2),
            kd_dm3_min_s_per_deg: NonNegative::ZERO,
            derivative_filter_s: NonNegative::constant(0.1),
        }
    }
}

/// `[actuators.valve]`. The dead time of a command is `delay_s` inflating (`vent_delay_s`
/// venting) plus `delay_per_kpa_s` times the bag's gauge pressure, with the base stepped by
/// `delay_schedule`; `lag_s` adds a first-order lag after it. The defaults are the paper's
/// valve: a fixed 0.2 s and no lag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ValveSpec {
    /// Dead time inflating (and venting, unless `vent_delay_s`), at zero gauge pressure, s
    /// (the paper: 0.2).
    pub delay_s: NonNegative,
    /// Dead time venting, s; default: `delay_s`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vent_delay_s: Option<NonNegative>,
    /// Change of the dead time per kPa of the bag's gauge pressure, s/kPa (signed); default 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delay_per_kpa_s: Option<Finite>,
    /// `[[time_s, delay_s], ...]`: from each time on, the inflating dead time's base is this
    /// (venting keeps its difference); times rising from 0. Unknown to the controller.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delay_schedule: Option<Vec<[NonNegative; 2]>>,
    /// Time constant of a first-order lag on the delivered flow, after the dead time, s;
    /// default 0 (none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lag_s: Option<NonNegative>,
    /// Largest inflow, dm^3/min.
    pub max_flow_dm3_min: Positive,
    /// Largest outflow, dm^3/min (negative).
    pub min_flow_dm3_min: NonPositive,
    /// The valve's worn mass, kg, in the control box at the waist (on the trunk, 0.1 m above
    /// the hip, multibody); default 0: the shipped scenarios count the box in the payload.
    pub mass_kg: NonNegative,
}

impl Default for ValveSpec {
    fn default() -> Self {
        ValveSpec {
            delay_s: NonNegative::constant(0.2),
            vent_delay_s: None,
            delay_per_kpa_s: None,
            delay_schedule: None,
            lag_s: None,
            max_flow_dm3_min: Positive::constant(70.0),
            min_flow_dm3_min: NonPositive::constant(-70.0),
            mass_kg: NonNegative::ZERO,
        }
    }
}

/// What a controller's predictor takes for the valve's dead time (`compensation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Compensation {
    /// No prediction: no posture projected, no air counted in flight (the angle PID's
    /// default, the paper's loop).
    Off,
    /// The box's assumed dead time: the torque-assist's `horizon_s` (its default), the
    /// valve's `delay_s` for the PID.
    Fixed,
    /// The dead time the box identifies online ([`IdentifySpec`]).
    Identified,
    /// The valve's true dead time now, told to the box: the reference a compensation is judged
    /// against, not something a real box has.
    Known,
}

/// `[actuators.identify]`: the online identification of the valve's dead time, which every run
/// does (it only watches unless `compensation = "identified"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdentifySpec {
    /// Forgetting time constant of the evidence, s.
    pub window_s: Positive,
    /// The longest dead time considered, s.
    pub max_delay_s: Positive,
    /// One estimate per flow direction (inflating, venting).
    pub per_direction: bool,
    /// The confidence an estimate needs to be taken, 0..1.
    pub min_confidence: NonNegative,
    /// Leave out of the evidence the periods whose command was at the valve's limit (a real
    /// valve's flow there depends on its supply); default false: the simulated valve delivers
    /// its limit exactly, and a loop that chatters between its limits would starve the
    /// identifier.
    pub mask_saturated: bool,
}

impl Default for IdentifySpec {
    fn default() -> Self {
        IdentifySpec {
            window_s: Positive::constant(0.5),
            max_delay_s: Positive::constant(0.6),
            per_direction: false,
            min_confidence: NonNegative::constant(0.5),
            mask_saturated: false,
        }
    }
}

/// `[actuators.closed_form]`: the paper's `J theta'' + c theta' + k theta = tau - Load`.
/// The load and `J` follow from the payload (Eq. 26-31); `c` and `k` default to the paper's
/// values for the joint (ankle 1 and 0.05, knee 2.5 and 0.02).
///
/// The last three fields are readings of the paper's model that its text leaves open (see the
/// guide's docs/12-fidelity.md, "The paper's knee in paper mode"). Their defaults are the physical ones; they are
/// read in closed-form mode only, and the leg (`multibody`) ignores them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ClosedFormSpec {
    /// `c`, N m s/rad.
    pub damping_nm_s_per_rad: Option<Positive>,
    /// `k`, N m/rad.
    pub stiffness_nm_per_rad: Option<NonNegative>,
    /// The one-sided stop the joint rests on, deg; default: the start angle.
    pub stop_deg: Option<Finite>,
    /// The stop above, deg; default 180, the end of the actuator's bending range. The paper
    /// gives each run a bending range (knee 40-157.1 deg, ankle 60-86 deg): its end here reads
    /// that range as a limit of the mechanics.
    pub upper_stop_deg: Option<BendingDeg>,
    /// `[low, high]`, deg: the bending range over which the load and inertia follow their
    /// formulas; outside it both keep their value at the nearer end. Default: the formulas at
    /// every angle. `[40, 157.1]` at the knee holds the load at zero past the knee's zero-load
    /// angle instead of letting it reverse: the paper's range read as the load function's
    /// domain.
    pub load_range_deg: Option<[BendingDeg; 2]>,
    /// `push-only` (default: an airbag only pushes) or `signed` (the plant's torque with no
    /// floor, a pull below the bag's zero-torque mass, as the paper's block diagram has it).
    pub torque: TorqueSign,
}

impl CommandSpec {
    /// The final target (deg) and the time from which the command holds it (s), for a command
    /// of its own; `None` for `coupled`, whose target is the other joint's.
    pub fn own_target(&self) -> Option<(f64, f64)> {
        match self {
            CommandSpec::Step { target_deg } => Some((target_deg.get(), 0.0)),
            CommandSpec::Ramp {
                target_deg,
                start_s,
                duration_s,
            } => Some((target_deg.get(), start_s.get() + duration_s.get())),
            CommandSpec::Waypoints { points } => {
                let (time_s, angle_deg) = points.last();
                Some((angle_deg, time_s))
            }
            CommandSpec::Coupled { .. } => None,
        }
    }
}
