//! Issue 16: the paper's knee run (Sec. 4.4, Fig. 10) reports the knee held at 157.1 deg, its
//! zero-load posture, with no torque. This file holds why none of the readings of the paper's
//! model we tried does that, and what each paper-mode option does instead.
//!
//! The argument, with the shipped nets and the paper's loads, `c` and `k`:
//!
//! - Take `x` (rad), the knee's deviation from a state in which the bag holds it still (its
//!   torque equal to the load plus `k theta`). At fixed air mass, `J x'' + c x' = s x`, where `s`
//!   is how much faster the load falls with the angle than the bag's torque does. Up to about
//!   112 deg the bag is the stiffer (`s < 0`). Past it the load falls faster, and at 157.1 deg,
//!   where `J` is all but zero, the pole `a = s / c` is about 8.4 /s.
//! - The PID acts on flow, so the mass is an integrator, and the valve delays it by `T = 0.2 s`.
//!   At frequency `w` (rad/s) the open loop's phase adds up as:
//!   - -90 deg from the integrator;
//!   - -180 deg + atan(w / a) from the unstable pole;
//!   - -w T from the delay;
//!   - at most +90 deg of lead from the PID.
//!
//!   The Nyquist criterion needs one counter-clockwise turn around -1. That needs the phase
//!   above -180 deg somewhere, so `atan(w / a) > w T` for some `w`, which holds only if
//!   `a T < 1`. At 155.1-157.1 deg `a T` is 1.6-1.7. So no gains of any PID hold the linearised
//!   knee there, whether the bag pushes only or pulls too. This is a limit on PIDs: a controller
//!   that predicts across the delay is not bound by it.
//! - [`softleg_wearer::margin`]'s root count confirms the bound over a grid of gains. As a
//!   control, it finds stable gains once `c` is raised so that `a T` is 0.2.
//! - The runs agree: every reading below leaves 157.1 deg, except the stop at the range's end.
//!   That one holds the angle by construction, and so keeps the air the bag arrived with.
#![allow(clippy::unwrap_used)]

use std::f64::consts::PI;
use std::sync::Arc;

use softleg_actuator::{Prediction, TorqueSign};
use softleg_bench::actuator::GasConditions;
use softleg_bench::solve::{Ends, Method, increasing_root};
use softleg_leg::paper;
use softleg_nets::Net;
use softleg_pneumatics::gas::density_kg_m3;
use softleg_scenario::{ActuatorSummary, LoadMode, RunOutput, Scenario, ScenarioFile};
use softleg_units::convert::{deg_to_rad, dm3_min_to_m3_s, kpa_to_pa};
use softleg_units::{BendingDeg, NonNegative, Positive};
use softleg_wearer::margin::DelayedLoop;

/// The paper's knee run: 45 kg on one leg, c and k of Sec. 4.4, the valve's transport delay.
const PAYLOAD_KG: f64 = 45.0;
const DAMPING_NM_S_PER_RAD: f64 = 2.5;
const STIFFNESS_NM_PER_RAD: f64 = 0.02;
const VALVE_DELAY_S: f64 = 0.2;
/// The paper's final knee angle, which it calls the zero-load posture (the formula's load is
/// zero at 156.9 deg).
const PAPER_FINAL_DEG: f64 = 157.1;
/// One dm^3/min per degree in m^3/s per radian.
const DM3_MIN_PER_DEG: f64 = dm3_min_to_m3_s(1.0) / deg_to_rad(1.0);

struct Nets {
    a: Arc<Net>,
    b: Arc<Net>,
}

impl Nets {
    fn shipped() -> Nets {
        let assets = Scenario::shipped("knee_45kg").unwrap().assets().unwrap();
        Nets {
            a: assets.net_a.net.clone(),
            b: assets.net_b.net.clone(),
        }
    }

    fn pressure_kpa(&self, mass_g: f64, angle_deg: f64) -> f64 {
        self.a.eval1(&[mass_g, angle_deg]).unwrap()
    }

    /// The plant's torque, N m: Net_B at Net_A's pressure.
    fn torque_nm(&self, mass_g: f64, angle_deg: f64) -> f64 {
        let p = self.pressure_kpa(mass_g, angle_deg);
        self.b.eval1(&[mass_g, p]).unwrap()
    }

    /// What the bag must give to hold the knee still at `angle_deg`: the load and `k theta`.
    fn holding_torque_nm(angle_deg: f64) -> f64 {
        let load = paper::knee_load_nm(PAYLOAD_KG, paper::coupled_ankle_deg(angle_deg));
        load + STIFFNESS_NM_PER_RAD * angle_deg.to_radians()
    }

    /// The mass that holds the knee still at `angle_deg`, by bisection over Net_A's masses there.
    fn holding_mass_g(&self, angle_deg: f64) -> f64 {
        // Over the masses Net_A's data cover at this angle (its hull's chord there).
        let range = &self.a.inputs()[0];
        let span = self
            .a
            .hull()
            .and_then(|h| h.chord_at(angle_deg))
            .unwrap_or([range.min, range.max]);
        let need = Self::holding_torque_nm(angle_deg);
        let excess = |m_g: f64| Ok::<_, ()>(self.torque_nm(m_g, angle_deg) - need);
        let mass_g = increasing_root(excess, span, Ends::Refuse, Method::bisection(60)).unwrap();
        let miss = self.torque_nm(mass_g, angle_deg) - need;
        assert!(
            miss.abs() < 0.01,
            "{angle_deg} deg: no holding mass ({miss} N m off)"
        );
        mass_g
    }

    /// The knee linearised about its holding state at `angle_deg` (central differences).
    fn linearise(&self, angle_deg: f64) -> Linear {
        let mass_g = self.holding_mass_g(angle_deg);
        let (dth, dm): (f64, f64) = (0.5, 0.01);
        let per_rad = 1.0 / (2.0 * dth).to_radians();
        let torque_slope = (self.torque_nm(mass_g, angle_deg + dth)
            - self.torque_nm(mass_g, angle_deg - dth))
            * per_rad;
        let hold_slope = (Self::holding_torque_nm(angle_deg + dth)
            - Self::holding_torque_nm(angle_deg - dth))
            * per_rad;
        let per_kg = (self.torque_nm(mass_g + dm, angle_deg)
            - self.torque_nm(mass_g - dm, angle_deg))
            / (2.0 * dm * 1e-3);
        let p_kpa = self.pressure_kpa(mass_g, angle_deg);
        Linear {
            mass_g,
            p_kpa,
            toppling_nm_per_rad: torque_slope - hold_slope,
            torque_per_kg: per_kg,
            inertia_kg_m2: paper::knee_inertia_kg_m2(
                PAYLOAD_KG,
                paper::coupled_ankle_deg(angle_deg),
            ),
            density_kg_m3: {
                let gas = GasConditions::default();
                density_kg_m3(kpa_to_pa(p_kpa) + gas.p_atm_pa, gas.temp_k)
            },
        }
    }
}

/// The knee about a holding state: `J x'' + c x' = s x + tau_M m`, `m' = rho q(t - T)`.
struct Linear {
    mass_g: f64,
    p_kpa: f64,
    /// `s`: the bag's torque slope minus the holding torque's, N m/rad (positive topples).
    toppling_nm_per_rad: f64,
    /// `tau_M`, N m/kg.
    torque_per_kg: f64,
    inertia_kg_m2: f64,
    density_kg_m3: f64,
}

impl Linear {
    /// The fixed-mass knee's unstable pole, 1/s (`None`: stable).
    fn unstable_pole(&self, damping: f64) -> Option<f64> {
        let (j, s) = (self.inertia_kg_m2, self.toppling_nm_per_rad);
        if s <= 0.0 {
            return None;
        }
        Some(if j < 1e-9 {
            s / damping
        } else {
            (-damping + (damping * damping + 4.0 * j * s).sqrt()) / (2.0 * j)
        })
    }

    /// The loop under a PID on the angle (gains in dm^3/min per deg, per deg s, s per deg), in
    /// the margin module's form: the equation differentiated once, `c x'' - s x' =
    /// -tau_M rho (kp x + kd x' + ki int x)(t - T)` (valid where `J` is zero).
    fn loop_with(&self, damping: f64, kp: f64, ki: f64, kd: f64) -> DelayedLoop {
        let g = self.torque_per_kg * self.density_kg_m3 * DM3_MIN_PER_DEG;
        DelayedLoop {
            inertia_kg_m2: damping,
            damping_nm_s_per_rad: -self.toppling_nm_per_rad,
            stiffness_nm_per_rad: 0.0,
            gravity_stiffness_nm_per_rad: 0.0,
            kp_nm_per_rad: g * kp,
            kd_nm_s_per_rad: g * kd,
            ki_nm_per_rad_s: g * ki,
            delay_s: VALVE_DELAY_S,
        }
    }
}

#[test]
fn the_holding_postures_turn_unstable_past_about_112_deg() {
    let nets = Nets::shipped();
    println!("angle deg | holding mass g | pressure kPa | s N m/rad | J kg m2 | pole 1/s | a T");
    for angle in [
        40.0,
        60.0,
        80.0,
        100.0,
        110.0,
        120.0,
        130.0,
        140.0,
        150.0,
        PAPER_FINAL_DEG,
    ] {
        let lin = nets.linearise(angle);
        let pole = lin.unstable_pole(DAMPING_NM_S_PER_RAD);
        println!(
            "{angle:.1} | {:.3} | {:.1} | {:.1} | {:.3} | {} | {}",
            lin.mass_g,
            lin.p_kpa,
            lin.toppling_nm_per_rad,
            lin.inertia_kg_m2,
            pole.map_or("stable".into(), |a| format!("{a:.2}")),
            pole.map_or("-".into(), |a| format!("{:.2}", a * VALVE_DELAY_S)),
        );
    }
    // The bag's torque falls more slowly with the angle than the load does from about 112 deg.
    assert!(nets.linearise(110.0).toppling_nm_per_rad < 0.0);
    assert!(nets.linearise(115.0).toppling_nm_per_rad > 0.0);
    // Within 2 deg below 157.1 deg, where a push-only bag could still rest, no PID holds it.
    for angle in [155.1, 156.1] {
        let a = nets.linearise(angle);
        let pole = a.unstable_pole(DAMPING_NM_S_PER_RAD).unwrap();
        assert!(
            pole * VALVE_DELAY_S > 1.0,
            "{angle} deg: a T = {}",
            pole * VALVE_DELAY_S
        );
    }
    // A push-only bag can hold no angle past 157.0 deg: the formula's load is zero at 156.9 deg
    // and beyond 157.0 its opening pull exceeds k theta, so holding takes a pull.
    assert!(Nets::holding_torque_nm(156.9) > 0.0);
    let at_157 = Nets::holding_torque_nm(PAPER_FINAL_DEG);
    assert!(at_157 < 0.0 && at_157 > -0.1, "{at_157} N m");
    // At 157.1 deg the holding state is all but the bag's free state. The surrogate the nets
    // were fitted on was calibrated to the paper's final point as a free state, so this is a
    // check of the fit (2 % and 6 % here), not evidence about the paper.
    let lin = nets.linearise(PAPER_FINAL_DEG);
    assert!((lin.mass_g / 2.73 - 1.0).abs() < 0.03, "{} g", lin.mass_g);
    assert!((lin.p_kpa / 4.37 - 1.0).abs() < 0.08, "{} kPa", lin.p_kpa);
    let a = lin.unstable_pole(DAMPING_NM_S_PER_RAD).unwrap();
    // The load's inertia vanishes there: J a^2 is under a thousandth of c a, so the loop below
    // may drop it.
    assert!(lin.inertia_kg_m2 * a < 1e-3 * DAMPING_NM_S_PER_RAD);
    assert!(a * VALVE_DELAY_S > 1.0, "a T = {}", a * VALVE_DELAY_S);
}

/// How many PIDs of a log grid (kp 0.01-30 dm^3/min per deg, ki 0-1, kd 0-3) hold the
/// linearised knee at 157.1 deg with damping `c`, by the margin module's root count.
fn stable_pids(lin: &Linear, damping: f64) -> (usize, usize) {
    let kps = [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0];
    let kis = [0.0, 0.01, 0.1, 1.0];
    let kds = [0.0, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0];
    let mut stable = 0;
    let mut total = 0;
    for kp in kps {
        for ki in kis {
            for kd in kds {
                total += 1;
                if lin.loop_with(damping, kp, ki, kd).margins().unwrap().stable {
                    stable += 1;
                }
            }
        }
    }
    (stable, total)
}

#[test]
fn no_pid_holds_the_knee_at_its_zero_load_angle_behind_the_valve_delay() {
    let lin = Nets::shipped().linearise(PAPER_FINAL_DEG);
    let (stable, total) = stable_pids(&lin, DAMPING_NM_S_PER_RAD);
    println!("c = 2.5 N m s/rad: {stable} of {total} PIDs hold 157.1 deg");
    assert_eq!(stable, 0);
    // The control: with eight times the damping, a T is about 0.2 and gains that hold exist.
    let a = lin.unstable_pole(8.0 * DAMPING_NM_S_PER_RAD).unwrap();
    let (stable, total) = stable_pids(&lin, 8.0 * DAMPING_NM_S_PER_RAD);
    println!(
        "c = 20 N m s/rad (a T = {:.2}): {stable} of {total} PIDs hold it",
        a * VALVE_DELAY_S
    );
    assert!(stable > 0);
}

/// The knee run in closed-form mode, edited.
fn knee(edit: impl FnOnce(&mut ScenarioFile)) -> RunOutput {
    let mut s = Scenario::shipped("knee_45kg").unwrap();
    s.edit(|f| {
        f.load = LoadMode::ClosedForm;
        edit(f);
    })
    .unwrap();
    s.run().unwrap()
}

/// The largest distance from 157.1 deg over the run's last 5 s, deg.
fn late_spread_deg(out: &RunOutput) -> f64 {
    let time = out.series.column("time_s").unwrap();
    let angle = out.series.column("knee_angle_deg").unwrap();
    let end = time.last().copied().unwrap();
    time.iter()
        .zip(&angle)
        .filter(|(t, _)| **t >= end - 5.0)
        .map(|(_, a)| (a - PAPER_FINAL_DEG).abs())
        .fold(0.0, f64::max)
}

fn row(name: &str, out: &RunOutput) -> f64 {
    let a: &ActuatorSummary = &out.summary.actuators["knee"];
    let spread = late_spread_deg(out);
    println!(
        "{name} | {:.1} | {spread:.1} | {:.2} s, {:.2} g, {:.1} kPa | {:.1} | {} | {:.2} / {:.2} | {:.0} .. {:.0}",
        a.final_angle_deg,
        a.stage1_end_s.unwrap_or(f64::NAN),
        a.stage1_mass_g.unwrap_or(f64::NAN),
        a.stage1_pressure_kpa.unwrap_or(f64::NAN),
        a.peak_pressure_kpa,
        a.at_target_s.map_or("-".into(), |t| format!("{t:.2}")),
        a.final_mass_g,
        a.final_pressure_kpa,
        a.min_flow_dm3_min,
        a.max_flow_dm3_min,
    );
    spread
}

fn deg(x: f64) -> BendingDeg {
    BendingDeg::new(x).unwrap()
}

#[test]
fn each_reading_of_the_paper_and_what_it_does_to_the_knee() {
    println!(
        "reading | final deg | off 157.1 in the last 5 s | stage 1 | peak kPa | at 157.1 s | final g / kPa | flow dm3/min"
    );
    let shipped = knee(|_| {});
    let signed = knee(|f| f.actuators[0].closed_form.torque = TorqueSign::Signed);
    let held = knee(|f| {
        f.actuators[0].closed_form.load_range_deg = Some([deg(40.0), deg(PAPER_FINAL_DEG)]);
    });
    let held_signed = knee(|f| {
        f.actuators[0].closed_form.load_range_deg = Some([deg(40.0), deg(PAPER_FINAL_DEG)]);
        f.actuators[0].closed_form.torque = TorqueSign::Signed;
    });
    let coarse = knee(|f| f.physics.dt_s = Positive::new(0.05).unwrap());
    let predicted = knee(|f| {
        f.physics.dt_s = Positive::new(0.05).unwrap();
        f.nets.prediction = Prediction::BackwardDifference;
    });
    let per_degree = knee(|f| {
        let spec = &mut f.actuators[0].closed_form;
        spec.damping_nm_s_per_rad = Some(Positive::new(DAMPING_NM_S_PER_RAD * 180.0 / PI).unwrap());
        spec.stiffness_nm_per_rad =
            Some(NonNegative::new(STIFFNESS_NM_PER_RAD * 180.0 / PI).unwrap());
    });
    let stop = knee(|f| f.actuators[0].closed_form.upper_stop_deg = Some(deg(PAPER_FINAL_DEG)));
    let readings = [
        ("as shipped: SI, push-only, the formula's load", &shipped),
        ("torque signed", &signed),
        ("load held at its range's end", &held),
        ("load held and torque signed", &held_signed),
        ("0.05 s step", &coarse),
        ("0.05 s step, backward-difference plant", &predicted),
        ("c and k per degree", &per_degree),
    ];
    for (name, out) in readings {
        let spread = row(name, out);
        // None of these holds the knee within 2 deg of 157.1 deg, as the bound says.
        assert!(spread > 2.0, "{name}: within {spread} deg of 157.1");
    }
    // Signed changes nothing: on the stop the valve drains the bag only to its free state at
    // 180 deg (the run draws no air below the nets' lowest pressure), so it never pulls.
    let column = |out: &RunOutput, name: &str| out.series.column(name).unwrap();
    assert_eq!(
        column(&signed, "knee_angle_deg"),
        column(&shipped, "knee_angle_deg")
    );
    let least = column(&signed, "knee_torque_nm")
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    assert!(least >= 0.0, "signed: {least} N m");
    // Held past 157.1 deg the load lets the knee rest where the bag is free; overfilled, it
    // goes to the stop and stays there.
    assert!(held.summary.actuators["knee"].final_angle_deg > 179.0);
    // Held and signed, the bag pulls the knee off the stop and past 157.1 deg, where the load
    // grips it again: it falls far below (whether it rises again depends on the nets: with the
    // paper-protocol nets it did, with the envelope nets it stays near 78 deg).
    let angle = column(&held_signed, "knee_angle_deg");
    let top = angle.iter().position(|a| *a > 179.0).unwrap();
    let low = (top..angle.len())
        .min_by(|&i, &j| angle[i].total_cmp(&angle[j]))
        .unwrap();
    assert!(angle[low] < 60.0, "fell to {} deg", angle[low]);
    // The paper's step size moves the arrival at 157.1 deg by at most 0.3 s (0.05 s, and 0.25 s
    // with the backward-difference plant, on the shipped nets) and stage 1's pressure by under
    // 7 %.
    let base = &shipped.summary.actuators["knee"];
    for out in [&coarse, &predicted] {
        let a = &out.summary.actuators["knee"];
        assert!((a.at_target_s.unwrap() - base.at_target_s.unwrap()).abs() <= 0.3 + 1e-9);
        let dp = a.stage1_pressure_kpa.unwrap() / base.stage1_pressure_kpa.unwrap() - 1.0;
        assert!(dp.abs() < 0.07, "stage 1 pressure {dp}");
    }
    // Read per degree, the damping is 143 N m s/rad: the full bag cannot open the knee in time.
    let top = per_degree
        .series
        .column("knee_angle_deg")
        .unwrap()
        .into_iter()
        .fold(0.0, f64::max);
    assert!(top < 120.0, "per-degree damping: reached {top} deg");

    // The range's end as a stop holds the angle, and stage 1 and the peak pressure are the
    // paper's; but the bag keeps the air it arrived with, not the free state's 2.73 g.
    let spread = row("upper stop at 157.1 deg", &stop);
    assert!(spread < 2.0);
    let a = &stop.summary.actuators["knee"];
    assert!((a.stage1_mass_g.unwrap() / 2.23 - 1.0).abs() < 0.2);
    assert!((a.stage1_pressure_kpa.unwrap() / 51.0 - 1.0).abs() < 0.2);
    assert!((a.peak_pressure_kpa / 51.0 - 1.0).abs() < 0.1);
    let arrived_g = a.at_target_mass_g.unwrap();
    assert!((a.final_mass_g / arrived_g - 1.0).abs() < 0.03);
    assert!(a.final_mass_g > 1.15 * 2.73, "{} g", a.final_mass_g);
}

#[test]
fn more_damping_does_not_hold_it_either() {
    // With c from 5 to 40 N m s/rad, a T is 0.84 down to 0.10 and the linearised knee is within
    // a PID's reach. The runs still leave 157.1 deg: a push-only bag cannot pull the knee back
    // once past it, and with the load held the rest point is the edge below which the load
    // grips again. Each run arrives with more air than the 2.77 g that holds 157.1 deg.
    let gains = [(0.5, 0.05, 0.1), (1.0, 0.1, 0.3)];
    let mut runs = 0;
    for c in [5.0, 10.0, 20.0, 40.0] {
        for held in [false, true] {
            for torque in [TorqueSign::PushOnly, TorqueSign::Signed] {
                for (kp, ki, kd) in gains {
                    let out = knee(|f| {
                        let a = &mut f.actuators[0];
                        a.closed_form.damping_nm_s_per_rad = Some(Positive::new(c).unwrap());
                        a.closed_form.torque = torque;
                        if held {
                            a.closed_form.load_range_deg = Some([deg(40.0), deg(PAPER_FINAL_DEG)]);
                        }
                        let pid = a.pid.as_mut().unwrap();
                        pid.kp_dm3_min_per_deg = NonNegative::new(kp).unwrap();
                        pid.ki_dm3_min_per_deg_s = NonNegative::new(ki).unwrap();
                        pid.kd_dm3_min_s_per_deg = NonNegative::new(kd).unwrap();
                    });
                    let spread = late_spread_deg(&out);
                    let a = &out.summary.actuators["knee"];
                    let arrived_g = a.at_target_mass_g.unwrap();
                    println!(
                        "c {c}, held {held}, {torque:?}, gains {kp}/{ki}/{kd}: {spread:.1} deg off, arrived with {arrived_g:.2} g at {:.2} s",
                        a.at_target_s.unwrap()
                    );
                    assert!(spread > 2.0, "c {c}: within {spread} deg");
                    assert!(arrived_g > 1.1 * 2.77, "c {c}: arrived with {arrived_g} g");
                    runs += 1;
                }
            }
        }
    }
    assert_eq!(runs, 32);
}

#[test]
fn a_stop_at_the_ankle_range_end_keeps_more_air_than_the_paper_reports() {
    // The paper's ankle ends at 86 deg holding its load (21.2 N m, 2.8 g, 27.1 kPa): the
    // holding state, not a bag pressed on a stop. With the range's end as a stop the bag keeps
    // filling past it.
    let mut s = Scenario::shipped("ankle_45kg").unwrap();
    s.edit(|f| {
        f.load = LoadMode::ClosedForm;
        f.actuators[0].closed_form.upper_stop_deg = Some(deg(86.0));
    })
    .unwrap();
    let out = s.run().unwrap();
    let a = &out.summary.actuators["ankle"];
    println!(
        "ankle, stop at 86 deg: final {:.2} deg, {:.2} g, {:.1} kPa",
        a.final_angle_deg, a.final_mass_g, a.final_pressure_kpa
    );
    assert!((a.final_angle_deg - 86.0).abs() < 0.01);
    assert!(a.final_mass_g > 1.15 * 2.8, "{} g", a.final_mass_g);
}

#[test]
fn on_the_leg_the_paper_readings_are_ignored_with_a_warning() {
    let mut s = Scenario::shipped("knee_45kg").unwrap();
    s.edit(|f| {
        f.duration_s = Positive::new(0.2).unwrap();
        f.actuators[0].closed_form.upper_stop_deg = Some(deg(PAPER_FINAL_DEG));
        f.actuators[0].closed_form.torque = TorqueSign::Signed;
    })
    .unwrap();
    let out = s.run().unwrap();
    let warned: Vec<_> = out
        .summary
        .events
        .iter()
        .filter(|e| e.what.contains("closed-form mode only"))
        .collect();
    assert_eq!(warned.len(), 1, "{:?}", out.summary.events);
    let e = warned[0];
    assert_eq!((e.joint.as_str(), e.time_s), ("knee", 0.0));
    assert_eq!(e.level, softleg_scenario::Level::Warning);
    assert!(
        e.what
            .contains("closed_form.upper_stop_deg, closed_form.torque"),
        "{}",
        e.what
    );
    // Without them, no such warning.
    let mut plain = Scenario::shipped("knee_45kg").unwrap();
    plain
        .edit(|f| f.duration_s = Positive::new(0.2).unwrap())
        .unwrap();
    let out = plain.run().unwrap();
    assert!(
        out.summary
            .events
            .iter()
            .all(|e| !e.what.contains("closed-form mode only"))
    );
}
