//! What the wearer did on one joint over a run: the figures the exoskeleton field compares
//! across the protocol's conditions.

use softleg_wearer::Effort;

/// Running statistics of the wearer's torque on one joint, step by step.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct EffortStats {
    /// +1 when an extension torque raises the joint coordinate, -1 when it lowers it.
    extension_sign: f64,
    /// Largest extension and flexion torque (each >= 0), N m.
    pub peak_extension_nm: f64,
    pub peak_flexion_nm: f64,
    /// Integral of the squared torque, N^2 m^2 s, and the time it covers, s.
    square_nm2_s: f64,
    time_s: f64,
    /// Work done on the joint while it moved with the torque and against it, J.
    pub positive_work_j: f64,
    pub negative_work_j: f64,
    /// Time its muscles spent cut to their strength, s.
    pub saturated_s: f64,
    /// Smallest strength over muscle torque (`None`: no strength model).
    pub strength_margin: Option<f64>,
    /// Sum of squared tracking errors and their count.
    square_error_rad2: f64,
    errors: u64,
    /// The torque through a high-pass filter at [`OSCILLATION_HZ`], and the integral of its
    /// square, N^2 m^2 s.
    high_pass: Option<HighPass>,
    high_square_nm2_s: f64,
}

/// The frequency above which a wearer's torque counts as oscillation, Hz: a squat to stand
/// over 5 s has its torque's content under 1 Hz; a delayed feedback that limit-cycles swings
/// at 2-3 Hz.
pub(crate) const OSCILLATION_HZ: f64 = 2.0;

/// A second-order Butterworth high-pass filter (transposed direct form II), started at rest on
/// its first input so that a constant torque gives nothing.
#[derive(Debug, Clone, PartialEq)]
struct HighPass {
    b: [f64; 3],
    a: [f64; 2],
    state: [f64; 2],
}

impl HighPass {
    /// The filter at `cutoff_hz` for samples `dt_s` apart (bilinear transform, prewarped),
    /// at rest on `first`.
    fn new(cutoff_hz: f64, dt_s: f64, first: f64) -> HighPass {
        let k = (std::f64::consts::PI * cutoff_hz * dt_s).tan();
        let q = std::f64::consts::FRAC_1_SQRT_2;
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b = [norm, -2.0 * norm, norm];
        let a = [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm];
        // At rest on a constant input x the output is 0: s2 = b2 x, s1 = b1 x + s2.
        let s2 = b[2] * first;
        HighPass {
            b,
            a,
            state: [b[1] * first + s2, s2],
        }
    }

    fn filter(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.state[0];
        self.state[0] = self.b[1] * x - self.a[0] * y + self.state[1];
        self.state[1] = self.b[2] * x - self.a[1] * y;
        y
    }
}

impl EffortStats {
    pub(crate) fn new(extension_sign: f64) -> EffortStats {
        EffortStats {
            extension_sign,
            peak_extension_nm: 0.0,
            peak_flexion_nm: 0.0,
            square_nm2_s: 0.0,
            time_s: 0.0,
            positive_work_j: 0.0,
            negative_work_j: 0.0,
            saturated_s: 0.0,
            strength_margin: None,
            square_error_rad2: 0.0,
            errors: 0,
            high_pass: None,
            high_square_nm2_s: 0.0,
        }
    }

    /// One step of `dt_s`: the wearer's torque, the joint's move over the step, the muscles'
    /// effort and the error against the wearer's intent, if it has one.
    pub(crate) fn add(
        &mut self,
        torque_nm: f64,
        dq_rad: f64,
        dt_s: f64,
        effort: Option<Effort>,
        error_rad: Option<f64>,
    ) {
        let extension = self.extension_sign * torque_nm;
        self.peak_extension_nm = self.peak_extension_nm.max(extension);
        self.peak_flexion_nm = self.peak_flexion_nm.max(-extension);
        self.square_nm2_s += torque_nm * torque_nm * dt_s;
        self.time_s += dt_s;
        let hp = self
            .high_pass
            .get_or_insert_with(|| HighPass::new(OSCILLATION_HZ, dt_s, torque_nm));
        let high = hp.filter(torque_nm);
        self.high_square_nm2_s += high * high * dt_s;
        let work = torque_nm * dq_rad;
        if work > 0.0 {
            self.positive_work_j += work;
        } else {
            self.negative_work_j += work;
        }
        if let Some(e) = effort {
            if e.saturated {
                self.saturated_s += dt_s;
            }
            // Strength over what it wanted: under 1 when it was cut. A step that wants no
            // torque sets no margin; a wearer that never wants any has none.
            if e.wanted_nm != 0.0 {
                let ratio = e.limit_nm / e.wanted_nm.abs();
                self.strength_margin = Some(self.strength_margin.map_or(ratio, |m| m.min(ratio)));
            }
        }
        if let Some(e) = error_rad {
            self.square_error_rad2 += e * e;
            self.errors += 1;
        }
    }

    /// RMS of the torque, N m.
    pub(crate) fn rms_torque_nm(&self) -> f64 {
        if self.time_s > 0.0 {
            (self.square_nm2_s / self.time_s).sqrt()
        } else {
            0.0
        }
    }

    /// The RMS of the torque above [`OSCILLATION_HZ`], N m (`None` before any step).
    pub(crate) fn oscillation_rms_nm(&self) -> Option<f64> {
        (self.time_s > 0.0).then(|| (self.high_square_nm2_s / self.time_s).sqrt())
    }

    /// RMS of the tracking error, deg (`None` without an intent).
    pub(crate) fn rms_tracking_error_deg(&self) -> Option<f64> {
        (self.errors > 0).then(|| {
            (self.square_error_rad2 / self.errors as f64)
                .sqrt()
                .to_degrees()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A torque of `f(t)` over `duration_s` at 2 ms steps, and its RMS above 2 Hz.
    fn oscillation_of(f: impl Fn(f64) -> f64, duration_s: f64) -> f64 {
        let mut s = EffortStats::new(1.0);
        let dt = 0.002;
        let n = (duration_s / dt).round() as usize;
        for k in 0..n {
            s.add(f(k as f64 * dt), 0.0, dt, None, None);
        }
        s.oscillation_rms_nm().unwrap()
    }

    #[test]
    fn the_oscillation_figure_passes_what_is_above_2_hz_and_stops_what_is_below() {
        use std::f64::consts::TAU;
        // A swing of 30 N m at 5 Hz about a mean of 50: its RMS is 30 / sqrt 2, of which the
        // filter passes |H| = 1 / sqrt(1 + (2/5)^4); the mean, nothing.
        let high = oscillation_of(|t| 50.0 + 30.0 * (TAU * 5.0 * t).sin(), 10.0);
        let expected = 30.0 / 2f64.sqrt() / (1.0 + 0.4f64.powi(4)).sqrt();
        assert!(
            (high - expected).abs() < 0.01 * expected,
            "{high} against {expected}"
        );
        // At 0.2 Hz (a 5 s rise), |H| = 0.1^2 / sqrt(1 + 0.1^4): 1 % of the swing, and the
        // start's transient.
        let low = oscillation_of(|t| 50.0 + 30.0 * (TAU * 0.2 * t).sin(), 10.0);
        assert!(low < 0.02 * 30.0 / 2f64.sqrt(), "{low}");
        // At the cutoff, the swing's RMS over sqrt 2.
        let cut = oscillation_of(|t| 30.0 * (TAU * 2.0 * t).sin(), 20.0);
        assert!((cut - 15.0).abs() < 0.3, "{cut}");
        // A minimum-jerk rise of 100 N m over 5 s, held before and after: under 0.1 N m.
        let rise = oscillation_of(
            |t| {
                let s = ((t - 1.0) / 5.0).clamp(0.0, 1.0);
                100.0 * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5))
            },
            8.0,
        );
        assert!(rise < 0.1, "{rise}");
    }
}
