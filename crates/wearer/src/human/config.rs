//! How a human wearer is set up: each joint's delayed feedback and tissue, and the whole
//! person's size, delay, movement, learning and pacing.

use super::movement::Movement;
use super::pacing::Pacing;
use crate::adaptation::{Adaptation, LearningConfig};
use crate::strength::Subject;

/// The delayed feedback's gains on one joint, as accelerations: the feedback asks each joint
/// for `kp e + kd e' + ki integral of e` (rad/s^2) and the internal model's mass matrix at the
/// intended posture turns the three into torques. The gains so follow the load, as a person's
/// stiffen with it, and one set keeps the loop's margins over the whole squat, where the
/// knee's inertia goes from 4 to 34 kg m^2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeedbackGains {
    /// On the delayed angle error, 1/s^2 (N m/rad per kg m^2).
    pub kp_per_s2: f64,
    /// On the delayed rate error, 1/s.
    pub kd_per_s: f64,
    /// On the integral of the delayed angle error, 1/s^3.
    pub ki_per_s3: f64,
}

/// Undelayed joint stiffness and damping of muscle and tissue on one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsic {
    /// Stiffness toward the intended angle, N m/rad.
    pub stiffness_nm_per_rad: f64,
    /// Viscous damping, N m s/rad.
    pub damping_nm_s_per_rad: f64,
}

/// One joint's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanJoint {
    /// Its delayed feedback.
    pub feedback: FeedbackGains,
    /// Its tissue.
    pub intrinsic: Intrinsic,
}

/// How the human wearer is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct HumanConfig {
    /// Size and strength.
    pub subject: Subject,
    /// The sensorimotor delay on everything it feels, s.
    pub delay_s: f64,
    /// The ankle's, knee's and hip's settings.
    pub ankle: HumanJoint,
    /// The knee's.
    pub knee: HumanJoint,
    /// The hip's.
    pub hip: HumanJoint,
    /// How often the internal model is evaluated, s (the run's control period).
    pub model_period_s: f64,
    /// What it means to do.
    pub movement: Movement,
    /// What it has learned of this movement with this device in earlier trials.
    pub learned: Adaptation,
    /// How it learns from this trial for the next.
    pub learning: LearningConfig,
    /// How it paces the movement to its strength.
    pub pacing: Pacing,
}
