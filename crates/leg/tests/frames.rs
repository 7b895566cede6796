//! Rotations and poses against independent answers: elementary rotations written out here, and
//! the frames Rapier reports for a leg whose URDF turns its joints' origins and axes off the
//! coordinate axes (the shipped leg's are all zero, which would let a wrong convention pass).

// The URDF below is valid: failing to load it fails the test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use softleg_leg::description::{pose_from_origin, rotation_from_rpy};
use softleg_leg::{Leg, LegConfig, parse_urdf};

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

#[test]
fn a_pitch_of_a_quarter_turn_takes_x_to_minus_z() {
    let x = rotation_from_rpy([0.0, FRAC_PI_2, 0.0]) * Vector3::x();
    assert!((x - -Vector3::z()).norm() < 1e-15, "x went to {x}");
    // And roll and yaw alone: y to z, x to y.
    let y = rotation_from_rpy([FRAC_PI_2, 0.0, 0.0]) * Vector3::y();
    assert!((y - Vector3::z()).norm() < 1e-15, "y went to {y}");
    let x = rotation_from_rpy([0.0, 0.0, FRAC_PI_2]) * Vector3::x();
    assert!((x - Vector3::y()).norm() < 1e-15, "x went to {x}");
}

#[test]
fn roll_pitch_yaw_is_yaw_after_pitch_after_roll() {
    for rpy in [[0.4, -0.7, 1.2], [-2.0, 0.3, -0.9], [1.1, 1.4, 2.9]] {
        let expected = rz(rpy[2]) * ry(rpy[1]) * rx(rpy[0]);
        let got = *rotation_from_rpy(rpy).matrix();
        assert!(
            (got - expected).norm() < 1e-14,
            "rpy {rpy:?}: {got} against Rz Ry Rx {expected}"
        );
        // The other order is far off at these angles, so the comparison can tell them apart.
        let reversed = rx(rpy[0]) * ry(rpy[1]) * rz(rpy[2]);
        assert!(
            (got - reversed).norm() > 0.1,
            "rpy {rpy:?}: the orders agree"
        );
    }
}

/// A joint's origin: xyz (m) and rpy (rad).
type Origin = ([f64; 3], [f64; 3]);
/// The shoulder pitches the arm a quarter turn.
const SHOULDER: Origin = ([0.0, 0.0, 0.1], [0.0, FRAC_PI_2, 0.0]);
/// The wrist's origin is turned every way...
const WRIST: Origin = ([0.05, 0.1, 0.2], [0.4, -0.7, 1.2]);
/// ... and its axis is along none of the payload's axes.
const WRIST_AXIS: [f64; 3] = [1.0, 2.0, 2.0];

fn xyz(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

fn link(name: &str, com: [f64; 3]) -> String {
    let i = r#"ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01""#;
    format!(
        r#"<link name="{name}"><inertial><origin xyz="{}"/><mass value="1"/><inertia {i}/></inertial></link>"#,
        xyz(com)
    )
}

fn joint(name: &str, parent: &str, child: &str, (at, rpy): Origin, axis: [f64; 3]) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
        <origin xyz="{}" rpy="{}"/><axis xyz="{}"/>
        <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>"#,
        xyz(at),
        xyz(rpy),
        xyz(axis)
    )
}

/// A base, an arm on the shoulder, a payload on the wrist.
fn turned_leg() -> Leg {
    let urdf = format!(
        r#"<robot name="turned">{}{}{}{}{}</robot>"#,
        link("base", [0.0; 3]),
        link("arm", [0.0, 0.0, 0.1]),
        link("payload", [0.05, 0.0, 0.02]),
        joint("shoulder", "base", "arm", SHOULDER, [0.0, 1.0, 0.0]),
        joint("wrist", "arm", "payload", WRIST, WRIST_AXIS),
    );
    let config = LegConfig {
        gravity_m_s2: softleg_units::Finite::ZERO,
        ..LegConfig::default()
    };
    Leg::new(parse_urdf(&urdf, "turned").unwrap(), &config).unwrap()
}

fn close(a: Vector3<f64>, b: Vector3<f64>, what: &str) {
    assert!((a - b).norm() < 2e-6, "{what}: {a} against {b}");
}

#[test]
fn rapier_places_each_link_where_the_urdf_origins_compose() {
    let leg = turned_leg();
    let arm = leg.world_from_link(leg.link("arm").unwrap());
    // The quarter pitch: Rapier reports the arm's x axis pointing down.
    close(arm.rotation * Vector3::x(), -Vector3::z(), "arm's x axis");
    let expected = pose_from_origin(SHOULDER.0, SHOULDER.1) * pose_from_origin(WRIST.0, WRIST.1);
    let payload = leg.world_from_link(leg.link("payload").unwrap());
    close(
        payload.translation.vector,
        expected.translation.vector,
        "payload's origin",
    );
    for (k, axis) in [Vector3::x(), Vector3::y(), Vector3::z()]
        .iter()
        .enumerate()
    {
        close(
            payload.rotation * axis,
            expected.rotation * axis,
            &format!("payload's axis {k}"),
        );
    }
}

#[test]
fn the_urdf_axis_turned_by_the_pose_is_the_axis_rapier_turns_the_link_about() {
    let mut leg = turned_leg();
    let (shoulder, wrist) = (leg.joint("shoulder").unwrap(), leg.joint("wrist").unwrap());
    let payload = leg.link("payload").unwrap();
    // The URDF's axis in the world, from the URDF alone: (1, 2, 2) / 3 in the payload's frame.
    let world_from_payload = rotation_from_rpy(SHOULDER.1) * rotation_from_rpy(WRIST.1);
    let urdf_axis = world_from_payload * Vector3::from(WRIST_AXIS) / 3.0;
    assert!(
        urdf_axis.y.abs() < 0.9,
        "the axis must not be near y: {urdf_axis}"
    );
    close(
        leg.joint_axis_world(wrist),
        urdf_axis,
        "the leg's wrist axis at zero",
    );

    let before = leg.world_from_link(payload).rotation;
    let q = 0.8;
    leg.set_posture(&[(wrist, q)]).unwrap();
    let after = leg.world_from_link(payload).rotation;
    // What Rapier did to the payload: a turn about some world axis by some angle.
    let (turned_about, angle) = (after * before.inverse()).axis_angle().unwrap();
    close(
        turned_about.into_inner(),
        urdf_axis,
        "the axis Rapier turned the payload about",
    );
    assert!((angle - q).abs() < 2e-6, "turned by {angle} rad, not {q}");
    close(
        leg.joint_axis_world(wrist),
        urdf_axis,
        "the leg's wrist axis, posed",
    );

    // Turn the shoulder too: the wrist's axis goes with the arm, about the shoulder's axis.
    leg.set_posture(&[(shoulder, 0.5)]).unwrap();
    let shoulder_axis = Unit::new_normalize(rotation_from_rpy(SHOULDER.1) * Vector3::y());
    let carried = Rotation3::from_axis_angle(&shoulder_axis, 0.5) * urdf_axis;
    close(
        leg.joint_axis_world(wrist),
        carried,
        "the wrist axis after the shoulder turned",
    );
}
