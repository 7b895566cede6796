//! Evaluation inside the confidence box, with an explicit policy for inputs outside it.
//!
//! A net knows nothing beyond the data it was fitted to. The box is the span of that data, per
//! input. What happens outside is the caller's choice, and the count of such evaluations is the
//! caller's state: a shared, read-only net serves parallel runs that each keep their own count.
//!
//! A net with a [`Hull`](crate::Hull) of its training inputs also has its inputs tested against
//! the hull and counted; the policy still acts on the box alone (an input inside the box but
//! outside the hull is evaluated as given).

use serde::{Deserialize, Serialize};

use crate::net::MAX_WIDTH;
use crate::{Net, NetError};

/// What to do with an input outside the confidence box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutsidePolicy {
    /// Move the input to the nearest edge of the box, evaluate there, and count it.
    #[default]
    Clamp,
    /// Evaluate as given (extrapolate) and count it.
    Flag,
    /// Refuse: return [`NetError::OutsideBox`].
    Error,
}

/// A run's tally of guarded evaluations.
///
/// `outside` and `outside_hull` are two tests of the same evaluations. The hull lies in the box,
/// so an input outside the box is outside the hull too (up to the hull's tolerance), but one
/// inside the box may be outside the hull; a net without a hull counts nothing in
/// `outside_hull`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct OutOfBoxCount {
    /// Guarded evaluations made.
    pub evaluations: u64,
    /// Of those, how many had an input outside the confidence box (the one the policy acts on).
    pub outside: u64,
    /// Of those, how many were of a net that has a hull of its training inputs.
    pub hull_evaluations: u64,
    /// Of those, how many had an input outside that hull.
    pub outside_hull: u64,
}

impl OutOfBoxCount {
    /// The fraction of evaluations outside the box, percent (`None` with no evaluations).
    pub fn outside_box_pct(&self) -> Option<f64> {
        percent(self.outside, self.evaluations)
    }

    /// The fraction of hull-checked evaluations outside the hull, percent (`None` with none).
    pub fn outside_hull_pct(&self) -> Option<f64> {
        percent(self.outside_hull, self.hull_evaluations)
    }
}

fn percent(part: u64, whole: u64) -> Option<f64> {
    (whole > 0).then(|| 100.0 * part as f64 / whole as f64)
}

impl Net {
    /// Evaluates with the inputs checked against the confidence box, and counted against the
    /// hull where the net has one (allocates nothing).
    pub fn eval_guarded(
        &self,
        input: &[f64],
        output: &mut [f64],
        policy: OutsidePolicy,
        count: &mut OutOfBoxCount,
    ) -> Result<(), NetError> {
        if input.len() != self.inputs().len() {
            return Err(NetError::Shape {
                what: "net input",
                expected: self.inputs().len(),
                got: input.len(),
            });
        }
        count.evaluations += 1;
        if let Some(hull) = self.hull() {
            count.hull_evaluations += 1;
            count.outside_hull += u64::from(!hull.contains(input));
        }
        let outside = self
            .inputs()
            .iter()
            .zip(input)
            .position(|(s, x)| !(s.min..=s.max).contains(x));
        let Some(k) = outside else {
            return self.eval_into(input, output);
        };
        count.outside += 1;
        match policy {
            OutsidePolicy::Flag => self.eval_into(input, output),
            OutsidePolicy::Error => {
                let s = &self.inputs()[k];
                Err(NetError::OutsideBox {
                    name: s.name.clone(),
                    value: input[k],
                    min: s.min,
                    max: s.max,
                })
            }
            OutsidePolicy::Clamp => {
                let mut clamped = [0.0; MAX_WIDTH];
                for (c, (x, s)) in clamped.iter_mut().zip(input.iter().zip(self.inputs())) {
                    // NaN stays NaN through clamp; it is caught as not finite below.
                    *c = x.clamp(s.min, s.max);
                }
                let clamped = &clamped[..input.len()];
                if let Some(i) = clamped.iter().position(|x| !x.is_finite()) {
                    let s = &self.inputs()[i];
                    return Err(NetError::OutsideBox {
                        name: s.name.clone(),
                        value: input[i],
                        min: s.min,
                        max: s.max,
                    });
                }
                self.eval_into(clamped, output)
            }
        }
    }
}
