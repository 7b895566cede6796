//! The paper-mode mechanics and a run's bookkeeping against independent answers.
#![allow(clippy::unwrap_used)]

use softleg_bench::sensors::LineSensors;
use softleg_scenario::Scenario;
use softleg_scenario::mechanics::{ClosedFormJoint, LoadLaw};
use softleg_units::{Finite, NonNegative, Positive};

fn ankle(payload_kg: f64, c: f64, k: f64) -> ClosedFormJoint {
    ClosedFormJoint {
        law: LoadLaw::Ankle,
        payload_kg,
        damping_nm_s_per_rad: c,
        stiffness_nm_per_rad: k,
        stop_rad: 0.0,
        upper_stop_rad: std::f64::consts::PI,
        load_range_rad: None,
        theta_rad: 1.0,
        omega_rad_s: 0.0,
    }
}

#[test]
fn a_constant_drive_gives_the_exact_first_order_velocity() {
    // J w' + c w = F with J = W x1^2, F = tau - 9.8 W x1: w(t) = F/c (1 - exp(-c t / J)).
    let mut j = ankle(45.0, 1.0, 0.0);
    let inertia = j.inertia_kg_m2();
    let drive = 30.0 - j.load_nm();
    let dt = 1e-5;
    for _ in 0..20_000 {
        j.step(30.0, dt);
    }
    let t: f64 = 0.2;
    let exact_w = drive / 1.0 * (1.0 - (-t / inertia).exp());
    assert!(
        (j.omega_rad_s - exact_w).abs() < 1e-3 * exact_w,
        "{} vs {exact_w}",
        j.omega_rad_s
    );
    let exact_theta = 1.0 + drive * (t - inertia * (1.0 - (-t / inertia).exp()));
    assert!((j.theta_rad - exact_theta).abs() < 1e-3 * (exact_theta - 1.0));
}

#[test]
fn with_no_inertia_the_motion_is_first_order_and_stable_at_any_step() {
    // The knee's inertia vanishes at 157.1 deg; with J = 0 the step must stay stable and give
    // c theta' = F - k theta, whose solution relaxes to F/k.
    let mut j = ankle(0.0, 2.5, 20.0);
    let (f, c, k) = (10.0, 2.5, 20.0);
    let theta0 = j.theta_rad;
    for dt in [1e-3, 0.05, 1.0] {
        let mut jj = j.clone();
        for _ in 0..(2.0 / dt) as usize {
            jj.step(f, dt);
        }
        assert!(jj.theta_rad.is_finite() && (jj.theta_rad - f / k).abs() < (theta0 - f / k).abs());
    }
    let dt = 1e-5;
    for _ in 0..10_000 {
        j.step(f, dt);
    }
    let exact = f / k + (theta0 - f / k) * (-k / c * 0.1f64).exp();
    assert!(
        (j.theta_rad - exact).abs() < 1e-4,
        "{} vs {exact}",
        j.theta_rad
    );
}

#[test]
fn the_stop_holds_a_joint_whose_torque_is_below_its_load() {
    let mut j = ankle(45.0, 1.0, 0.0);
    j.stop_rad = 1.0;
    for _ in 0..1000 {
        j.step(0.5 * j.load_nm(), 1e-3);
    }
    assert_eq!(j.theta_rad, 1.0);
    assert_eq!(j.omega_rad_s, 0.0);
}

fn knee(theta_deg: f64, load_range_deg: Option<(f64, f64)>) -> ClosedFormJoint {
    ClosedFormJoint {
        law: LoadLaw::Knee,
        load_range_rad: load_range_deg.map(|(lo, hi)| (lo.to_radians(), hi.to_radians())),
        theta_rad: theta_deg.to_radians(),
        ..ankle(45.0, 2.5, 0.02)
    }
}

#[test]
fn past_its_range_the_knee_load_keeps_its_value_at_the_range_end() {
    // Eq. 26-29 through Eq. 25, evaluated here from the formulas: at 170 deg the load has
    // reversed; held to the range 40-157.1 deg it is the load at 157.1 deg (about zero), and so
    // is the inertia. Inside the range the formulas stand.
    let formula = |deg: f64| {
        let beta = (0.188 * (deg - 40.0) + 60.0).to_radians();
        let arm = 0.344 * beta.cos() - 0.048;
        (9.8 * 45.0 * arm, 45.0 * arm * arm)
    };
    let (load_170, inertia_170) = formula(170.0);
    let (load_end, inertia_end) = formula(157.1);
    assert!(load_170 < -5.0);
    let free = knee(170.0, None);
    assert!((free.load_nm() - load_170).abs() < 1e-9);
    assert!((free.inertia_kg_m2() - inertia_170).abs() < 1e-12);
    let held = knee(170.0, Some((40.0, 157.1)));
    assert!((held.load_nm() - load_end).abs() < 1e-9);
    assert!(held.load_nm().abs() < 0.1);
    assert!((held.inertia_kg_m2() - inertia_end).abs() < 1e-12);
    let (load_100, _) = formula(100.0);
    assert!((knee(100.0, Some((40.0, 157.1))).load_nm() - load_100).abs() < 1e-9);
}

#[test]
fn the_upper_stop_holds_a_joint_pushed_past_it() {
    let mut j = knee(150.0, None);
    j.upper_stop_rad = 157.1f64.to_radians();
    for _ in 0..1000 {
        j.step(20.0, 1e-3);
    }
    assert_eq!(j.theta_rad, j.upper_stop_rad);
    assert_eq!(j.omega_rad_s, 0.0);
    // Pulled back, it leaves the stop.
    j.step(-20.0, 1e-3);
    assert!(j.theta_rad < j.upper_stop_rad && j.omega_rad_s < 0.0);
}

#[test]
fn a_run_accounts_for_all_its_air() {
    // Inflow, outflow, relief and a leak: start + supplied - drawn - vented - leaked = end.
    for name in ["knee_45kg", "squat_cycles_pid_45kg"] {
        let mut s = Scenario::shipped(name).unwrap();
        s.edit(|f| f.load = softleg_scenario::LoadMode::ClosedForm)
            .unwrap();
        s.edit(|f| f.actuators[0].set_cap_kpa(Positive::constant(40.0)))
            .unwrap();
        s.edit(|f| f.actuators[0].leak_dm3_min_per_kpa = NonNegative::constant(0.05))
            .unwrap();
        let out = s.run().unwrap();
        for (joint, a) in &out.summary.actuators {
            let ledger = a.air_initial_g + a.air_supplied_g
                - a.air_drawn_g
                - a.air_vented_g
                - a.air_leaked_g;
            let mass = out.series.column(&format!("{joint}_mass_g")).unwrap();
            let end = *mass.last().unwrap();
            assert!(
                (ledger - end).abs() < 1e-9,
                "{name}/{joint}: {ledger} vs {end}"
            );
            if joint == "knee" {
                assert!(a.air_vented_g > 0.0 && a.relief_openings > 0, "{a:?}");
                // The relief acts at the start of each physics step: one step of inflow can
                // take the pressure a little over the cap before it vents again (here at most
                // 2 % at 70 dm3/min and 2 ms steps).
                assert!(
                    a.peak_pressure_kpa <= 40.0 * 1.03,
                    "{}",
                    a.peak_pressure_kpa
                );
                assert!(a.air_leaked_g > 0.0);
            }
        }
    }
}

#[test]
fn with_ideal_sensors_the_estimate_follows_the_plant() {
    // The estimator's mass differs from the plant's only by sampling (0.05 s against the
    // physics step), so the estimate error stays small on the ankle scenario.
    let mut s = Scenario::shipped("ankle_45kg").unwrap();
    s.edit(|f| {
        f.load = softleg_scenario::LoadMode::ClosedForm;
        f.sensors = LineSensors::ideal();
    })
    .unwrap();
    let out = s.run().unwrap();
    let m = out.series.column("ankle_mass_g").unwrap();
    let m_hat = out.series.column("ankle_mass_estimate_g").unwrap();
    let worst = m
        .iter()
        .zip(&m_hat)
        .map(|(a, b)| (a - b).abs() / a)
        .fold(0.0, f64::max);
    assert!(worst < 0.01, "mass estimate off by {:.3} %", worst * 100.0);
    // An untared pressure offset makes it worse: the test can fail.
    s.edit(|f| {
        f.sensors.p_gauge_kpa.offset = Some(Finite::constant(3.0));
        f.sensors.tare_samples = 0;
    })
    .unwrap();
    let biased = s.run().unwrap();
    let a0 = &out.summary.actuators["ankle"];
    let a1 = &biased.summary.actuators["ankle"];
    assert!(
        a1.rms_estimate_error_deg > 2.0 * a0.rms_estimate_error_deg,
        "{a0:?} {a1:?}"
    );
}

/// The start squat's holding torques (the pre-run strength check): at a fixed posture statics
/// is linear in the payload (the segments' share is the intercept; the balanced hip moves a
/// little), the strength there does not depend on it, and the hip's part crosses
/// `NEAR_STRENGTH` between the payloads the shipped sweep completes (45 kg) and does not
/// (52.5 kg).
#[test]
fn the_start_squat_s_holding_torques_grow_linearly_with_the_payload() {
    let demands = |p: f64| {
        let mut s = softleg_scenario::Scenario::shipped("squat_to_stand_45kg").unwrap();
        s.edit(|f| f.payload_kg = softleg_units::NonNegative::constant(p))
            .unwrap();
        s.hold_demands().unwrap()
    };
    let (d30, d60, d90) = (demands(30.0), demands(60.0), demands(90.0));
    assert_eq!(d30.len(), 3);
    for k in 0..3 {
        let (a, b, c) = (d30[k].holding_nm, d60[k].holding_nm, d90[k].holding_nm);
        // Equal steps of payload, equal steps of torque (the balance moves the hip a little).
        assert!(
            ((c - b) - (b - a)).abs() < 0.02 * (c - a),
            "{}: {a} {b} {c}",
            d30[k].joint
        );
        // The strength at the squat does not depend on the payload.
        assert_eq!(d30[k].strength_nm, d90[k].strength_nm);
    }
    let hip =
        |d: &[softleg_scenario::HoldDemand]| d.iter().find(|d| d.joint == "hip").unwrap().ratio();
    assert!(hip(&demands(45.0)) < softleg_scenario::NEAR_STRENGTH);
    assert!(hip(&demands(52.5)) > softleg_scenario::NEAR_STRENGTH);
    assert!(hip(&d90) > 1.0);
}
