//! Set-point profiles: a step, a smooth ramp, or a series of waypoints.

use serde::{Deserialize, Serialize};
use softleg_units::{Finite, NonNegative, Positive};

/// Points `(time_s, value)`: at least one, times at or after zero and strictly increasing,
/// values finite. Read from a file as `[[time_s, value], ...]` and refused by the parser
/// otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<[f64; 2]>", into = "Vec<[f64; 2]>")]
pub struct Waypoints(Vec<(f64, f64)>);

/// Points that are not [`Waypoints`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum WaypointError {
    /// No point at all.
    #[error("needs at least one point")]
    Empty,
    /// A point out of order, before time zero, or not finite.
    #[error(
        "point {index}: times must be >= 0 and increasing and values finite, got [{time_s}, {value}]"
    )]
    Order {
        /// Position of the point (0-based).
        index: usize,
        /// Its time, s.
        time_s: f64,
        /// Its value.
        value: f64,
    },
}

impl Waypoints {
    /// Checks the points.
    pub fn new(points: Vec<(f64, f64)>) -> Result<Waypoints, WaypointError> {
        if points.is_empty() {
            return Err(WaypointError::Empty);
        }
        let mut last = -1.0;
        for (index, &(time_s, value)) in points.iter().enumerate() {
            if !(time_s.is_finite() && value.is_finite() && time_s > last && time_s >= 0.0) {
                return Err(WaypointError::Order {
                    index,
                    time_s,
                    value,
                });
            }
            last = time_s;
        }
        Ok(Waypoints(points))
    }

    /// The points, in time order.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.0
    }

    /// The last point `(time_s, value)`.
    pub fn last(&self) -> (f64, f64) {
        self.0.last().copied().unwrap_or((0.0, 0.0))
    }

    /// The same times with each value mapped (a unit change); refused if a value becomes
    /// non-finite.
    pub fn map_values(&self, f: impl Fn(f64) -> f64) -> Result<Waypoints, WaypointError> {
        Waypoints::new(self.0.iter().map(|&(t, v)| (t, f(v))).collect())
    }
}

impl TryFrom<Vec<[f64; 2]>> for Waypoints {
    type Error = WaypointError;
    fn try_from(points: Vec<[f64; 2]>) -> Result<Waypoints, WaypointError> {
        Waypoints::new(points.into_iter().map(|[t, v]| (t, v)).collect())
    }
}

impl From<Waypoints> for Vec<[f64; 2]> {
    fn from(w: Waypoints) -> Vec<[f64; 2]> {
        w.0.into_iter().map(|(t, v)| [t, v]).collect()
    }
}

/// What the controller is told to do, in bending angle (rad) over time (s).
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Jump to the target at time zero (the paper's command).
    Step {
        /// The target, rad.
        target_rad: Finite,
    },
    /// Waypoints `(time_s, angle_rad)` joined by minimum-jerk segments (zero velocity and
    /// acceleration at every waypoint). The profile starts from the start angle at time zero
    /// and holds the last waypoint's angle after it. A ramp is one segment.
    Waypoints {
        /// The waypoints.
        points: Waypoints,
    },
}

/// Minimum-jerk blend on [0, 1]: `10 s^3 - 15 s^4 + 6 s^5`.
fn min_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
}

impl Command {
    /// A smooth ramp from `start_rad` to `target_rad`, from `start_s` to `start_s + duration_s`.
    /// Refused only if the duration is lost in rounding (`start_s + duration_s == start_s`) or
    /// the end time overflows.
    pub fn ramp(
        start_rad: Finite,
        target_rad: Finite,
        start_s: NonNegative,
        duration_s: Positive,
    ) -> Result<Command, WaypointError> {
        let (t0, t1) = (start_s.get(), start_s.get() + duration_s.get());
        let points = Waypoints::new(vec![(t0, start_rad.get()), (t1, target_rad.get())])?;
        Ok(Command::Waypoints { points })
    }

    /// The set-point at `time_s`, for an actuator that starts at `start_rad`.
    pub fn setpoint_rad(&self, time_s: f64, start_rad: f64) -> f64 {
        match self {
            Command::Step { target_rad } => target_rad.get(),
            Command::Waypoints { points } => {
                let (mut t0, mut a0) = (0.0, start_rad);
                for &(t1, a1) in points.points() {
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
    pub fn final_target_rad(&self) -> f64 {
        match self {
            Command::Step { target_rad } => target_rad.get(),
            Command::Waypoints { points } => points.last().1,
        }
    }

    /// From when the set-point stays at its final target, s.
    pub fn settled_from_s(&self) -> f64 {
        match self {
            Command::Step { .. } => 0.0,
            Command::Waypoints { points } => points.last().0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ramp_is_smooth_and_reaches_its_target() {
        let c = Command::ramp(
            Finite::constant(1.0),
            Finite::constant(2.0),
            NonNegative::constant(1.0),
            Positive::constant(2.0),
        )
        .unwrap();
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
        let err = Waypoints::new(vec![(2.0, 1.0), (1.0, 0.0)]).unwrap_err();
        assert!(err.to_string().contains("point 1"), "{err}");
        assert_eq!(Waypoints::new(vec![]), Err(WaypointError::Empty));
        assert!(Waypoints::new(vec![(-0.1, 1.0)]).is_err());
        assert!(Waypoints::new(vec![(0.0, f64::NAN)]).is_err());
        assert!(Waypoints::new(vec![(0.0, 1.0), (0.5, 2.0)]).is_ok());
    }
}
