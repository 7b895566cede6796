//! The scenario file: a TOML document, every field with its unit in its name.
//!
//! Unknown fields and missing required ones are refused by the parser; impossible values by
//! [`ScenarioFile::validate`], with the dotted path of the field in the message.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::ScenarioError;

/// Where the actuator's load comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoadMode {
    /// The Rapier leg of `assets/leg.urdf`: joint angles and loads from its multibody dynamics.
    #[default]
    Multibody,
    /// The paper's mode: `J theta'' + c theta' + k theta = tau - Load` with its closed-form load
    /// and inertia functions (Eq. 26-31).
    ClosedForm,
}

/// Which angle the PID closes the loop on (the paper's switch).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Feedback {
    /// A: the true angle of the joint.
    Measured,
    /// B: the estimator's `Net_C(M_hat, P)`.
    #[default]
    Estimated,
}

/// What plays the actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantKind {
    /// The paper: Net_A and Net_B are the plant.
    #[default]
    Nn,
    /// The calibrated physical surrogate is the plant; the nets only estimate.
    Bench,
}

/// Segment masses of the leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Segments {
    /// The URDF's masses (Winter's anthropometry for the shipped leg).
    #[default]
    Urdf,
    /// Segments at 1e-3 of the payload: the paper's massless-segment assumption.
    NearMassless,
}

/// What a net does with an input outside its confidence box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OutsidePolicySpec {
    /// Evaluate at the nearest edge of the box, and count it.
    #[default]
    Clamp,
    /// Extrapolate, and count it.
    Flag,
    /// Stop the run with an error.
    Error,
}

/// How the plant's pressure and torque are stepped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PredictionSpec {
    /// Evaluated at the current state.
    #[default]
    Direct,
    /// The paper's backward difference, Eq. 14-15.
    BackwardDifference,
}

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name of the run (output file names); default: the file's stem.
    pub name: Option<String>,
    /// One line on what it shows.
    #[serde(default)]
    pub description: String,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Seed of the sensor noise.
    #[serde(default)]
    pub seed: u64,
    /// Payload on this leg, kg (the paper: 45 kg on one leg).
    pub payload_kg: f64,
    /// `multibody` (default) or `closed-form`.
    #[serde(default)]
    pub load: LoadMode,
    /// `estimated` (default) or `measured`.
    #[serde(default)]
    pub feedback: Feedback,
    /// `nn` (default) or `bench`.
    #[serde(default)]
    pub plant: PlantKind,
    /// Physics settings.
    #[serde(default)]
    pub physics: Physics,
    /// Control settings.
    #[serde(default)]
    pub control: Control,
    /// Which nets, and how they are used.
    #[serde(default)]
    pub nets: NetsSpec,
    /// The gas in the actuators.
    #[serde(default)]
    pub gas: Gas,
    /// Errors of the controller's sensors.
    #[serde(default)]
    pub sensors: Sensors,
    /// The wearer's servos (multibody mode).
    #[serde(default)]
    pub wearer: Wearer,
    /// When the run counts as completed.
    #[serde(default)]
    pub completion: Completion,
    /// The actuators, one per joint.
    pub actuators: Vec<ActuatorSpec>,
}

/// `[physics]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Physics {
    /// Physics time step, s; the control period must be a whole number of steps.
    pub dt_s: f64,
    /// Gravity, m/s^2.
    pub gravity_m_s2: f64,
    /// The leg; default: the shipped `assets/leg.urdf`. Relative to the scenario file.
    pub urdf: Option<PathBuf>,
    /// `urdf` (default) or `near-massless`.
    pub segments: Segments,
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            dt_s: 0.002,
            gravity_m_s2: 9.81,
            urdf: None,
            segments: Segments::Urdf,
        }
    }
}

/// `[control]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Control {
    /// Sample period of sensors, estimator and PID, s (the paper: 0.05).
    pub period_s: f64,
}

impl Default for Control {
    fn default() -> Self {
        Control { period_s: 0.05 }
    }
}

/// `[nets]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct NetsSpec {
    /// Directory with `net_a.json`, `net_b.json`, `net_c.json`; default: the shipped nets.
    /// Relative to the scenario file.
    pub dir: Option<PathBuf>,
    /// `clamp` (default), `flag` or `error`.
    pub outside_policy: OutsidePolicySpec,
    /// `direct` (default) or `backward-difference`.
    pub prediction: PredictionSpec,
}

/// `[gas]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gas {
    /// Air temperature (isothermal), °C.
    pub temp_c: f64,
    /// Atmospheric pressure, kPa.
    pub p_atm_kpa: f64,
}

impl Default for Gas {
    fn default() -> Self {
        Gas {
            temp_c: 25.0,
            p_atm_kpa: 101.325,
        }
    }
}

/// `[sensors]`: errors of the controller's flow and pressure sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Sensors {
    /// White noise on each pressure reading (standard deviation), kPa.
    pub pressure_noise_kpa: f64,
    /// Constant pressure offset, kPa.
    pub pressure_bias_kpa: f64,
    /// Pressure offset growth, kPa/s.
    pub pressure_drift_kpa_s: f64,
    /// White noise on each flow reading (standard deviation), dm^3/min.
    pub flow_noise_dm3_min: f64,
    /// Constant flow offset, dm^3/min.
    pub flow_bias_dm3_min: f64,
    /// Flow offset growth, dm^3/min per s.
    pub flow_drift_dm3_min_s: f64,
}

/// `[wearer]`: the servos on the joints no actuator drives, and the hip's balance servo.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Wearer {
    /// Stiffness of the knee or ankle servo, N m/rad.
    pub servo_kp_nm_per_rad: f64,
    /// Damping of the knee or ankle servo, N m s/rad.
    pub servo_kd_nm_s_per_rad: f64,
    /// Stiffness of the hip's balance servo, N m/rad.
    pub hip_kp_nm_per_rad: f64,
    /// Damping of the hip's balance servo, N m s/rad.
    pub hip_kd_nm_s_per_rad: f64,
    /// The wearer's reaction time: a coupled servo follows the other joint's angle through a
    /// first-order lag of this time constant, s.
    pub reaction_lag_s: f64,
    /// The wearer's own effort on an actuated joint: stiffness of a PD toward the actuator's
    /// set-point, N m/rad. It has no gravity compensation, so once the actuator's integral action
    /// holds the joint on target it carries nothing; it steadies the transients, which a
    /// push-only actuator behind a 0.2 s valve delay cannot do alone on the multibody leg.
    pub assist_kp_nm_per_rad: f64,
    /// Damping of that PD, N m s/rad.
    pub assist_kd_nm_s_per_rad: f64,
    /// The wearer's own movement: the assist aims at the command, except that a step becomes a
    /// minimum-jerk movement over this many seconds (nobody stands up in an instant), s.
    pub movement_s: f64,
    /// What a coupled wearer servo follows on the actuated joint: the wearer's intent
    /// (`command`, default: the command, smoothed as above) or its angle (`feedback`).
    pub coupling_follows: CouplingSource,
}

impl Default for Wearer {
    fn default() -> Self {
        Wearer {
            servo_kp_nm_per_rad: 1000.0,
            servo_kd_nm_s_per_rad: 200.0,
            hip_kp_nm_per_rad: 3000.0,
            hip_kd_nm_s_per_rad: 150.0,
            reaction_lag_s: 0.0,
            assist_kp_nm_per_rad: 300.0,
            assist_kd_nm_s_per_rad: 600.0,
            movement_s: 3.0,
            coupling_follows: CouplingSource::Command,
        }
    }
}

/// `[completion]`: a run is completed when every actuator's true angle is within
/// `tolerance_deg` of its final target (or, with `extension_stop_counts`, past the target and
/// within 1 deg of the joint's extension stop) for `hold_s` without a break, after its command
/// has reached that target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Completion {
    /// Band around the target, deg.
    pub tolerance_deg: f64,
    /// How long the band must be held, s.
    pub hold_s: f64,
    /// Resting on the extension stop past the target counts too (a push-only knee past its
    /// zero-load angle extends to its stop).
    pub extension_stop_counts: bool,
}

impl Default for Completion {
    fn default() -> Self {
        Completion {
            tolerance_deg: 2.0,
            hold_s: 1.0,
            extension_stop_counts: true,
        }
    }
}

/// `[[actuators]]`: one soft actuator on a joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// URDF joint name (`knee` or `ankle` for the shipped leg).
    pub joint: String,
    /// Bending angle at the start, deg (the paper: knee 40, ankle 60).
    pub start_deg: f64,
    /// Air mass at the start, g; default: the plant's free (zero-torque) state at the start
    /// angle, the paper's pre-inflated start.
    pub initial_mass_g: Option<f64>,
    /// The set-point profile.
    pub command: CommandSpec,
    /// Controller gains.
    #[serde(default)]
    pub pid: PidSpec,
    /// Gains for multibody mode, if they differ: the closed-form joint (a small inertia and the
    /// paper's damping) and the Rapier leg (the body's inertia, the wearer's damping) are
    /// different plants. Default: `pid`.
    pub pid_multibody: Option<PidSpec>,
    /// The valve.
    #[serde(default)]
    pub valve: ValveSpec,
    /// The relief valve's cap, gauge kPa (default 72, the top of the confidence range).
    #[serde(default = "default_relief_kpa")]
    pub relief_kpa: f64,
    /// Leak to atmosphere that the flow sensor does not see, dm^3/min per kPa gauge.
    #[serde(default)]
    pub leak_dm3_min_per_kpa: f64,
    /// Closed-form (paper-mode) mechanics of this joint.
    #[serde(default)]
    pub closed_form: ClosedFormSpec,
}

fn default_relief_kpa() -> f64 {
    72.0
}

/// `command = { kind = ... }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum CommandSpec {
    /// Jump to the target at t = 0 (the paper).
    Step {
        /// Target bending angle, deg.
        target_deg: f64,
    },
    /// A minimum-jerk ramp from the start angle.
    Ramp {
        /// Target bending angle, deg.
        target_deg: f64,
        /// When the ramp starts, s.
        #[serde(default)]
        start_s: f64,
        /// How long it takes, s.
        duration_s: f64,
    },
    /// Minimum-jerk segments through `[time_s, angle_deg]` points.
    Waypoints {
        /// The points.
        points: Vec<[f64; 2]>,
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

/// `[actuators.pid]`: gains in flow per angle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PidSpec {
    /// dm^3/min per deg of error.
    pub kp_dm3_min_per_deg: f64,
    /// dm^3/min per deg s of integrated error.
    pub ki_dm3_min_per_deg_s: f64,
    /// dm^3/min per deg/s of the measurement's rate.
    pub kd_dm3_min_s_per_deg: f64,
    /// Low-pass time constant of the derivative, s.
    pub derivative_filter_s: f64,
}

impl Default for PidSpec {
    fn default() -> Self {
        PidSpec {
            kp_dm3_min_per_deg: 1.0,
            ki_dm3_min_per_deg_s: 0.2,
            kd_dm3_min_s_per_deg: 0.0,
            derivative_filter_s: 0.1,
        }
    }
}

/// `[actuators.valve]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ValveSpec {
    /// Transport delay, s (the paper: 0.2).
    pub delay_s: f64,
    /// Largest inflow, dm^3/min.
    pub max_flow_dm3_min: f64,
    /// Largest outflow, dm^3/min (negative).
    pub min_flow_dm3_min: f64,
}

impl Default for ValveSpec {
    fn default() -> Self {
        ValveSpec {
            delay_s: 0.2,
            max_flow_dm3_min: 70.0,
            min_flow_dm3_min: -70.0,
        }
    }
}

/// `[actuators.closed_form]`: the paper's `J theta'' + c theta' + k theta = tau - Load`.
/// The load and `J` follow from the payload (Eq. 26-31); `c` and `k` default to the paper's
/// values for the joint (ankle 1 and 0.05, knee 2.5 and 0.02).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ClosedFormSpec {
    /// `c`, N m s/rad.
    pub damping_nm_s_per_rad: Option<f64>,
    /// `k`, N m/rad.
    pub stiffness_nm_per_rad: Option<f64>,
    /// The one-sided stop the joint rests on, deg; default: the start angle.
    pub stop_deg: Option<f64>,
}

impl CommandSpec {
    /// The final target (deg) and the time from which the command holds it (s), for a command
    /// of its own; `None` for `coupled`, whose target is the other joint's.
    pub fn own_target(&self) -> Option<(f64, f64)> {
        match self {
            CommandSpec::Step { target_deg } => Some((*target_deg, 0.0)),
            CommandSpec::Ramp {
                target_deg,
                start_s,
                duration_s,
            } => Some((*target_deg, start_s + duration_s)),
            CommandSpec::Waypoints { points } => points.last().map(|p| (p[1], p[0])),
            CommandSpec::Coupled { .. } => None,
        }
    }
}

impl ScenarioFile {
    /// Parses a scenario; `source` names it in messages.
    pub fn parse(text: &str, source: &str) -> Result<ScenarioFile, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            let message = e.message().replace('\n', " ");
            ScenarioError::Parse {
                source_name: source.to_string(),
                location: line.map_or(String::new(), |l| format!(" line {l}")),
                message,
            }
        })?;
        file.validate()?;
        Ok(file)
    }

    /// The scenario as TOML text (what a run with overrides actually ran).
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        toml::to_string(self).map_err(|e| ScenarioError::Invalid {
            field: "(scenario)".into(),
            message: e.to_string(),
        })
    }

    /// Checks every value a parser cannot: signs, ranges, consistency.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let bad = |field: &str, message: String| -> Result<(), ScenarioError> {
            Err(ScenarioError::Invalid {
                field: field.to_string(),
                message,
            })
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bad(field, format!("must be > 0, got {v}"))
            }
        };
        let non_negative = |field: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                bad(field, format!("must be >= 0, got {v}"))
            }
        };
        let finite = |field: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                bad(field, format!("must be finite, got {v}"))
            }
        };
        positive("duration_s", self.duration_s)?;
        non_negative("payload_kg", self.payload_kg)?;
        positive("physics.dt_s", self.physics.dt_s)?;
        positive("physics.gravity_m_s2", self.physics.gravity_m_s2)?;
        positive("control.period_s", self.control.period_s)?;
        let steps = self.control.period_s / self.physics.dt_s;
        if steps < 1.0 || (steps - steps.round()).abs() > 1e-6 * steps {
            return bad(
                "control.period_s",
                format!(
                    "{} s is not a whole number of physics steps of {} s",
                    self.control.period_s, self.physics.dt_s
                ),
            );
        }
        positive("gas.p_atm_kpa", self.gas.p_atm_kpa)?;
        if !(self.gas.temp_c.is_finite() && self.gas.temp_c > -273.15) {
            return bad(
                "gas.temp_c",
                format!("must be above -273.15, got {}", self.gas.temp_c),
            );
        }
        let s = &self.sensors;
        non_negative("sensors.pressure_noise_kpa", s.pressure_noise_kpa)?;
        finite("sensors.pressure_bias_kpa", s.pressure_bias_kpa)?;
        finite("sensors.pressure_drift_kpa_s", s.pressure_drift_kpa_s)?;
        non_negative("sensors.flow_noise_dm3_min", s.flow_noise_dm3_min)?;
        finite("sensors.flow_bias_dm3_min", s.flow_bias_dm3_min)?;
        finite("sensors.flow_drift_dm3_min_s", s.flow_drift_dm3_min_s)?;
        let w = &self.wearer;
        non_negative("wearer.servo_kp_nm_per_rad", w.servo_kp_nm_per_rad)?;
        non_negative("wearer.servo_kd_nm_s_per_rad", w.servo_kd_nm_s_per_rad)?;
        non_negative("wearer.hip_kp_nm_per_rad", w.hip_kp_nm_per_rad)?;
        non_negative("wearer.hip_kd_nm_s_per_rad", w.hip_kd_nm_s_per_rad)?;
        non_negative("wearer.reaction_lag_s", w.reaction_lag_s)?;
        non_negative("wearer.assist_kp_nm_per_rad", w.assist_kp_nm_per_rad)?;
        non_negative("wearer.assist_kd_nm_s_per_rad", w.assist_kd_nm_s_per_rad)?;
        positive("wearer.movement_s", w.movement_s)?;
        positive("completion.tolerance_deg", self.completion.tolerance_deg)?;
        non_negative("completion.hold_s", self.completion.hold_s)?;
        if self.actuators.is_empty() {
            return bad("actuators", "needs at least one actuator".into());
        }
        for (i, a) in self.actuators.iter().enumerate() {
            let f = |name: &str| format!("actuators[{i}].{name}");
            if self.actuators[..i].iter().any(|b| b.joint == a.joint) {
                return bad(
                    &f("joint"),
                    format!("joint '{}' has two actuators", a.joint),
                );
            }
            if !(a.start_deg.is_finite() && (0.0..=180.0).contains(&a.start_deg)) {
                return bad(
                    &f("start_deg"),
                    format!(
                        "must be a bending angle within 0..180 deg, got {}",
                        a.start_deg
                    ),
                );
            }
            if let Some(m) = a.initial_mass_g {
                positive(&f("initial_mass_g"), m)?;
            }
            match &a.command {
                CommandSpec::Step { target_deg } => finite(&f("command.target_deg"), *target_deg)?,
                CommandSpec::Ramp {
                    target_deg,
                    start_s,
                    duration_s,
                } => {
                    finite(&f("command.target_deg"), *target_deg)?;
                    non_negative(&f("command.start_s"), *start_s)?;
                    positive(&f("command.duration_s"), *duration_s)?;
                }
                CommandSpec::Waypoints { points } => {
                    if points.is_empty() {
                        return bad(&f("command.points"), "needs at least one point".into());
                    }
                    let mut last = -1.0;
                    for (k, [t, angle]) in points.iter().enumerate() {
                        if !(t.is_finite() && angle.is_finite() && *t > last && *t >= 0.0) {
                            return bad(
                                &f(&format!("command.points[{k}]")),
                                format!("times must be >= 0 and increasing, got [{t}, {angle}]"),
                            );
                        }
                        last = *t;
                    }
                }
                CommandSpec::Coupled { to, .. } => {
                    let follows = self
                        .actuators
                        .iter()
                        .find(|b| &b.joint == to)
                        .and_then(|k| k.command.own_target())
                        .is_some();
                    let pair = matches!(
                        (a.joint.as_str(), to.as_str()),
                        ("ankle", "knee") | ("knee", "ankle")
                    );
                    if !pair || !follows {
                        return bad(
                            &f("command.to"),
                            format!(
                                "a coupled '{}' must follow the other of knee and ankle, which needs an actuator with a command of its own; got '{to}'",
                                a.joint
                            ),
                        );
                    }
                }
            }
            for (name, p) in [
                ("pid", Some(&a.pid)),
                ("pid_multibody", a.pid_multibody.as_ref()),
            ] {
                let Some(p) = p else { continue };
                non_negative(
                    &f(&format!("{name}.kp_dm3_min_per_deg")),
                    p.kp_dm3_min_per_deg,
                )?;
                non_negative(
                    &f(&format!("{name}.ki_dm3_min_per_deg_s")),
                    p.ki_dm3_min_per_deg_s,
                )?;
                non_negative(
                    &f(&format!("{name}.kd_dm3_min_s_per_deg")),
                    p.kd_dm3_min_s_per_deg,
                )?;
                non_negative(
                    &f(&format!("{name}.derivative_filter_s")),
                    p.derivative_filter_s,
                )?;
            }
            non_negative(&f("valve.delay_s"), a.valve.delay_s)?;
            positive(&f("valve.max_flow_dm3_min"), a.valve.max_flow_dm3_min)?;
            if !(a.valve.min_flow_dm3_min.is_finite() && a.valve.min_flow_dm3_min <= 0.0) {
                return bad(
                    &f("valve.min_flow_dm3_min"),
                    format!("must be <= 0, got {}", a.valve.min_flow_dm3_min),
                );
            }
            positive(&f("relief_kpa"), a.relief_kpa)?;
            non_negative(&f("leak_dm3_min_per_kpa"), a.leak_dm3_min_per_kpa)?;
            let c = &a.closed_form;
            if let Some(v) = c.damping_nm_s_per_rad {
                positive(&f("closed_form.damping_nm_s_per_rad"), v)?;
            }
            if let Some(v) = c.stiffness_nm_per_rad {
                non_negative(&f("closed_form.stiffness_nm_per_rad"), v)?;
            }
            if let Some(v) = c.stop_deg {
                finite(&f("closed_form.stop_deg"), v)?;
            }
        }
        Ok(())
    }
}
