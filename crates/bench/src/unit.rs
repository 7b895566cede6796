//! A unit's calibration file: the factors that bring one unit's flow meter and gauge onto the
//! readings of the unit the nets were fitted on, and what they were measured from. The session
//! that measures them is `softleg_fit::unit::calibrate`; a run's estimator applies
//! [`UnitCalibration::factors`] to its readings.

use serde::{Deserialize, Serialize};

use crate::BenchLog;
use crate::sensors::Gains;

/// The layout version of a calibration file.
pub const CALIBRATION_VERSION: u32 = 1;

/// A factor that is not positive and finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} must be positive and finite, got {value}")]
pub struct FactorError {
    /// The factor's name.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
}

/// A flow meter's and a gauge's factors: a reading times its factor is what the reference unit
/// would read.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorFactors {
    /// Multiplies the flow meter's readings.
    pub flow_factor: f64,
    /// Multiplies the gauge's readings.
    pub gauge_factor: f64,
}

impl SensorFactors {
    /// No correction.
    pub const IDENTITY: SensorFactors = SensorFactors {
        flow_factor: 1.0,
        gauge_factor: 1.0,
    };

    /// Checks both factors are positive and finite.
    pub fn check(&self) -> Result<(), FactorError> {
        for (name, value) in [
            ("flow_factor", self.flow_factor),
            ("gauge_factor", self.gauge_factor),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(FactorError { name, value });
            }
        }
        Ok(())
    }

    /// A bench log as the reference unit would have logged it: flow and gauge columns times
    /// their factors, and the mass column's increments from its first row times the flow
    /// factor. For a session integrated once from its first row (the paper's protocol), not for
    /// one re-anchored at its holds.
    pub fn apply_to_log(&self, log: &BenchLog) -> BenchLog {
        let m0 = log.rows.first().map_or(0.0, |r| r.mass_g);
        BenchLog {
            rows: log
                .rows
                .iter()
                .map(|r| crate::BenchRow {
                    flow_dm3_s: r.flow_dm3_s * self.flow_factor,
                    p_gauge_kpa: r.p_gauge_kpa * self.gauge_factor,
                    mass_g: m0 + (r.mass_g - m0) * self.flow_factor,
                    ..*r
                })
                .collect(),
        }
    }
}

/// The session's known quantities: the stop's angle and the syringe's volume.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSetup {
    /// The bending angle the stop holds, deg.
    pub stop_angle_deg: f64,
    /// The syringe's volume at room conditions, dm^3.
    pub stroke_volume_dm3: f64,
}

/// One unit's calibration: what was measured, against which reference, and the factors a run
/// applies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitCalibration {
    /// [`CALIBRATION_VERSION`].
    pub format_version: u32,
    /// The session's known quantities.
    pub setup: CalibrationSetup,
    /// The syringe's mass from the room readings, g.
    pub known_step_g: f64,
    /// The flow meter's integrated mass over the stroke, g.
    pub measured_step_g: f64,
    /// Ramp rows used for the gauge.
    pub ramp_rows: usize,
    /// This unit's factors against the syringe (flow) and Net_A (gauge).
    pub measured: SensorFactors,
    /// The reference unit's measured factors (the nets' `calibration.json`), if one was given.
    pub reference: Option<SensorFactors>,
    /// What a run applies: `measured` over `reference` (or `measured` without one).
    pub factors: SensorFactors,
    /// Whose instruments these are, when the session was a run's unit (`softleg calibrate
    /// --scenario`); `None` for a bench log's session.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<UnitOrigin>,
}

/// The run's unit a calibration was made for: a run draws each actuator's flow meter and gauge
/// from its seed, so the factors hold for that seed's instruments of that actuator only.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitOrigin {
    /// The actuator's name in the scenario.
    pub actuator: String,
    /// The run seed (the actuator draws its instruments from seed plus its index).
    pub seed: u64,
    /// Where the instruments' gains came from.
    pub gains: Gains,
}

impl UnitCalibration {
    /// Reads a calibration file and checks its version and factors.
    pub fn from_json(text: &str) -> Result<UnitCalibration, String> {
        let c: UnitCalibration = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if c.format_version != CALIBRATION_VERSION {
            return Err(format!(
                "format_version {}, this build reads {CALIBRATION_VERSION}",
                c.format_version
            ));
        }
        c.factors.check().map_err(|e| e.to_string())?;
        Ok(c)
    }
}
