//! On linear nets with known answers: the net plant's inversions (relief mass, free mass), the
//! check that each net given to the plant or the estimator is the one its role needs, and the
//! estimator's thermal option and logged rows.

use softleg_units::Finite;
use std::sync::Arc;

use softleg_actuator::zero::MeterZero;
use softleg_actuator::{Estimator, Plant, PlantModel, Prediction};
use softleg_bench::BenchRow;
use softleg_bench::GasConditions;
use softleg_bench::sensors::LineSensors;
use softleg_bench::unit::SensorFactors;
use softleg_nets::{Activation, Layer, Net, OutsidePolicy, Signal};
use softleg_pneumatics::Thermal;

/// A net with no hidden layer whose output, in its own scaling, is the first input's
/// scaled value plus `bias`: on a mass range of 0..4 g, `out = min + (m / 4 + bias / 2) span`.
fn linear_net(inputs: [&str; 2], output: &str, out_range: [f64; 2], bias: f64) -> Arc<Net> {
    weighted_net(inputs, output, out_range, [1.0, 0.0], bias)
}

/// A net with no hidden layer: the scaled output is `weights . scaled inputs + bias`, the first
/// input on 0..4, the second on 0..180.
fn weighted_net(
    inputs: [&str; 2],
    output: &str,
    out_range: [f64; 2],
    weights: [f64; 2],
    bias: f64,
) -> Arc<Net> {
    let ins = vec![
        Signal::new(inputs[0], "", 0.0, 4.0),
        Signal::new(inputs[1], "", 0.0, 180.0),
    ];
    let outs = vec![Signal::new(output, "", out_range[0], out_range[1])];
    let layer = Layer {
        inputs: 2,
        outputs: 1,
        weights: weights.to_vec(),
        biases: vec![bias],
        activation: Activation::Linear,
    };
    Arc::new(Net::new(ins, outs, vec![layer]).unwrap_or_else(|e| panic!("{e}")))
}

/// Net_A: 25 kPa per gram. Net_B: `5 m - 10 (1 - b)` N m, zero at `2 (1 - b)` g.
fn plant(torque_bias: f64) -> Plant {
    let model = PlantModel::Nets {
        net_a: linear_net(["mass_g", "angle_deg"], "pressure_kpa", [0.0, 100.0], 0.0),
        net_b: linear_net(
            ["mass_g", "pressure_kpa"],
            "torque_nm",
            [-10.0, 10.0],
            torque_bias,
        ),
    };
    Plant::new(
        model,
        GasConditions::default(),
        OutsidePolicy::Flag,
        Prediction::Direct,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_relief_mass_inverts_net_a_and_clamps_to_the_box_and_the_mass() {
    let p = plant(0.0);
    let theta = 1.0;
    let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
    assert!(close(
        p.mass_at_pressure_kg(theta, 50e3, 5e-3).unwrap(),
        2e-3
    ));
    // Below the pressure of the box's lightest mass: that mass.
    assert_eq!(p.mass_at_pressure_kg(theta, -1e3, 5e-3).unwrap(), 0.0);
    // Above the pressure at the mass held now (3 g, 75 kPa): the mass held.
    assert_eq!(p.mass_at_pressure_kg(theta, 90e3, 3e-3).unwrap(), 3e-3);
}

#[test]
fn the_free_mass_is_where_net_b_gives_no_torque_or_an_error_naming_the_range() {
    let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
    assert!(close(plant(0.0).free_mass_kg(1.0).unwrap(), 2e-3));
    assert!(close(plant(0.5).free_mass_kg(1.0).unwrap(), 1e-3));
    // 5 m + 10 > 0 over the whole box: no free state.
    let e = plant(2.0).free_mass_kg(1.0).unwrap_err().to_string();
    assert!(
        e.contains("no free (zero-torque) state") && e.contains("0.000..4.000 g"),
        "{e}"
    );
}

#[test]
fn a_net_in_the_wrong_role_is_named_with_both_shapes() {
    let net_a = linear_net(["mass_g", "angle_deg"], "pressure_kpa", [0.0, 100.0], 0.0);
    let net_b = linear_net(["mass_g", "pressure_kpa"], "torque_nm", [-10.0, 10.0], 0.0);
    let swapped = PlantModel::Nets {
        net_a: Arc::clone(&net_b),
        net_b: Arc::clone(&net_a),
    };
    let gas = GasConditions::default();
    let e = Plant::new(swapped, gas, OutsidePolicy::Flag, Prediction::Direct).unwrap_err();
    assert_eq!(
        e.to_string(),
        r#"Net_A must map ["mass_g", "angle_deg"] to ["pressure_kpa"], this one maps ["mass_g", "pressure_kpa"] to ["torque_nm"]"#
    );
    let estimator = |net_c: &Arc<Net>, net_b: &Arc<Net>| {
        let (c, b) = (Arc::clone(net_c), Arc::clone(net_b));
        Estimator::new(
            c,
            b,
            1e-3,
            Thermal::Isothermal { temp_k: 298.15 },
            101_325.0,
            OutsidePolicy::Flag,
        )
    };
    let e = estimator(&net_b, &net_b).unwrap_err().to_string();
    assert!(
        e.starts_with(r#"Net_C must map ["mass_g", "pressure_kpa"] to ["angle_deg"]"#),
        "{e}"
    );
    let net_c = linear_net(["mass_g", "pressure_kpa"], "angle_deg", [0.0, 180.0], 0.0);
    assert!(estimator(&net_c, &net_b).is_ok());
    let e = estimator(&net_c, &net_a).unwrap_err().to_string();
    assert!(
        e.starts_with(r#"Net_B must map ["mass_g", "pressure_kpa"] to ["torque_nm"]"#),
        "{e}"
    );
}

/// An estimator on nets whose outputs depend on the pressure (Net_C) and the mass (Net_B).
fn estimator(thermal: Thermal) -> Estimator {
    let inputs = ["mass_g", "pressure_kpa"];
    let net_c = weighted_net(inputs, "angle_deg", [0.0, 180.0], [0.0, 1.0], 0.0);
    let net_b = weighted_net(inputs, "torque_nm", [-10.0, 10.0], [1.0, 0.0], 0.0);
    let policy = OutsidePolicy::Flag;
    Estimator::new(net_c, net_b, 1e-3, thermal, 101_325.0, policy).unwrap_or_else(|e| panic!("{e}"))
}

/// Logged pressures (kPa) that do not come back to the bit from Pa: `(x * 1e3) * 1e-3 != x`.
const P_KPA: [f64; 4] = [19.961, 61.16, 13.748, 28.836];

/// Rows 0.05 s apart with a steady inflow, at these temperatures (deg C, at most four).
fn rows(temps_c: &[f64]) -> Vec<BenchRow> {
    let row = |k: usize, temp_c: f64| BenchRow {
        time_s: 0.05 * k as f64,
        flow_dm3_s: 0.5,
        p_gauge_kpa: P_KPA[k],
        p_atm_kpa: 101.339 - 0.001 * k as f64,
        temp_c,
        angle_deg: 0.0,
        torque_nm: 0.0,
        mass_g: 0.0,
    };
    temps_c
        .iter()
        .enumerate()
        .map(|(k, t)| row(k, *t))
        .collect()
}

#[test]
fn a_measured_temperature_is_the_logged_one_and_an_isothermal_one_ignores_it() {
    let masses = |thermal: Thermal, temps_c: &[f64]| -> Vec<f64> {
        let mut e = estimator(thermal);
        let rows = rows(temps_c);
        rows.iter()
            .map(|r| e.sample_logged(r).unwrap().mass_kg)
            .collect()
    };
    let steady = [25.0; 4];
    let warming = [25.0, 35.0, 45.0, 55.0];
    let iso = Thermal::Isothermal { temp_k: 298.15 };
    // At a steady 25 C, Eq. 5 is Eq. 32 (to the bit: 2 R T either way).
    assert_eq!(masses(Thermal::Measured, &steady), masses(iso, &steady));
    assert_eq!(masses(iso, &warming), masses(iso, &steady));
    // Warming air is thinner: each period adds mass at the mean of its two temperatures.
    let (hot, cold) = (masses(Thermal::Measured, &warming), masses(iso, &steady));
    for k in 1..4 {
        let (added_hot, added_cold) = (hot[k] - hot[k - 1], cold[k] - cold[k - 1]);
        let mean_k = 298.15 + 5.0 + 10.0 * (k - 1) as f64;
        let ratio = added_hot / added_cold;
        assert!(
            (ratio - 298.15 / mean_k).abs() < 1e-12,
            "period {k}: {ratio}"
        );
    }
}

#[test]
fn logged_rows_reach_the_nets_as_logged_with_no_sensor_errors_added() {
    let mut sensors = LineSensors::default();
    sensors.p_gauge_kpa.offset = Some(Finite::constant(0.5));
    sensors.flow_dm3_s.offset = Some(Finite::constant(0.01));
    sensors.tare_samples = 0;
    let mut e = estimator(Thermal::Measured).with_sensors(&sensors, 4);
    let net_c = weighted_net(
        ["mass_g", "pressure_kpa"],
        "angle_deg",
        [0.0, 180.0],
        [0.0, 1.0],
        0.0,
    );
    let mut through_pa_differs = false;
    for row in rows(&[25.0, 26.0, 27.0, 28.0]) {
        let est = e.sample_logged(&row).unwrap();
        let reading = row.flow_sample();
        assert_eq!(
            (est.time_s, est.flow_m3_s, est.p_gauge_pa),
            (reading.time_s, reading.flow_m3_s, reading.p_gauge_pa)
        );
        let angle = net_c.eval1(&[est.mass_kg * 1e3, row.p_gauge_kpa]).unwrap();
        assert_eq!(est.angle_deg.to_bits(), angle.to_bits());
        assert_eq!(est.theta_rad, angle.to_radians());
        let through_pa = net_c.eval1(&[est.mass_kg * 1e3, reading.p_gauge_pa * 1e-3]);
        through_pa_differs |= through_pa.unwrap() != angle;
    }
    assert!(
        through_pa_differs,
        "the rows should tell a logged kPa from one through Pa"
    );
    assert_eq!(e.out_of_box().evaluations, 8);
}

#[test]
fn the_simulated_sensors_need_an_isothermal_estimator() {
    let mut iso = estimator(Thermal::Isothermal { temp_k: 298.15 });
    assert!(iso.sample(0.0, 1e-5, 20e3).is_ok());
    let mut measured = estimator(Thermal::Measured);
    let e = measured.sample(0.0, 1e-5, 20e3).unwrap_err().to_string();
    assert!(e.contains("read no temperature"), "{e}");
    assert!(measured.last().is_none());
}

#[test]
fn the_run_tares_its_gauge_before_use_and_keeps_its_gain_error() {
    // A gauge 2 kPa high at zero and 2 % high in span; no noise, so the figures are exact.
    let mut sensors = LineSensors::ideal();
    sensors.p_gauge_kpa.offset = Some(Finite::constant(2.0));
    sensors.p_gauge_kpa.gain = Some(Finite::constant(0.02));
    let reading_kpa = |tare_samples: usize| {
        let specs = LineSensors {
            tare_samples,
            ..sensors
        };
        let mut e = estimator(Thermal::Isothermal { temp_k: 298.15 }).with_sensors(&specs, 1);
        e.sample(0.05, 0.0, 30e3).unwrap().p_gauge_pa * 1e-3
    };
    // Untared: 30 * 1.02 + 2 = 32.6 kPa; tared: the 2 kPa is gone, the 0.6 kPa of gain stays.
    assert!((reading_kpa(0) - 32.6).abs() < 1e-9, "{}", reading_kpa(0));
    assert!((reading_kpa(20) - 30.6).abs() < 1e-9, "{}", reading_kpa(20));
}

#[test]
fn a_unit_calibration_brings_a_gained_flow_meter_and_gauge_back_to_the_truth() {
    // A flow meter 3 % high and a gauge 2.5 % low, no noise, offset or drift: the class edges.
    let mut sensors = LineSensors::ideal();
    sensors.flow_dm3_s.gain = Some(Finite::constant(0.03));
    sensors.p_gauge_kpa.gain = Some(Finite::constant(-0.025));
    let factors = SensorFactors {
        flow_factor: 1.0 / 1.03,
        gauge_factor: 1.0 / 0.975,
    };
    let isothermal = Thermal::Isothermal { temp_k: 298.15 };
    // The same steady inflow at 30 kPa through exact readings, the gained sensors, and the
    // gained sensors with the calibration.
    let mut exact = estimator(isothermal);
    let mut gained = estimator(isothermal).with_sensors(&sensors, 3);
    let mut calibrated = estimator(isothermal)
        .with_sensors(&sensors, 3)
        .with_calibration(factors);
    assert_eq!(calibrated.calibration(), Some(factors));
    assert_eq!(gained.calibration(), None);
    let (mut e, mut g, mut c) = (None, None, None);
    for k in 1..=40 {
        let t = 0.05 * f64::from(k);
        e = Some(exact.sample(t, 0.5e-3, 30e3).unwrap());
        g = Some(gained.sample(t, 0.5e-3, 30e3).unwrap());
        c = Some(calibrated.sample(t, 0.5e-3, 30e3).unwrap());
    }
    let (e, g, c) = (e.unwrap(), g.unwrap(), c.unwrap());
    // Resolutions (1e-5 dm3/s, 1e-3 kPa) are all that is left after the calibration.
    assert!((c.p_gauge_pa - 30e3).abs() < 1.5, "{}", c.p_gauge_pa);
    assert!((g.p_gauge_pa - 29.25e3).abs() < 1.5, "{}", g.p_gauge_pa);
    let added = |x: &softleg_actuator::Estimate| x.mass_kg - 1e-3;
    assert!((added(&c) / added(&e) - 1.0).abs() < 1e-4, "{c:?} {e:?}");
    // Uncalibrated, the mass gained 3 % more, at a density 2.5 % of 30 kPa lower.
    let line = |p: f64| (101_325.0 + p) / (101_325.0 + 30e3);
    let expected = 1.03 * line(29.25e3);
    assert!((added(&g) / added(&e) - expected).abs() < 1e-4, "{g:?}");
}

#[test]
fn readings_with_the_valve_shut_become_the_meters_zero_and_its_drift_stops_integrating() {
    // A flow meter reading 0.004 dm3/s high, growing by 1e-4 dm3/s each second, untared, with
    // no noise; a steady 0.5 dm3/s at 30 kPa except in two shut windows (no flow).
    let mut sensors = LineSensors::ideal();
    sensors.tare_samples = 0;
    sensors.flow_dm3_s.offset = Some(Finite::constant(0.004));
    sensors.flow_dm3_s.drift_per_s = Some(Finite::constant(1e-4));
    let isothermal = Thermal::Isothermal { temp_k: 298.15 };
    let zero = MeterZero::after_tare(0.005, 1e-4, 1e-5, 0.0);
    let mut plain = estimator(isothermal).with_sensors(&sensors, 5);
    let mut zeroed = estimator(isothermal)
        .with_sensors(&sensors, 5)
        .with_meter_zero(zero);
    // The same flows through exact readings: the mass the two should have.
    let mut exact = estimator(isothermal);
    let shut = |k: u32| (100..120).contains(&k) || (300..320).contains(&k);
    let (mut m_plain, mut m_zeroed, mut m_exact) = (0.0, 0.0, 0.0);
    for k in 1..=600 {
        let t = 0.05 * f64::from(k);
        let flow = if shut(k) { 0.0 } else { 0.5e-3 };
        m_exact = exact.sample(t, flow, 30e3).unwrap().mass_kg;
        m_plain = plain.sample(t, flow, 30e3).unwrap().mass_kg;
        m_zeroed = match shut(k) {
            true => zeroed.sample_shut(t, flow, 30e3).unwrap().mass_kg,
            false => zeroed.sample(t, flow, 30e3).unwrap().mass_kg,
        };
    }
    let zero = zeroed.meter_zero().unwrap();
    assert_eq!((zero.updates(), zero.rejected()), (40, 0));
    // The density at 30 kPa gauge and 25 C, kg per dm3.
    let rho = softleg_pneumatics::gas::density_kg_m3(101_325.0 + 30e3, 298.15) * 1e-3;
    // Untracked, the offset and its drift integrate over samples 2..=600 (the first opens the
    // series): 0.05 * sum of (0.004 + 1e-4 t_k) dm3.
    let error_dm3 = |from: u32, to: u32| {
        (from..=to)
            .map(|k| 0.05 * (0.004 + 1e-4 * 0.05 * f64::from(k)))
            .sum::<f64>()
    };
    let untracked = rho * error_dm3(2, 600);
    // Within the readings' rounding to 1e-5 dm3/s (at most 1.5e-4 dm3 over the 30 s, 0.1 %).
    assert!(
        ((m_plain - m_exact) / untracked - 1.0).abs() < 1.5e-3,
        "{m_plain} {m_exact} {untracked}"
    );
    // Tracked, only the samples before the first window (2..=99) integrate the zero's error;
    // the windows learn it to well under 1e-4 dm3/s, about 2 % of the error's own offset.
    let before = rho * error_dm3(2, 99);
    assert!(
        (m_zeroed - m_exact - before).abs() < 0.05 * before,
        "{} g off against {} g before the first window",
        (m_zeroed - m_exact) * 1e3,
        before * 1e3
    );
}

#[allow(clippy::unwrap_used)]
mod torque_assist {
    use super::*;
    use softleg_actuator::{
        ActuatorError, ActuatorSignals, ControlContext, Controller, Estimate, Statics,
        TorqueAssist, TorqueAssistConfig,
    };
    use std::cell::Cell;

    fn shipped(name: &str) -> Arc<Net> {
        let path = format!("{}/../../assets/nets/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        Arc::new(softleg_nets::NetFile::parse(&text, &path).unwrap().1)
    }

    /// A load of 40 N m on every joint, counting its evaluations.
    struct Flat(Cell<usize>);
    impl Statics for Flat {
        fn gravity_load_nm(&self, _: &[f64], load: &mut [f64]) -> Result<(), ActuatorError> {
            self.0.set(self.0.get() + 1);
            load.fill(40.0);
            Ok(())
        }
    }

    #[test]
    fn it_inflates_toward_its_command_asks_the_statics_once_and_stops_at_its_mark() {
        let gas = GasConditions {
            temp_k: 298.15,
            p_atm_pa: 101_325.0,
        };
        let config = TorqueAssistConfig {
            assist_ratio: 0.5,
            gain_m3_s_per_nm: 10.0 / 60_000.0,
            relief_gauge_pa: 72e3,
        };
        let (a, b) = (shipped("net_a.json"), shipped("net_b.json"));
        let mut knee = TorqueAssist::new(config, a.clone(), b.clone(), gas).unwrap();
        let mut ankle = TorqueAssist::new(config, a, b, gas).unwrap();
        let at = |mass_g: f64| ActuatorSignals {
            estimate: Estimate {
                mass_kg: mass_g * 1e-3,
                theta_rad: 60f64.to_radians(),
                ..Estimate::default()
            },
            dead_time_s: 0.2,
            flow_min_m3_s: f64::NEG_INFINITY,
            flow_max_m3_s: f64::INFINITY,
            ..ActuatorSignals::default()
        };
        let statics = Flat(Cell::new(0));
        // An empty-ish bag under a 20 N m command inflates; both controllers share one posture.
        let signals = [at(1.0), at(1.0)];
        let ctx = ControlContext::new(0.0, 0.05, &signals, &statics);
        assert!(knee.update(&ctx, 0).unwrap() > 0.0);
        assert!(ankle.update(&ctx, 1).unwrap() > 0.0);
        assert_eq!(statics.0.get(), 1, "one statics evaluation per period");
        // At the nets' top the command (20 N m) is exceeded: it draws air out.
        let signals = [at(3.9), at(3.9)];
        let ctx = ControlContext::new(0.05, 0.05, &signals, &statics);
        assert!(knee.update(&ctx, 0).unwrap() < 0.0);
        let summary: std::collections::BTreeMap<String, f64> = knee.summary().into_iter().collect();
        assert_eq!(summary["peak_command_nm"], 20.0);
    }
}
