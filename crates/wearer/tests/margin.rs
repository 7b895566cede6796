//! The stability margins of a joint's delayed feedback loop: analytic cases, and the margins
//! checked against an independent time-domain simulation on both sides of each limit.

// The fixtures are valid loops: a helper failing to analyse or simulate one fails the test.
#![allow(clippy::unwrap_used)]

use softleg_wearer::margin::{DelayedLoop, MarginError, Margins};

/// A loop on a pure inertia: no intrinsic damping or stiffness, no gravity.
fn inertia(inertia_kg_m2: f64, kp: f64, kd: f64, delay_s: f64) -> DelayedLoop {
    DelayedLoop {
        inertia_kg_m2,
        damping_nm_s_per_rad: 0.0,
        stiffness_nm_per_rad: 0.0,
        gravity_stiffness_nm_per_rad: 0.0,
        kp_nm_per_rad: kp,
        kd_nm_s_per_rad: kd,
        ki_nm_per_rad_s: 0.0,
        delay_s,
    }
}

/// A knee held against gravity with a 100 ms reflex delay: gravity's toppling stiffness is
/// twice the intrinsic stiffness, so the open loop has one unstable pole.
fn knee() -> DelayedLoop {
    DelayedLoop {
        inertia_kg_m2: 1.5,
        damping_nm_s_per_rad: 5.0,
        stiffness_nm_per_rad: 50.0,
        gravity_stiffness_nm_per_rad: 100.0,
        kp_nm_per_rad: 90.0,
        kd_nm_s_per_rad: 10.0,
        ki_nm_per_rad_s: 0.0,
        delay_s: 0.1,
    }
}

/// Initial deviation of every simulated run, rad.
const Q0: f64 = 0.01;
/// Length of a simulated run, s (a run closer to a limit is longer), and its step (the
/// verdicts are the same at a tenth of it).
const DURATION_S: f64 = 40.0;
const DT_S: f64 = 1e-3;

/// The largest |q| over the last quarter of a run from `Q0`, relative to `Q0`.
fn late_peak_over(l: &DelayedLoop, gain_factor: f64, duration_s: f64) -> f64 {
    let q = l.simulate(gain_factor, Q0, duration_s, DT_S).unwrap();
    assert_eq!(q.len(), (duration_s / DT_S).round() as usize + 1);
    assert_eq!(q[0], Q0);
    let tail = &q[q.len() * 3 / 4..];
    tail.iter().fold(0.0_f64, |m, x| m.max(x.abs())) / Q0
}

fn late_peak(l: &DelayedLoop, gain_factor: f64) -> f64 {
    late_peak_over(l, gain_factor, DURATION_S)
}

fn assert_decays(l: &DelayedLoop, gain_factor: f64, what: &str) {
    let peak = late_peak(l, gain_factor);
    eprintln!("{what}: late peak {peak:.3e} x q0");
    assert!(peak < 1.0, "{what}: late peak {peak} x q0, expected decay");
}

fn assert_grows(l: &DelayedLoop, gain_factor: f64, what: &str) {
    let peak = late_peak(l, gain_factor);
    eprintln!("{what}: late peak {peak:.3e} x q0");
    assert!(peak > 1.0, "{what}: late peak {peak} x q0, expected growth");
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

/// The gain crossover of `kp + kd s` over `I s²`: `I² ω⁴ = kp² + kd² ω²`.
fn inertia_crossover(i: f64, kp: f64, kd: f64) -> f64 {
    ((kd * kd + (kd.powi(4) + 4.0 * i * i * kp * kp).sqrt()) / (2.0 * i * i)).sqrt()
}

#[test]
fn pd_on_an_inertia_without_delay_is_stable_at_any_gain() {
    for (i, kp, kd) in [(1.0, 100.0, 20.0), (2.0, 1.0, 0.1), (0.05, 1e4, 1.0)] {
        let m = inertia(i, kp, kd, 0.0).margins().unwrap();
        assert!(m.stable, "{m:?}");
        assert_eq!(m.gain_margin, None, "{m:?}");
        assert_eq!(m.gain_margin_lower, None, "{m:?}");
        assert_eq!(m.closed_loop_unstable_roots, 0);
        // The double pole at s = 0 is on the axis.
        assert_eq!(m.open_loop_unstable_poles, 2);
        // Without delay the phase margin is the PD's lead at crossover, and the delay margin
        // that lead over the crossover frequency.
        let wc = inertia_crossover(i, kp, kd);
        let lead = (kd * wc / kp).atan();
        assert!(close(m.crossover_rad_s.unwrap(), wc, 1e-9), "{m:?} vs {wc}");
        assert!(close(m.phase_margin_deg.unwrap(), lead.to_degrees(), 1e-9));
        assert!(close(m.delay_margin_s.unwrap(), lead / wc, 1e-9));
    }
}

#[test]
fn delayed_pd_on_an_inertia_matches_the_analytic_crossover() {
    let (i, kp, kd, d) = (1.0, 100.0, 20.0, 0.05);
    let l = inertia(i, kp, kd, d);
    let m = l.margins().unwrap();
    let wc = inertia_crossover(i, kp, kd);
    let pm = (kd * wc / kp).atan() - wc * d;
    eprintln!(
        "{m:?}; analytic crossover {wc} rad/s, phase margin {} deg",
        pm.to_degrees()
    );
    assert!(pm > 0.0);
    assert!(m.stable, "{m:?}");
    assert!(close(m.crossover_rad_s.unwrap(), wc, 1e-9));
    assert!(close(m.phase_margin_deg.unwrap(), pm.to_degrees(), 1e-9));
    assert!(close(m.delay_margin_s.unwrap(), pm / wc, 1e-9));
    // A delay has a gain limit, and the simulation agrees with it and with the delay margin.
    let upper = m.gain_margin.unwrap();
    assert!(upper > 1.0 && upper < 10.0, "{m:?}");
    assert_eq!(m.gain_margin_lower, None);
    assert_decays(&l, 0.95 * upper, "inertia, 0.95 x gain margin");
    assert_grows(&l, 1.05 * upper, "inertia, 1.05 x gain margin");
    let dm = m.delay_margin_s.unwrap();
    assert_decays(
        &inertia(i, kp, kd, d + 0.9 * dm),
        1.0,
        "inertia, 0.9 x delay margin",
    );
    assert_grows(
        &inertia(i, kp, kd, d + 1.1 * dm),
        1.0,
        "inertia, 1.1 x delay margin",
    );
}

#[test]
fn delayed_p_on_an_inertia_is_never_stable() {
    // I q'' = -kp q(t - d): marginal without delay (roots at ±10j, counted as on the axis),
    // unstable with any. A pair of roots crosses into the right half-plane at ±10j each time
    // the delay passes a multiple of 2π/10 s.
    for (d, roots) in [
        (0.0, 2),
        (1e-3, 2),
        (0.01, 2),
        (0.1, 2),
        (0.5, 2),
        (1.0, 4),
        (2.0, 8),
    ] {
        let m = inertia(1.0, 100.0, 0.0, d).margins().unwrap();
        assert!(!m.stable, "d = {d}: {m:?}");
        assert_eq!(m.closed_loop_unstable_roots, roots, "d = {d}: {m:?}");
        assert_eq!((m.gain_margin, m.delay_margin_s), (None, None));
    }
    assert_grows(
        &inertia(1.0, 100.0, 0.0, 0.01),
        1.0,
        "delayed P on an inertia",
    );
}

fn knee_margins() -> Margins {
    let m = knee().margins().unwrap();
    eprintln!("knee: {m:?}");
    m
}

#[test]
fn the_knee_is_stable_between_two_gain_limits() {
    let m = knee_margins();
    assert!(m.stable);
    // Gravity topples the open loop: one unstable pole, which the Nyquist plot encircles.
    assert_eq!(m.open_loop_unstable_poles, 1);
    assert_eq!(m.closed_loop_unstable_roots, 0);
    let upper = m.gain_margin.unwrap();
    assert!(upper > 1.2 && upper < 5.0, "{m:?}");
    // Below the lower limit the static stiffness kp g + k_i - k_g is negative.
    let lower = m.gain_margin_lower.unwrap();
    assert!(close(lower, 50.0 / 90.0, 1e-9), "{m:?}");
    let l = knee();
    assert_decays(&l, 0.95 * upper, "knee, 0.95 x gain margin");
    assert_grows(&l, 1.05 * upper, "knee, 1.05 x gain margin");
    assert_decays(&l, 1.05 * lower, "knee, 1.05 x lower gain margin");
    assert_grows(&l, 0.95 * lower, "knee, 0.95 x lower gain margin");
}

#[test]
fn the_knee_tolerates_its_delay_margin() {
    let m = knee_margins();
    let dm = m.delay_margin_s.unwrap();
    assert!(dm > 0.0 && dm < knee().delay_s, "{m:?}");
    let with_delay = |extra: f64| DelayedLoop {
        delay_s: knee().delay_s + extra * dm,
        ..knee()
    };
    assert_decays(&with_delay(0.9), 1.0, "knee, 0.9 x delay margin");
    assert_grows(&with_delay(1.1), 1.0, "knee, 1.1 x delay margin");
    // The margins agree with themselves: inside the delay margin stable, outside not.
    assert!(with_delay(0.9).margins().unwrap().stable);
    assert!(!with_delay(1.1).margins().unwrap().stable);
}

#[test]
fn the_knee_limits_hold_to_one_percent() {
    let m = knee_margins();
    let (upper, lower) = (m.gain_margin.unwrap(), m.gain_margin_lower.unwrap());
    let dm = m.delay_margin_s.unwrap();
    let with_delay = |extra: f64| DelayedLoop {
        delay_s: knee().delay_s + extra * dm,
        ..knee()
    };
    let peak = |l: &DelayedLoop, g: f64| late_peak_over(l, g, 100.0);
    let inside = [
        peak(&knee(), 0.99 * upper),
        peak(&knee(), 1.01 * lower),
        peak(&with_delay(0.99), 1.0),
    ];
    let outside = [
        peak(&knee(), 1.01 * upper),
        peak(&knee(), 0.99 * lower),
        peak(&with_delay(1.01), 1.0),
    ];
    eprintln!("knee at 1% inside its limits: {inside:?}; outside: {outside:?}");
    assert!(inside.iter().all(|&p| p < 1.0), "{inside:?}");
    assert!(outside.iter().all(|&p| p > 1.0), "{outside:?}");
}

#[test]
fn an_integral_gain_is_part_of_the_gain_factor() {
    let l = DelayedLoop {
        ki_nm_per_rad_s: 20.0,
        ..knee()
    };
    let m = l.margins().unwrap();
    eprintln!("knee with ki: {m:?}");
    assert!(m.stable, "{m:?}");
    // The integrator's pole at s = 0 is on the axis, the toppling one right of it.
    assert_eq!(m.open_loop_unstable_poles, 2);
    let (upper, lower) = (m.gain_margin.unwrap(), m.gain_margin_lower.unwrap());
    assert_decays(&l, 0.95 * upper, "knee with ki, 0.95 x gain margin");
    assert_grows(&l, 1.05 * upper, "knee with ki, 1.05 x gain margin");
    assert_decays(&l, 1.05 * lower, "knee with ki, 1.05 x lower gain margin");
    assert_grows(&l, 0.95 * lower, "knee with ki, 0.95 x lower gain margin");
}

#[test]
fn bad_fields_are_named() {
    let cases: [(DelayedLoop, &str); 5] = [
        (
            DelayedLoop {
                inertia_kg_m2: 0.0,
                ..knee()
            },
            "inertia_kg_m2",
        ),
        (
            DelayedLoop {
                inertia_kg_m2: f64::NAN,
                ..knee()
            },
            "inertia_kg_m2",
        ),
        (
            DelayedLoop {
                delay_s: -0.01,
                ..knee()
            },
            "delay_s",
        ),
        (
            DelayedLoop {
                kd_nm_s_per_rad: f64::INFINITY,
                ..knee()
            },
            "kd_nm_s_per_rad",
        ),
        (
            DelayedLoop {
                gravity_stiffness_nm_per_rad: f64::NAN,
                ..knee()
            },
            "gravity_stiffness_nm_per_rad",
        ),
    ];
    for (l, field) in cases {
        let err = l.margins().unwrap_err();
        assert!(err.to_string().contains(field), "{err}");
        let sim_err = l.simulate(1.0, Q0, 1.0, DT_S).unwrap_err();
        assert_eq!(sim_err.to_string(), err.to_string());
    }
    let l = knee();
    assert_eq!(
        l.simulate(1.0, Q0, 1.0, 0.0).unwrap_err(),
        MarginError::Step(0.0)
    );
    assert_eq!(
        l.simulate(1.0, Q0, -1.0, DT_S).unwrap_err(),
        MarginError::Duration(-1.0)
    );
    assert!(
        l.simulate(f64::NAN, Q0, 1.0, DT_S)
            .unwrap_err()
            .to_string()
            .contains("gain_factor")
    );
    assert!(matches!(
        l.simulate(1.0, Q0, 1e9, 1e-6),
        Err(MarginError::TooManySteps { .. })
    ));
}

#[test]
fn odd_loops_answer_without_panicking() {
    let values: [f64; 5] = [0.0, -3.0, 1e-9, 7.0, 1e9];
    for &a in &values {
        for &b in &values {
            for (ki, d) in [(0.0, 0.0), (a, 0.02), (b, 1e-7), (0.0, 2.0)] {
                let l = DelayedLoop {
                    inertia_kg_m2: 1e-3 + a.abs(),
                    damping_nm_s_per_rad: b,
                    stiffness_nm_per_rad: a,
                    gravity_stiffness_nm_per_rad: b,
                    kp_nm_per_rad: a,
                    kd_nm_s_per_rad: b,
                    ki_nm_per_rad_s: ki,
                    delay_s: d,
                };
                if let Ok(m) = l.margins() {
                    if m.stable {
                        assert_eq!(m.closed_loop_unstable_roots, 0, "{l:?}: {m:?}");
                        assert!(m.gain_margin.is_none_or(|g| g > 1.0), "{l:?}: {m:?}");
                        assert!(m.gain_margin_lower.is_none_or(|g| g < 1.0), "{l:?}: {m:?}");
                        assert!(m.delay_margin_s.is_none_or(|t| t >= 0.0), "{l:?}: {m:?}");
                    } else {
                        assert_eq!(m.gain_margin, None, "{l:?}: {m:?}");
                    }
                }
                let q = l.simulate(1.0, Q0, 0.01, 1e-3).unwrap();
                assert_eq!(q.len(), 11);
            }
        }
    }
}
