//! A human wearer: torque generators of limited strength at the ankle, knee and hip, driven by
//! an internal model's feed-forward and a delayed feedback, on top of undelayed intrinsic
//! stiffness and damping.
//!
//! Each physics step, on each of its joints:
//!
//! ```text
//! active  = clamp(ff + M (kp e(t - d) + kd e'(t - d) + ki integral of e(t - d)),  strength)
//! tissue  = -k_i (q - q_intent(t)) - c_i q'          (Rapier's implicit joint drive)
//! wearer  = active + tissue
//! ```
//!
//! - `e = q_intent - q` is the tracking error, felt `d` seconds late (the sensorimotor delay,
//!   default 0.1 s). It feels the device only this way: the actuator's torque changes the
//!   state, and the state reaches it late. It never reads the device's torque.
//! - `ff` is the internal model's torque for the intended movement: the inverse dynamics from
//!   rest (gravity plus the mass matrix times the intended acceleration) of a copy of the leg
//!   whose payload is off (the caller builds it; the scenario's `payload_estimate_factor`,
//!   default 0.9), evaluated once per
//!   [`HumanConfig::model_period_s`] at the middle of the period (its gravity torques every
//!   period, its mass matrix every fourth). It leaves out the velocity terms; the feedback
//!   takes them up.
//! - The strength is [`crate::strength`]'s, at the current angle and speed (a muscle's
//!   force-length-velocity is not delayed). The integral stops while the torque is at the limit.
//! - The intended movement ([`Movement`]) is minimum-jerk at the knee between its points; the ankle follows it
//!   through the paper's coupling; the hip keeps the internal model's centre of mass over the
//!   paper's line of gravity ([`Balance`]) at the intended knee and ankle.

mod config;
mod movement;
mod pacing;

pub use config::{FeedbackGains, HumanConfig, HumanJoint, Intrinsic};
pub use movement::{Movement, MovementError};
pub use pacing::{Failure, Pacing};

use std::collections::VecDeque;

use softleg_leg::statics::inverse_dynamics_at_rest;
use softleg_leg::{JointId, Leg, LegError, ThetaMap};

use crate::adaptation::{Adaptation, TrialFeedback};
use crate::balance::Balance;
use crate::seam::{Effort, Wearer};
use crate::strength::{BodyJoint, JointStrength, Limits};

/// The internal model's mass matrix is taken afresh every this many model updates (0.2 s at the
/// paper's 0.05 s period); its gravity torques every update.
const MASS_MATRIX_EVERY: u64 = 4;

/// One driven joint's state between steps.
#[derive(Debug, Clone)]
struct Driven {
    id: JointId,
    settings: HumanJoint,
    strength: JointStrength,
    /// (angle error, rate error) of past steps, oldest first: the delay line.
    felt: VecDeque<(f64, f64)>,
    integral: f64,
    /// The internal model's torque for this period, N m.
    ff_nm: f64,
    /// The learned feed-forward now, N m.
    learned_nm: f64,
    /// The feedback's torque summed per period over the trial, N m s / dt, and the steps
    /// summed.
    felt_sum_nm: Vec<f64>,
    felt_steps: Vec<u32>,
    /// This step's feedback acceleration, `kp e + kd e' + ki integral of e`, rad/s^2, and the
    /// delayed angle error it came from, rad.
    feedback_rad_s2: f64,
    felt_error_rad: f64,
    /// The intent now (rad, rad/s).
    intent: (f64, f64),
    /// The last step's active torque and its limits.
    active_nm: f64,
    /// The torque it wanted before the strength cut it, N m.
    wanted_nm: f64,
    limits: Limits,
    /// Whether the last step's torque was cut to the strength.
    saturated: bool,
}

/// The human wearer on the shipped leg's joint names (`ankle`, `knee`, `hip`; balance links
/// `payload` and `tibia`).
pub struct Human {
    config: HumanConfig,
    driven: Vec<Driven>,
    joints: Vec<JointId>,
    /// The internal model: a copy of the leg (no joint limits) with the estimated payload.
    model: Leg,
    balance: Balance,
    /// The real hip's stops, rad: the plan stays within them.
    hip_range_rad: Option<[f64; 2]>,
    delay_steps: usize,
    next_model_s: f64,
    /// The hip's intent at the last two model updates (rad) and when the later was for.
    hip_plan: (f64, f64, f64),
    /// The internal model's mass matrix at the intended posture (ankle, knee, hip), kg m^2.
    mass_matrix: nalgebra::DMatrix<f64>,
    /// Model updates so far.
    updates: u64,
    explicit: Vec<(JointId, f64)>,
    /// The person's own clock along the plan, s, and its pace (0..=1).
    plan_s: f64,
    pace: f64,
    /// The pace's rate of change, 1/s.
    pace_rate: f64,
    /// How long a joint has been at its strength with the plan stopped, s.
    stalled_s: f64,
    failure: Option<Failure>,
    /// Whether, having given up, it has started back.
    returning: bool,
    /// What is left of its feedback: 1, fading to 0 once it has given up (it lets go).
    effort_scale: f64,
    shortfall: Option<String>,
    /// The internal model's last failure, kept until it succeeds again (its feed-forward is
    /// then that of its last good update).
    model_failure: Option<String>,
}

impl std::fmt::Debug for Human {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Human")
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl Human {
    /// The wearer of `leg`, with `model` its internal model (a leg built without joint limits,
    /// with the payload it believes it carries); sets its tissue damping on `leg`.
    pub fn new(leg: &mut Leg, model: Leg, config: HumanConfig) -> Result<Human, LegError> {
        let balance = Balance::for_leg(&model)?;
        let mut driven = Vec::with_capacity(3);
        for (name, joint, settings) in [
            ("ankle", BodyJoint::Ankle, config.ankle),
            ("knee", BodyJoint::Knee, config.knee),
            ("hip", BodyJoint::Hip, config.hip),
        ] {
            let id = leg.joint(name)?;
            leg.set_joint_damping(id, settings.intrinsic.damping_nm_s_per_rad);
            driven.push(Driven {
                id,
                settings,
                strength: JointStrength::of(joint, &config.subject),
                felt: VecDeque::new(),
                integral: 0.0,
                ff_nm: 0.0,
                learned_nm: 0.0,
                felt_sum_nm: Vec::new(),
                felt_steps: Vec::new(),
                feedback_rad_s2: 0.0,
                felt_error_rad: 0.0,
                intent: (leg.q(id), 0.0),
                active_nm: 0.0,
                limits: Limits {
                    min_nm: 0.0,
                    max_nm: 0.0,
                },
                saturated: false,
                wanted_nm: 0.0,
            });
        }
        let delay_steps = (config.delay_s / leg.dt_s()).round().max(0.0) as usize;
        let hip = leg.q(balance.hip);
        let hip_range_rad = leg.limits(balance.hip);
        Ok(Human {
            hip_range_rad,
            joints: driven.iter().map(|d| d.id).collect(),
            driven,
            model,
            balance,
            delay_steps,
            next_model_s: 0.0,
            hip_plan: (hip, hip, 0.0),
            mass_matrix: nalgebra::DMatrix::zeros(3, 3),
            updates: 0,
            explicit: Vec::with_capacity(3),
            plan_s: 0.0,
            pace: 1.0,
            pace_rate: 0.0,
            stalled_s: 0.0,
            failure: None,
            returning: false,
            effort_scale: 1.0,
            shortfall: None,
            model_failure: None,
            config,
        })
    }

    /// Its settings.
    pub fn config(&self) -> &HumanConfig {
        &self.config
    }

    /// The hip angle that balances the internal model at the intended knee and ankle of `t`.
    fn planned_hip_q(&mut self, time_s: f64) -> Result<f64, LegError> {
        let m = &self.config.movement;
        let (knee, ankle) = (self.driven[1].id, self.driven[0].id);
        self.model
            .set_posture(&[(knee, m.knee(time_s).0), (ankle, m.ankle(time_s).0)])?;
        let target = self.balance.hip_target(&self.model);
        self.shortfall = target.shortfall;
        // The rule's angle is only known to a turn: take the turn nearest the last plan, so a
        // lean that passes a half turn does not jump. The internal model has no joint stops;
        // the person does not aim past the real ones.
        let last = self.hip_plan.1;
        let turns = ((last - target.q_rad) / std::f64::consts::TAU).round();
        let q = target.q_rad + turns * std::f64::consts::TAU;
        Ok(match self.hip_range_rad {
            Some([lo, hi]) => q.clamp(lo, hi),
            None => q,
        })
    }

    /// The internal model's update at `t`: the hip's plan for the coming period and every
    /// joint's feed-forward for its middle.
    fn update_model(&mut self, time_s: f64) -> Result<(), LegError> {
        let period = self.config.model_period_s;
        // The plan's own clock: it moves `pace` seconds of plan per second.
        let (plan, r) = (self.plan_s, self.pace);
        let next_hip = self.planned_hip_q(plan + r * period)?;
        let (_, prev_hip, _) = self.hip_plan;
        let rate_before = (prev_hip - self.hip_plan.0) / period;
        self.hip_plan = (prev_hip, next_hip, time_s);
        let rate = (next_hip - prev_hip) / period;
        let mid = plan + 0.5 * r * period;
        let m = &self.config.movement;
        let (ka, kn) = (m.ankle(mid), m.knee(mid));
        // On the person's clock q(plan(t)): q' = q_p r, q'' = q_pp r^2 + q_p r'.
        let r_dot = self.pace_rate;
        let (ka, kn) = (
            (ka.0, ka.1 * r, ka.2 * r * r + ka.1 * r_dot),
            (kn.0, kn.1 * r, kn.2 * r * r + kn.1 * r_dot),
        );
        let posture = [
            (self.driven[0].id, ka.0),
            (self.driven[1].id, kn.0),
            (self.driven[2].id, 0.5 * (prev_hip + next_hip)),
        ];
        // The hip's acceleration is the second difference of its plan, centred on `t` rather
        // than on the middle of the period: half a period early, on a slow joint.
        let qdd = [ka.2, kn.2, (rate - rate_before) / period];
        if self.updates.is_multiple_of(MASS_MATRIX_EVERY) {
            // The mass matrix changes slowly along the movement: Rapier's response to probe
            // torques (4 steps of the copy) gives it every few periods.
            self.mass_matrix =
                inverse_dynamics_at_rest(&mut self.model, &posture, &[0.0; 3])?.mass_matrix;
        } else {
            self.model.set_posture(&posture)?;
        }
        self.updates += 1;
        // Holding a serial chain at rest takes minus gravity's torque beyond each joint.
        for (k, d) in self.driven.iter_mut().enumerate() {
            let inertial: f64 = (0..3).map(|c| self.mass_matrix[(k, c)] * qdd[c]).sum();
            d.ff_nm = -self.model.gravity_torque_nm(d.id) + inertial;
        }
        Ok(())
    }

    /// Its pace for this step, from the effort it felt `delay` ago; a failure when it has
    /// stood still at its strength for too long.
    fn update_pace(&mut self, time_s: f64, dt_s: f64) {
        let pacing = self.config.pacing;
        if self.failure.is_some() {
            // Having given up, it lets go: its feedback fades over the return.
            self.effort_scale = (self.effort_scale - dt_s / pacing.return_s).max(0.0);
            // It stops the movement (the pace falls to 0), then goes back.
            if !self.returning {
                let a = dt_s / (pacing.time_constant_s + dt_s);
                self.pace -= a * self.pace;
                if self.pace < 0.02 {
                    let m = &self.config.movement;
                    let knee_now = m.knee(self.plan_s).0;
                    if let Ok(back) =
                        Movement::ramp(knee_now, m.start_q_rad(), self.plan_s, pacing.return_s)
                    {
                        self.config.movement = back;
                    }
                    self.pace = 1.0;
                    self.returning = true;
                }
            }
            self.plan_s += self.pace * dt_s;
            return;
        }
        // How far a joint at its strength has fallen behind where it pushes, as felt (the
        // errors are the delayed ones).
        let lag = self
            .driven
            .iter()
            .filter(|d| d.saturated)
            .map(|d| d.felt_error_rad * d.wanted_nm.signum())
            .fold(0.0, f64::max);
        let target = pacing.target(lag);
        let a = dt_s / (pacing.time_constant_s + dt_s);
        self.pace_rate = a * (target - self.pace) / dt_s;
        self.pace += a * (target - self.pace);
        if lag >= pacing.stop_lag_rad {
            self.stalled_s += dt_s;
        } else {
            self.stalled_s = 0.0;
        }
        if self.stalled_s > pacing.give_up_s {
            self.give_up(time_s);
        }
        self.plan_s += self.pace * dt_s;
    }

    /// It cannot go on: back to the start of the movement, and the failure kept.
    fn give_up(&mut self, time_s: f64) {
        let Some(d) = self.driven.iter().find(|d| d.saturated) else {
            return;
        };
        let m = &self.config.movement;
        let knee_now = m.knee(self.plan_s).0;
        let name =
            ["ankle", "knee", "hip"][self.driven.iter().position(|x| x.id == d.id).unwrap_or(0)];
        self.failure = Some(Failure {
            joint: name.to_string(),
            time_s,
            what: format!(
                "at its strength ({:.0} N m of {:.0} wanted) for {:.1} s with the movement stopped at knee {:.1} deg; went back to the start",
                d.limits.toward(d.wanted_nm),
                d.wanted_nm.abs(),
                self.config.pacing.give_up_s,
                ThetaMap::KNEE.theta(knee_now).to_degrees(),
            ),
        });
    }

    /// Every joint's intent at `t` (the hip between its planned ends).
    fn intents(&mut self, time_s: f64) {
        let m = &self.config.movement;
        let (plan, r) = (self.plan_s, self.pace);
        let (a, k) = (m.ankle(plan), m.knee(plan));
        self.driven[0].intent = (a.0, a.1 * r);
        self.driven[1].intent = (k.0, k.1 * r);
        let (from, to, at) = self.hip_plan;
        let period = self.config.model_period_s;
        let s = ((time_s - at) / period).clamp(0.0, 1.0);
        self.driven[2].intent = (from + (to - from) * s, (to - from) / period);
    }
}

impl Wearer for Human {
    fn joints(&self) -> &[JointId] {
        &self.joints
    }

    fn prepare(
        &mut self,
        leg: &mut Leg,
        _intents_q: &[(JointId, f64)],
        dt_s: f64,
    ) -> &[(JointId, f64)] {
        let t = leg.time_s();
        self.update_pace(t, dt_s);
        if t >= self.next_model_s - 1e-9 {
            self.model_failure = self
                .update_model(t)
                .err()
                .map(|e| format!("the internal model failed: {e}"));
            self.next_model_s += self.config.model_period_s;
        }
        self.intents(t);
        self.explicit.clear();
        for d in &mut self.driven {
            let (q, qdot) = (leg.q(d.id), leg.qdot(d.id));
            d.felt.push_back((d.intent.0 - q, d.intent.1 - qdot));
            while d.felt.len() > self.delay_steps + 1 {
                d.felt.pop_front();
            }
            // Before the delay line fills, it feels the first state it had.
            let (e, edot) = d.felt.front().copied().unwrap_or((0.0, 0.0));
            let g = d.settings.feedback;
            d.feedback_rad_s2 = self.effort_scale
                * (g.kp_per_s2 * e + g.kd_per_s * edot + g.ki_per_s3 * d.integral);
            d.felt_error_rad = e;
        }
        // The feedback asks for accelerations; the internal model's mass matrix turns them
        // into torques, so a joint's correction does not throw the others.
        let n = self.driven.len();
        // What it learns is indexed by its own clock along the plan.
        let plan = self.plan_s;
        let bin = (plan / self.config.model_period_s + 1e-9).floor().max(0.0) as usize;
        for k in 0..n {
            let coupled: f64 = (0..n)
                .map(|c| self.mass_matrix[(k, c)] * self.driven[c].feedback_rad_s2)
                .sum();
            let learned = self.config.learned.feed_forward_nm(k, plan);
            let d = &mut self.driven[k];
            let (q, qdot) = (leg.q(d.id), leg.qdot(d.id));
            d.learned_nm = learned;
            let wanted = d.ff_nm + learned + coupled;
            d.limits = d.strength.limits(q, qdot);
            d.active_nm = wanted.clamp(d.limits.min_nm, d.limits.max_nm);
            d.wanted_nm = wanted;
            d.saturated = d.active_nm != wanted;
            // The signal it learns from: what its feedback gave after the strength cut, and its
            // tissue's pull toward the intent (undelayed; what its stretched muscles feel),
            // together the correction the feed-forwards left to be made.
            let tissue = -d.settings.intrinsic.stiffness_nm_per_rad * (q - d.intent.0)
                - d.settings.intrinsic.damping_nm_s_per_rad * qdot;
            if d.felt_sum_nm.len() <= bin {
                d.felt_sum_nm.resize(bin + 1, 0.0);
                d.felt_steps.resize(bin + 1, 0);
            }
            d.felt_sum_nm[bin] += d.active_nm - d.ff_nm - d.learned_nm + tissue;
            d.felt_steps[bin] += 1;
            if !d.saturated {
                d.integral += d.felt_error_rad * dt_s;
            }
            let k_tissue = d.settings.intrinsic.stiffness_nm_per_rad;
            leg.set_joint_spring(d.id, k_tissue, d.intent.0);
            self.explicit.push((d.id, d.active_nm));
        }
        &self.explicit
    }

    fn torque_nm(&self, leg: &Leg, joint: JointId) -> f64 {
        let active = self
            .driven
            .iter()
            .find(|d| d.id == joint)
            .map_or(0.0, |d| d.active_nm);
        active + leg.spring_damper_torque_nm(joint)
    }

    fn shortfall(&self) -> Option<&str> {
        self.model_failure.as_deref().or(self.shortfall.as_deref())
    }

    fn effort(&self, joint: JointId) -> Option<Effort> {
        let d = self.driven.iter().find(|d| d.id == joint)?;
        Some(Effort {
            active_nm: d.active_nm,
            wanted_nm: d.wanted_nm,
            limit_nm: d.limits.toward(d.wanted_nm),
            saturated: d.saturated,
        })
    }

    fn intent_q(&self, joint: JointId) -> Option<f64> {
        self.driven
            .iter()
            .find(|d| d.id == joint)
            .map(|d| d.intent.0)
    }

    fn failure(&self) -> Option<&Failure> {
        self.failure.as_ref()
    }

    fn learned(&self) -> Option<Adaptation> {
        Some(
            self.config
                .learned
                .learn(&self.felt(), &self.config.learning),
        )
    }
}

impl Human {
    /// What its feedback did in this trial so far, per period.
    pub fn felt(&self) -> TrialFeedback {
        TrialFeedback {
            period_s: self.config.model_period_s,
            feedback_nm: self
                .driven
                .iter()
                .map(|d| {
                    d.felt_sum_nm
                        .iter()
                        .zip(&d.felt_steps)
                        .map(|(s, n)| if *n > 0 { s / f64::from(*n) } else { 0.0 })
                        .collect()
                })
                .collect(),
        }
    }
}
