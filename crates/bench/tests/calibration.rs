//! The surrogate against the paper's six static operating points.

use softleg_bench::Actuator;
use softleg_bench::calibration::{
    CALIBRATED, INITIAL_GUESS, PAPER_STATIC_POINTS, calibrate, calibration_table, mass_tolerance_g,
    pressure_tolerance_kpa,
};

#[test]
fn every_paper_point_is_reproduced_within_tolerance() {
    let rows = calibration_table(&Actuator::default_calibrated()).unwrap();
    assert_eq!(rows.len(), PAPER_STATIC_POINTS.len());
    for row in &rows {
        let p = row.point;
        let dm = (row.model_mass_g - p.mass_g).abs();
        let dp = (row.model_pressure_kpa - p.pressure_kpa).abs();
        assert!(
            dm <= mass_tolerance_g(p.mass_g),
            "{}: mass {:.3} g vs paper {} g",
            p.what,
            row.model_mass_g,
            p.mass_g
        );
        assert!(
            dp <= pressure_tolerance_kpa(p.pressure_kpa),
            "{}: pressure {:.2} kPa vs paper {} kPa",
            p.what,
            row.model_pressure_kpa,
            p.pressure_kpa
        );
    }
}

#[test]
fn shipped_parameters_are_the_calibration() {
    // The fit starts from a guess far from the answer ...
    let start = INITIAL_GUESS;
    assert!((start.volume_exponent - CALIBRATED.volume_exponent).abs() > 0.1);
    let fit = calibrate().unwrap();
    // ... and lands on the shipped values (which are rounded to 6 digits).
    let pairs = [
        (fit.params.volume_at_1_rad_m3, CALIBRATED.volume_at_1_rad_m3),
        (fit.params.volume_exponent, CALIBRATED.volume_exponent),
        (fit.params.compliance_per_pa, CALIBRATED.compliance_per_pa),
        (fit.params.compliance_fade_pa, CALIBRATED.compliance_fade_pa),
        (fit.params.elastic_torque_nm, CALIBRATED.elastic_torque_nm),
        (
            fit.params.elastic_stiffness_nm_per_rad,
            CALIBRATED.elastic_stiffness_nm_per_rad,
        ),
    ];
    for (fitted, shipped) in pairs {
        assert!(
            (fitted - shipped).abs() <= 2e-5 * shipped.abs().max(1e-3),
            "fitted {fitted} vs shipped {shipped}"
        );
    }
    // A perfect fit is impossible (12 numbers, 6 parameters); the residual is a fraction of the tolerance.
    assert!(fit.cost > 0.0 && fit.cost < 1.0, "cost {}", fit.cost);
}
