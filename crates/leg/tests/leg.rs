//! The leg against independent answers: energy conservation, virtual work, determinism, and
//! refusals of bad URDFs. (Its balanced postures against the paper's closed-form loads need the
//! wearer's balance rule: they are `softleg-wearer`'s `tests/balance.rs`.)

// Fixtures (the shipped URDF, fixed postures) are valid: failing to load one fails the test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use softleg_units::{Finite, Positive};
use std::path::PathBuf;

use softleg_leg::{Leg, LegConfig, LegError, ThetaMap, parse_urdf};

fn urdf_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/leg.urdf")
}
fn urdf_text() -> String {
    std::fs::read_to_string(urdf_path()).unwrap()
}

/// Released from a swing about the chain's hanging rest (limits off, no damping): the swing
/// energy over 10 s.
fn swing_energy_drift(dt_s: f64) -> (f64, f64) {
    let pi = std::f64::consts::PI;
    let rest = LegConfig {
        initial_q: vec![("ankle".into(), pi)],
        limits: false,
        dt_s: Positive::new(dt_s).unwrap(),
        ..LegConfig::default()
    };
    let e_rest = Leg::from_urdf_file(&urdf_path(), &rest)
        .unwrap()
        .mechanical_energy_j();
    let amp = 0.6;
    let config = LegConfig {
        initial_q: vec![
            ("ankle".into(), pi - amp),
            ("knee".into(), amp),
            ("hip".into(), -amp),
        ],
        ..rest
    };
    let mut leg = Leg::from_urdf_file(&urdf_path(), &config).unwrap();
    let e0 = leg.mechanical_energy_j() - e_rest;
    let mut worst: f64 = 0.0;
    for _ in 0..(10.0 / dt_s).round() as usize {
        leg.step(&[]);
        worst = worst.max((leg.mechanical_energy_j() - e_rest - e0).abs());
    }
    (e0, worst)
}

#[test]
fn the_free_chain_keeps_its_energy_at_a_small_enough_step() {
    // (c) Rapier's multibody treats the Coriolis terms semi-implicitly, which dissipates energy
    // in proportion to dt: at 1 ms a swing loses about half its energy in 10 s; at 25 us the
    // drift is under 1 %.
    let (e0, worst) = swing_energy_drift(25e-6);
    println!(
        "dt 25 us: swing energy {e0:.2} J, largest drift {worst:.3} J ({:.2} %)",
        100.0 * worst / e0
    );
    assert!(e0 > 50.0, "the swing must carry real energy: {e0} J");
    assert!(worst < 0.01 * e0, "drift {worst} J of {e0} J");
    let (e0, worst) = swing_energy_drift(1e-3);
    println!(
        "dt 1 ms: swing energy {e0:.2} J, largest drift {worst:.3} J ({:.1} %)",
        100.0 * worst / e0
    );
}

#[test]
fn the_same_inputs_give_a_bit_identical_trajectory() {
    // (d)
    let run = || {
        let config = LegConfig {
            initial_q: vec![
                ("ankle".into(), 0.3),
                ("knee".into(), -1.2),
                ("hip".into(), 1.0),
            ],
            ..LegConfig::default()
        };
        let mut leg = Leg::from_urdf_file(&urdf_path(), &config).unwrap();
        let (a, k) = (leg.joint("ankle").unwrap(), leg.joint("knee").unwrap());
        let mut trace = Vec::new();
        for n in 0..3000 {
            let tau = 30.0 * (n as f64 * 0.01).sin();
            leg.step(&[(a, -tau), (k, 2.0 * tau)]);
            trace.extend(
                leg.joint_names()
                    .iter()
                    .map(|name| leg.q(leg.joint(name).unwrap()).to_bits()),
            );
        }
        trace
    };
    assert_eq!(run(), run());
}

#[test]
fn torque_reaches_the_joint_by_virtual_work() {
    // An ankle actuator pushing with 10 N m on its bending angle beta = 90 deg - q: the joint
    // gets -10 N m, and with gravity off the kinetic energy gained equals the work
    // integral of tau d(beta), which equals that of tau_q dq.
    let config = LegConfig {
        gravity_m_s2: Finite::constant(0.0),
        limits: false,
        initial_q: vec![
            ("ankle".into(), 0.2),
            ("knee".into(), -1.0),
            ("hip".into(), 0.8),
        ],
        ..LegConfig::default()
    };
    let mut leg = Leg::from_urdf_file(&urdf_path(), &config).unwrap();
    let ankle = leg.joint("ankle").unwrap();
    let map = ThetaMap::ANKLE;
    let tau_actuator = 10.0;
    let mut work_theta = 0.0;
    let mut work_q = 0.0;
    let e0 = leg.mechanical_energy_j();
    for _ in 0..200 {
        let (q0, theta0) = (leg.q(ankle), map.theta(leg.q(ankle)));
        let tau_q = map.joint_torque(tau_actuator);
        leg.step(&[(ankle, tau_q)]);
        work_theta += tau_actuator * (map.theta(leg.q(ankle)) - theta0);
        work_q += tau_q * (leg.q(ankle) - q0);
    }
    let gained = leg.mechanical_energy_j() - e0;
    assert!(map.joint_torque(1.0) == -1.0 && ThetaMap::KNEE.joint_torque(1.0) == 1.0);
    assert!(
        work_theta > 0.1,
        "the actuator must open the ankle (beta up): {work_theta} J"
    );
    assert!((work_theta - work_q).abs() < 1e-12);
    assert!(
        (gained - work_q).abs() < 0.03 * work_q,
        "kinetic energy {gained} J vs work {work_q} J"
    );
    // The map's own virtual-work identity at any angle.
    for q in [-0.4, 0.0, 0.3] {
        let dq = 1e-6;
        let lhs = map.joint_torque(7.0) * dq;
        let rhs = 7.0 * (map.theta(q + dq) - map.theta(q));
        assert!((lhs - rhs).abs() < 1e-15);
        assert!((map.q(map.theta(q)) - q).abs() < 1e-15);
    }
}

#[test]
fn urdf_dynamics_damping_is_honoured() {
    let damped = urdf_text().replace("<dynamics damping=\"0.0\"", "<dynamics damping=\"20.0\"");
    let energy_after_1s = |text: &str| {
        let description = parse_urdf(text, "leg").unwrap();
        let config = LegConfig {
            limits: false,
            initial_q: vec![
                ("ankle".into(), 0.2),
                ("knee".into(), -1.0),
                ("hip".into(), 0.8),
            ],
            ..LegConfig::default()
        };
        let mut leg = Leg::new(description, &config).unwrap();
        let e0 = leg.mechanical_energy_j();
        for _ in 0..300 {
            leg.step(&[]);
        }
        leg.mechanical_energy_j() - e0
    };
    let (free, with_damping) = (energy_after_1s(&urdf_text()), energy_after_1s(&damped));
    assert!(
        with_damping < free - 5.0,
        "damping must dissipate: {with_damping} J vs {free} J"
    );
}

#[test]
fn the_initial_posture_is_set_and_the_limits_stop_a_squat() {
    let config = LegConfig {
        initial_q: vec![
            ("ankle".into(), std::f64::consts::FRAC_PI_6),
            ("knee".into(), -2.443461),
            ("hip".into(), 2.6),
        ],
        ..LegConfig::default()
    };
    let mut leg = Leg::from_urdf_file(&urdf_path(), &config).unwrap();
    let (a, k) = (leg.joint("ankle").unwrap(), leg.joint("knee").unwrap());
    assert!(
        (leg.q(a) - std::f64::consts::FRAC_PI_6).abs() < 1e-6 && (leg.q(k) + 2.443461).abs() < 1e-6
    );
    // At the deepest squat with no help, the 45 kg load sits on the flexion stops.
    for _ in 0..1000 {
        leg.step(&[]);
    }
    assert!(
        leg.q(a) < std::f64::consts::FRAC_PI_6 + 0.02,
        "ankle went {} rad past its stop",
        leg.q(a) - std::f64::consts::FRAC_PI_6
    );
    assert!(
        leg.q(k) > -2.443461 - 0.02,
        "knee went {} rad past its stop",
        -2.443461 - leg.q(k)
    );
}

#[test]
fn bad_urdfs_and_names_are_refused_by_name() {
    let good = urdf_text();
    let cases = [
        ("<robot name=\"x\"><link name=\"a\"".to_string(), "not a valid URDF"),
        (good.replace("<mass value=\"7.5\"/>", "<mass value=\"0\"/>"), "link 'femur': mass 0 kg must be positive"),
        (good.replace("<mass value=\"7.5\"/>", "<mass value=\"-2\"/>"), "link 'femur': mass -2 kg"),
        (
            good.replace("ixx=\"0.143834\" ixy=\"0\" ixz=\"0\" iyy=\"0.143834\"", "ixx=\"0.005\" ixy=\"0\" ixz=\"0\" iyy=\"0.005\""),
            "link 'femur': principal moments",
        ),
        (good.replace("izz=\"0.003531\"", "izz=\"-0.003531\""), "link 'tibia': inertia is not positive definite"),
        (good.replace("<parent link=\"tibia\"/>", "<parent link=\"shin\"/>"), "joint 'knee': parent link 'shin' does not exist"),
        (good.replace("type=\"revolute\">\n    <parent link=\"femur\"/>", "type=\"planar\">\n    <parent link=\"femur\"/>"), "joint 'hip': type Planar"),
        (good.replace("<link name=\"payload\">", "<link name=\"spare\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n  <link name=\"payload\">"), "exactly one root"),
    ];
    for (text, expected) in cases {
        let err = parse_urdf(&text, "bad.urdf").unwrap_err().to_string();
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
        assert!(err.starts_with("bad.urdf: "), "{err}");
    }
    let leg = Leg::from_urdf_file(&urdf_path(), &LegConfig::default()).unwrap();
    let err = leg.joint("elbow").unwrap_err().to_string();
    assert!(
        err.contains("'elbow'") && err.contains("ankle, knee, hip"),
        "{err}"
    );
    // A negative payload cannot reach the leg: its type refuses it.
    assert!(Positive::new(-5.0).is_err());
    let err = Leg::from_urdf_file(
        &urdf_path(),
        &LegConfig {
            initial_q: vec![("wrist".into(), 0.1)],
            ..LegConfig::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("'wrist'"), "{err}");
}

#[test]
fn a_capsule_is_refused_naming_the_tag_and_the_link() {
    // urdf-rs reads `<capsule>`; urdfdom and yourdfpy refuse it, so the loader does too.
    let good = urdf_text();
    assert!(parse_urdf(&good, "leg.urdf").is_ok());
    let capsule = "<geometry><capsule radius=\"0.07\" length=\"0.28875\"/></geometry>";
    let femur_shaft = "<geometry><cylinder radius=\"0.07\" length=\"0.28875\"/></geometry>";
    assert_eq!(good.matches(femur_shaft).count(), 1);
    let in_visual = good.replace(femur_shaft, capsule);
    let in_collision = good.replace(
        "<link name=\"femur\">",
        &format!("<link name=\"femur\">\n    <collision>{capsule}</collision>"),
    );
    for (text, element) in [(in_visual, "visual"), (in_collision, "collision")] {
        let err = parse_urdf(&text, "bad.urdf").unwrap_err();
        let message = err.to_string();
        match err {
            LegError::NotUrdfGeometry {
                source_name,
                link,
                element: e,
                tag,
            } => assert_eq!(
                (source_name.as_str(), link.as_str(), e, tag),
                ("bad.urdf", "femur", element, "capsule")
            ),
            other => panic!("expected NotUrdfGeometry, got {other:?}"),
        }
        assert_eq!(
            message,
            format!(
                "bad.urdf: link 'femur': <capsule> in its <{element}> is not URDF geometry (URDF has box, cylinder, sphere and mesh)"
            )
        );
    }
}

#[test]
fn an_implicit_joint_spring_holds_a_light_link_where_the_same_explicit_torque_diverges() {
    // The tibia alone (everything above it nearly massless, gravity off) on a stiff spring at
    // a 2 ms step: the explicit spring torque overshoots and grows; Rapier's implicit spring
    // settles on its rest angle, and reports the torque it exerts.
    let config = LegConfig {
        gravity_m_s2: Finite::constant(0.0),
        limits: false,
        dt_s: Positive::constant(2e-3),
        segment_mass_fraction_of_payload: Some(Positive::constant(1e-3)),
        payload_kg: Some(Positive::constant(1e-3)),
        ..LegConfig::default()
    };
    let (k, d, rest) = (2.0e4, 50.0, 0.1);
    let mut implicit = Leg::from_urdf_file(&urdf_path(), &config).unwrap();
    let ankle = implicit.joint("ankle").unwrap();
    implicit.set_joint_spring(ankle, k, rest);
    implicit.set_joint_damping(ankle, d);
    let mut explicit = Leg::from_urdf_file(&urdf_path(), &config).unwrap();
    for _ in 0..500 {
        implicit.step(&[]);
        let tau = k * (rest - explicit.q(ankle)) - d * explicit.qdot(ankle);
        explicit.step(&[(ankle, tau)]);
    }
    assert!(
        (implicit.q(ankle) - rest).abs() < 1e-3,
        "implicit at {}",
        implicit.q(ankle)
    );
    assert!(implicit.spring_damper_torque_nm(ankle).abs() < 1.0);
    // The explicit one has blown up (about 1e26 rad when this was written).
    let drift = (explicit.q(ankle) - rest).abs();
    assert!(
        drift > 1.0 || !drift.is_finite(),
        "the explicit spring should have diverged: {}",
        explicit.q(ankle)
    );
}
