//! What the actuators push on: the Rapier leg with its wearer ([`Multibody`]), or the paper's
//! closed-form loads ([`ClosedForm`]). Either way the actuators are joint-torque plugins, asked
//! once per physics step for their torque at their joint's state.

mod closed_form;
mod effort;
mod human;
mod multibody;
mod preflight;

pub use closed_form::{ClosedForm, ClosedFormJoint, LoadLaw};
pub(crate) use effort::{EffortStats, OSCILLATION_HZ};
pub(crate) use human::movement;
pub(crate) use multibody::{Multibody, hip_bag_start_deg};
pub use preflight::HoldDemand;
pub(crate) use preflight::{hold_demands, short_reaches};

use softleg_actuator::Statics;
use softleg_leg::Leg;

use crate::channel::Channel;

/// The mechanics of a run.
pub(crate) enum Mechanics {
    /// The Rapier leg and its wearer.
    Multibody(Box<Multibody>),
    /// The paper's closed-form joints.
    ClosedForm(ClosedForm),
}

impl Mechanics {
    /// Channel `i`'s bending angle now, rad.
    pub fn bending_rad(&self, i: usize, ch: &Channel) -> f64 {
        match self {
            Mechanics::ClosedForm(c) => c.joints[i].theta_rad,
            Mechanics::Multibody(m) => m.bending_rad(ch),
        }
    }

    /// The load on channel `i`'s joint in its bending sense, N m: the paper's closed-form load,
    /// or on the leg the quasi-static gravity load.
    pub fn load_nm(&self, i: usize, ch: &Channel) -> f64 {
        match self {
            Mechanics::ClosedForm(c) => c.joints[i].load_nm(),
            Mechanics::Multibody(m) => m.load_nm(ch),
        }
    }

    /// The wearer's torque on channel `ch`'s joint now (0 in closed-form mode), N m.
    pub fn wearer_torque_nm(&self, ch: &Channel) -> f64 {
        match self {
            Mechanics::ClosedForm(_) => 0.0,
            Mechanics::Multibody(m) => m.wearer_torque_nm(ch),
        }
    }

    /// The wearer's torques on its joints without an actuator.
    pub fn wearer_only_torques(&self, out: &mut Vec<f64>) {
        out.clear();
        if let Mechanics::Multibody(m) = self {
            m.wearer_only_torques(out);
        }
    }

    /// The names of the wearer's joints without an actuator.
    pub fn wearer_only_names(&self) -> Vec<String> {
        match self {
            Mechanics::ClosedForm(_) => Vec::new(),
            Mechanics::Multibody(m) => {
                let names = m.leg.joint_names();
                m.wearer_only
                    .iter()
                    .map(|j| names[j.0].to_string())
                    .collect()
            }
        }
    }

    /// Every joint of the leg (multibody; none in closed-form mode), in tree order.
    pub fn joint_names(&self) -> Vec<String> {
        match self {
            Mechanics::ClosedForm(_) => Vec::new(),
            Mechanics::Multibody(m) => m.leg.joint_names().iter().map(|n| n.to_string()).collect(),
        }
    }

    /// Each joint's coordinate, the wearer's torque and the device's torque now, joint after
    /// joint in [`Mechanics::joint_names`]' order (N m, the URDF's signs).
    pub fn joint_row(&self, out: &mut Vec<f64>) {
        out.clear();
        if let Mechanics::Multibody(m) = self {
            for j in &m.all_joints {
                out.push(m.leg.q(*j));
                out.push(m.wearer.torque_nm(&m.leg, *j));
                out.push(m.device_nm[j.0]);
                out.push(m.wearer.intent_q(*j).unwrap_or(f64::NAN));
            }
        }
    }

    /// The leg, in multibody mode.
    pub fn leg(&self) -> Option<&Leg> {
        match self {
            Mechanics::ClosedForm(_) => None,
            Mechanics::Multibody(m) => Some(&m.leg),
        }
    }

    /// One physics step of `dt_s` from `time_s`, the actuators asked through the plugin
    /// interface; the work done is added to the channels' statistics and `wearer_work_j`.
    pub fn step(
        &mut self,
        time_s: f64,
        dt_s: f64,
        channels: &mut [Channel],
        wearer_work_j: &mut f64,
    ) {
        match self {
            Mechanics::ClosedForm(c) => c.step(time_s, dt_s, channels),
            Mechanics::Multibody(m) => m.step(time_s, dt_s, channels, wearer_work_j),
        }
    }

    /// The statics model controllers see.
    pub fn statics(&self) -> &dyn Statics {
        match self {
            Mechanics::ClosedForm(c) => c,
            Mechanics::Multibody(m) => m.as_ref(),
        }
    }
}
