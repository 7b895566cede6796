//! The virtual bench session: determinism, coverage of the box, the derived mass column, the
//! sensors' scatter and the temperature response.

use softleg_bench::bench::Thermal;
use softleg_bench::log::BenchLog;
use softleg_bench::sensors::SensorSet;
use softleg_bench::{BenchConfig, run_bench};
use softleg_pneumatics::{FlowReference, FlowSample, Thermal as GasThermal, integrate_mass};
use softleg_units::{BendingDeg, NonNegative};

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let config = BenchConfig {
        seed: 42,
        ..BenchConfig::default()
    };
    let a = run_bench(&config).unwrap().log.to_csv_string();
    let b = run_bench(&config).unwrap().log.to_csv_string();
    assert_eq!(a, b);
    let c = run_bench(&BenchConfig { seed: 43, ..config })
        .unwrap()
        .log
        .to_csv_string();
    assert_ne!(a, c);
}

#[test]
fn default_session_is_shaped_like_the_papers_data_set() {
    let run = run_bench(&BenchConfig::default()).unwrap();
    let rows = &run.log.rows;
    assert_eq!(rows.len(), 128);
    let max = |f: fn(&softleg_bench::BenchRow) -> f64| rows.iter().map(f).fold(f64::MIN, f64::max);
    let min = |f: fn(&softleg_bench::BenchRow) -> f64| rows.iter().map(f).fold(f64::MAX, f64::min);
    // The box: 30-180 deg, up to 80 N m and 4 g (plus sensor scatter). 72 kPa is not reached:
    // below 63 deg the torque limit comes first, above it the mass limit (the surrogate tops
    // out near 69 kPa), so the pressure peaks at the 51 deg hold.
    assert!(min(|r| r.angle_deg) < 31.0 && max(|r| r.angle_deg) > 179.0);
    assert!(max(|r| r.p_gauge_kpa) > 65.0 && max(|r| r.p_gauge_kpa) < 72.0);
    assert!(max(|r| r.torque_nm) > 78.0 && max(|r| r.torque_nm) < 83.0);
    assert!(min(|r| r.torque_nm) > -1.5);
    assert!(min(|r| r.mass_g) > 0.3 && max(|r| r.mass_g) < 4.5);
    // Both inflation and venting happen, and the true torque stays in the box (the limits are
    // set at room temperature; the compression's warming adds a fraction of a kPa at the top).
    assert!(min(|r| r.flow_dm3_s) < -0.1 && max(|r| r.flow_dm3_s) > 0.1);
    assert!(
        run.truth
            .iter()
            .all(|t| t.torque_nm <= 81.5 && t.p_gauge_pa <= 72e3)
    );
    // The temperature moves (the non-isothermal path is exercised), by less than 2 K.
    let span = max(|r| r.temp_c) - min(|r| r.temp_c);
    assert!(span > 0.1 && span < 2.0, "temperature span {span} K");
}

#[test]
fn mass_column_is_eq5_of_the_logged_readings_and_carries_integration_error() {
    let config = BenchConfig {
        sensors: SensorSet::ideal(),
        ..BenchConfig::default()
    };
    let run = run_bench(&config).unwrap();
    // Re-integrating the logged columns independently gives the logged mass.
    let samples: Vec<FlowSample> = run
        .log
        .rows
        .iter()
        .map(|r| FlowSample {
            time_s: r.time_s,
            flow_m3_s: r.flow_dm3_s * 1e-3,
            p_gauge_pa: r.p_gauge_kpa * 1e3,
            p_atm_pa: r.p_atm_kpa * 1e3,
            temp_k: r.temp_c + 273.15,
        })
        .collect();
    let m0 = run.log.rows[0].mass_g * 1e-3;
    let masses = integrate_mass(
        &samples,
        m0,
        GasThermal::Measured,
        FlowReference::LinePressure,
    )
    .unwrap();
    for (row, m) in run.log.rows.iter().zip(&masses) {
        assert!(
            (row.mass_g - m * 1e3).abs() < 2e-6,
            "logged {} g vs re-integrated {} g",
            row.mass_g,
            m * 1e3
        );
    }
    // Even with perfect sensors the sampled integration differs from the true mass (a real
    // bench's error), but only by a little.
    let worst = run
        .log
        .rows
        .iter()
        .zip(&run.truth)
        .map(|(r, t)| (r.mass_g * 1e-3 - t.mass_kg).abs() / t.mass_kg)
        .fold(0.0, f64::max);
    println!("worst relative integration error with ideal sensors: {worst:.2e}");
    assert!(
        worst > 1e-6 && worst < 0.005,
        "worst relative integration error {worst}"
    );
}

#[test]
fn sensor_scatter_matches_the_configured_noise() {
    // No bias, default noise, a long session: the residuals' spread is the configured one.
    let mut sensors = SensorSet::default();
    for s in [
        &mut sensors.p_gauge_kpa,
        &mut sensors.torque_nm,
        &mut sensors.angle_deg,
    ] {
        s.gain_bound = NonNegative::ZERO;
        s.offset_bound = NonNegative::ZERO;
    }
    let config = BenchConfig {
        samples: 4000,
        sensors,
        ..BenchConfig::default()
    };
    let run = run_bench(&config).unwrap();
    let sd = |residuals: Vec<f64>| {
        let n = residuals.len() as f64;
        let mean = residuals.iter().sum::<f64>() / n;
        (residuals.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n).sqrt()
    };
    let rows = run.log.rows.iter().zip(&run.truth);
    let p = sd(rows
        .clone()
        .map(|(r, t)| r.p_gauge_kpa - t.p_gauge_pa * 1e-3)
        .collect());
    let a = sd(rows
        .clone()
        .map(|(r, t)| r.angle_deg - t.angle_rad.to_degrees())
        .collect());
    // Torque: only where the rope is taut (the tension meter reads noise around a true zero too).
    let tq = sd(rows.map(|(r, t)| r.torque_nm - t.torque_nm).collect());
    for (name, got, want) in [
        ("pressure", p, 0.27),
        ("angle", a, 0.31),
        ("torque", tq, 0.22),
    ] {
        assert!(
            (got - want).abs() < 0.1 * want,
            "{name}: sd {got} vs {want}"
        );
    }
}

#[test]
fn the_papers_fastest_inflation_warms_the_air_by_about_0_6_c() {
    // 0 -> 100 kPa in 2 s (the paper's Fig. 4), stepped finely; compare with the exact solution
    // of dT/dt = c dP/dt - (T - T0)/tau for a linear ramp: c r tau (1 - exp(-t/tau)).
    let thermal = Thermal::default();
    let (t0, h, steps) = (298.15, 1e-4, 20_000);
    let mut temp = t0;
    for _ in 0..steps {
        temp = thermal.step(temp, t0, 100e3 / steps as f64, h);
    }
    let (c, tau) = (
        thermal.heating_c_per_kpa.get(),
        thermal.time_constant_s.get(),
    );
    let exact = c * 50.0 * tau * (1.0 - (-2.0 / tau).exp());
    assert!(
        (temp - t0 - exact).abs() < 1e-3,
        "stepped {} vs exact {exact}",
        temp - t0
    );
    assert!((temp - t0 - 0.6).abs() < 0.01, "rise {} K", temp - t0);
}

#[test]
fn the_log_survives_a_round_trip_through_csv() {
    let run = run_bench(&BenchConfig::default()).unwrap();
    let text = run.log.to_csv_string();
    let back = BenchLog::parse_csv(&text, "round-trip").unwrap();
    assert_eq!(back.to_csv_string(), text);
    assert_eq!(back.rows.len(), 128);
}

#[test]
fn impossible_protocols_are_refused_naming_the_field_and_the_line() {
    // Values a field's type refuses: the parser names the field's path and its line.
    for (text, expected) in [
        (
            "sample_period_s = 0.0\n",
            "p.toml line 1: sample_period_s: must be > 0",
        ),
        (
            "\nmax_pressure_kpa = -1.0\n",
            "p.toml line 2: max_pressure_kpa: must be > 0",
        ),
        (
            "hold_angles_deg = [60.0, 200.0]\n",
            "p.toml line 1: hold_angles_deg[1]: must be a bending angle within 0..=180 deg",
        ),
        (
            "[sensors.flow_dm3_s]\ngain_bound = 0.03\noffset_bound = 0.0\nnoise_sd = -1.0\nresolution = 1e-5\n",
            "p.toml line 4: sensors.flow_dm3_s.noise_sd: must be >= 0, got -1",
        ),
        ("substeps = 0\n", "substeps"),
        (
            "[actuator]\nvolume_at_1_rad_m3 = 1e-4\nvolume_exponent = -1.0\ncompliance_per_pa = 1e-5\ncompliance_fade_pa = 3e4\nelastic_torque_nm = 0.0\nelastic_stiffness_nm_per_rad = 0.0\n",
            "actuator.volume_exponent must be > 0, got -1",
        ),
        ("[actuator]\nvolume = 1.0\n", "unknown field `volume`"),
        ("warp = 1\n", "unknown field `warp`"),
    ] {
        let err = BenchConfig::from_toml(text, "p.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
    }
    // The rules between fields: each hold angle needs 4 samples; no angle at 0 deg; one angle.
    for (config, expected) in [
        (
            BenchConfig {
                samples: 10,
                ..BenchConfig::default()
            },
            "samples",
        ),
        (
            BenchConfig {
                hold_angles_deg: vec![],
                ..BenchConfig::default()
            },
            "hold_angles_deg is empty",
        ),
        (
            BenchConfig {
                hold_angles_deg: vec![BendingDeg::constant(0.0)],
                ..BenchConfig::default()
            },
            "hold_angles_deg: 0 is outside (0, 180] deg",
        ),
    ] {
        let err = run_bench(&config).unwrap_err().to_string();
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
    }
}
