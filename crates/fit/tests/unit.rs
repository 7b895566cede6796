//! The unit calibration against units whose gains are known: the factors it finds are the
//! ratios of the gains the sessions were given, not anything the calibration computed itself.

// Helpers load fixed, valid fixtures: a failure there should fail the test loudly.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use softleg_bench::{BenchConfig, BenchLog, run_bench};
use softleg_fit::unit::{CalibrationError, CalibrationSetup, calibrate};
use softleg_nets::{Net, NetFile};
use softleg_units::Finite;

fn assets() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets")
}

fn net_a() -> Net {
    NetFile::load(&assets().join("nets/net_a.json")).unwrap().1
}

const SETUP: CalibrationSetup = CalibrationSetup {
    stop_angle_deg: 150.0,
    stroke_volume_dm3: 1.0,
};

/// The shipped calibration session through a unit whose flow meter and gauge have exactly
/// these gains (every other error and the noise at zero, or at their classes with `noisy`).
fn session(flow_gain: f64, gauge_gain: f64, noisy: bool, seed: u64) -> BenchLog {
    let text = std::fs::read_to_string(assets().join("bench/calibration.toml")).unwrap();
    let mut config = BenchConfig::from_toml(&text, "calibration.toml").unwrap();
    config.seed = seed;
    for spec in config.sensors.specs_mut() {
        if !noisy {
            spec.noise_sd = softleg_units::NonNegative::ZERO;
            spec.offset = Some(Finite::ZERO);
            spec.drift_per_s = Some(Finite::ZERO);
        }
        spec.gain = Some(Finite::ZERO);
    }
    config.sensors.flow_dm3_s.gain = Some(Finite::new(flow_gain).unwrap());
    config.sensors.p_gauge_kpa.gain = Some(Finite::new(gauge_gain).unwrap());
    run_bench(&config).unwrap().log
}

#[test]
fn another_units_factors_are_the_ratio_of_its_gains_to_the_references() {
    let net_a = net_a();
    // The reference: gains +1 % and -2 %; the unit: +3 % and +2.5 % (the classes' edges).
    let reference = calibrate(&session(0.01, -0.02, false, 0), &net_a, SETUP, None).unwrap();
    // Against the syringe the flow factor is the meter's own: 1 / (1 + gain).
    assert!((reference.measured.flow_factor * 1.01 - 1.0).abs() < 2e-3);
    let unit = calibrate(
        &session(0.03, 0.025, false, 0),
        &net_a,
        SETUP,
        Some(reference.measured),
    )
    .unwrap();
    let (flow, gauge) = (1.01 / 1.03, 0.98 / 1.025);
    assert!(
        (unit.factors.flow_factor / flow - 1.0).abs() < 2e-3,
        "flow factor {} against {flow}",
        unit.factors.flow_factor
    );
    assert!(
        (unit.factors.gauge_factor / gauge - 1.0).abs() < 5e-3,
        "gauge factor {} against {gauge}",
        unit.factors.gauge_factor
    );
    // The reference unit against itself: no correction (to the fixed point's three rounds).
    let itself = calibrate(
        &session(0.01, -0.02, false, 0),
        &net_a,
        SETUP,
        Some(reference.measured),
    )
    .unwrap();
    assert!(
        (itself.factors.flow_factor - 1.0).abs() < 1e-4,
        "{itself:?}"
    );
    assert!(
        (itself.factors.gauge_factor - 1.0).abs() < 1e-4,
        "{itself:?}"
    );
}

#[test]
fn with_the_sensors_noise_and_offsets_the_factors_stay_within_one_percent() {
    let net_a = net_a();
    for seed in 0..5 {
        let reference = calibrate(&session(0.0, 0.0, true, seed), &net_a, SETUP, None).unwrap();
        let unit = calibrate(
            &session(-0.03, 0.025, true, seed + 100),
            &net_a,
            SETUP,
            Some(reference.measured),
        )
        .unwrap();
        let (flow, gauge) = (1.0 / 0.97, 1.0 / 1.025);
        assert!(
            (unit.factors.flow_factor / flow - 1.0).abs() < 1e-2,
            "seed {seed}: {unit:?}"
        );
        assert!(
            (unit.factors.gauge_factor / gauge - 1.0).abs() < 1e-2,
            "seed {seed}: {unit:?}"
        );
    }
}

#[test]
fn a_session_without_a_stroke_or_a_ramp_is_refused() {
    let net_a = net_a();
    let mut still = session(0.0, 0.0, false, 0);
    for row in &mut still.rows {
        row.flow_dm3_s = 0.0;
    }
    assert_eq!(
        calibrate(&still, &net_a, SETUP, None).unwrap_err(),
        CalibrationError::NoStroke
    );
    let mut stroke_only = session(0.0, 0.0, false, 0);
    stroke_only.rows.truncate(40);
    assert!(matches!(
        calibrate(&stroke_only, &net_a, SETUP, None).unwrap_err(),
        CalibrationError::NoRamp { .. }
    ));
}
