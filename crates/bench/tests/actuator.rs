//! The surrogate's physics: virtual-work consistency, monotonic trends over the confidence box,
//! and robust inversion with errors (not NaN) outside its domain.

use proptest::prelude::*;
use softleg_bench::{Actuator, GasConditions};

fn model() -> Actuator {
    Actuator::default_calibrated()
}

const GAS: GasConditions = GasConditions {
    temp_k: 298.15,
    p_atm_pa: 101_325.0,
};

#[test]
fn maxwell_relation_dtau_dp_equals_dv_dtheta() {
    let a = model();
    for angle_deg in [30.0, 45.0, 60.0, 90.0, 120.0, 157.1, 180.0] {
        for p_kpa in [-20.0, 0.5, 5.0, 20.0, 40.0, 72.0] {
            let (th, p) = (f64::to_radians(angle_deg), p_kpa * 1e3);
            let (dth, dp) = (1e-5, 1e-2);
            let dtau_dp = (a.torque_nm(th, p + dp) - a.torque_nm(th, p - dp)) / (2.0 * dp);
            let dv_dth = (a.volume_m3(th + dth, p) - a.volume_m3(th - dth, p)) / (2.0 * dth);
            let rel = (dtau_dp - dv_dth).abs() / dv_dth.abs();
            assert!(
                rel < 1e-5,
                "at {angle_deg} deg, {p_kpa} kPa: dtau/dP {dtau_dp:e} vs dV/dtheta {dv_dth:e}"
            );
        }
    }
}

/// Work done on the gas minus work done by the lever, around a closed path in (theta, P).
fn loop_work(a: &Actuator, path: impl Fn(f64) -> (f64, f64), steps: usize) -> (f64, f64) {
    let mut net = 0.0;
    let mut gross = 0.0;
    for i in 0..steps {
        let (s0, s1) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
        let ((th0, p0), (th1, p1)) = (path(s0), path(s1));
        let p_mid = 0.5 * (p0 + p1);
        let tau_mid = 0.5 * (a.torque_nm(th0, p0) + a.torque_nm(th1, p1));
        let gas_in = p_mid * (a.volume_m3(th1, p1) - a.volume_m3(th0, p0));
        let lever_out = tau_mid * (th1 - th0);
        net += gas_in - lever_out;
        gross += gas_in.abs() + lever_out.abs();
    }
    (net, gross)
}

#[test]
fn no_net_work_around_a_closed_cycle() {
    let a = model();
    // An inflate-open-deflate-close cycle, as a smooth loop through most of the box.
    let ellipse = |s: f64| {
        let phi = std::f64::consts::TAU * s;
        (
            f64::to_radians(100.0 + 60.0 * phi.cos()),
            36e3 + 30e3 * phi.sin(),
        )
    };
    let (net, gross) = loop_work(&a, ellipse, 20_000);
    assert!(gross > 10.0, "the loop must exchange real work: {gross} J");
    assert!(net.abs() < 1e-6 * gross, "net {net} J of {gross} J");
    // The check has teeth: an extra torque that is no derivative of an energy breaks it.
    let (net_bad, _) = {
        let mut net = 0.0;
        let steps = 20_000;
        for i in 0..steps {
            let ((th0, p0), (th1, p1)) = (
                ellipse(i as f64 / steps as f64),
                ellipse((i + 1) as f64 / steps as f64),
            );
            let spurious = 1e-4 * 0.5 * (p0 + p1); // a torque term in P alone
            net -= spurious * (th1 - th0);
        }
        (net, ())
    };
    assert!(net_bad.abs() > 1e3 * net.abs().max(1e-9));
}

#[test]
fn trends_the_paper_reports_hold_over_the_feasible_box() {
    let a = model();
    let angles: Vec<f64> = (0..=150)
        .map(|k| f64::to_radians(30.0 + k as f64))
        .collect();
    let pressures: Vec<f64> = (0..=144).map(|k| 500.0 * k as f64).collect(); // 0..72 kPa
    let mut feasible = 0;
    for &th in &angles {
        let mut last: Option<(f64, f64)> = None; // (mass, torque) at the previous pressure
        for &p in &pressures {
            let tau = a.torque_nm(th, p);
            let m = a.mass_kg(th, p, GAS);
            if (0.0..=80.0).contains(&tau) {
                feasible += 1;
                if let Some((m0, tau0)) = last {
                    assert!(
                        m > m0,
                        "at {:.0} deg mass must rise with pressure",
                        th.to_degrees()
                    );
                    assert!(
                        tau > tau0,
                        "at {:.0} deg torque must rise with pressure",
                        th.to_degrees()
                    );
                    // Continuity on this grid: a 0.5 kPa step moves the torque by under 2.5 N m and the mass by 3 %.
                    assert!(
                        tau - tau0 < 2.5 && m - m0 < 0.03 * m,
                        "jump at {:.0} deg, {p} Pa: torque {tau0} -> {tau}, mass {m0} -> {m}",
                        th.to_degrees()
                    );
                }
                last = Some((m, tau));
            }
        }
    }
    assert!(
        feasible > 10_000,
        "the feasible part of the box was barely sampled: {feasible}"
    );
    // With no load the angle grows with the air mass (the free states).
    let free: Vec<f64> = angles
        .iter()
        .map(|&th| a.equilibrium(th, 0.0, GAS).unwrap().mass_kg)
        .collect();
    assert!(
        free.windows(2).all(|w| w[1] > w[0]),
        "free mass must rise with angle"
    );
    // At fixed torque, opening further needs more air (the ankle's 60 -> 86 deg at 21.2 N m).
    let held: Vec<f64> = angles
        .iter()
        .map(|&th| a.equilibrium(th, 21.2, GAS).unwrap().mass_kg)
        .collect();
    assert!(held.windows(2).all(|w| w[1] > w[0]));
}

#[test]
fn outside_the_domain_is_an_error_not_a_nan() {
    let a = model();
    let th = f64::to_radians(60.0);
    assert!(a.state(-1e-3, th, GAS).is_err());
    assert!(a.state(0.0, th, GAS).is_err());
    assert!(a.state(f64::NAN, th, GAS).is_err());
    assert!(a.state(1e-3, f64::to_radians(200.0), GAS).is_err());
    assert!(a.state(1e-3, 0.0, GAS).is_err());
    assert!(
        a.state(1.0, th, GAS).is_err(),
        "a kilogram of air is far past the burst pressure"
    );
    assert!(
        a.state(
            1e-3,
            th,
            GasConditions {
                temp_k: -1.0,
                ..GAS
            }
        )
        .is_err()
    );
    assert!(a.equilibrium(th, 1e6, GAS).is_err());
    assert!(a.equilibrium(th, f64::INFINITY, GAS).is_err());
    let err = a.state(1e-3, f64::to_radians(200.0), GAS).unwrap_err();
    assert!(
        matches!(err, softleg_bench::BenchError::OutOfDomain(softleg_bench::DomainError::Angle { angle_deg }) if (angle_deg - 200.0).abs() < 1e-9),
        "{err:?}"
    );
    let msg = std::error::Error::source(&err).map(ToString::to_string);
    assert!(msg.is_some_and(|m| m.contains("bending angle")), "{err}");
}

proptest! {
    /// The state function inverts the mass: pressure from (mass, angle) is the pressure the mass came from.
    #[test]
    fn state_inverts_mass(angle_deg in 5.0..180.0f64, p_kpa in -60.0..140.0f64, temp_c in 0.0..50.0f64) {
        let a = model();
        let gas = GasConditions { temp_k: temp_c + 273.15, ..GAS };
        let th = angle_deg.to_radians();
        let m = a.mass_kg(th, p_kpa * 1e3, gas);
        let s = a.state(m, th, gas).unwrap();
        prop_assert!((s.p_gauge_pa - p_kpa * 1e3).abs() < 1e-6 * (1.0 + (p_kpa * 1e3).abs()));
        prop_assert!((s.torque_nm - a.torque_nm(th, p_kpa * 1e3)).abs() < 1e-6);
        // And the equilibrium at that torque is the same state.
        let e = a.equilibrium(th, s.torque_nm, gas).unwrap();
        prop_assert!((e.mass_kg - m).abs() < 1e-9 * m.max(1e-6));
    }
}
