//! Set-point profiles: a step, a smooth ramp, or a series of waypoints.

use crate::ActuatorError;

/// What the controller is told to do, in bending angle (rad) over time (s).
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Jump to the target at time zero (the paper's command).
    Step {
        /// The target, rad.
        target_rad: f64,
    },
    /// Waypoints `(time_s, angle_rad)` in increasing time, joined by minimum-jerk segments
    /// (zero velocity and acceleration at every waypoint). The profile starts from the start
    /// angle at time zero and holds the last waypoint's angle after it. A ramp is one waypoint.
    Waypoints {
        /// The waypoints.
        points: Vec<(f64, f64)>,
    },
}

/// Minimum-jerk blend on [0, 1]: `10 s^3 - 15 s^4 + 6 s^5`.
fn min_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
}

impl Command {
    /// A smooth ramp from the start angle to `target_rad`, from `start_s` to `start_s + duration_s`.
    pub fn ramp(start_rad: f64, target_rad: f64, start_s: f64, duration_s: f64) -> Command {
        Command::Waypoints {
            points: vec![(start_s, start_rad), (start_s + duration_s, target_rad)],
        }
    }

    /// Checks the profile: finite values, waypoint times increasing and >= 0.
    pub fn validate(&self) -> Result<(), ActuatorError> {
        match self {
            Command::Step { target_rad } if !target_rad.is_finite() => Err(ActuatorError::Config(
                format!("command target must be finite, got {target_rad}"),
            )),
            Command::Step { .. } => Ok(()),
            Command::Waypoints { points } => {
                if points.is_empty() {
                    return Err(ActuatorError::Config("command has no waypoints".into()));
                }
                let mut last = 0.0;
                for (k, &(t, a)) in points.iter().enumerate() {
                    if !(t.is_finite() && a.is_finite()) || t < last || (k > 0 && t <= last) {
                        return Err(ActuatorError::Config(format!(
                            "command waypoint {k}: times must be >= 0 and increasing, got ({t}, {a})"
                        )));
                    }
                    last = t;
                }
                Ok(())
            }
        }
    }

    /// The set-point at `time_s`, for an actuator that starts at `start_rad`.
    pub fn setpoint_rad(&self, time_s: f64, start_rad: f64) -> f64 {
        match self {
            Command::Step { target_rad } => *target_rad,
            Command::Waypoints { points } => {
                let (mut t0, mut a0) = (0.0, start_rad);
                for &(t1, a1) in points {
                    if time_s < t1 {
                        return a0 + (a1 - a0) * min_jerk((time_s - t0) / (t1 - t0));
                    }
                    (t0, a0) = (t1, a1);
                }
                a0
            }
        }
    }

    /// The final target, rad.
    pub fn final_target_rad(&self, start_rad: f64) -> f64 {
        match self {
            Command::Step { target_rad } => *target_rad,
            Command::Waypoints { points } => points.last().map_or(start_rad, |p| p.1),
        }
    }

    /// From when the set-point stays at its final target, s.
    pub fn settled_from_s(&self) -> f64 {
        match self {
            Command::Step { .. } => 0.0,
            Command::Waypoints { points } => points.last().map_or(0.0, |p| p.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ramp_is_smooth_and_reaches_its_target() {
        let c = Command::ramp(1.0, 2.0, 1.0, 2.0);
        assert_eq!(c.setpoint_rad(0.5, 1.0), 1.0);
        assert!((c.setpoint_rad(2.0, 1.0) - 1.5).abs() < 1e-12); // symmetric about its middle
        assert_eq!(c.setpoint_rad(3.0, 1.0), 2.0);
        assert_eq!(c.setpoint_rad(9.0, 1.0), 2.0);
        // Zero slope at the ends: a small step in time moves it by O(h^3).
        let h = 1e-3;
        assert!((c.setpoint_rad(1.0 + h, 1.0) - 1.0).abs() < 1e-8);
        assert!((c.setpoint_rad(3.0 - h, 1.0) - 2.0).abs() < 1e-8);
        assert_eq!(c.settled_from_s(), 3.0);
    }

    #[test]
    fn waypoints_must_go_forward_in_time() {
        let c = Command::Waypoints {
            points: vec![(2.0, 1.0), (1.0, 0.0)],
        };
        assert!(c.validate().unwrap_err().to_string().contains("waypoint 1"));
    }
}
