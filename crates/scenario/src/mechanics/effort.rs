//! What the wearer did on one joint over a run: the figures the exoskeleton field compares
//! across the protocol's conditions.

use softleg_leg::wearer::Effort;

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

    /// RMS of the tracking error, deg (`None` without an intent).
    pub(crate) fn rms_tracking_error_deg(&self) -> Option<f64> {
        (self.errors > 0).then(|| {
            (self.square_error_rad2 / self.errors as f64)
                .sqrt()
                .to_degrees()
        })
    }
}
