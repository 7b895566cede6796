//! A unit calibration a user can do without an angle sensor: the flow meter's and the gauge's
//! factors of one unit (its instruments) against the unit the nets were fitted on.
//!
//! The nets learned the bench's readings: its flow meter's and its gauge's gains are inside
//! them. Another unit reads the same air through other gains (up to 3 % and 2.5 %), and its
//! angle estimate is off by that much of the nets' slopes. The calibration session
//! (`assets/bench/calibration.toml`) has the joint on a stop, at a known angle, and two steps:
//!
//! 1. **A known mass step.** A calibration syringe pushes a known volume of room air into the
//!    vented bag through the flow meter. Its mass follows from the barometer and the thermistor,
//!    `rho(p_atm, T) V`. The integrated mass step over it gives the flow meter's factor,
//!    `known / measured`.
//! 2. **A ramp on the stop.** The bag is vented and inflated toward the cap while the stop holds
//!    the angle. With the mass corrected by step 1, Net_A (mass, angle -> pressure, in the
//!    nets' own gauge units) says what the nets' gauge would read. The least-squares ratio of
//!    that to this gauge's readings is the gauge's factor.
//!
//! The same session on the bench's own unit gives the reference factors
//! (`assets/nets/calibration.json`): its flow factor is what the nets' own mass scale is to
//! the syringe, and its gauge factor is what Net_A's own fit error at the stop makes it. The
//! factors a run applies are this unit's over the reference's. The bench's own unit then gets
//! exactly 1 and 1.

use softleg_bench::BenchLog;
pub use softleg_bench::unit::{
    CALIBRATION_VERSION, CalibrationSetup, FactorError, SensorFactors, UnitCalibration, UnitOrigin,
};
use softleg_nets::Net;
use softleg_pneumatics::{FlowReference, FlowSample, Thermal, integrate_mass};
use softleg_units::convert::{celsius_to_kelvin, dm3_to_m3, g_to_kg, kg_to_g, kpa_to_pa};

/// Flow below this (dm^3/s, in magnitude) is a shut valve: a rest.
const REST_FLOW_DM3_S: f64 = 0.02;
/// Rows of rest that end the stroke.
const REST_ROWS: usize = 3;
/// Ramp rows below this gauge reading (kPa) are left out: the gauge's noise and Net_A's error
/// near zero would weigh more than the gain.
const RAMP_FROM_KPA: f64 = 5.0;
/// A reading below this (kPa) is the vented bag.
const VENTED_KPA: f64 = 1.0;

/// What goes wrong reading a calibration session.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// No stroke: the flow never rises and then rests.
    #[error(
        "no syringe stroke: expected the flow to rise above {REST_FLOW_DM3_S} dm3/s and then rest for {REST_ROWS} rows"
    )]
    NoStroke,
    /// The stroke's integrated mass is not positive.
    #[error("the stroke's integrated mass step is {measured_g} g: not a positive step")]
    StrokeNotPositive {
        /// The measured step, g.
        measured_g: f64,
    },
    /// No ramp after the stroke.
    #[error(
        "no ramp on the stop after the stroke: need at least 3 rows from a vented bag up above {RAMP_FROM_KPA} kPa, found {rows}"
    )]
    NoRamp {
        /// Ramp rows found.
        rows: usize,
    },
    /// A row the mass integration refuses.
    #[error("the session's rows: {0}")]
    Log(String),
    /// Net_A is not a (mass, angle) -> pressure net.
    #[error("the reference nets' Net_A: {0}")]
    Net(String),
    /// Factors that are not positive and finite.
    #[error(transparent)]
    Factor(#[from] FactorError),
}

/// Reads a calibration session (a bench log: a stroke from the vented bag, a rest, then a
/// vented start and a ramp, all on the stop) against the reference nets' Net_A. With
/// `reference`, the gauge is fitted with the mass on the reference's scale and the factors are
/// relative to it.
pub fn calibrate(
    log: &BenchLog,
    net_a: &Net,
    setup: CalibrationSetup,
    reference: Option<SensorFactors>,
) -> Result<UnitCalibration, CalibrationError> {
    net_a
        .expect_shape(&["mass_g", "angle_deg"], &["pressure_kpa"], "Net_A")
        .map_err(|e| CalibrationError::Net(e.to_string()))?;
    let rows = &log.rows;
    let (first, end) = stroke(log)?;
    let room = &rows[first];
    let known_step_g = kg_to_g(
        softleg_pneumatics::gas::density_kg_m3(
            kpa_to_pa(room.p_atm_kpa),
            celsius_to_kelvin(room.temp_c),
        ) * dm3_to_m3(setup.stroke_volume_dm3),
    );
    let ramp = ramp(log, end);
    if ramp.len() < 3 {
        return Err(CalibrationError::NoRamp { rows: ramp.len() });
    }
    // The stroke's mass depends a little on the gauge (the line density), and the gauge's fit
    // on the flow factor (the masses Net_A is read at): three rounds settle both.
    let (mut measured_step_g, mut flow_factor, mut gauge_factor) = (0.0, 1.0, 1.0);
    for _ in 0..3 {
        let with_gauge = SensorFactors {
            flow_factor: 1.0,
            gauge_factor,
        };
        let stroke_g = integrated_g(log, (first, end), 0.0, with_gauge)?;
        measured_step_g = stroke_g.last().copied().unwrap_or(0.0);
        if measured_step_g.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(CalibrationError::StrokeNotPositive {
                measured_g: measured_step_g,
            });
        }
        flow_factor = known_step_g / measured_step_g;
        // The flow on the reference's scale: this unit's over the reference's flow factor.
        let to_reference = SensorFactors {
            flow_factor: flow_factor / reference.map_or(flow_factor, |r| r.flow_factor),
            gauge_factor,
        };
        gauge_factor = gauge_fit(log, &ramp, net_a, setup.stop_angle_deg, to_reference)?;
    }
    let measured = SensorFactors {
        flow_factor,
        gauge_factor,
    };
    measured.check()?;
    let factors = reference.map_or(measured, |r| SensorFactors {
        flow_factor: measured.flow_factor / r.flow_factor,
        gauge_factor: measured.gauge_factor / r.gauge_factor,
    });
    factors.check()?;
    Ok(UnitCalibration {
        format_version: CALIBRATION_VERSION,
        setup,
        known_step_g,
        measured_step_g,
        ramp_rows: ramp.len(),
        measured,
        reference,
        factors,
        unit: None,
    })
}

/// The masses over rows `from..=to`, integrated with Eq. 5 from `start_g` at `from` with the
/// log's flow times `flow_factor`, gauge times `gauge_factor`, barometer and thermistor: what
/// a unit reading through those factors would have integrated, g.
fn integrated_g(
    log: &BenchLog,
    (from, to): (usize, usize),
    start_g: f64,
    factors: SensorFactors,
) -> Result<Vec<f64>, CalibrationError> {
    let samples: Vec<FlowSample> = log.rows[from..=to]
        .iter()
        .map(|r| FlowSample {
            time_s: r.time_s,
            flow_m3_s: dm3_to_m3(r.flow_dm3_s * factors.flow_factor),
            p_gauge_pa: kpa_to_pa(r.p_gauge_kpa * factors.gauge_factor),
            p_atm_pa: kpa_to_pa(r.p_atm_kpa),
            temp_k: celsius_to_kelvin(r.temp_c),
        })
        .collect();
    let masses = integrate_mass(
        &samples,
        g_to_kg(start_g),
        Thermal::Measured,
        FlowReference::LinePressure,
    )
    .map_err(|e| CalibrationError::Log(e.to_string()))?;
    Ok(masses.into_iter().map(kg_to_g).collect())
}

/// The least-squares factor from the gauge's ramp readings to Net_A's pressure at the stop,
/// with the ramp's masses integrated from its vented start as the reference unit would have
/// (this unit's flow and gauge times `to_reference`).
fn gauge_fit(
    log: &BenchLog,
    ramp: &[usize],
    net_a: &Net,
    stop_angle_deg: f64,
    to_reference: SensorFactors,
) -> Result<f64, CalibrationError> {
    let rows = &log.rows;
    let (from, to) = (ramp[0] - 1, ramp[ramp.len() - 1]);
    let masses = integrated_g(log, (from, to), rows[from].mass_g, to_reference)?;
    let (mut pa, mut pp) = (0.0, 0.0);
    for &k in ramp {
        let predicted_kpa = net_a
            .eval1(&[masses[k - from], stop_angle_deg])
            .map_err(|e| CalibrationError::Net(e.to_string()))?;
        pa += rows[k].p_gauge_kpa * predicted_kpa;
        pp += rows[k].p_gauge_kpa * rows[k].p_gauge_kpa;
    }
    Ok(pa / pp)
}

/// The stroke: from the first row to the first of `REST_ROWS` rows at rest after the flow rose.
fn stroke(log: &BenchLog) -> Result<(usize, usize), CalibrationError> {
    let rows = &log.rows;
    let rising = rows
        .iter()
        .position(|r| r.flow_dm3_s > REST_FLOW_DM3_S)
        .ok_or(CalibrationError::NoStroke)?;
    (rising..rows.len().saturating_sub(REST_ROWS))
        .find(|&k| {
            rows[k..k + REST_ROWS]
                .iter()
                .all(|r| r.flow_dm3_s.abs() < REST_FLOW_DM3_S)
        })
        .map(|end| (0, end))
        .ok_or(CalibrationError::NoStroke)
}

/// The ramp after row `after`: from the last vented row before the pressure's peak up to the
/// peak, the rows above `RAMP_FROM_KPA`.
fn ramp(log: &BenchLog, after: usize) -> Vec<usize> {
    let rows = &log.rows;
    let Some(peak) = (after + 1..rows.len()).max_by(|&a, &b| {
        rows[a]
            .p_gauge_kpa
            .total_cmp(&rows[b].p_gauge_kpa)
            .then(b.cmp(&a))
    }) else {
        return Vec::new();
    };
    let Some(vented) = (after + 1..peak)
        .rev()
        .find(|&k| rows[k].p_gauge_kpa < VENTED_KPA)
    else {
        return Vec::new();
    };
    (vented + 1..=peak)
        .filter(|&k| rows[k].p_gauge_kpa > RAMP_FROM_KPA)
        .collect()
}
