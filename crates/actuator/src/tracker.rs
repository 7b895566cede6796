//! An alpha-beta tracker on the estimated angle: the control box's smoothing of Net_C's output.
//!
//! Net_C reads the gauge, whose noise (0.27 kPa for the shipped class) is several degrees of
//! angle near standing, where a kPa is about 7 deg. The tracker keeps an angle and a rate; each
//! sample it predicts the angle from them and moves both toward the new estimate by the
//! residual: `angle += alpha * r`, `rate += beta * r / dt`. Unlike a low-pass, it follows a
//! steady ramp with no lag, so a rising leg is not read late. Its price is overshoot when the
//! motion turns. White noise of variance `s^2` on a held angle leaves
//! `s^2 (2 alpha^2 + 2 beta - 3 alpha beta) / (alpha (4 - 2 alpha - beta))` (the tracker's
//! steady-state variance, checked in the tests).
//!
//! Low-passing the gauge reading itself instead was tried and is worse: it pairs a current mass
//! with a late pressure, a state off the bag's curve (chapter 7 has the figures).

/// Why a tracker's gains were refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum TrackerError {
    /// `alpha` outside `(0, 1]`.
    #[error("alpha {0} is outside (0, 1] (1: no smoothing)")]
    Alpha(f64),
    /// `beta` outside `[0, 1]` (past 1 the tracker rings).
    #[error("beta {0} is outside 0..=1")]
    Beta(f64),
}

/// The alpha-beta tracker of one estimator (see the module's documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleTracker {
    alpha: f64,
    beta: f64,
    /// Time (s), angle (deg) and rate (deg/s) after the last sample.
    state: Option<(f64, f64, f64)>,
}

impl AngleTracker {
    /// A tracker with these gains, per sample; it starts at its first sample, at rest.
    pub fn new(alpha: f64, beta: f64) -> Result<AngleTracker, TrackerError> {
        if !(alpha > 0.0 && alpha <= 1.0) {
            return Err(TrackerError::Alpha(alpha));
        }
        if !(0.0..=1.0).contains(&beta) {
            return Err(TrackerError::Beta(beta));
        }
        Ok(AngleTracker {
            alpha,
            beta,
            state: None,
        })
    }

    /// The variance a held angle's white noise keeps through the tracker, as a fraction of the
    /// noise's own.
    pub fn noise_variance_ratio(&self) -> f64 {
        let (a, b) = (self.alpha, self.beta);
        (2.0 * a * a + 2.0 * b - 3.0 * a * b) / (a * (4.0 - 2.0 * a - b))
    }

    /// Takes the estimate `angle_deg` at `time_s` and returns the tracked angle.
    pub fn update(&mut self, time_s: f64, angle_deg: f64) -> f64 {
        let next = match self.state {
            None => (time_s, angle_deg, 0.0),
            Some((t0, a0, w0)) if time_s > t0 => {
                let dt = time_s - t0;
                let predicted = a0 + w0 * dt;
                let r = angle_deg - predicted;
                (time_s, predicted + self.alpha * r, w0 + self.beta * r / dt)
            }
            // No time has passed: nothing to predict, the angle moves by alpha of the residual.
            Some((t0, a0, w0)) => (t0, a0 + self.alpha * (angle_deg - a0), w0),
        };
        self.state = Some(next);
        next.1
    }

    /// Forgets its state (the box restarted): the next sample starts it again.
    pub fn reset(&mut self) {
        self.state = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_ramp_is_followed_with_no_lag() {
        // 44 deg/s, the main job's fastest knee, sampled at the control period.
        let mut t = AngleTracker::new(0.5, 0.1).unwrap();
        let mut last = f64::NAN;
        for k in 0..400 {
            let time = k as f64 * 0.05;
            last = t.update(time, 40.0 + 44.0 * time) - (40.0 + 44.0 * time);
        }
        assert!(last.abs() < 1e-9, "lag {last} deg");
        // With no rate gain it is a low-pass, and it lags by (1 - alpha) / alpha samples.
        let mut lp = AngleTracker::new(0.5, 0.0).unwrap();
        for k in 0..400 {
            let time = k as f64 * 0.05;
            last = lp.update(time, 44.0 * time) - 44.0 * time;
        }
        assert!((last + 44.0 * 0.05).abs() < 1e-9, "lag {last} deg");
    }

    #[test]
    fn held_noise_keeps_the_variance_the_closed_form_gives() {
        // A seeded uniform stream (variance 1/12), 200,000 samples.
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for (alpha, beta) in [(0.5, 0.1), (0.3, 0.05), (1.0, 0.0)] {
            let mut t = AngleTracker::new(alpha, beta).unwrap();
            let n = 200_000;
            let mut sum_sq = 0.0;
            for k in 0..n {
                let out = t.update(k as f64 * 0.05, 90.0 + uniform());
                if k >= 1_000 {
                    sum_sq += (out - 90.0).powi(2);
                }
            }
            let ratio = sum_sq / (n - 1_000) as f64 * 12.0;
            let want = t.noise_variance_ratio();
            assert!(
                (ratio / want - 1.0).abs() < 0.03,
                "alpha {alpha} beta {beta}: {ratio} against {want}"
            );
        }
    }

    #[test]
    fn gains_outside_the_stable_range_are_refused() {
        assert_eq!(AngleTracker::new(0.0, 0.1), Err(TrackerError::Alpha(0.0)));
        assert_eq!(AngleTracker::new(1.5, 0.1), Err(TrackerError::Alpha(1.5)));
        assert!(matches!(
            AngleTracker::new(f64::NAN, 0.1),
            Err(TrackerError::Alpha(_))
        ));
        assert_eq!(AngleTracker::new(0.5, -0.1), Err(TrackerError::Beta(-0.1)));
        assert_eq!(AngleTracker::new(0.5, 1.5), Err(TrackerError::Beta(1.5)));
    }

    #[test]
    fn a_reset_starts_again_at_the_next_sample() {
        let mut t = AngleTracker::new(0.5, 0.1).unwrap();
        t.update(0.0, 10.0);
        t.update(0.05, 20.0);
        t.reset();
        assert_eq!(t.update(0.1, 90.0), 90.0);
    }
}
