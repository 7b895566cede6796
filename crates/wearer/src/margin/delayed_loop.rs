//! The loop itself: one joint's delayed feedback about a posture, its fields checked, and the
//! limits of the work asked of it.

/// The gain factors scanned for critical gains are `[1/MAX_GAIN_FACTOR, MAX_GAIN_FACTOR]`.
pub const MAX_GAIN_FACTOR: f64 = 1e3;

/// The most steps [`DelayedLoop::simulate`] takes in one run.
pub const MAX_SIMULATION_STEPS: usize = 20_000_000;

/// The most frequency samples one scan of [`DelayedLoop::margins`] takes.
pub const MAX_SCAN_SAMPLES: usize = 10_000_000;

/// One joint's delayed feedback loop, linearised about a posture (see the [`margin`](super)
/// module's docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DelayedLoop {
    /// Effective inertia of everything the joint moves, about the joint, kg m^2 (> 0).
    pub inertia_kg_m2: f64,
    /// Intrinsic (undelayed) viscous damping, N m s/rad.
    pub damping_nm_s_per_rad: f64,
    /// Intrinsic (undelayed) stiffness, N m/rad.
    pub stiffness_nm_per_rad: f64,
    /// Gravitational toppling stiffness: gravity's torque per radian of deviation, N m/rad
    /// (positive destabilises).
    pub gravity_stiffness_nm_per_rad: f64,
    /// Delayed feedback's proportional gain, N m/rad.
    pub kp_nm_per_rad: f64,
    /// Delayed feedback's derivative gain, N m s/rad.
    pub kd_nm_s_per_rad: f64,
    /// Delayed feedback's integral gain, N m/(rad s) (0: none).
    pub ki_nm_per_rad_s: f64,
    /// Feedback delay, s (>= 0).
    pub delay_s: f64,
}

/// What is wrong with a [`DelayedLoop`] or a call on it.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MarginError {
    /// The inertia is not finite and positive.
    #[error("inertia_kg_m2 must be finite and positive, got {0}")]
    Inertia(f64),
    /// The delay is not finite and non-negative.
    #[error("delay_s must be finite and non-negative, got {0}")]
    Delay(f64),
    /// A field or argument that must be finite is not.
    #[error("{field} must be finite, got {value}")]
    NotFinite {
        /// The field or argument.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The simulation step is not finite and positive.
    #[error("dt_s must be finite and positive, got {0}")]
    Step(f64),
    /// The simulation's duration is not finite and non-negative.
    #[error("duration_s must be finite and non-negative, got {0}")]
    Duration(f64),
    /// The simulation would take too many steps.
    #[error("duration_s / dt_s is {steps} steps, over the limit of {limit}")]
    TooManySteps {
        /// The steps asked for.
        steps: f64,
        /// [`MAX_SIMULATION_STEPS`].
        limit: usize,
    },
    /// A frequency scan would be too long: gains or delay far out of scale with the inertia.
    #[error("the frequency scan would have to reach {frequency_rad_s} rad/s, over {limit} samples")]
    ScanTooLong {
        /// Where the scan would have to end, rad/s.
        frequency_rad_s: f64,
        /// [`MAX_SCAN_SAMPLES`].
        limit: usize,
    },
    /// The characteristic function overflowed during a scan.
    #[error("the characteristic function is not finite at {frequency_rad_s} rad/s")]
    Overflow {
        /// Where, rad/s.
        frequency_rad_s: f64,
    },
}

impl DelayedLoop {
    /// Checks that every field is finite, the inertia positive and the delay non-negative.
    pub fn validate(&self) -> Result<(), MarginError> {
        if !(self.inertia_kg_m2.is_finite() && self.inertia_kg_m2 > 0.0) {
            return Err(MarginError::Inertia(self.inertia_kg_m2));
        }
        if !(self.delay_s.is_finite() && self.delay_s >= 0.0) {
            return Err(MarginError::Delay(self.delay_s));
        }
        let fields = [
            ("damping_nm_s_per_rad", self.damping_nm_s_per_rad),
            ("stiffness_nm_per_rad", self.stiffness_nm_per_rad),
            (
                "gravity_stiffness_nm_per_rad",
                self.gravity_stiffness_nm_per_rad,
            ),
            ("kp_nm_per_rad", self.kp_nm_per_rad),
            ("kd_nm_s_per_rad", self.kd_nm_s_per_rad),
            ("ki_nm_per_rad_s", self.ki_nm_per_rad_s),
        ];
        match fields.into_iter().find(|(_, value)| !value.is_finite()) {
            Some((field, value)) => Err(MarginError::NotFinite { field, value }),
            None => Ok(()),
        }
    }
}
