//! A sampled PID controller with anti-windup, derivative on the measurement and output limits.

use softleg_units::{NonNegative, NonPositive, Positive};

/// Gains and limits, in the controller's own units (here: angle in rad in, flow in m^3/s out).
/// The types hold the rules: gains at or above zero, the output range around zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    /// Proportional gain.
    pub kp: NonNegative,
    /// Integral gain (per second).
    pub ki: NonNegative,
    /// Derivative gain (seconds).
    pub kd: NonNegative,
    /// Time constant of the first-order filter on the derivative, s (0: unfiltered).
    pub derivative_filter_s: NonNegative,
    /// Lowest output.
    pub out_min: NonPositive,
    /// Highest output.
    pub out_max: Positive,
}

/// The controller: `u = kp e + I - kd y'` with `e = r - y`, clamped to the output limits.
///
/// - The derivative acts on the measurement `y`, not on the error, so a step in the set-point
///   gives no derivative kick; it is filtered with a first-order lag.
/// - Anti-windup by conditional integration: while the output is saturated, the integral only
///   takes error that drives the output back inside the limits, and it is held within them.
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    gains: PidGains,
    integral: f64,
    previous_measurement: Option<f64>,
    derivative: f64,
}

impl Pid {
    /// A controller at rest.
    pub fn new(gains: PidGains) -> Pid {
        Pid {
            gains,
            integral: 0.0,
            previous_measurement: None,
            derivative: 0.0,
        }
    }

    /// The gains.
    pub fn gains(&self) -> &PidGains {
        &self.gains
    }

    /// The integral term now.
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// One sample: set-point, measurement, and the time since the last sample (> 0).
    pub fn update(&mut self, setpoint: f64, measurement: f64, dt_s: f64) -> f64 {
        self.update_within(
            setpoint,
            measurement,
            dt_s,
            f64::NEG_INFINITY,
            f64::INFINITY,
        )
    }

    /// As [`Pid::update`], with the output limits narrowed to `[lo, hi]` for this sample: what
    /// the actuator can deliver now (a full bag takes no more air, an empty one gives none).
    /// The anti-windup treats the narrowed limits as saturation.
    pub fn update_within(
        &mut self,
        setpoint: f64,
        measurement: f64,
        dt_s: f64,
        lo: f64,
        hi: f64,
    ) -> f64 {
        let g = self.gains;
        let (kp, ki, kd) = (g.kp.get(), g.ki.get(), g.kd.get());
        let (full_min, full_max) = (g.out_min.get(), g.out_max.get());
        let out_min = full_min.max(lo.min(full_max));
        let out_max = full_max.min(hi.max(out_min));
        let error = setpoint - measurement;
        if let Some(previous) = self.previous_measurement {
            let raw = (measurement - previous) / dt_s;
            let a = dt_s / (g.derivative_filter_s.get() + dt_s);
            self.derivative += a * (raw - self.derivative);
        }
        self.previous_measurement = Some(measurement);
        let without_integral = kp * error - kd * self.derivative;
        let candidate = self.integral + ki * error * dt_s;
        let unsaturated = without_integral + candidate;
        let winding_up =
            (unsaturated > out_max && error > 0.0) || (unsaturated < out_min && error < 0.0);
        if !winding_up {
            self.integral = candidate.clamp(full_min, full_max);
        }
        // Narrowed limits (a full or empty actuator) also empty the integral's store on that
        // side: a full bag has no use for a stored push, so the output follows the error at once
        // when it turns.
        if out_max < full_max {
            self.integral = self.integral.min(0.0);
        }
        if out_min > full_min {
            self.integral = self.integral.max(0.0);
        }
        (without_integral + self.integral).clamp(out_min, out_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> PidGains {
        PidGains {
            kp: NonNegative::constant(2.0),
            ki: NonNegative::constant(1.0),
            kd: NonNegative::ZERO,
            derivative_filter_s: NonNegative::ZERO,
            out_min: NonPositive::constant(-1.0),
            out_max: Positive::constant(1.0),
        }
    }

    #[test]
    fn proportional_and_integral_terms_add_up_by_hand() {
        let mut pid = Pid::new(PidGains {
            out_min: NonPositive::constant(-100.0),
            out_max: Positive::constant(100.0),
            ..gains()
        });
        // e = 1: u = 2*1 + 1*1*0.1 = 2.1, then 2 + 0.2 = 2.2.
        assert!((pid.update(1.0, 0.0, 0.1) - 2.1).abs() < 1e-12);
        assert!((pid.update(1.0, 0.0, 0.1) - 2.2).abs() < 1e-12);
    }

    #[test]
    fn a_set_point_step_gives_no_derivative_kick() {
        let mut pid = Pid::new(PidGains {
            kp: NonNegative::ZERO,
            ki: NonNegative::ZERO,
            kd: NonNegative::constant(5.0),
            out_min: NonPositive::constant(-100.0),
            out_max: Positive::constant(100.0),
            ..gains()
        });
        assert_eq!(pid.update(0.0, 0.0, 0.05), 0.0);
        assert_eq!(pid.update(10.0, 0.0, 0.05), 0.0);
        // The measurement moving up by 0.1 in 0.05 s: -kd * 2 = -10.
        assert!((pid.update(10.0, 0.1, 0.05) + 10.0).abs() < 1e-12);
    }

    #[test]
    fn a_narrowed_limit_stops_the_integral_too() {
        let mut pid = Pid::new(PidGains {
            out_min: NonPositive::constant(-100.0),
            out_max: Positive::constant(100.0),
            ..gains()
        });
        // A full actuator: nothing more can go in, so the error must not pile up.
        for _ in 0..100 {
            assert_eq!(pid.update_within(1.0, 0.0, 0.1, -100.0, 0.0), 0.0);
        }
        assert!(pid.integral() <= 0.0, "integral {}", pid.integral());
        // Once it can deliver again, the output is the plain P + I of a fresh error.
        let u = pid.update(1.0, 0.0, 0.1);
        assert!((u - 2.1).abs() < 1e-9, "{u}");
    }

    #[test]
    fn the_integral_does_not_wind_up_while_saturated() {
        let mut pid = Pid::new(gains());
        for _ in 0..1000 {
            assert_eq!(pid.update(10.0, 0.0, 0.05), 1.0);
        }
        // A windup-free integral is at most the output limit: once the error reverses the
        // output leaves saturation at once.
        assert!(pid.integral() <= 1.0);
        let u = pid.update(-1.0, 0.0, 0.05);
        assert!(u < 1.0, "output {u} stayed saturated");
        // A plain integral would have reached 10 * 1000 * 0.05 = 500 and stay saturated.
    }
}
