//! What the actuators push on: the Rapier leg with its wearer, or the paper's closed-form loads.

use softleg_leg::paper;
use softleg_leg::wearer::{Balance, Servo};
use softleg_leg::{JointId, Leg, ThetaMap};

use crate::ScenarioError;

/// The paper's mechanics of one joint (Eq. 23, 26-31): `J theta'' + c theta' + k theta = tau - L`.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedFormJoint {
    /// Which load law.
    pub law: LoadLaw,
    /// Payload W, kg.
    pub payload_kg: f64,
    /// `c`, N m s/rad.
    pub damping_nm_s_per_rad: f64,
    /// `k`, N m/rad (acting on the bending angle in rad, as in the paper).
    pub stiffness_nm_per_rad: f64,
    /// The one-sided stop below, rad.
    pub stop_rad: f64,
    /// The end of the actuator's bending range above (180 deg), rad.
    pub upper_stop_rad: f64,
    /// Bending angle, rad.
    pub theta_rad: f64,
    /// Bending rate, rad/s.
    pub omega_rad_s: f64,
}

/// The paper's load laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadLaw {
    /// Eq. 30-31: constant `9.8 W x1`, `J = W x1^2`.
    Ankle,
    /// Eq. 26-29 with the coupling of Eq. 25: `9.8 W (L_T cos beta - x1)`,
    /// `J = W (L_T cos beta - x1)^2`, `beta = S (alpha - 40 deg) + 60 deg`.
    Knee,
}

impl ClosedFormJoint {
    /// Load torque at the current angle, N m.
    pub fn load_nm(&self) -> f64 {
        match self.law {
            LoadLaw::Ankle => paper::ankle_load_nm(self.payload_kg),
            LoadLaw::Knee => paper::knee_load_nm(
                self.payload_kg,
                paper::coupled_ankle_deg(self.theta_rad.to_degrees()),
            ),
        }
    }

    /// Load inertia at the current angle, kg m^2 (the knee's goes to zero at 157.1 deg).
    pub fn inertia_kg_m2(&self) -> f64 {
        match self.law {
            LoadLaw::Ankle => paper::ankle_inertia_kg_m2(self.payload_kg),
            LoadLaw::Knee => paper::knee_inertia_kg_m2(
                self.payload_kg,
                paper::coupled_ankle_deg(self.theta_rad.to_degrees()),
            ),
        }
    }

    /// One step with actuator torque `tau_nm`, implicit in the damping and stiffness terms:
    /// `omega' = (J omega + dt (tau - L - k theta)) / (J + c dt + k dt^2)`, `theta' = theta +
    /// dt omega'`. The denominator stays above `c dt > 0` for any `J >= 0`, so the knee's
    /// vanishing inertia near 157.1 deg needs no floor: the equation then becomes first order,
    /// `c theta' = tau - L - k theta`. The stops are inelastic.
    pub fn step(&mut self, tau_nm: f64, dt_s: f64) {
        let (j, c, k) = (
            self.inertia_kg_m2(),
            self.damping_nm_s_per_rad,
            self.stiffness_nm_per_rad,
        );
        let drive = tau_nm - self.load_nm() - k * self.theta_rad;
        let mut omega = (j * self.omega_rad_s + dt_s * drive) / (j + c * dt_s + k * dt_s * dt_s);
        let mut theta = self.theta_rad + dt_s * omega;
        if theta <= self.stop_rad {
            theta = self.stop_rad;
            omega = omega.max(0.0);
        }
        if theta >= self.upper_stop_rad {
            theta = self.upper_stop_rad;
            omega = omega.min(0.0);
        }
        self.theta_rad = theta;
        self.omega_rad_s = omega;
    }
}

/// A wearer servo on a joint that no actuator drives: it follows the paper's ankle-knee
/// coupling from the other joint's actual angle, with the weight beyond the joint compensated.
#[derive(Debug, Clone, PartialEq)]
pub struct CouplingServo {
    /// The joint it drives.
    pub joint: JointId,
    /// The joint whose angle it follows.
    pub leader: JointId,
    /// `true` for the ankle following the knee, `false` for the knee following the ankle.
    pub ankle_follows_knee: bool,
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
        if self.ankle_follows_knee {
            let alpha = ThetaMap::KNEE.theta(lead_q).to_degrees();
            let beta = paper::coupled_ankle_deg(alpha).to_radians();
            (
                ThetaMap::ANKLE.q(beta),
                ThetaMap::ANKLE.sign * paper::COUPLING_S * ThetaMap::KNEE.theta_dot(lead_qdot),
            )
        } else {
            let beta = ThetaMap::ANKLE.theta(lead_q).to_degrees();
            let alpha = paper::coupled_knee_deg(beta);
            (
                ThetaMap::KNEE.q(alpha.to_radians()),
                ThetaMap::KNEE.sign * ThetaMap::ANKLE.theta_dot(lead_qdot) / paper::COUPLING_S,
            )
        }
    }
}

/// The leg and the wearer around the actuators.
///
/// The wearer's servos are PD laws whose stiffness and damping Rapier integrates implicitly (a
/// joint spring toward the target and joint damping, [`Leg::set_joint_spring`]); only the
/// gravity compensation is applied as a torque. Explicit PD torques on
/// the light tibia need a step under 1 ms to stay stable; the implicit ones do not, and they
/// carry no effort limit.
pub struct Multibody {
    /// The leg.
    pub leg: Leg,
    /// The balance rule for the hip.
    pub balance: Balance,
    /// Stiffness and damping of the hip's balance servo.
    pub hip_servo: Servo,
    /// Servos on the joints no actuator drives.
    pub servos: Vec<CouplingServo>,
    /// The wearer's own effort on the actuated joints: a PD toward the actuator's set-point,
    /// with no gravity compensation, so it fades as the actuator's integral action takes the load.
    pub assist: Servo,
    /// The actuated joints, in the order of the scenario's actuators.
    pub actuated: Vec<JointId>,
    /// Explicit torques of this step: actuators first, then the wearer's explicit parts.
    pub torques: Vec<(JointId, f64)>,
    /// Why the balance is out of reach this step, if it is.
    pub balance_shortfall: Option<String>,
}

impl std::fmt::Debug for Multibody {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Multibody")
            .field("leg", &self.leg)
            .field("servos", &self.servos)
            .finish_non_exhaustive()
    }
}

impl Multibody {
    /// The wearer for the shipped leg's joint names: the hip balances; a knee or ankle without
    /// an actuator follows the other through the coupling.
    pub fn new(
        mut leg: Leg,
        actuated: &[&str],
        servo: Servo,
        hip_servo: Servo,
        lag_s: f64,
        assist: Servo,
        follows_intent: bool,
    ) -> Result<Multibody, ScenarioError> {
        let asset = |e: softleg_leg::LegError| ScenarioError::Asset(e.to_string());
        let balance = Balance::for_leg(&leg).map_err(asset)?;
        let knee = leg.joint("knee").map_err(asset)?;
        let ankle = leg.joint("ankle").map_err(asset)?;
        let mut servos = Vec::new();
        let has = |name: &str| actuated.contains(&name);
        let coupled = |joint, leader, ankle_follows_knee| CouplingServo {
            joint,
            leader,
            ankle_follows_knee,
            servo,
            lag_s,
            lagged: None,
            follows_intent,
        };
        match (has("knee"), has("ankle")) {
            (true, false) => servos.push(coupled(ankle, knee, true)),
            (false, true) => servos.push(coupled(knee, ankle, false)),
            (true, true) => {}
            (false, false) => {
                return Err(ScenarioError::Invalid {
                    field: "actuators".into(),
                    message: "multibody mode needs an actuator on 'knee' or 'ankle'".into(),
                });
            }
        }
        let actuated: Vec<JointId> = actuated
            .iter()
            .map(|n| leg.joint(n))
            .collect::<Result<_, _>>()
            .map_err(asset)?;
        for s in &servos {
            leg.set_joint_damping(s.joint, s.servo.kd);
        }
        leg.set_joint_damping(balance.hip, hip_servo.kd);
        for j in &actuated {
            leg.set_joint_damping(*j, assist.kd);
        }
        Ok(Multibody {
            leg,
            balance,
            hip_servo,
            servos,
            assist,
            actuated,
            torques: Vec::with_capacity(8),
            balance_shortfall: None,
        })
    }

    /// Sets the wearer's springs for the coming step and appends the wearer's explicit torques
    /// (gravity compensation) to [`Multibody::torques`], after the
    /// actuators'. `setpoints_q` are the wearer's intents for the actuated joints (joint
    /// coordinates).
    pub fn prepare_wearer(&mut self, setpoints_q: &[f64], dt_s: f64) {
        for k in 0..self.servos.len() {
            self.servos[k].track(&self.leg, dt_s);
            let s = &self.servos[k];
            let intent = self
                .actuated
                .iter()
                .position(|j| *j == s.leader)
                .and_then(|i| setpoints_q.get(i).copied());
            // The target's rate is left out: taken from a joint resting on its stop, it
            // chatters with the stop and the servo would feed that back.
            let (target, _rate) = s.target(&self.leg, intent);
            let joint = s.joint;
            self.leg.set_joint_spring(joint, s.servo.kp, target);
            let explicit = -self.leg.gravity_torque_nm(joint);
            self.torques.push((joint, explicit));
        }
        let target = self.balance.hip_target(&self.leg);
        self.balance_shortfall = target.shortfall;
        let hip = self.balance.hip;
        self.leg
            .set_joint_spring(hip, self.hip_servo.kp, target.q_rad);
        let explicit = -self.leg.gravity_torque_nm(hip);
        self.torques.push((hip, explicit));
        if self.assist.kp > 0.0 {
            for (j, q) in self.actuated.iter().zip(setpoints_q) {
                self.leg.set_joint_spring(*j, self.assist.kp, *q);
            }
        }
    }

    /// The wearer's whole torque on a joint now: its explicit part from the last step plus
    /// its implicit spring and damping at the current state.
    pub fn wearer_torque_nm(&self, joint: JointId) -> f64 {
        let explicit: f64 = self
            .torques
            .iter()
            .skip(self.actuated.len())
            .filter(|(j, _)| *j == joint)
            .map(|(_, t)| t)
            .sum();
        explicit + self.leg.spring_damper_torque_nm(joint)
    }

    /// The joints the wearer acts on: coupled servos, the hip, and (with an assist) the
    /// actuated joints.
    pub fn wearer_joints(&self) -> Vec<JointId> {
        let mut j: Vec<JointId> = self.servos.iter().map(|s| s.joint).collect();
        j.push(self.balance.hip);
        if self.assist.kp > 0.0 || self.assist.kd > 0.0 {
            j.extend_from_slice(&self.actuated);
        }
        j
    }
}
