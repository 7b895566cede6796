//! The wearer: the person inside the device, who moves and balances the leg of `softleg-leg`.
//!
//! This crate sits above the leg: it drives a [`softleg_leg::Leg`] through the leg's implicit
//! joint drives and explicit torques, and the leg knows nothing of it.
//!
//! * [`Wearer`] (in [`seam`]): the trait a run calls once per physics step, before the step,
//!   and [`Effort`], a wearer's muscle torque against its strength.
//! * [`Cooperative`]: today's stand-in for a person. It balances at the hip with [`Balance`],
//!   follows the paper's ankle-knee coupling on a joint no actuator drives, and steers the
//!   actuated joints toward its intent, all through implicit servos ([`Servo`]).
//! * [`Human`]: torque generators of limited strength ([`strength`]) driven by an internal
//!   model's feed-forward and a delayed feedback, on a [`Movement`] paced to its strength
//!   ([`Pacing`]), giving up with a [`Failure`].
//! * [`adaptation`]: the two-state learner of a feed-forward from one trial to the next.
//! * [`margin`]: the stability margins of one joint's delayed feedback loop.

#![warn(missing_docs)]

pub mod adaptation;
mod balance;
mod cooperative;
mod human;
pub mod margin;
pub mod seam;
pub mod strength;

pub use adaptation::{Adaptation, LearningConfig, LearningRates, TrialFeedback};
pub use balance::{Balance, BalanceError, HipTarget};
pub use cooperative::{Cooperative, CooperativeConfig, CouplingServo, Servo};
pub use human::{
    Failure, FeedbackGains, Human, HumanConfig, HumanJoint, Intrinsic, Movement, MovementError,
    Pacing,
};
pub use seam::{Effort, Wearer};
