//! The hulls of a bench log's training rows: the same rows and the same hull as the fitted nets
//! carry, the held-out rows left out, and the count of a run's states outside them.

use softleg_bench::{BenchLog, BenchRow};
use softleg_fit::coverage::{Coverage, JointCoverage, JointStates, Span, TrainingHulls};
use softleg_fit::{FitAllConfig, FitError, fit_all};
use softleg_nets::Hull;

/// A log of 40 rows along a band of mass against pressure and angle; row 4 (held out of
/// training, as every 5th is) lies far beyond the others.
fn band_log() -> BenchLog {
    let rows = (0..40)
        .map(|k| {
            let m = 0.1 + 0.1 * k as f64;
            let wobble = if k % 2 == 0 { 1.0 } else { -1.0 };
            let (mass_g, p_gauge_kpa) = if k == 4 {
                (9.0, 1.0)
            } else {
                (m, 10.0 * m + wobble)
            };
            BenchRow {
                time_s: 0.05 * k as f64,
                flow_dm3_s: 0.1,
                p_gauge_kpa,
                p_atm_kpa: 101.325,
                temp_c: 25.0,
                angle_deg: 40.0 + 20.0 * m - 3.0 * wobble,
                torque_nm: 2.0 * p_gauge_kpa - m,
                mass_g,
            }
        })
        .collect();
    BenchLog { rows }
}

#[test]
fn the_hulls_are_of_the_training_rows_only() {
    let log = band_log();
    let config = FitAllConfig::default();
    let hulls = TrainingHulls::of_log(&log, &config).unwrap();
    assert_eq!(hulls.training_rows, 32);
    for (k, r) in log.rows.iter().enumerate() {
        let held = k % 5 == 4;
        if !held {
            assert!(
                hulls.mass_pressure.contains(&[r.mass_g, r.p_gauge_kpa]),
                "row {k}"
            );
            assert!(
                hulls.mass_angle.contains(&[r.mass_g, r.angle_deg]),
                "row {k}"
            );
        }
    }
    // The far held-out row is not covered.
    assert!(!hulls.mass_pressure.contains(&[9.0, 1.0]));
    // The training rows' (mass, pressure) by hand: the hull of the rows not held out.
    let by_hand: Vec<[f64; 2]> = log
        .rows
        .iter()
        .enumerate()
        .filter(|(k, _)| k % 5 != 4)
        .map(|(_, r)| [r.mass_g, r.p_gauge_kpa])
        .collect();
    assert_eq!(hulls.mass_pressure, Hull::from_points(&by_hand).unwrap());
}

#[test]
fn every_fitted_two_input_net_carries_the_hull_of_the_rows_that_set_its_box() {
    let log = band_log();
    let mut config = FitAllConfig {
        folds: 0,
        hidden: [vec![2], vec![2], vec![2], vec![2]],
        ..FitAllConfig::default()
    };
    config.train.restarts = 1;
    config.train.epochs = 5;
    let hulls = TrainingHulls::of_log(&log, &config).unwrap();
    for fitted in fit_all(&log, &config).unwrap() {
        let net = &fitted.fit.net;
        let hull = net
            .hull()
            .unwrap_or_else(|| panic!("{} has no hull", fitted.spec.name));
        let expected = if fitted.spec.name == "net_a" {
            &hulls.mass_angle
        } else {
            &hulls.mass_pressure
        };
        assert_eq!(hull, expected, "{}", fitted.spec.name);
        // The box is the span of the same rows: its edges are the hull's extreme vertices.
        for (k, signal) in net.inputs().iter().enumerate() {
            let values = hull.vertices().iter().map(|v| v[k]);
            let lo = values.clone().fold(f64::INFINITY, f64::min);
            let hi = values.fold(f64::NEG_INFINITY, f64::max);
            assert_eq!((signal.min, signal.max), (lo, hi), "{}", signal.name);
        }
        // And the hull is written to the model file and read back (the JSON reader may land
        // an ulp away from the value written).
        let file = fitted.to_file("0", 0);
        let (_, back) = softleg_nets::NetFile::parse(&file.to_json().unwrap(), "x.json").unwrap();
        let read = back.hull().unwrap().vertices();
        assert_eq!(read.len(), hull.vertices().len());
        for (r, v) in read.iter().zip(hull.vertices()) {
            for k in 0..2 {
                assert!((r[k] - v[k]).abs() <= 1e-15 * v[k].abs(), "{r:?} vs {v:?}");
            }
        }
    }
}

#[test]
fn a_log_too_short_for_a_hull_is_refused_naming_the_inputs() {
    let mut log = band_log();
    log.rows.truncate(2);
    let err = TrainingHulls::of_log(&log, &FitAllConfig::default()).unwrap_err();
    assert!(
        matches!(err, FitError::Hull { ref inputs, .. } if inputs == &["mass_g", "pressure_kpa"]),
        "{err:?}"
    );
    assert_eq!(
        softleg_units::toml_file::one_line(&err),
        "training data: the inputs [\"mass_g\", \"pressure_kpa\"] have no convex hull: 2 points (2 distinct) span no area: a hull needs 3 points not on one line"
    );
}

#[test]
fn coverage_counts_and_spans_the_states_outside() {
    let square = Hull::from_points(&[[0.0, 0.0], [2.0, 0.0], [2.0, 10.0], [0.0, 10.0]]).unwrap();
    let mass = [1.0, 2.0, 3.0, 1.5, f64::NAN, 0.5, 4.0];
    let pressure = [5.0, 10.0, 5.0, 11.0, 5.0, -2.0, 12.0];
    let c = Coverage::of(&square, ["mass_g", "pressure_kpa"], &mass, &pressure);
    assert_eq!((c.total, c.outside, c.skipped), (6, 4, 1));
    assert!((c.percent_outside - 100.0 * 4.0 / 6.0).abs() < 1e-12);
    assert_eq!(
        c.outside_span,
        vec![
            Span {
                name: "mass_g",
                min: 0.5,
                max: 4.0
            },
            Span {
                name: "pressure_kpa",
                min: -2.0,
                max: 12.0
            },
        ]
    );
    let inside = Coverage::of(&square, ["mass_g", "pressure_kpa"], &[1.0], &[1.0]);
    assert_eq!((inside.outside, inside.percent_outside), (0, 0.0));
    assert!(inside.outside_span.is_empty());
}

#[test]
fn a_joint_is_tested_as_the_estimator_and_as_the_plant_see_it() {
    let log = band_log();
    let hulls = TrainingHulls::of_log(&log, &FitAllConfig::default()).unwrap();
    // Plant states on the band; the estimator's mass drifts off it halfway.
    let mass_g: Vec<f64> = (0..10).map(|k| 0.5 + 0.2 * k as f64).collect();
    let states = JointStates {
        pressure_kpa: mass_g.iter().map(|m| 10.0 * m).collect(),
        angle_deg: mass_g.iter().map(|m| 40.0 + 20.0 * m).collect(),
        mass_estimate_g: mass_g
            .iter()
            .enumerate()
            .map(|(k, m)| if k < 5 { *m } else { m + 1.0 })
            .collect(),
        pressure_measured_kpa: mass_g.iter().map(|m| 10.0 * m).collect(),
        mass_g,
    };
    let c = JointCoverage::of(&hulls, "knee", &states);
    assert_eq!(c.joint, "knee");
    assert_eq!(
        (c.plant_mass_pressure.outside, c.plant_mass_angle.outside),
        (0, 0)
    );
    assert_eq!(c.estimator_mass_pressure.outside, 5);
    assert_eq!(c.estimator_mass_pressure.total, 10);
    assert_eq!(c.plant_mass_angle.inputs, ["mass_g", "angle_deg"]);
}
