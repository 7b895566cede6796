//! The checks a parser cannot make: signs, ranges, consistency. Each refusal names the dotted
//! path of the field.

use super::{ActuatorSpec, CommandSpec, ControlSpec, PidSpec, ScenarioFile};
use crate::ScenarioError;

fn bad(field: &str, message: String) -> Result<(), ScenarioError> {
    Err(ScenarioError::Invalid {
        field: field.to_string(),
        message,
    })
}

fn positive(field: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        bad(field, format!("must be > 0, got {v}"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        bad(field, format!("must be >= 0, got {v}"))
    }
}

fn finite(field: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() {
        Ok(())
    } else {
        bad(field, format!("must be finite, got {v}"))
    }
}

impl ScenarioFile {
    /// Checks every value a parser cannot: signs, ranges, consistency.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.validate_run()?;
        self.validate_sensors_and_wearer()?;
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
            self.validate_command(a, &f)?;
            validate_control(a, &f)?;
            validate_hardware(a, &f)?;
        }
        Ok(())
    }

    fn validate_run(&self) -> Result<(), ScenarioError> {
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
        Ok(())
    }

    fn validate_sensors_and_wearer(&self) -> Result<(), ScenarioError> {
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
        non_negative("completion.hold_s", self.completion.hold_s)
    }

    fn validate_command(
        &self,
        a: &ActuatorSpec,
        f: &dyn Fn(&str) -> String,
    ) -> Result<(), ScenarioError> {
        match &a.command {
            CommandSpec::Step { target_deg } => finite(&f("command.target_deg"), *target_deg),
            CommandSpec::Ramp {
                target_deg,
                start_s,
                duration_s,
            } => {
                finite(&f("command.target_deg"), *target_deg)?;
                non_negative(&f("command.start_s"), *start_s)?;
                positive(&f("command.duration_s"), *duration_s)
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
                Ok(())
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
                if pair && follows {
                    return Ok(());
                }
                bad(
                    &f("command.to"),
                    format!(
                        "a coupled '{}' must follow the other of knee and ankle, which needs an actuator with a command of its own; got '{to}'",
                        a.joint
                    ),
                )
            }
        }
    }
}

/// The controller: given once (the `control` table, or the older `pid`/`pid_multibody` keys),
/// with sound settings.
fn validate_control(a: &ActuatorSpec, f: &dyn Fn(&str) -> String) -> Result<(), ScenarioError> {
    if a.control.is_some() {
        for (name, given) in [
            ("pid", a.pid.is_some()),
            ("pid_multibody", a.pid_multibody.is_some()),
        ] {
            if given {
                let new = if name == "pid" {
                    "control.kp_dm3_min_per_deg (and the other gains)"
                } else {
                    "control.multibody"
                };
                return bad(
                    &f(name),
                    format!(
                        "this actuator has an [actuators.control] table, so its gains go there: set {new} instead of {name}"
                    ),
                );
            }
        }
    }
    match a.control() {
        ControlSpec::Pid(pid) => {
            let (field, multibody) = if a.control.is_some() {
                ("control", "control.multibody")
            } else {
                ("pid", "pid_multibody")
            };
            validate_gains(&f(field), &pid.gains(super::LoadMode::ClosedForm))?;
            if let Some(g) = &pid.multibody {
                validate_gains(&f(multibody), g)?;
            }
            Ok(())
        }
    }
}

fn validate_gains(field: &str, p: &PidSpec) -> Result<(), ScenarioError> {
    non_negative(&format!("{field}.kp_dm3_min_per_deg"), p.kp_dm3_min_per_deg)?;
    non_negative(
        &format!("{field}.ki_dm3_min_per_deg_s"),
        p.ki_dm3_min_per_deg_s,
    )?;
    non_negative(
        &format!("{field}.kd_dm3_min_s_per_deg"),
        p.kd_dm3_min_s_per_deg,
    )?;
    non_negative(
        &format!("{field}.derivative_filter_s"),
        p.derivative_filter_s,
    )
}

/// The valve, relief, leak and closed-form joint.
fn validate_hardware(a: &ActuatorSpec, f: &dyn Fn(&str) -> String) -> Result<(), ScenarioError> {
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
    Ok(())
}
