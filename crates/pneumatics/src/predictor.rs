//! The first-order backward-difference predictor of the paper's Eq. 13-15.

/// Predicts the next value of a sampled signal by linear extrapolation from the last two:
/// `x(n+1) = 2 f(n) - f(n-1)`.
///
/// The paper uses it to step angle, pressure and torque one sample ahead from network outputs.
/// Before two values have been seen there is no slope, so the prediction is the latest value.
///
/// ```
/// use softleg_pneumatics::BackwardDifference;
/// let mut p = BackwardDifference::default();
/// assert_eq!(p.push(1.0), 1.0);
/// assert_eq!(p.push(3.0), 5.0); // the line through 1 and 3, one step on
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BackwardDifference {
    last: Option<f64>,
}

impl BackwardDifference {
    /// Takes the value `f(n)` and returns the prediction for `n + 1`.
    pub fn push(&mut self, value: f64) -> f64 {
        let prediction = match self.last {
            Some(previous) => 2.0 * value - previous,
            None => value,
        };
        self.last = Some(value);
        prediction
    }

    /// Forgets the history, as at the start of a run.
    pub fn reset(&mut self) {
        self.last = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extrapolates_a_line_exactly_and_lags_a_parabola_by_its_curvature() {
        let mut p = BackwardDifference::default();
        let line = |n: f64| 0.5 + 0.25 * n;
        p.push(line(0.0));
        for n in 1..10 {
            let n = n as f64;
            assert_eq!(p.push(line(n)), line(n + 1.0));
        }
        // For f = n², 2 f(n) - f(n-1) = f(n+1) - 2: the predictor misses by the second difference.
        p.reset();
        p.push(0.0);
        for n in 1..10 {
            let n = n as f64;
            assert_eq!(p.push(n * n), (n + 1.0) * (n + 1.0) - 2.0);
        }
    }
}
