//! The leg: a tibia/femur chain with a payload, described in URDF and simulated as a Rapier
//! reduced-coordinate multibody, with the interface through which actuators push on it.
//!
//! * [`description`]: the URDF, parsed with `urdf-rs` and checked (one root, positive masses,
//!   physical inertias, known joint types).
//! * [`Leg`]: the multibody built from it, with the foot fixed to the ground; joint angles and
//!   velocities by name, torques applied as equal and opposite pairs on parent and child.
//! * [`JointTorque`] (re-exported from `softleg-plugin`): the joint-torque plugin trait and the
//!   map from a joint coordinate to an actuator's bending angle; [`Leg::step_with_plugins`]
//!   drives plugins.
//! * Implicit joint drives ([`Leg::set_joint_spring`], [`Leg::set_joint_damping`]) and explicit
//!   torques, through which the person wearing the device (`softleg-wearer`, a crate above this
//!   one) moves the leg.
//! * [`statics`]: the torques that hold a posture, from the multibody's own dynamics, beside the
//!   paper's closed-form loads.
//!
//! Rapier 0.36 is single precision (its math types are glam's `f32`); this crate's interface is
//! `f64` and SI, converting at the boundary.

pub mod description;
mod leg;
pub mod paper;
pub mod statics;

pub use description::{LegDescription, parse_urdf, read_urdf};
pub use leg::{JointId, Leg, LegConfig, LinkId};
pub use softleg_plugin::{JointState, JointTorque, ThetaMap};

/// What can go wrong building or driving the leg.
#[derive(Debug, thiserror::Error)]
pub enum LegError {
    /// The URDF cannot be read.
    #[error("cannot read {path}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The URDF is malformed or describes something this model cannot simulate.
    #[error("{source_name}: {message}")]
    Urdf {
        /// File (or other source) name.
        source_name: String,
        /// What is wrong, naming the link or joint.
        message: String,
    },
    /// A shape that is not in the URDF format (urdf-rs reads `<capsule>`; URDF readers refuse it).
    #[error(
        "{source_name}: link '{link}': <{tag}> in its <{element}> is not URDF geometry (URDF has box, cylinder, sphere and mesh)"
    )]
    NotUrdfGeometry {
        /// File (or other source) name.
        source_name: String,
        /// The link.
        link: String,
        /// "visual" or "collision".
        element: &'static str,
        /// The tag, without brackets.
        tag: &'static str,
    },
    /// A joint or link name that the model does not have.
    #[error("no {kind} named '{name}' (the model has: {known})")]
    UnknownName {
        /// "joint" or "link".
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// The names there are.
        known: String,
    },
    /// A link other than the root with no joint above it.
    #[error("link '{link}' has no parent joint")]
    NoParentJoint {
        /// The link.
        link: String,
    },
    /// Rapier refused a joint (a kinematic loop, say).
    #[error("Rapier refused joint '{joint}' (a loop?)")]
    JointRefused {
        /// The joint.
        joint: String,
    },
    /// A joint that did not make it into the multibody.
    #[error("joint '{joint}' is not in the multibody")]
    NotInMultibody {
        /// The joint.
        joint: String,
    },
    /// The leg's multibody is gone from the physics world.
    #[error("the multibody is missing")]
    NoMultibody,
    /// A joint angle that is not a number.
    #[error("joint '{joint}': angle {q_rad} is not finite")]
    NonFiniteAngle {
        /// The joint.
        joint: String,
        /// The angle, rad.
        q_rad: f64,
    },
    /// A posture for statics that does not name every joint once.
    #[error("the posture names {given} joints; the leg has {joints}")]
    PostureSize {
        /// Joints the posture names.
        given: usize,
        /// Joints the leg has.
        joints: usize,
    },
    /// Statics asked of a leg built with its joint limits on.
    #[error("statics needs a leg built without joint limits")]
    StaticsWithLimits,
    /// The torque response of the posture is singular.
    #[error("the torque response is singular")]
    SingularResponse,
}
