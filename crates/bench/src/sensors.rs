//! One sensor model for the bench and for runs: per sensor a gain error, an offset and a drift
//! drawn once per session within the sensor's accuracy class, white noise on every reading, the
//! resolution it reports with, and a tare that removes the offset it can see.
//!
//! A reading at `t` s after the session starts is
//! `truth * (1 + gain) + offset + drift * t + noise - tare`, rounded to the resolution. The tare
//! is taken at `t = 0` against a known zero (the bag vented for the gauge, the valve shut for the
//! flow meter, the rope slack for the tension meter): the mean of `tare_samples` readings, so
//! what stays of the offset is the noise's mean over those readings; the gain error and the drift
//! stay whole. A sensor with no known zero at the start (barometer, thermistor, angle meter) is
//! not tared.
//!
//! Accuracy figures are the manufacturers' data-sheet classes as we read them, or assumptions
//! where we found no sheet (each says which); every one is a field that a lab overrides with its
//! own sensor's figure. Noise defaults for pressure, torque and angle are the square roots of the
//! paper's Table 2 fit errors (0.27 kPa, 0.22 N m, 0.31 deg): data with that scatter is what the
//! paper's nets were fitted to.

use serde::{Deserialize, Serialize};

use softleg_units::{Finite, NonNegative, Positive};

use crate::rng::SeededRng;

/// How one sensor errs. The gain, offset and drift of a session are drawn uniformly within their
/// bounds, unless a value is fixed (`gain`, `offset`, `drift_per_s`: for a sensitivity study);
/// the noise is normal on each reading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Bound of the session's relative (span) error, e.g. 0.025 for 2.5 % of reading.
    pub gain_bound: NonNegative,
    /// Bound of the session's offset, in the reading's unit.
    pub offset_bound: NonNegative,
    /// Bound of the session's offset growth, in the reading's unit per second (0 if left out).
    #[serde(default)]
    pub drift_bound_per_s: NonNegative,
    /// Standard deviation of the white noise, in the reading's unit.
    pub noise_sd: NonNegative,
    /// Resolution the reading is reported with, in its unit.
    pub resolution: Positive,
    /// The session's relative gain error, fixed instead of drawn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<Finite>,
    /// The session's offset at the start (before the tare), fixed instead of drawn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<Finite>,
    /// The session's offset growth per second, fixed instead of drawn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drift_per_s: Option<Finite>,
}

impl SensorSpec {
    /// A perfect sensor of this resolution: no gain error, offset, drift or noise.
    pub const fn ideal(resolution: Positive) -> SensorSpec {
        SensorSpec {
            gain_bound: NonNegative::ZERO,
            offset_bound: NonNegative::ZERO,
            drift_bound_per_s: NonNegative::ZERO,
            noise_sd: NonNegative::ZERO,
            resolution,
            gain: None,
            offset: None,
            drift_per_s: None,
        }
    }

    /// Its bounds and noise times `scale` (fixed values and the resolution as they are).
    pub fn scaled(&self, scale: NonNegative) -> SensorSpec {
        // A product of two numbers at or above zero is at or above zero, or infinite; an
        // infinite bound is refused at its use, so it falls back to the unscaled figure here.
        let by = |q: NonNegative| NonNegative::new(q.get() * scale.get()).unwrap_or(q);
        SensorSpec {
            gain_bound: by(self.gain_bound),
            offset_bound: by(self.offset_bound),
            drift_bound_per_s: by(self.drift_bound_per_s),
            noise_sd: by(self.noise_sd),
            ..*self
        }
    }

    const fn class(gain: f64, offset: f64, drift: f64, noise: f64, resolution: f64) -> Self {
        SensorSpec {
            gain_bound: NonNegative::constant(gain),
            offset_bound: NonNegative::constant(offset),
            drift_bound_per_s: NonNegative::constant(drift),
            noise_sd: NonNegative::constant(noise),
            resolution: Positive::constant(resolution),
            gain: None,
            offset: None,
            drift_per_s: None,
        }
    }
}

/// Readings averaged for a tare by default: the offset left after it is the noise's standard
/// deviation over sqrt(20), under a quarter of one reading's scatter.
pub const DEFAULT_TARE_SAMPLES: usize = 20;

/// The flow meter (MF5708), dm³/s at line pressure. Gain: 3 % of reading (assumed class). Offset:
/// 0.5 % of a 100 dm³/min full scale, 0.0083 dm³/s (assumed). Drift: 1e-4 dm³/s per s (assumed).
pub const FLOW_METER: SensorSpec = SensorSpec::class(0.03, 0.0083, 1e-4, 0.005, 1e-5);

/// The gauge pressure sensor (XGZP6847A), kPa. Its class is 2.5 % of span: we keep it as a 2.5 %
/// gain error, and add an offset of up to 1 kPa (1 % of a 100 kPa span) and a drift of up to
/// 0.005 kPa/s (both assumed).
pub const GAUGE: SensorSpec = SensorSpec::class(0.025, 1.0, 0.005, 0.27, 1e-3);

/// Where a run's flow meter and gauge get their gain errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Gains {
    /// They are the bench's own instruments (the paper's control box holds the flow meter and
    /// gauge the data were taken with): the gains of the session the nets were fitted on, from
    /// its [`SessionSensors`]. The nets learned the data through those gains. Offsets and drift
    /// are drawn afresh for the run (another power-up) and the offsets tared.
    #[default]
    Bench,
    /// Other instruments of the same classes: every error drawn from the run's seed.
    Drawn,
}

/// The sensors on the air line, which both the bench and a run's controller read: the flow meter
/// and the gauge, and the tare taken before use. A scenario's `[sensors]` table and a bench
/// protocol's `[sensors]` table give them with the same fields (a run adds `gains`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LineSensors {
    /// Readings averaged against the known zero before use (0: no tare).
    pub tare_samples: usize,
    /// A run's: whether the gains are the bench session's or drawn.
    pub gains: Gains,
    /// Multiplies every bound and noise level below (0: no noise, offset or drift, as in the
    /// paper's simulation; 1: the data-sheet classes). Values fixed in a spec, and the bench's
    /// gains, are not scaled.
    pub error_scale: NonNegative,
    /// Flow meter, dm³/s.
    pub flow_dm3_s: SensorSpec,
    /// Gauge pressure sensor, kPa.
    pub p_gauge_kpa: SensorSpec,
}

impl Default for LineSensors {
    fn default() -> Self {
        LineSensors {
            tare_samples: DEFAULT_TARE_SAMPLES,
            gains: Gains::Bench,
            error_scale: NonNegative::constant(1.0),
            flow_dm3_s: FLOW_METER,
            p_gauge_kpa: GAUGE,
        }
    }
}

impl LineSensors {
    /// Perfect sensors (readings still rounded to their resolution).
    pub fn ideal() -> Self {
        LineSensors {
            error_scale: NonNegative::ZERO,
            ..LineSensors::default()
        }
    }

    /// The flow meter's spec with the scale applied.
    pub fn flow(&self) -> SensorSpec {
        self.flow_dm3_s.scaled(self.error_scale)
    }

    /// The gauge's spec with the scale applied.
    pub fn gauge(&self) -> SensorSpec {
        self.p_gauge_kpa.scaled(self.error_scale)
    }
}

/// All the bench's sensors, in the units they report (the log's units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSet {
    /// Readings averaged against the known zero before the session (0: no tare): the flow
    /// meter with the valve shut, the gauge with the bag vented, the tension meter with the rope
    /// slack.
    pub tare_samples: usize,
    /// Multiplies every sensor's bounds and noise level (0: exact sensors; 1: the classes
    /// below). Values fixed in a spec are not scaled.
    pub error_scale: NonNegative,
    /// Flow meter (MF5708), dm³/s: [`FLOW_METER`].
    pub flow_dm3_s: SensorSpec,
    /// Gauge pressure sensor (XGZP6847A), kPa: [`GAUGE`].
    pub p_gauge_kpa: SensorSpec,
    /// Barometer (BY-2003P), kPa. Assumed class: 0.2 kPa offset. Not tared.
    pub p_atm_kpa: SensorSpec,
    /// Thermistor module, °C. Assumed class: 0.5 °C offset. Not tared.
    pub temp_c: SensorSpec,
    /// Digital tension meter on the winch rope, read as torque, N m. Assumed class: 0.5 % gain
    /// and a 0.1 N m offset, tared.
    pub torque_nm: SensorSpec,
    /// Digital angle meter on the lever, deg. Assumed class: 0.2 deg offset. Not tared.
    pub angle_deg: SensorSpec,
}

impl Default for SensorSet {
    fn default() -> Self {
        let line = LineSensors::default();
        SensorSet {
            tare_samples: line.tare_samples,
            error_scale: line.error_scale,
            flow_dm3_s: line.flow_dm3_s,
            p_gauge_kpa: line.p_gauge_kpa,
            p_atm_kpa: SensorSpec::class(0.0, 0.2, 0.0, 0.01, 1e-3),
            temp_c: SensorSpec::class(0.0, 0.5, 0.0, 0.05, 1e-3),
            torque_nm: SensorSpec::class(0.005, 0.1, 0.0, 0.22, 1e-3),
            angle_deg: SensorSpec::class(0.0, 0.2, 0.0, 0.31, 1e-3),
        }
    }
}

impl SensorSet {
    /// Every sensor perfect: no bias, drift or noise (readings still rounded to their
    /// resolution).
    pub fn ideal() -> Self {
        SensorSet {
            error_scale: NonNegative::ZERO,
            ..SensorSet::default()
        }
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

/// What one session drew for a sensor, and what its tare took off, in the reading's unit.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorErrors {
    /// Relative gain error.
    pub gain: f64,
    /// Offset at the start.
    pub offset: f64,
    /// Offset growth per second.
    pub drift_per_s: f64,
    /// What the tare subtracts (0 untared).
    pub tare: f64,
}

impl SensorErrors {
    /// The offset left at the start after the tare.
    pub fn residual_offset(&self) -> f64 {
        self.offset - self.tare
    }
}

/// Version of [`SessionSensors`]'s file layout.
pub const SESSION_SENSORS_VERSION: u32 = 1;

/// What a bench session's sensors drew, by log column: the calibration a lab keeps beside its
/// data. `softleg bench` writes it next to the log (`NAME.sensors.json`), `softleg fit` copies it
/// beside the nets (`sensors.json`), and a run whose controller reads the bench's own flow meter
/// and gauge (`[sensors] gains = "bench"`) takes their gain errors from it: the nets learned the
/// data through those gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionSensors {
    /// [`SESSION_SENSORS_VERSION`].
    pub format_version: u32,
    /// The session's seed.
    pub seed: u64,
    /// Each sensor's errors and tare, by the log column it fills.
    pub sensors: std::collections::BTreeMap<String, SensorErrors>,
}

impl SessionSensors {
    /// The errors of the sensor that fills `column`.
    pub fn get(&self, column: &str) -> Option<&SensorErrors> {
        self.sensors.get(column)
    }

    /// Pretty JSON, ending in a newline.
    pub fn to_json(&self) -> String {
        // A map of plain numbers cannot fail to serialize; NaN would become null.
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }

    /// Reads the file's text; `source` names it in the error.
    pub fn parse(text: &str, source: &str) -> Result<SessionSensors, crate::BenchError> {
        let parsed: SessionSensors =
            serde_json::from_str(text).map_err(|e| crate::BenchError::SessionSensors {
                path: source.to_string(),
                source: e,
            })?;
        if parsed.format_version != SESSION_SENSORS_VERSION {
            return Err(crate::BenchError::SessionSensorsVersion {
                path: source.to_string(),
                found: parsed.format_version,
                expected: SESSION_SENSORS_VERSION,
            });
        }
        Ok(parsed)
    }
}

/// A sensor for one session: its spec, the errors drawn for the session, and its tare.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    spec: SensorSpec,
    errors: SensorErrors,
}

impl Sensor {
    /// Draws the session's gain, offset and drift, in that order, from `rng`; a value the spec
    /// fixes replaces its draw (the draw is still made, so the stream that follows is the same).
    pub fn draw(spec: SensorSpec, rng: &mut SeededRng) -> Self {
        let mut draw = |bound: NonNegative, fixed: Option<Finite>| {
            let drawn = rng.symmetric(bound.get());
            fixed.map_or(drawn, Finite::get)
        };
        let errors = SensorErrors {
            gain: draw(spec.gain_bound, spec.gain),
            offset: draw(spec.offset_bound, spec.offset),
            drift_per_s: draw(spec.drift_bound_per_s, spec.drift_per_s),
            tare: 0.0,
        };
        Sensor { spec, errors }
    }

    /// A sensor with these errors (no tare yet).
    pub fn with_errors(spec: SensorSpec, errors: SensorErrors) -> Self {
        Sensor { spec, errors }
    }

    /// Its spec.
    pub fn spec(&self) -> &SensorSpec {
        &self.spec
    }

    /// The session's errors and tare.
    pub fn errors(&self) -> &SensorErrors {
        &self.errors
    }

    /// Tares at the session's start against a true zero: the mean of `samples` readings becomes
    /// the value subtracted from every later reading (no change for 0 samples).
    pub fn tare(&mut self, samples: usize, rng: &mut SeededRng) {
        self.retare(samples, 0.0, rng);
    }

    /// Tares again `time_s` into the session, against the same known zero: the offset and the
    /// drift so far are taken out (the gain stays).
    pub fn retare(&mut self, samples: usize, time_s: f64, rng: &mut SeededRng) {
        if samples == 0 {
            return;
        }
        self.errors.tare = 0.0;
        let sum: f64 = (0..samples).map(|_| self.read(0.0, time_s, rng)).sum();
        self.errors.tare = sum / samples as f64;
    }

    /// One reading of `truth` at `time_s` after the session's start, noisy, tared and rounded to
    /// the resolution.
    pub fn read(&self, truth: f64, time_s: f64, rng: &mut SeededRng) -> f64 {
        let noise = if self.spec.noise_sd.get() > 0.0 {
            self.spec.noise_sd.get() * rng.normal()
        } else {
            0.0
        };
        let e = &self.errors;
        let raw = truth * (1.0 + e.gain) + e.offset + e.drift_per_s * time_s + noise - e.tare;
        quantize(raw, self.spec.resolution.get())
    }
}

/// Rounds to a multiple of `resolution`, and avoids writing "-0".
pub(crate) fn quantize(value: f64, resolution: f64) -> f64 {
    let q = (value / resolution).round() * resolution;
    if q == 0.0 { 0.0 } else { q }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A gauge with a known offset and gain error and some noise.
    fn gauge(offset: f64, gain: f64) -> Sensor {
        Sensor::with_errors(
            SensorSpec {
                noise_sd: NonNegative::constant(0.27),
                ..GAUGE
            },
            SensorErrors {
                gain,
                offset,
                ..SensorErrors::default()
            },
        )
    }

    #[test]
    fn the_tare_removes_an_offset_and_leaves_the_gain_error() {
        let mut rng = SeededRng::new(5);
        let mut sensor = gauge(0.8, 0.02);
        sensor.tare(400, &mut rng);
        // 400 readings of sd 0.27: the mean is within 4 sd / 20 = 0.054 of the offset.
        let left = sensor.errors().residual_offset();
        assert!(left.abs() < 0.054, "offset left after the tare: {left} kPa");
        // At 50 kPa the gain error stays whole: 50 * 0.02 = 1 kPa, seen as the mean of many
        // readings minus the truth.
        let n = 4000;
        let mean = (0..n)
            .map(|_| sensor.read(50.0, 0.0, &mut rng))
            .sum::<f64>()
            / n as f64;
        let error = mean - 50.0;
        assert!((error - 1.0).abs() < 0.06, "error at 50 kPa {error} kPa");
        // Untared, the same sensor reads the offset at zero.
        let untared = gauge(0.8, 0.02);
        let mean0 = (0..n)
            .map(|_| untared.read(0.0, 0.0, &mut rng))
            .sum::<f64>()
            / n as f64;
        assert!((mean0 - 0.8).abs() < 0.03, "untared zero reads {mean0} kPa");
    }

    #[test]
    fn drift_grows_after_the_tare() {
        let mut rng = SeededRng::new(1);
        let mut sensor = Sensor::with_errors(
            SensorSpec::ideal(Positive::constant(1e-6)),
            SensorErrors {
                offset: 0.3,
                drift_per_s: 0.01,
                ..SensorErrors::default()
            },
        );
        sensor.tare(10, &mut rng);
        assert!(sensor.read(0.0, 0.0, &mut rng).abs() < 1e-9);
        assert!((sensor.read(0.0, 10.0, &mut rng) - 0.1).abs() < 1e-6);
    }

    #[test]
    fn draws_stay_within_their_bounds_and_repeat_with_the_seed() {
        let mut rng = SeededRng::new(3);
        for _ in 0..1000 {
            let s = Sensor::draw(GAUGE, &mut rng);
            let e = s.errors();
            assert!(e.gain.abs() <= 0.025 && e.offset.abs() <= 1.0);
            assert!(e.drift_per_s.abs() <= 0.005);
        }
        let a = Sensor::draw(FLOW_METER, &mut SeededRng::new(9));
        let b = Sensor::draw(FLOW_METER, &mut SeededRng::new(9));
        assert_eq!(a, b);
        // A fixed value replaces its draw and leaves the others as drawn.
        let fixed = SensorSpec {
            offset: Some(Finite::constant(0.5)),
            ..FLOW_METER
        };
        let c = Sensor::draw(fixed, &mut SeededRng::new(9));
        assert_eq!(c.errors().offset, 0.5);
        assert_eq!(c.errors().gain, a.errors().gain);
        assert_eq!(c.errors().drift_per_s, a.errors().drift_per_s);
    }
}
