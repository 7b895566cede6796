//! The bench's sensors: a bias drawn once per session within the data sheet's accuracy class,
//! white noise on every reading, and the resolution the log is written with.
//!
//! Accuracy figures are the manufacturers' data-sheet classes as we read them; we could not
//! re-check every sheet from this machine, so each is a field that a lab overrides with its own
//! sensor's figure. Noise defaults for pressure, torque and angle are the square roots of the
//! paper's Table 2 fit errors (0.27 kPa, 0.22 N m, 0.31 deg): data with that scatter is what the
//! paper's nets were fitted to.

use serde::{Deserialize, Serialize};

use softleg_units::{NonNegative, Positive};

use crate::rng::SeededRng;

/// How one sensor errs. A reading is `truth * (1 + gain) + offset + noise`, with `gain` and
/// `offset` drawn once per session, uniformly within the bounds, and `noise` normal each sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Bound of the session's relative (span) error, e.g. 0.025 for 2.5 % of reading.
    pub gain_bound: NonNegative,
    /// Bound of the session's offset, in the reading's unit.
    pub offset_bound: NonNegative,
    /// Standard deviation of the white noise, in the reading's unit.
    pub noise_sd: NonNegative,
    /// Resolution the reading is logged with, in its unit.
    pub resolution: Positive,
}

/// All the bench's sensors, in the units they report (the log's units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSet {
    /// Flow meter (MF5708), dm³/s. Assumed class: 3 % of reading.
    pub flow_dm3_s: SensorSpec,
    /// Gauge pressure sensor (XGZP6847A), kPa. Class 2.5 % of span; after taring at atmosphere
    /// we keep it as a 2.5 % span (gain) error.
    pub p_gauge_kpa: SensorSpec,
    /// Barometer (BY-2003P), kPa. Assumed class: 0.2 kPa.
    pub p_atm_kpa: SensorSpec,
    /// Thermistor module, °C. Assumed class: 0.5 °C.
    pub temp_c: SensorSpec,
    /// Digital tension meter on the winch rope, read as torque, N m. Assumed class: 0.5 %.
    pub torque_nm: SensorSpec,
    /// Digital angle meter on the lever, deg. Assumed class: 0.2 deg.
    pub angle_deg: SensorSpec,
}

impl Default for SensorSet {
    fn default() -> Self {
        const fn spec(
            gain_bound: f64,
            offset_bound: f64,
            noise_sd: f64,
            resolution: f64,
        ) -> SensorSpec {
            SensorSpec {
                gain_bound: NonNegative::constant(gain_bound),
                offset_bound: NonNegative::constant(offset_bound),
                noise_sd: NonNegative::constant(noise_sd),
                resolution: Positive::constant(resolution),
            }
        }
        SensorSet {
            flow_dm3_s: spec(0.03, 0.0, 0.005, 1e-5),
            p_gauge_kpa: spec(0.025, 0.0, 0.27, 1e-3),
            p_atm_kpa: spec(0.0, 0.2, 0.01, 1e-3),
            temp_c: spec(0.0, 0.5, 0.05, 1e-3),
            torque_nm: spec(0.005, 0.0, 0.22, 1e-3),
            angle_deg: spec(0.0, 0.2, 0.31, 1e-3),
        }
    }
}

impl SensorSet {
    /// Every sensor perfect: no bias, no noise (readings still rounded to their resolution).
    pub fn ideal() -> Self {
        let mut s = SensorSet::default();
        for spec in s.specs_mut() {
            spec.gain_bound = NonNegative::ZERO;
            spec.offset_bound = NonNegative::ZERO;
            spec.noise_sd = NonNegative::ZERO;
        }
        s
    }

    /// Every sensor's spec, to change them alike (a noise or bias scale).
    pub fn specs_mut(&mut self) -> [&mut SensorSpec; 6] {
        [
            &mut self.flow_dm3_s,
            &mut self.p_gauge_kpa,
            &mut self.p_atm_kpa,
            &mut self.temp_c,
            &mut self.torque_nm,
            &mut self.angle_deg,
        ]
    }
}

/// A sensor for one session: its spec with the session's bias drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sensor {
    spec: SensorSpec,
    gain: f64,
    offset: f64,
}

impl Sensor {
    pub(crate) fn draw(spec: SensorSpec, rng: &mut SeededRng) -> Self {
        let gain = rng.symmetric(spec.gain_bound.get());
        let offset = rng.symmetric(spec.offset_bound.get());
        Sensor { spec, gain, offset }
    }

    /// One reading of `truth`, noisy and rounded to the logged resolution.
    pub(crate) fn read(&self, truth: f64, rng: &mut SeededRng) -> f64 {
        let noise = if self.spec.noise_sd.get() > 0.0 {
            self.spec.noise_sd.get() * rng.normal()
        } else {
            0.0
        };
        let raw = truth * (1.0 + self.gain) + self.offset + noise;
        quantize(raw, self.spec.resolution.get())
    }
}

/// Rounds to a multiple of `resolution`, and avoids writing "-0".
pub(crate) fn quantize(value: f64, resolution: f64) -> f64 {
    let q = (value / resolution).round() * resolution;
    if q == 0.0 { 0.0 } else { q }
}
