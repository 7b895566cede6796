//! The cooperative wearer: a stand-in for a person that balances at the hip, follows the paper's
//! ankle-knee coupling on a joint no actuator drives, and steers the actuated joints toward its
//! own intent.
//!
//! Every servo is a PD whose stiffness and damping Rapier integrates implicitly; only the gravity
//! compensation is an explicit torque. It has no effort limit (implicit springs cannot be
//! clamped).

use softleg_leg::paper::Coupling;
use softleg_leg::{JointId, Leg, LegError};

use crate::balance::Balance;
use crate::seam::Wearer;

/// A PD servo's gains: stiffness toward its target and damping. The cooperative wearer's servos
/// are implicit joint drives (Rapier integrates them), which cannot be clamped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    /// Stiffness, N m/rad.
    pub kp: f64,
    /// Damping, N m s/rad.
    pub kd: f64,
}

/// A wearer servo on a joint that no actuator drives: it follows the paper's ankle-knee
/// coupling from the other joint's angle (or the wearer's intent for it), with the weight beyond
/// the joint compensated.
#[derive(Debug, Clone, PartialEq)]
pub struct CouplingServo {
    /// The joint it drives.
    pub joint: JointId,
    /// The joint whose angle it follows.
    pub leader: JointId,
    /// Which of knee and ankle it is, and so the rule it follows the leader by.
    pub coupling: Coupling,
    /// The servo.
    pub servo: Servo,
    /// The wearer's reaction time: the leader's angle reaches the servo through a first-order
    /// lag with this time constant, s (0: at once).
    pub lag_s: f64,
    /// The lagged leader angle (joint coordinate, rad) and its rate.
    pub lagged: Option<(f64, f64)>,
    /// Follow the wearer's intent for the leader (its command, smoothed) instead of its angle.
    /// Following the angle feeds the servo's reaction back into the leader (an extending knee
    /// pushes the tibia back, which asks for more knee); following the intent does not.
    pub follows_intent: bool,
}

impl CouplingServo {
    /// Advances the lag by one step.
    pub fn track(&mut self, leg: &Leg, dt_s: f64) {
        let (q, qdot) = (leg.q(self.leader), leg.qdot(self.leader));
        let (lq, _) = self.lagged.get_or_insert((q, 0.0));
        let a = dt_s / (self.lag_s + dt_s);
        let next = *lq + a * (q - *lq);
        let rate = if self.lag_s > 0.0 {
            (q - next) / self.lag_s
        } else {
            qdot
        };
        self.lagged = Some((next, rate));
    }

    /// The joint angle the servo aims at now and its rate (rad, rad/s).
    pub fn target(&self, leg: &Leg, leader_intent_q: Option<f64>) -> (f64, f64) {
        let (lead_q, lead_qdot) = match (self.follows_intent, leader_intent_q) {
            (true, Some(q)) => (q, 0.0),
            _ => self
                .lagged
                .unwrap_or((leg.q(self.leader), leg.qdot(self.leader))),
        };
        let (leader, follower) = (self.coupling.leader_map(), self.coupling.follower_map());
        let theta = self.coupling.follower_rad(leader.theta(lead_q));
        let rate = self.coupling.follower_rate(leader.theta_dot(lead_qdot));
        (follower.q(theta), follower.sign * rate)
    }
}

/// How the cooperative wearer is set up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CooperativeConfig {
    /// The servo on a knee or ankle that no actuator drives (and on a held knee).
    pub servo: Servo,
    /// The hip's balance servo.
    pub hip_servo: Servo,
    /// Reaction time of a coupled servo, s (see [`CouplingServo::lag_s`]).
    pub reaction_lag_s: f64,
    /// The wearer's own effort on an actuated joint: a PD toward its intent, with no gravity
    /// compensation, so it fades as the actuator takes the load.
    pub assist: Servo,
    /// Coupled servos follow the wearer's intent for the leader (not its angle).
    pub follows_intent: bool,
}

/// The cooperative wearer on the shipped leg's joint names (`hip`, `knee`, `ankle`, links
/// `payload` and `tibia`).
///
/// - The hip balances: its implicit spring aims at the angle that puts the centre of mass over
///   the paper's line of gravity ([`Balance`]), with the weight beyond it compensated.
/// - A knee or ankle with no actuator follows the other through the paper's coupling; with no
///   actuator at all, the knee holds the angle it starts at and the ankle follows it.
/// - Each actuated joint gets the assist PD toward the wearer's intent.
#[derive(Debug, Clone, PartialEq)]
pub struct Cooperative {
    balance: Balance,
    config: CooperativeConfig,
    /// Joints held where they started: (joint, angle).
    holds: Vec<(JointId, f64)>,
    servos: Vec<CouplingServo>,
    joints: Vec<JointId>,
    /// The explicit torques of the last step.
    explicit: Vec<(JointId, f64)>,
    shortfall: Option<String>,
}

impl Cooperative {
    /// The wearer for a leg whose `actuated` joints carry actuators; sets its damping on `leg`.
    pub fn new(
        leg: &mut Leg,
        actuated: &[JointId],
        config: CooperativeConfig,
    ) -> Result<Cooperative, LegError> {
        let balance = Balance::for_leg(leg)?;
        let knee = leg.joint("knee")?;
        let ankle = leg.joint("ankle")?;
        let coupled = |joint, leader, coupling| CouplingServo {
            joint,
            leader,
            coupling,
            servo: config.servo,
            lag_s: config.reaction_lag_s,
            lagged: None,
            follows_intent: config.follows_intent,
        };
        let (mut holds, mut servos) = (Vec::new(), Vec::new());
        match (actuated.contains(&knee), actuated.contains(&ankle)) {
            (true, false) => servos.push(coupled(ankle, knee, Coupling::AnkleFollowsKnee)),
            (false, true) => servos.push(coupled(knee, ankle, Coupling::KneeFollowsAnkle)),
            (true, true) => {}
            (false, false) => {
                holds.push((knee, leg.q(knee)));
                servos.push(coupled(ankle, knee, Coupling::AnkleFollowsKnee));
            }
        }
        for &(j, _) in &holds {
            leg.set_joint_damping(j, config.servo.kd);
        }
        for s in &servos {
            leg.set_joint_damping(s.joint, s.servo.kd);
        }
        leg.set_joint_damping(balance.hip, config.hip_servo.kd);
        for j in actuated {
            leg.set_joint_damping(*j, config.assist.kd);
        }
        let mut joints: Vec<JointId> = holds.iter().map(|(j, _)| *j).collect();
        joints.extend(servos.iter().map(|s| s.joint));
        joints.push(balance.hip);
        if config.assist.kp > 0.0 || config.assist.kd > 0.0 {
            joints.extend_from_slice(actuated);
        }
        Ok(Cooperative {
            balance,
            config,
            holds,
            servos,
            joints,
            explicit: Vec::with_capacity(4),
            shortfall: None,
        })
    }

    /// The balance rule it keeps.
    pub fn balance(&self) -> &Balance {
        &self.balance
    }

    /// Its servos on joints no actuator drives.
    pub fn servos(&self) -> &[CouplingServo] {
        &self.servos
    }
}

impl Wearer for Cooperative {
    fn joints(&self) -> &[JointId] {
        &self.joints
    }

    fn prepare(
        &mut self,
        leg: &mut Leg,
        intents_q: &[(JointId, f64)],
        dt_s: f64,
    ) -> &[(JointId, f64)] {
        self.explicit.clear();
        for &(joint, q) in &self.holds {
            leg.set_joint_spring(joint, self.config.servo.kp, q);
            self.explicit.push((joint, -leg.gravity_torque_nm(joint)));
        }
        for s in &mut self.servos {
            s.track(leg, dt_s);
            let intent = intents_q
                .iter()
                .find(|(j, _)| *j == s.leader)
                .map(|(_, q)| *q);
            // The target's rate is left out: taken from a joint resting on its stop, it
            // chatters with the stop and the servo would feed that back.
            let (target, _rate) = s.target(leg, intent);
            leg.set_joint_spring(s.joint, s.servo.kp, target);
            self.explicit
                .push((s.joint, -leg.gravity_torque_nm(s.joint)));
        }
        let target = self.balance.hip_target(leg);
        self.shortfall = target.shortfall;
        let hip = self.balance.hip;
        leg.set_joint_spring(hip, self.config.hip_servo.kp, target.q_rad);
        self.explicit.push((hip, -leg.gravity_torque_nm(hip)));
        if self.config.assist.kp > 0.0 {
            for &(j, q) in intents_q {
                leg.set_joint_spring(j, self.config.assist.kp, q);
            }
        }
        &self.explicit
    }

    fn torque_nm(&self, leg: &Leg, joint: JointId) -> f64 {
        let explicit: f64 = self
            .explicit
            .iter()
            .filter(|(j, _)| *j == joint)
            .map(|(_, t)| t)
            .sum();
        explicit + leg.spring_damper_torque_nm(joint)
    }

    fn shortfall(&self) -> Option<&str> {
        self.shortfall.as_deref()
    }
}
