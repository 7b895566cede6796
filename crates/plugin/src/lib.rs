//! The joint-torque plugin interface: what a plugin sees of its joint each step
//! ([`JointState`]), what it answers ([`JointTorque`]), and the map from a joint coordinate to an
//! actuator's bending angle ([`ThetaMap`]).
//!
//! This crate has no dependencies: an actuator implements the trait without pulling in the
//! physics engine, and any mechanics (the Rapier leg of `softleg-leg`, the paper's closed-form
//! joint of `softleg-scenario`) drives it.
#![warn(missing_docs)]

/// What a plugin sees of its joint at each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState {
    /// Joint coordinate, rad (URDF convention).
    pub q_rad: f64,
    /// Joint velocity, rad/s.
    pub qdot_rad_s: f64,
    /// Simulated time, s.
    pub time_s: f64,
    /// The step about to be taken, s.
    pub dt_s: f64,
}

/// Something that pushes on a joint: an actuator, a wearer's muscle, a test spring. It keeps
/// its own internal state, and each step returns the torque (N m, in the joint coordinate's
/// sense) to apply over that step.
pub trait JointTorque {
    /// The torque for this step.
    fn torque(&mut self, joint: &JointState) -> f64;
}

impl<F: FnMut(&JointState) -> f64> JointTorque for F {
    fn torque(&mut self, joint: &JointState) -> f64 {
        self(joint)
    }
}

/// The map from a joint coordinate `q` to an actuator's bending angle `theta = offset + sign q`
/// (both rad). The actuator's torque reaches the joint as `tau_q = (d theta / d q) tau = sign tau`:
/// where the bending angle falls as `q` grows, the sign flips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThetaMap {
    /// `theta` at `q = 0`, rad.
    pub offset_rad: f64,
    /// `d theta / d q`: +1 or -1.
    pub sign: f64,
}

impl ThetaMap {
    /// The joint coordinate is the bending angle itself (the paper's closed-form joint). Exact:
    /// `theta(q) == q` and `joint_torque(tau) == tau` bit for bit.
    pub const IDENTITY: ThetaMap = ThetaMap {
        offset_rad: 0.0,
        sign: 1.0,
    };
    /// The knee actuator of `assets/leg.urdf`: the interior knee angle, `alpha = 180 deg + q`.
    pub const KNEE: ThetaMap = ThetaMap {
        offset_rad: std::f64::consts::PI,
        sign: 1.0,
    };
    /// The ankle actuator of `assets/leg.urdf`: the tibia's angle to the horizontal,
    /// `beta = 90 deg - q`.
    pub const ANKLE: ThetaMap = ThetaMap {
        offset_rad: std::f64::consts::FRAC_PI_2,
        sign: -1.0,
    };
    /// The hip actuator of `assets/leg.urdf`: the interior angle between trunk and thigh,
    /// `gamma = 180 deg - q` (the hip's coordinate grows as it flexes, so the bag's opening
    /// torque extends it).
    pub const HIP: ThetaMap = ThetaMap {
        offset_rad: std::f64::consts::PI,
        sign: -1.0,
    };

    /// Bending angle at this joint coordinate.
    pub fn theta(&self, q_rad: f64) -> f64 {
        self.offset_rad + self.sign * q_rad
    }
    /// Joint coordinate at this bending angle.
    pub fn q(&self, theta_rad: f64) -> f64 {
        self.q_in(theta_rad, self.offset_rad)
    }
    /// Joint coordinate (rad) at a bending angle given in degrees. The offset comes off in
    /// degrees, where the shipped maps' are whole (180 and 90), so a posture given in degrees
    /// is rounded once, on its way to radians:
    ///
    /// ```
    /// use softleg_plugin::ThetaMap;
    /// // beta = 75 deg is q = 90 - 75 = 15 deg, to the last bit...
    /// assert_eq!(ThetaMap::ANKLE.q_from_deg(75.0), 15_f64.to_radians());
    /// // ...which the map in radians misses by one.
    /// assert_ne!(ThetaMap::ANKLE.q(75_f64.to_radians()), 15_f64.to_radians());
    /// assert_eq!(ThetaMap::KNEE.q_from_deg(120.0), (-60_f64).to_radians());
    /// ```
    pub fn q_from_deg(&self, theta_deg: f64) -> f64 {
        self.q_in(theta_deg, self.offset_rad.to_degrees())
            .to_radians()
    }
    /// The inverse map in the unit of `theta` and `offset`.
    fn q_in(&self, theta: f64, offset: f64) -> f64 {
        (theta - offset) * self.sign
    }
    /// Bending rate at this joint rate.
    pub fn theta_dot(&self, qdot_rad_s: f64) -> f64 {
        self.sign * qdot_rad_s
    }
    /// The joint torque from an actuator torque (virtual work: `tau_q dq = tau dtheta`).
    pub fn joint_torque(&self, actuator_torque_nm: f64) -> f64 {
        self.sign * actuator_torque_nm
    }
}
