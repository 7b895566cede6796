//! The intended movement: minimum-jerk at the knee through its points, the ankle through the
//! paper's coupling.

use softleg_leg::paper::{COUPLING_S, Coupling};

/// The intended movement: the knee through `(time_s, q_rad)` points, minimum-jerk from each
/// point to the next (at rest at every point), held before the first and after the last. A
/// squat to stand is two points; squat cycles are many.
#[derive(Debug, Clone, PartialEq)]
pub struct Movement {
    knee_points: Vec<(f64, f64)>,
}

/// Points that are not a [`Movement`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MovementError {
    /// No point at all.
    #[error("a movement needs at least one point")]
    Empty,
    /// A point out of order or not finite.
    #[error(
        "movement point {index}: times must be increasing and values finite, got ({time_s} s, {q_rad} rad)"
    )]
    Order {
        /// Position of the point (0-based).
        index: usize,
        /// Its time, s.
        time_s: f64,
        /// Its knee coordinate, rad.
        q_rad: f64,
    },
}

impl Movement {
    /// The knee through `points` (time s, coordinate rad), times increasing.
    pub fn through(points: Vec<(f64, f64)>) -> Result<Movement, MovementError> {
        if points.is_empty() {
            return Err(MovementError::Empty);
        }
        let mut last = f64::NEG_INFINITY;
        for (index, &(time_s, q_rad)) in points.iter().enumerate() {
            if !(time_s.is_finite() && q_rad.is_finite() && time_s > last) {
                return Err(MovementError::Order {
                    index,
                    time_s,
                    q_rad,
                });
            }
            last = time_s;
        }
        Ok(Movement {
            knee_points: points,
        })
    }

    /// One minimum-jerk segment from `from_q_rad` to `to_q_rad`, starting at `start_s` and
    /// taking `duration_s` (> 0).
    pub fn ramp(
        from_q_rad: f64,
        to_q_rad: f64,
        start_s: f64,
        duration_s: f64,
    ) -> Result<Movement, MovementError> {
        Movement::through(vec![
            (start_s, from_q_rad),
            (start_s + duration_s, to_q_rad),
        ])
    }

    /// The knee's points (time s, coordinate rad).
    pub fn knee_points(&self) -> &[(f64, f64)] {
        &self.knee_points
    }

    /// The knee's intended coordinate, rate and acceleration at `t` (rad, rad/s, rad/s^2).
    pub fn knee(&self, time_s: f64) -> (f64, f64, f64) {
        let p = &self.knee_points;
        // The segment that holds `t`: the last point at or before it, and the next.
        let next = p.partition_point(|&(t, _)| t <= time_s);
        if next == 0 {
            return (p[0].1, 0.0, 0.0);
        }
        let Some(&(t1, q1)) = p.get(next) else {
            return (p[p.len() - 1].1, 0.0, 0.0);
        };
        let (t0, q0) = p[next - 1];
        let (d, tau) = (q1 - q0, t1 - t0);
        let s = (time_s - t0) / tau;
        let (s2, s3) = (s * s, s * s * s);
        let pos = 10.0 * s3 - 15.0 * s3 * s + 6.0 * s3 * s2;
        let vel = (30.0 * s2 - 60.0 * s3 + 30.0 * s2 * s2) / tau;
        let acc = (60.0 * s - 180.0 * s2 + 120.0 * s3) / (tau * tau);
        (q0 + d * pos, d * vel, d * acc)
    }

    /// The ankle's intended coordinate, rate and acceleration (the paper's coupling).
    pub fn ankle(&self, time_s: f64) -> (f64, f64, f64) {
        let (q, qd, qdd) = self.knee(time_s);
        // beta = S (alpha - 40 deg) + 60 deg with q_knee = alpha - 180 deg and
        // q_ankle = 90 deg - beta: d q_ankle / d q_knee = -S.
        (
            Coupling::AnkleFollowsKnee.follower_q(q),
            -COUPLING_S * qd,
            -COUPLING_S * qdd,
        )
    }

    /// The knee's coordinate at the start, rad.
    pub fn start_q_rad(&self) -> f64 {
        self.knee_points[0].1
    }

    /// The knee's coordinate at the end, rad.
    pub fn end_q_rad(&self) -> f64 {
        self.knee_points[self.knee_points.len() - 1].1
    }

    /// When the knee first moves, s: the start of the first segment that goes somewhere (the
    /// last point's time for a movement that never moves).
    pub fn start_s(&self) -> f64 {
        self.knee_points
            .windows(2)
            .find(|w| w[0].1 != w[1].1)
            .map_or_else(|| self.end_s(), |w| w[0].0)
    }

    /// When it ends, s.
    pub fn end_s(&self) -> f64 {
        self.knee_points[self.knee_points.len() - 1].0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ramp_is_the_minimum_jerk_polynomial_and_holds_outside_it() {
        let m = Movement::ramp(-2.0, -0.5, 1.0, 3.0).unwrap();
        // Before, at rest at the start; after, at rest at the end.
        assert_eq!(m.knee(0.0), (-2.0, 0.0, 0.0));
        assert_eq!(m.knee(9.0), (-0.5, 0.0, 0.0));
        // Half-way: half the distance, the peak speed 15/8 d/T, no acceleration.
        let (q, qd, qdd) = m.knee(2.5);
        assert!((q - -1.25).abs() < 1e-12, "{q}");
        assert!((qd - 15.0 / 8.0 * 1.5 / 3.0).abs() < 1e-12, "{qd}");
        assert!(qdd.abs() < 1e-12, "{qdd}");
        // The acceleration's peak, 10 / sqrt(3) d / T^2, at s = 1/2 - sqrt(3)/6.
        let s = 0.5 - 3f64.sqrt() / 6.0;
        let (_, _, peak) = m.knee(1.0 + 3.0 * s);
        assert!(
            (peak - 10.0 / 3f64.sqrt() * 1.5 / 9.0).abs() < 1e-9,
            "{peak}"
        );
        assert_eq!((m.start_s(), m.end_s()), (1.0, 4.0));
        assert_eq!((m.start_q_rad(), m.end_q_rad()), (-2.0, -0.5));
    }

    #[test]
    fn waypoints_join_at_rest_and_the_start_is_the_first_move() {
        let m =
            Movement::through(vec![(0.0, -1.0), (2.0, -1.0), (4.0, -2.0), (6.0, -1.0)]).unwrap();
        assert_eq!(m.start_s(), 2.0);
        assert_eq!(m.end_s(), 6.0);
        for t in [2.0, 4.0] {
            // Continuous position, at rest on either side of a waypoint.
            let (before, after) = (m.knee(t - 1e-9), m.knee(t + 1e-9));
            assert!((before.0 - after.0).abs() < 1e-8);
            assert!(before.1.abs() < 1e-6 && after.1.abs() < 1e-6);
        }
        assert!((m.knee(3.0).0 - -1.5).abs() < 1e-12);
        assert!((m.knee(5.0).0 - -1.5).abs() < 1e-12);
        // Going down, then up.
        assert!(m.knee(3.0).1 < 0.0 && m.knee(5.0).1 > 0.0);
    }

    #[test]
    fn points_out_of_order_or_not_finite_are_refused() {
        assert_eq!(Movement::through(vec![]), Err(MovementError::Empty));
        assert!(matches!(
            Movement::through(vec![(1.0, 0.0), (1.0, 0.5)]),
            Err(MovementError::Order { index: 1, .. })
        ));
        assert!(matches!(
            Movement::ramp(0.0, f64::NAN, 0.0, 1.0),
            Err(MovementError::Order { index: 1, .. })
        ));
    }
}
