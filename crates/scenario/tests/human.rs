//! The human wearer and the protocol: No-Exo and Zero-Torque complete within the tracking
//! target, strength matters the right way, the wearer's torque is the leg's inverse dynamics,
//! and the loop has margins at the shipped gains.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../../leg/tests/planar/mod.rs"]
mod planar;

use softleg_scenario::{Condition, ConditionSummary, Frame, Observer, Scenario, Start, Summary};
use softleg_units::NonNegative;
use softleg_wearer::margin::DelayedLoop;

fn human(conditions: &[Condition], strength_scale: f64) -> Scenario {
    let mut s = Scenario::shipped("squat_human_45kg").unwrap();
    s.edit(|f| {
        f.protocol.conditions = conditions.to_vec();
        f.wearer.human.strength_scale = NonNegative::new(strength_scale).unwrap();
    })
    .unwrap();
    s
}

fn figures(s: &Scenario) -> Summary {
    let out = s.run_protocol(&mut softleg_scenario::Unobserved).unwrap();
    out.main().summary.clone()
}

fn margin(c: &ConditionSummary, joint: &str) -> f64 {
    c.joints[joint].strength_margin.unwrap()
}

#[test]
fn no_exo_and_zero_torque_complete_tracking_within_3_deg() {
    let all = [Condition::NoExo, Condition::ZeroTorque, Condition::Assist];
    let s = figures(&human(&all, 1.0));
    assert_eq!(s.conditions.len(), 3);
    for key in ["no_exo", "zero_torque"] {
        let c = &s.conditions[key];
        assert!(c.completed, "{key} did not complete");
        for (joint, err) in &c.rms_tracking_error_deg {
            let err = err.unwrap();
            assert!(err <= 3.0, "{key} {joint}: {err:.2} deg RMS");
        }
    }
    // Worn, the device's mass and its vented bags' elastic torque cost the knee work.
    let (n, z) = (&s.conditions["no_exo"], &s.conditions["zero_torque"]);
    assert!(
        z.joints["knee"].positive_work_j > n.joints["knee"].positive_work_j,
        "zero-torque {} J, no-exo {} J",
        z.joints["knee"].positive_work_j,
        n.joints["knee"].positive_work_j
    );
    // The reductions are assist against no-exo, from the figures above.
    let r = &s.reductions["knee"];
    let (base, with) = (
        n.joints["knee"].peak_extension_nm,
        s.conditions["assist"].joints["knee"].peak_extension_nm,
    );
    let expected = 100.0 * (base - with) / base;
    assert!((r.peak_extension_pct.unwrap() - expected).abs() < 1e-9);
}

#[test]
fn a_wearer_without_strength_never_completes() {
    let s = figures(&human(&[Condition::NoExo], 0.0));
    let c = &s.conditions["no_exo"];
    assert!(!c.completed);
    // With no strength every joint is at its limit from the start: the person cannot follow
    // the plan, stops, and after the give-up time says so, naming the joint and the time.
    let failure = c.failure.as_ref().expect("the run says why it failed");
    assert!(failure.what.contains("at its strength"), "{failure:?}");
    assert!(["ankle", "knee", "hip"].contains(&failure.joint.as_str()));
    assert!(failure.time_s < 3.0, "gave up at {} s", failure.time_s);
    // Its effort counts until it gives up; what it had was nothing of what it wanted.
    assert_eq!(
        c.joints["knee"].strength_margin,
        Some(0.0),
        "{:?}",
        c.joints["knee"]
    );
}

#[test]
fn strength_moves_the_margins_the_right_way() {
    let at = |scale| figures(&human(&[Condition::NoExo], scale)).conditions["no_exo"].clone();
    let (weak, mean, strong) = (at(0.7), at(1.0), at(1.3));
    for joint in ["ankle", "knee", "hip"] {
        let (w, m, s) = (
            margin(&weak, joint),
            margin(&mean, joint),
            margin(&strong, joint),
        );
        println!("{joint}: margin {w:.3} at 70 %, {m:.3} at 100 %, {s:.3} at 130 %");
        assert!(w <= m && m <= s, "{joint}: {w} {m} {s}");
        assert!(
            weak.joints[joint].saturated_s >= strong.joints[joint].saturated_s,
            "{joint}"
        );
    }
    assert!(margin(&strong, "knee") > margin(&weak, "knee"));
    println!(
        "limiting joint: {:?} / {:?} / {:?}; completed {} / {} / {}",
        weak.limiting_joint,
        mean.limiting_joint,
        strong.limiting_joint,
        weak.completed,
        mean.completed,
        strong.completed
    );
}

/// Every physics step's joint state and the wearer's torques.
#[derive(Default)]
struct Steps {
    joints: Vec<String>,
    q: Vec<Vec<f64>>,
    qdot: Vec<Vec<f64>>,
    tau: Vec<Vec<f64>>,
    limits: Vec<Option<[f64; 2]>>,
}

impl Observer for Steps {
    type Error = std::convert::Infallible;
    fn period_s(&self) -> f64 {
        1e-9
    }
    fn start(&mut self, start: &Start) -> Result<(), Self::Error> {
        self.joints = start.wearer_joints.clone();
        Ok(())
    }
    fn frame(&mut self, frame: &Frame) -> Result<(), Self::Error> {
        let leg = frame.leg.unwrap();
        let ids: Vec<_> = self.joints.iter().map(|n| leg.joint(n).unwrap()).collect();
        self.limits = ids.iter().map(|j| leg.limits(*j)).collect();
        self.q.push(ids.iter().map(|j| leg.q(*j)).collect());
        self.qdot.push(ids.iter().map(|j| leg.qdot(*j)).collect());
        self.tau.push(frame.wearer_torques_nm.to_vec());
        Ok(())
    }
    fn event(&mut self, _: &softleg_scenario::Event) -> Result<(), Self::Error> {
        Ok(())
    }
    fn finish(&mut self, _: &Summary) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// Along the No-Exo squat, away from the joint stops, the wearer's torque on each joint is the
/// leg's inverse dynamics, computed independently (a planar Newton-Euler on the URDF's masses,
/// `crates/leg/tests/planar`) from the recorded motion. The torque applied over a step is the
/// one reported at its end (the explicit part was set at the step's start, the tissue's
/// implicit part acts at its end state); Rapier evaluates the step at the start angles and the
/// end velocities, so that is where the inverse dynamics is taken.
#[test]
fn the_wearer_torque_is_the_legs_inverse_dynamics() {
    let s = human(&[Condition::NoExo], 1.0);
    let mut steps = Steps::default();
    s.run_protocol(&mut steps).unwrap();
    let description = softleg_leg::parse_urdf(softleg_scenario::shipped::LEG_URDF, "leg").unwrap();
    let chain = planar::PlanarChain::new(&description).unwrap();
    assert_eq!(chain.joint_names(), ["ankle", "knee", "hip"]);
    assert_eq!(steps.joints, ["ankle", "knee", "hip"]);
    let dt = s.file().physics.dt_s.get();
    let g = s.file().physics.gravity_m_s2.get();
    let (mut worst, mut compared, mut peak) = (0.0f64, 0, 0.0f64);
    for k in 0..steps.q.len() - 1 {
        let near_stop = steps.q[k].iter().zip(&steps.limits).any(|(q, l)| {
            l.is_some_and(|[lo, hi]| {
                (q - lo).abs() < 2f64.to_radians() || (hi - q).abs() < 2f64.to_radians()
            })
        });
        if near_stop {
            continue;
        }
        let qdd: Vec<f64> = (0..3)
            .map(|j| (steps.qdot[k + 1][j] - steps.qdot[k][j]) / dt)
            .collect();
        let tau = chain.inverse_dynamics(&steps.q[k], &steps.qdot[k + 1], &qdd, g);
        for (model, applied) in tau.iter().zip(&steps.tau[k + 1]) {
            peak = peak.max(applied.abs());
            worst = worst.max((model - applied).abs());
        }
        compared += 1;
    }
    println!(
        "{compared} steps compared; worst difference {worst:.3} N m of torques up to {peak:.1} N m"
    );
    assert!(compared > 2000, "{compared}");
    // Measured: 0.021 N m at worst. The allowance covers Rapier's single precision
    // (velocities differenced over 2 ms) with room, and stays far under the velocity terms and
    // the torques themselves (up to 160 N m), so a wrong torque or a missed term fails it.
    assert!(
        worst < 0.25,
        "worst {worst} N m against a peak of {peak} N m"
    );
}

/// The delayed loop of each joint, linearised at the squat and at standing (inertia and
/// gravity stiffness of the planar chain, the shipped gains times the inertia, the shipped
/// tissue), is stable with margins.
#[test]
fn the_shipped_gains_have_margins_along_the_squat() {
    let f = human(&[Condition::NoExo], 1.0).file().clone();
    let h = &f.wearer.human;
    let description = softleg_leg::parse_urdf(softleg_scenario::shipped::LEG_URDF, "leg").unwrap();
    let chain = planar::PlanarChain::new(&description).unwrap();
    let g = f.physics.gravity_m_s2.get();
    // (ankle, knee, hip) along the squat: the balance's hip angles at those knees (deg).
    for posture_deg in [
        [30.0, -140.0, 150.5],
        [18.7, -80.0, 109.9],
        [8.0, -22.9, 30.7],
    ] {
        let q: Vec<f64> = posture_deg.iter().map(|d: &f64| d.to_radians()).collect();
        let m = chain.mass_matrix(&q);
        let g0 = chain.gravity_torques(&q, g);
        for (j, spec) in [h.ankle, h.knee, h.hip].iter().enumerate() {
            let mut q1 = q.clone();
            q1[j] += 1e-6;
            let k_g = -(chain.gravity_torques(&q1, g)[j] - g0[j]) / 1e-6;
            let i = m[(j, j)];
            let lp = DelayedLoop {
                inertia_kg_m2: i,
                damping_nm_s_per_rad: spec.damping_nm_s_per_rad.get(),
                stiffness_nm_per_rad: spec.stiffness_nm_per_rad.get(),
                gravity_stiffness_nm_per_rad: k_g,
                kp_nm_per_rad: spec.kp_per_s2.get() * i,
                kd_nm_s_per_rad: spec.kd_per_s.get() * i,
                ki_nm_per_rad_s: spec.ki_per_s3.get() * i,
                delay_s: h.delay_s.get(),
            };
            let margins = lp.margins().unwrap();
            println!(
                "{posture_deg:?} joint {j}: I {i:.1} kg m^2, k_g {k_g:.0} N m/rad: gain x{:?}..x{:?}, delay margin {:?} s",
                margins.gain_margin_lower, margins.gain_margin, margins.delay_margin_s
            );
            assert!(margins.stable, "{posture_deg:?} joint {j}");
            assert!(margins.gain_margin.unwrap_or(f64::INFINITY) > 1.5);
            assert!(margins.delay_margin_s.unwrap_or(f64::INFINITY) > 0.03);
        }
    }
}
