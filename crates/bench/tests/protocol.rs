//! Segment protocols: each segment does what it says to the true plant (checked against the
//! surrogate's own state functions and the gas law, not against the schedule), the relief cap
//! holds, a replay reproduces the run it replays, and bad protocols are refused by name.

use softleg_bench::actuator::{Actuator, GasConditions};
use softleg_bench::protocol::Segment;
use softleg_bench::sensors::SensorSet;
use softleg_bench::{BenchConfig, BenchError, run_bench};
use softleg_pneumatics::gas::density_kg_m3;
use softleg_units::{BendingDeg, NonNegative, Positive};

fn exact(segments: Vec<Segment>) -> BenchConfig {
    BenchConfig {
        sample_period_s: Positive::constant(0.1),
        sensors: SensorSet {
            error_scale: NonNegative::ZERO,
            ..SensorSet::default()
        },
        segments,
        ..BenchConfig::default()
    }
}

fn hold(angle_deg: f64, inflate_dm3_min: f64, rest_s: f64) -> Segment {
    Segment::Hold {
        angle_deg: BendingDeg::constant(angle_deg),
        inflate_dm3_min: Positive::constant(inflate_dm3_min),
        vent_dm3_min: Positive::constant(70.0),
        to_kpa: None,
        rest_s: NonNegative::constant(rest_s),
    }
}

fn ambient() -> GasConditions {
    GasConditions {
        temp_k: 298.15,
        p_atm_pa: 101_325.0,
    }
}

#[test]
fn a_hold_inflates_to_the_relief_cap_at_its_flow_and_vents_to_zero_gauge() {
    let run = run_bench(&exact(vec![hold(20.0, 35.0, 1.0), hold(150.0, 70.0, 0.0)])).unwrap();
    let truth = &run.truth;
    for angle_deg in [20.0f64, 150.0] {
        let at: Vec<_> = truth
            .iter()
            .filter(|s| (s.angle_rad.to_degrees() - angle_deg).abs() < 1e-9)
            .collect();
        let top = at.iter().map(|s| s.p_gauge_pa).fold(f64::MIN, f64::max);
        // The cap (72 kPa at room temperature) plus the compression's warming, at most about a
        // degree C: 0.4 % of the absolute pressure.
        assert!(
            top > 71_000.0 && top < 72_000.0 + 0.004 * 173_000.0,
            "{angle_deg} deg: top {top} Pa"
        );
        let last = at.last().unwrap();
        assert!(
            last.p_gauge_pa.abs() < 800.0,
            "{angle_deg} deg ends vented: {}",
            last.p_gauge_pa
        );
    }
    // While it inflates, the meter sees the set line flow: 35 dm3/min at 20 deg.
    let inflating: Vec<f64> = truth
        .windows(2)
        .filter(|w| {
            (w[1].angle_rad.to_degrees() - 20.0).abs() < 1e-9 && w[1].mass_kg > w[0].mass_kg
        })
        .map(|w| w[1].flow_m3_s * 60_000.0)
        .collect();
    assert!(inflating.len() > 5);
    // Every full period (the last may stop short at the top) at 35 dm3/min within 2 %.
    for f in &inflating[..inflating.len() - 1] {
        assert!((f - 35.0).abs() < 0.7, "inflating at {f} dm3/min");
    }
    // The rest: 10 rows with the valve shut at the top, the air cooling back to room
    // temperature, so the pressure falls at a constant mass.
    let top_rows: Vec<_> = truth
        .windows(2)
        .filter(|w| {
            w[1].mass_kg == w[0].mass_kg && (w[1].angle_rad.to_degrees() - 20.0).abs() < 1e-9
        })
        .collect();
    assert!(top_rows.len() >= 10, "{} rows at rest", top_rows.len());
    assert!(
        top_rows
            .iter()
            .all(|w| w[1].p_gauge_pa <= w[0].p_gauge_pa + 1e-9)
    );
}

#[test]
fn a_sweep_holds_the_mass_and_opening_the_bag_past_its_free_state_draws_a_vacuum() {
    let mass_g = 2.0;
    let run = run_bench(&exact(vec![Segment::Sweep {
        from_deg: BendingDeg::constant(40.0),
        to_deg: BendingDeg::constant(180.0),
        rate_deg_s: Positive::constant(20.0),
        mass_g: Some(Positive::constant(mass_g)),
        fill_dm3_min: Positive::constant(70.0),
    }]))
    .unwrap();
    let sweep: Vec<_> = run
        .truth
        .iter()
        .filter(|s| (s.mass_kg - mass_g * 1e-3).abs() < 1e-12)
        .collect();
    // 140 deg at 20 deg/s in 0.1 s rows: 70 rows after the fill's last.
    assert!(sweep.len() >= 70, "{} rows at the held mass", sweep.len());
    let actuator = Actuator::default_calibrated();
    let last = sweep.last().unwrap();
    assert!((last.angle_rad.to_degrees() - 180.0).abs() < 1e-9);
    // The gas law on the surrogate's volume: 2 g in the 180 deg bag at room temperature.
    let v = actuator.volume_m3(last.angle_rad, last.p_gauge_pa);
    let rho = density_kg_m3(last.p_gauge_pa + 101_325.0, last.temp_k);
    assert!((rho * v - 2.0e-3).abs() < 2e-6, "{} kg", rho * v);
    // Below the free mass at 180 deg (2.76 g) the open bag is below the atmosphere, and its
    // torque below zero: the brake holds the lever either way and the log keeps the sign.
    assert!(last.p_gauge_pa < -5_000.0, "{} Pa", last.p_gauge_pa);
    assert!(last.torque_nm < 0.0);
    assert!(run.log.rows.iter().any(|r| r.torque_nm < 0.0));
}

#[test]
fn no_state_of_any_segment_exceeds_the_relief_cap() {
    // A sweep at a mass the cap cannot hold at its start angle, and a lever move down onto a
    // full bag: the relief lets the excess out.
    let run = run_bench(&exact(vec![
        hold(160.0, 70.0, 0.0),
        Segment::Sweep {
            from_deg: BendingDeg::constant(60.0),
            to_deg: BendingDeg::constant(30.0),
            rate_deg_s: Positive::constant(30.0),
            mass_g: Some(Positive::constant(6.0)),
            fill_dm3_min: Positive::constant(70.0),
        },
    ]))
    .unwrap();
    let actuator = Actuator::default_calibrated();
    for s in &run.truth {
        let cap_kg = actuator.mass_kg(s.angle_rad, 72_000.0, ambient());
        assert!(s.mass_kg <= cap_kg * (1.0 + 1e-12), "{s:?}");
        assert!(s.p_gauge_pa < 72_000.0 + 0.004 * 173_000.0, "{s:?}");
    }
}

#[test]
fn the_integrated_mass_column_follows_the_true_mass_with_exact_sensors() {
    let run = run_bench(&exact(vec![
        hold(40.0, 70.0, 0.5),
        hold(120.0, 20.0, 0.0),
        Segment::Sweep {
            from_deg: BendingDeg::constant(60.0),
            to_deg: BendingDeg::constant(170.0),
            rate_deg_s: Positive::constant(40.0),
            mass_g: Some(Positive::constant(3.0)),
            fill_dm3_min: Positive::constant(70.0),
        },
    ]))
    .unwrap();
    let worst = run
        .log
        .rows
        .iter()
        .zip(&run.truth)
        .map(|(r, t)| (r.mass_g - t.mass_kg * 1e3).abs() / (t.mass_kg * 1e3))
        .fold(0.0, f64::max);
    assert!(worst < 0.01, "worst relative mass error {worst}");
}

#[test]
fn a_replay_puts_the_bench_through_the_runs_angles_and_masses() {
    let dir = std::env::temp_dir().join(format!("softleg-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let mut text = String::from("time_s,knee_angle_deg,knee_mass_g,other\n");
    for k in 0..40 {
        let t = k as f64 * 0.05;
        text.push_str(&format!("{t},{},{},1\n", 60.0 + 40.0 * t, 1.5 + 0.5 * t));
    }
    std::fs::write(&csv, text).unwrap();
    let replay = |actuator: &str| Segment::Replay {
        csv: csv.display().to_string(),
        actuator: actuator.to_string(),
        every: std::num::NonZeroUsize::new(2).unwrap(),
    };
    let run = run_bench(&exact(vec![replay("knee")])).unwrap();
    let last = run.truth.last().unwrap();
    // The CSV's last row kept at every 2nd: t = 1.9 s, 136 deg, 2.45 g.
    assert!((last.angle_rad.to_degrees() - 136.0).abs() < 1e-9);
    assert!((last.mass_kg - 2.45e-3).abs() < 1e-12);
    let err = run_bench(&exact(vec![replay("ankle")])).unwrap_err();
    assert!(matches!(err, BenchError::Replay { .. }));
    assert!(
        err.to_string().contains("no column ankle_angle_deg"),
        "{err}"
    );
}

#[test]
fn a_protocol_file_names_a_bad_segment_field() {
    let err = BenchConfig::from_toml(
        "[[segments]]\n[segments.hold]\nangle_deg = 40\ninflate_dm3_min = 0\nvent_dm3_min = 70\n",
        "p.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.starts_with("p.toml line 4: segments[0].hold.inflate_dm3_min: must be > 0"),
        "{err}"
    );
    let err = BenchConfig::from_toml("[[segments]]\nspin = { rate_deg_s = 3 }\n", "p.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("spin"), "{err}");
    let err = BenchConfig::from_toml(
        "[[segments]]\nrest = { duration_s = 1, color = 2 }\n",
        "p.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("color"), "{err}");
}

#[test]
fn the_shipped_protocol_is_deterministic_and_reaches_the_cap_at_every_hold() {
    let text = include_str!("../../../assets/bench/protocol.toml");
    let config = BenchConfig::from_toml(text, "protocol.toml").unwrap();
    let a = run_bench(&config).unwrap();
    let b = run_bench(&config).unwrap();
    assert_eq!(a.log.to_csv_string(), b.log.to_csv_string());
    for segment in &config.segments {
        if let Segment::Hold { angle_deg, .. } = segment {
            let top = a
                .truth
                .iter()
                .filter(|s| (s.angle_rad.to_degrees() - angle_deg.get()).abs() < 1e-9)
                .map(|s| s.p_gauge_pa)
                .fold(f64::MIN, f64::max);
            assert!(top > 71_000.0, "{} deg: top {top} Pa", angle_deg.get());
        }
    }
}

#[test]
fn taring_again_at_each_vented_hold_stops_the_flow_meters_drift_from_building_up() {
    // Exact sensors but a flow meter drifting at its class bound (1e-4 dm3/s per s).
    let drifting = |reanchor: bool| {
        let mut config = exact(
            [20.0, 60.0, 100.0, 140.0, 180.0, 120.0, 80.0, 40.0]
                .iter()
                .map(|&a| hold(a, 70.0, 1.0))
                .collect(),
        );
        config.sensors.error_scale = NonNegative::constant(1.0);
        for spec in config.sensors.specs_mut() {
            spec.noise_sd = NonNegative::ZERO;
            spec.gain = Some(softleg_units::Finite::ZERO);
            spec.offset = Some(softleg_units::Finite::ZERO);
            spec.drift_per_s = Some(softleg_units::Finite::ZERO);
        }
        config.sensors.flow_dm3_s.drift_per_s = Some(softleg_units::Finite::constant(1e-4));
        config.reanchor_when_vented = reanchor;
        let run = run_bench(&config).unwrap();
        let last = (run.log.rows.last().unwrap(), run.truth.last().unwrap());
        (
            last.0.mass_g - last.1.mass_kg * 1e3,
            run.truth.last().unwrap().time_s,
        )
    };
    let (free_running_g, duration_s) = drifting(false);
    let (anchored_g, _) = drifting(true);
    // Without: the drift integrates to drift * T^2 / 2 of line volume, at a line density
    // between a vented bag's (1.18 g/dm3) and the cap's (2.03 g/dm3 at 72 kPa gauge): the
    // independent bounds the log's error must lie within.
    let volume_dm3 = 1e-4 * duration_s * duration_s / 2.0;
    let (low_g, high_g) = (1.18 * volume_dm3, 2.03 * volume_dm3);
    assert!(
        free_running_g > low_g && free_running_g < high_g,
        "free-running error {free_running_g} g, outside {low_g}..{high_g} g over {duration_s} s"
    );
    // With: only the last hold's share of the drift is left.
    assert!(
        anchored_g.abs() < 0.2 * low_g,
        "anchored error {anchored_g} g"
    );
}
