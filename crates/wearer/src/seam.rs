//! The seam between a person and the leg: the [`Wearer`] trait, called once per physics step
//! before the step, and the [`Effort`] it reports of its muscles.
//!
//! A [`Wearer`] acts on the leg each physics step in two ways:
//!
//! - through **implicit joint drives**: springs toward a target and viscous damping that Rapier
//!   integrates with the multibody ([`Leg::set_joint_spring`], [`Leg::set_joint_damping`]). These
//!   are stable at any stiffness on the light tibia at a 2 ms step, where the same PD applied
//!   as an explicit torque diverges; they cannot be clamped;
//! - through **explicit torques** it computes from the state (gravity compensation, or a
//!   muscle's clamped torque), returned by [`Wearer::prepare`] and applied after the plugins'.
//!
//! It reports its whole torque on any joint ([`Wearer::torque_nm`]) so a run can account for
//! its work and its share of each joint's torque.

use softleg_leg::{JointId, Leg};

use crate::adaptation::Adaptation;
use crate::human::Failure;

/// Someone who moves the leg: called once per physics step, before the step.
pub trait Wearer {
    /// Every joint it acts on, in a fixed order (a run sums its work in this order).
    fn joints(&self) -> &[JointId];

    /// Before a step of `dt_s`: sets its implicit drives on `leg` and returns its explicit
    /// torques for the step (N m, in each joint coordinate's sense). `intents_q` holds, for each
    /// actuated joint, the joint coordinate the wearer means it to have now.
    fn prepare(
        &mut self,
        leg: &mut Leg,
        intents_q: &[(JointId, f64)],
        dt_s: f64,
    ) -> &[(JointId, f64)];

    /// Its whole torque on `joint` now: the explicit part of the last step plus the joint's
    /// implicit spring and damping at the current state, N m.
    fn torque_nm(&self, leg: &Leg, joint: JointId) -> f64;

    /// What it could not do at the last step (for example the balance out of reach), if
    /// anything.
    fn shortfall(&self) -> Option<&str> {
        None
    }

    /// Its muscles' part of the torque on `joint` at the last step and the strength it had
    /// then, for a wearer with a strength model.
    fn effort(&self, _joint: JointId) -> Option<Effort> {
        None
    }

    /// The joint coordinate it means `joint` to have now, rad, for a wearer with a movement of
    /// its own.
    fn intent_q(&self, _joint: JointId) -> Option<f64> {
        None
    }

    /// What it knows for the next trial of the same movement, having learned from this one,
    /// for a wearer that learns.
    fn learned(&self) -> Option<Adaptation> {
        None
    }

    /// Why it did not finish its movement, for a wearer that can fail.
    fn failure(&self) -> Option<&Failure> {
        None
    }
}

/// A wearer's muscle torque on one joint at one step, against its strength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effort {
    /// The active (muscle) torque, N m, in the joint coordinate's sense.
    pub active_nm: f64,
    /// The torque it wanted, before the strength cut it, N m.
    pub wanted_nm: f64,
    /// The strength in the wanted torque's sense, N m (>= 0).
    pub limit_nm: f64,
    /// Whether the torque it wanted was cut to the strength.
    pub saturated: bool,
}
