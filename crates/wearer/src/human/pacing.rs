//! How a person paces a movement to their strength, and the failure when they give up.

/// How a person paces a movement to their strength: they slow down when a joint nears its
/// strength, stop when it is over, and give up when they cannot hold where they stopped.
///
/// The plan runs on the person's own clock, which advances at the pace `r` (1: as planned).
/// Each step `r` follows, with the time constant, `(m - stop) / (full - stop)` clamped to
/// `0..=1`, where `m` is the smallest strength margin (strength over the torque it wanted) over
/// the joints, felt the sensorimotor delay late. A joint that stays at its strength for
/// `give_up_s` while the plan has stopped is a failure: the person goes back to the start of
/// the movement over `return_s` and the failure is kept ([`Wearer::failure`](crate::Wearer::failure)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pacing {
    /// Lag of a joint at its strength (how far it has fallen behind where it pushes, felt)
    /// from which the plan slows, rad.
    pub slow_lag_rad: f64,
    /// Lag at which it stops, rad.
    pub stop_lag_rad: f64,
    /// Time constant of the pace, s.
    pub time_constant_s: f64,
    /// Time at the strength with the lag at `stop_lag_rad` or more before giving up, s.
    pub give_up_s: f64,
    /// Time to go back to the start after giving up, s.
    pub return_s: f64,
}

impl Pacing {
    /// Never slows: the plan runs on the clock (the model before pacing).
    pub const OFF: Pacing = Pacing {
        slow_lag_rad: f64::INFINITY,
        stop_lag_rad: f64::INFINITY,
        time_constant_s: 0.0,
        give_up_s: f64::INFINITY,
        return_s: 1.0,
    };

    /// The pace it would take at a lag of `lag_rad`, 0..=1.
    pub(super) fn target(&self, lag_rad: f64) -> f64 {
        if lag_rad <= self.slow_lag_rad {
            1.0
        } else if lag_rad >= self.stop_lag_rad {
            0.0
        } else {
            (self.stop_lag_rad - lag_rad) / (self.stop_lag_rad - self.slow_lag_rad)
        }
    }
}

/// Why a person did not finish a movement: which joint, when, what.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Failure {
    /// The joint that stopped it.
    pub joint: String,
    /// When, s.
    pub time_s: f64,
    /// What happened.
    pub what: String,
}
