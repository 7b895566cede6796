//! The Rapier leg with its wearer: the actuators push on it as joint-torque plugins.

use std::cell::RefCell;

use softleg_actuator::{ActuatorError, Statics};
use softleg_bench::Actuator;
use softleg_leg::paper::Coupling;
use softleg_leg::{JointId, Leg, LegConfig, LegDescription, LegError, ThetaMap};
use softleg_plugin::JointTorque;
use softleg_wearer::strength::BodyJoint;
use softleg_wearer::{
    Adaptation, Balance, Cooperative, CooperativeConfig, Movement, Servo, Wearer,
};

use softleg_units::{NonNegative, Positive};

use super::effort::EffortStats;
use super::human;
use crate::ScenarioError;
use crate::assets::Assets;
use crate::channel::Channel;
use crate::file::{Condition, CouplingSource, Device, ScenarioFile, Segments, WearerKind};

/// A worn, vented bag: the surrogate's elastic torque at zero gauge pressure, which resists
/// opening (the Zero-Torque condition).
pub(crate) struct VentedBag {
    joint: JointId,
    map: ThetaMap,
    surrogate: Actuator,
}

impl VentedBag {
    /// Its torque on the joint at coordinate `q`, N m (joint sense).
    fn torque_nm(&self, q_rad: f64) -> f64 {
        let theta = self.map.theta(q_rad).clamp(0.0, std::f64::consts::PI);
        self.map.sign * -self.surrogate.elastic_torque_nm(theta)
    }
}

/// The vented bag of each of the file's actuators on `leg`; an actuator on a joint the leg
/// does not have, or that has no actuator mount, is refused naming the field (as the assisting
/// condition refuses it).
fn vented_bags(f: &ScenarioFile, leg: &Leg) -> Result<Vec<VentedBag>, ScenarioError> {
    let mut bags = Vec::with_capacity(f.actuators.len());
    for (i, a) in f.actuators.iter().enumerate().filter(|(_, a)| a.worn) {
        let map = crate::theta_map(&a.joint).ok_or_else(|| ScenarioError::Invalid {
            field: format!("actuators[{i}].joint"),
            message: format!(
                "no actuator mount on joint '{}' (there are: knee, ankle, hip)",
                a.joint
            ),
        })?;
        bags.push(VentedBag {
            joint: leg.joint(&a.joint)?,
            map,
            surrogate: Actuator::default_calibrated(),
        });
    }
    Ok(bags)
}

/// Empty statistics for every joint of `leg`, each knowing its extension sense (a joint other
/// than the shipped leg's hip, knee and ankle counts extension as raising its coordinate).
fn effort_stats(leg: &Leg) -> Vec<EffortStats> {
    leg.joint_names()
        .iter()
        .map(|name| {
            EffortStats::new(BodyJoint::from_name(name).map_or(1.0, BodyJoint::extension_sign))
        })
        .collect()
}

/// Distance from the joint along each segment at which a worn actuator's halves sit, m.
const STRAP_OFFSET_M: f64 = 0.08;

/// Height of the control box (the valves) above the hip, on the trunk, m: a belt.
const BOX_ABOVE_HIP_M: f64 = 0.10;

/// The description with each worn actuator's mass strapped on, half on each segment its joint
/// joins (on the root, the foot, it changes nothing that moves), and its valve's in the control
/// box on the trunk.
fn worn_description(
    f: &ScenarioFile,
    description: &LegDescription,
) -> Result<LegDescription, ScenarioError> {
    let mut worn = description.clone();
    for (i, a) in f.actuators.iter().enumerate().filter(|(_, a)| a.worn) {
        let m = a.mass_kg.get();
        let Some(j) = description.joint(&a.joint) else {
            continue;
        };
        let (parent, child) = (j.parent.clone(), j.child.clone());
        // The joint sits at `xyz` in the parent's frame and at the child's origin.
        let below = [j.xyz[0], j.xyz[1], j.xyz[2] - STRAP_OFFSET_M];
        let field = || format!("actuators[{i}].mass_kg");
        worn.add_point_mass(&parent, 0.5 * m, below)
            .map_err(|e| ScenarioError::Invalid {
                field: field(),
                message: e.to_string(),
            })?;
        worn.add_point_mass(&child, 0.5 * m, [0.0, 0.0, STRAP_OFFSET_M])
            .map_err(|e| ScenarioError::Invalid {
                field: field(),
                message: e.to_string(),
            })?;
        // The valve sits in the control box at the waist: on the trunk, above the hip.
        let valve_kg = a.valve.mass_kg.get();
        if valve_kg > 0.0 {
            let trunk = description
                .joint("hip")
                .map(|hip| hip.child.clone())
                .ok_or_else(|| ScenarioError::Invalid {
                    field: format!("actuators[{i}].valve.mass_kg"),
                    message: "the leg has no hip, whose trunk would carry the control box".into(),
                })?;
            worn.add_point_mass(&trunk, valve_kg, [0.0, 0.0, BOX_ABOVE_HIP_M])
                .map_err(|e| ScenarioError::Invalid {
                    field: format!("actuators[{i}].valve.mass_kg"),
                    message: e.to_string(),
                })?;
        }
    }
    Ok(worn)
}

/// The knee and ankle (deg) where the human wearer's movement starts.
fn movement_start_deg(m: &Movement) -> (f64, f64) {
    let knee = ThetaMap::KNEE.theta(m.start_q_rad()).to_degrees();
    (knee, Coupling::AnkleFollowsKnee.follower_deg(knee))
}

/// The leg of `description` at the start: the file's payload, time step and gravity, the knee
/// and ankle at `knee_ankle_deg`, the hip where balance puts it; with the balance rule and that
/// hip coordinate (rad).
fn start_leg(
    f: &ScenarioFile,
    description: &LegDescription,
    (knee_deg, ankle_deg): (f64, f64),
) -> Result<(LegConfig, Leg, Balance, f64), ScenarioError> {
    let mut config = LegConfig {
        // Rapier needs mass on every link: a 1 g payload stands in for none (a payload
        // beyond f64's range is refused by the file's type before this).
        payload_kg: Some(Positive::new(f.payload_kg.get().max(1e-3)).unwrap_or(ONE_GRAM_KG)),
        dt_s: f.physics.dt_s,
        gravity_m_s2: f.physics.gravity_m_s2.into(),
        ..LegConfig::default()
    };
    if f.physics.segments == Segments::NearMassless {
        config.segment_mass_fraction_of_payload = Some(Positive::constant(1e-3));
    }
    config.initial_q = vec![
        ("knee".into(), ThetaMap::KNEE.q(knee_deg.to_radians())),
        ("ankle".into(), ThetaMap::ANKLE.q(ankle_deg.to_radians())),
    ];
    let mut leg = Leg::new(description.clone(), &config)?;
    let balance = Balance::for_leg(&leg)?;
    let hip_q = balance.hip_target(&leg).q_rad;
    leg.set_posture(&[(balance.hip, hip_q)])?;
    Ok((config, leg, balance, hip_q))
}

/// Where a worn hip bag starts on the leg, deg of its bending angle: where the person's balance
/// puts the hip in the start squat, with the device's mass worn (the file does not pose the
/// hip, so a hip bag's `start_deg` gives way to this).
pub(crate) fn hip_bag_start_deg(f: &ScenarioFile, assets: &Assets) -> Result<f64, ScenarioError> {
    let description = worn_description(f, &assets.description)?;
    let posture = match f.wearer.kind {
        WearerKind::Human => movement_start_deg(&human::movement(f)?),
        WearerKind::Cooperative => knee_ankle_deg(
            |name| {
                f.actuators
                    .iter()
                    .find(|a| a.worn && a.joint == name)
                    .map(|a| a.start_deg.get())
            },
            (40.0, 60.0),
        ),
    };
    let (_, _, _, hip_q) = start_leg(f, &description, posture)?;
    Ok(ThetaMap::HIP.theta(hip_q).to_degrees())
}

/// The leg, its wearer, and the buffers of one step.
pub(crate) struct Multibody {
    /// The leg.
    pub leg: Leg,
    /// Who moves it besides the actuators.
    pub wearer: Box<dyn Wearer>,
    /// The wearer's joints that carry no actuator (reported on their own), in its order.
    pub wearer_only: Vec<JointId>,
    /// The joint whose angle says whether the multibody has diverged.
    watch: JointId,
    /// The wearer's intents for the actuated joints, the plugins' torques, and the joint
    /// angles before a step (kept to spare allocations per step).
    intents_q: Vec<(JointId, f64)>,
    applied: Vec<f64>,
    q_before: Vec<f64>,
    wearer_q_before: Vec<f64>,
    /// Each actuated joint and its bending-angle map, in the run's order (what the statics
    /// model's postures and loads are given in).
    actuated_maps: Vec<(JointId, ThetaMap)>,
    /// A second leg for the statics model, built when first asked.
    probe: RefCell<Option<Leg>>,
    probe_config: LegConfig,
    /// The vented bags of the Zero-Torque condition.
    vented: Vec<VentedBag>,
    /// The human wearer's intended movement.
    pub movement: Option<softleg_wearer::Movement>,
    /// Every joint of the leg, in tree order, and what the wearer and the device did on each
    /// (multibody): the figures of the protocol.
    pub all_joints: Vec<JointId>,
    pub effort: Vec<EffortStats>,
    /// The device's torque on each joint at the last step, N m.
    pub device_nm: Vec<f64>,
    /// Per-step scratch (kept to spare allocations per step).
    buffers: StepBuffers,
}

/// One step's scratch: every joint's angle before it and the wearer's intent, and the torques
/// applied besides the plugins'.
#[derive(Debug, Default)]
struct StepBuffers {
    q_before: Vec<f64>,
    intents: Vec<Option<f64>>,
    extra: Vec<(JointId, f64)>,
}

impl std::fmt::Debug for Multibody {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Multibody")
            .field("leg", &self.leg)
            .finish_non_exhaustive()
    }
}

fn servo(kp: NonNegative, kd: NonNegative) -> Servo {
    Servo {
        kp: kp.get(),
        kd: kd.get(),
    }
}

/// The payload that stands in for none (Rapier needs mass on every link).
const ONE_GRAM_KG: Positive = Positive::constant(1e-3);

/// The start posture of the knee and ankle, deg: actuated joints at their start angles, a
/// joint without an actuator where the coupling puts it, (40, 60) with no actuator.
fn start_posture_deg(channels: &[Channel]) -> (f64, f64) {
    knee_ankle_deg(
        |name| {
            channels
                .iter()
                .find(|c| c.spec.joint == name)
                .map(|c| c.spec.start_rad.to_degrees())
        },
        (40.0, 60.0),
    )
}

/// The knee and ankle angles, deg, from the angles `given` for some of them: a joint not
/// given where the coupling puts it from the other, `neither` when none is.
pub(crate) fn knee_ankle_deg(
    given: impl Fn(&str) -> Option<f64>,
    neither: (f64, f64),
) -> (f64, f64) {
    match (given("knee"), given("ankle")) {
        (Some(k), Some(a)) => (k, a),
        (Some(k), None) => (k, Coupling::AnkleFollowsKnee.follower_deg(k)),
        (None, Some(a)) => (Coupling::KneeFollowsAnkle.follower_deg(a), a),
        (None, None) => neither,
    }
}

impl Multibody {
    /// The Rapier leg in its start posture (the hip where balance puts it), with the wearer;
    /// sets each channel's joint.
    pub(crate) fn new(
        f: &ScenarioFile,
        assets: &Assets,
        channels: &mut [Channel],
        condition: Condition,
        learned: Option<Adaptation>,
    ) -> Result<Multibody, ScenarioError> {
        let description = match condition.device() {
            Device::Absent => assets.description.clone(),
            Device::Vented | Device::Assisting => worn_description(f, &assets.description)?,
        };
        let movement = match f.wearer.kind {
            WearerKind::Human => Some(human::movement(f)?),
            WearerKind::Cooperative => None,
        };
        let (knee_deg, ankle_deg) = match &movement {
            Some(m) => movement_start_deg(m),
            None => start_posture_deg(channels),
        };
        let (mut config, mut leg, balance, hip_q) =
            start_leg(f, &description, (knee_deg, ankle_deg))?;
        for ch in channels.iter_mut() {
            ch.spec.joint_id = Some(leg.joint(&ch.spec.joint)?);
        }
        // Each joint once, however many bags it carries (stacked ones share it).
        let mut actuated: Vec<JointId> = Vec::with_capacity(channels.len());
        for j in channels.iter().filter_map(|c| c.spec.joint_id) {
            if !actuated.contains(&j) {
                actuated.push(j);
            }
        }
        let w = &f.wearer;
        let wearer: Box<dyn Wearer> = match (w.kind, movement.clone()) {
            (WearerKind::Human, Some(m)) => Box::new(human::wearer(
                f,
                &description,
                &config,
                &mut leg,
                m,
                learned,
            )?),
            _ => Box::new(Cooperative::new(
                &mut leg,
                &actuated,
                CooperativeConfig {
                    servo: servo(w.servo_kp_nm_per_rad, w.servo_kd_nm_s_per_rad),
                    hip_servo: servo(w.hip_kp_nm_per_rad, w.hip_kd_nm_s_per_rad),
                    reaction_lag_s: w.reaction_lag_s.get(),
                    assist: servo(w.assist_kp_nm_per_rad, w.assist_kd_nm_s_per_rad),
                    follows_intent: w.coupling_follows == CouplingSource::Command,
                },
            )?),
        };
        let vented = match condition.device() {
            Device::Vented => vented_bags(f, &leg)?,
            Device::Absent | Device::Assisting => Vec::new(),
        };
        let all_joints: Vec<JointId> = (0..leg.joint_names().len()).map(JointId).collect();
        let effort = effort_stats(&leg);
        let wearer_only: Vec<JointId> = wearer
            .joints()
            .iter()
            .copied()
            .filter(|j| !actuated.contains(j))
            .collect();
        config.initial_q.push(("hip".into(), hip_q));
        Ok(Multibody {
            watch: balance.hip,
            wearer_only,
            intents_q: Vec::with_capacity(channels.len()),
            applied: Vec::with_capacity(channels.len()),
            q_before: Vec::with_capacity(channels.len()),
            wearer_q_before: vec![0.0; wearer.joints().len()],
            wearer,
            leg,
            actuated_maps: channels
                .iter()
                .filter_map(|c| c.spec.joint_id.map(|j| (j, c.spec.map)))
                .collect(),
            probe: RefCell::new(None),
            probe_config: config,
            vented,
            movement,
            device_nm: vec![0.0; all_joints.len()],
            buffers: StepBuffers::default(),
            effort,
            all_joints,
        })
    }

    /// Channel `ch`'s bending angle now.
    pub(crate) fn bending_rad(&self, ch: &Channel) -> f64 {
        ch.spec
            .joint_id
            .map_or(ch.spec.start_rad, |j| ch.spec.map.theta(self.leg.q(j)))
    }

    /// The quasi-static gravity load on channel `ch`'s joint in its bending sense, N m: the
    /// torque that would hold the joint still, from the weight of everything beyond it (motion
    /// adds to it).
    pub(crate) fn load_nm(&self, ch: &Channel) -> f64 {
        ch.spec.joint_id.map_or(f64::NAN, |id| {
            ch.spec.map.sign * -self.leg.gravity_torque_nm(id)
        })
    }

    /// The wearer's torque on channel `ch`'s joint now, N m (joint coordinate).
    pub(crate) fn wearer_torque_nm(&self, ch: &Channel) -> f64 {
        ch.spec
            .joint_id
            .map_or(0.0, |id| self.wearer.torque_nm(&self.leg, id))
    }

    /// The wearer's torques on its joints without an actuator, in [`Multibody::wearer_only`]'s
    /// order.
    pub(crate) fn wearer_only_torques(&self, out: &mut Vec<f64>) {
        out.extend(
            self.wearer_only
                .iter()
                .map(|j| self.wearer.torque_nm(&self.leg, *j)),
        );
    }

    /// One step: the wearer prepares, the leg asks each actuator for its torque (as a plugin)
    /// and steps; the work of the actuators and the wearer is counted.
    pub(crate) fn step(
        &mut self,
        time_s: f64,
        dt_s: f64,
        channels: &mut [Channel],
        wearer_work_j: &mut f64,
    ) {
        self.intents_q.clear();
        for ch in channels.iter() {
            if let Some(id) = ch.spec.joint_id {
                self.intents_q
                    .push((id, ch.spec.map.q(ch.state.intent_rad)));
            }
        }
        // Joint angles before the step, for the work done over it (the actuated joints in the
        // plugins' order, then the wearer's).
        self.q_before.clear();
        self.q_before.extend(
            channels
                .iter()
                .filter_map(|ch| ch.spec.joint_id.map(|j| self.leg.q(j))),
        );
        for (q0, j) in self.wearer_q_before.iter_mut().zip(self.wearer.joints()) {
            *q0 = self.leg.q(*j);
        }
        let mut buffers = std::mem::take(&mut self.buffers);
        buffers.q_before.clear();
        buffers
            .q_before
            .extend(self.all_joints.iter().map(|j| self.leg.q(*j)));
        let explicit = self.wearer.prepare(&mut self.leg, &self.intents_q, dt_s);
        buffers.extra.clear();
        buffers.extra.extend_from_slice(explicit);
        buffers.intents.clear();
        buffers
            .intents
            .extend(self.all_joints.iter().map(|j| self.wearer.intent_q(*j)));
        let (all_q_before, intent_before, extra) =
            (&buffers.q_before, &buffers.intents, &mut buffers.extra);
        self.device_nm.fill(0.0);
        for bag in &self.vented {
            let tau = bag.torque_nm(self.leg.q(bag.joint));
            self.device_nm[bag.joint.0] += tau;
            extra.push((bag.joint, tau));
        }
        let plugins = channels.iter_mut().filter_map(|ch| {
            let id = ch.spec.joint_id?;
            Some((id, &mut ch.actuator as &mut dyn JointTorque))
        });
        self.leg
            .step_with_plugins(time_s, plugins, extra, &mut self.applied);
        let actuated = channels.iter().filter_map(|c| c.spec.joint_id);
        for (j, tau) in actuated.zip(&self.applied) {
            self.device_nm[j.0] += tau;
        }
        // The protocol's figures cover the movement: from when the wearer starts it.
        let counted = time_s >= self.movement.as_ref().map_or(0.0, Movement::start_s) - 1e-9
            && self.wearer.failure().is_none_or(|f| time_s < f.time_s);
        let joints = if counted {
            self.all_joints.as_slice()
        } else {
            &[]
        };
        for (k, j) in joints.iter().enumerate() {
            let wearer = self.wearer.torque_nm(&self.leg, *j);
            let dq = self.leg.q(*j) - all_q_before[k];
            self.effort[k].add(
                wearer,
                dq,
                dt_s,
                self.wearer.effort(*j),
                intent_before[k].map(|i| all_q_before[k] - i),
            );
        }
        self.buffers = buffers;
        let with_joint = channels.iter_mut().filter(|c| c.spec.joint_id.is_some());
        for ((ch, tau), q0) in with_joint.zip(&self.applied).zip(&self.q_before) {
            let Some(j) = ch.spec.joint_id else { continue };
            let dq = self.leg.q(j) - q0;
            let wearer = self.wearer.torque_nm(&self.leg, j);
            ch.stats.work_j += tau * dq;
            ch.stats.wearer_work_j += wearer * dq;
            ch.stats.actuator_impulse_nm_s += tau.abs() * dt_s;
            ch.stats.wearer_impulse_nm_s += wearer.abs() * dt_s;
        }
        for (j, q0) in self.wearer.joints().iter().zip(&self.wearer_q_before) {
            *wearer_work_j += self.wearer.torque_nm(&self.leg, *j) * (self.leg.q(*j) - q0);
        }
    }

    /// Whether the multibody has diverged (a non-finite joint angle).
    pub(crate) fn diverged(&self) -> bool {
        !self.leg.q(self.watch).is_finite()
    }

    /// What the wearer could not do at the last step.
    pub(crate) fn shortfall(&self) -> Option<&str> {
        self.wearer.shortfall()
    }
}

/// The statics model a controller may use: a second leg, put at the asked posture (the
/// actuated joints at the given bending angles, a joint without an actuator where the coupling
/// puts it, the hip where balance puts it), and its gravity torques there.
impl Statics for Multibody {
    fn gravity_load_nm(
        &self,
        bending_rad: &[f64],
        load_nm: &mut [f64],
    ) -> Result<(), ActuatorError> {
        let m = self;
        let config_error = |e: LegError| ActuatorError::Statics(Box::new(e));
        let mut probe = m.probe.borrow_mut();
        if probe.is_none() {
            *probe =
                Some(Leg::new(m.leg.description().clone(), &m.probe_config).map_err(config_error)?);
        }
        let Some(leg) = probe.as_mut() else {
            return Ok(());
        };
        let (knee, ankle, hip) = (
            leg.joint("knee").map_err(config_error)?,
            leg.joint("ankle").map_err(config_error)?,
            leg.joint("hip").map_err(config_error)?,
        );
        let find = |j: JointId| {
            self.actuated_maps
                .iter()
                .zip(bending_rad)
                .find(|((id, _), _)| *id == j)
                .map(|((_, map), theta)| map.q(*theta))
        };
        let hip_given = find(hip);
        let knee_q = match (find(knee), find(ankle), hip_given) {
            (Some(q), _, _) => q,
            (None, Some(ankle_q), _) => Coupling::KneeFollowsAnkle.follower_q(ankle_q),
            // A hip bag alone: the knee (and the ankle through the coupling) where balance
            // would put the hip at the estimated hip angle.
            (None, None, Some(hip_q)) => knee_for_hip_q(leg, hip_q).map_err(config_error)?,
            (None, None, None) => m.leg.q(knee),
        };
        let ankle_q = find(ankle).unwrap_or_else(|| Coupling::AnkleFollowsKnee.follower_q(knee_q));
        leg.set_posture(&[(knee, knee_q), (ankle, ankle_q)])
            .map_err(config_error)?;
        let hip_q = match hip_given {
            Some(q) => q,
            None => {
                let balance = Balance::for_leg(leg).map_err(config_error)?;
                balance.hip_target(leg).q_rad
            }
        };
        leg.set_posture(&[(hip, hip_q)]).map_err(config_error)?;
        for (((id, map), _), load) in self
            .actuated_maps
            .iter()
            .zip(bending_rad)
            .zip(load_nm.iter_mut())
        {
            *load = map.sign * -leg.gravity_torque_nm(*id);
        }
        Ok(())
    }
}

/// The knee coordinate (rad) at which the balance rule puts the hip at `hip_q` (the ankle
/// following the knee through the paper's coupling), by bisection over the knee's range: a
/// hip bag's controller knows only its own estimated angle, and the squat's posture follows
/// from it. Deeper knee flexion asks for more hip flexion (the rule moves the hip one way as the
/// knee bends); outside the range the nearer end is taken. Leaves `leg` at that knee and ankle.
fn knee_for_hip_q(leg: &mut Leg, hip_q: f64) -> Result<f64, LegError> {
    let knee = leg.joint("knee")?;
    let ankle = leg.joint("ankle")?;
    let [lo, hi] = leg.limits(knee).unwrap_or([-2.4, 0.0]);
    let balance = Balance::for_leg(leg)?;
    let hip_at = |leg: &mut Leg, knee_q: f64| -> Result<f64, LegError> {
        let ankle_q = Coupling::AnkleFollowsKnee.follower_q(knee_q);
        leg.set_posture(&[(knee, knee_q), (ankle, ankle_q)])?;
        Ok(balance.hip_target(leg).q_rad)
    };
    // The knee's coordinate falls as it flexes; the hip's grows.
    let (mut flexed, mut straight) = (lo, hi);
    let (hip_flexed, hip_straight) = (hip_at(leg, flexed)?, hip_at(leg, straight)?);
    let knee_q = if hip_q >= hip_flexed {
        flexed
    } else if hip_q <= hip_straight {
        straight
    } else {
        for _ in 0..40 {
            let mid = 0.5 * (flexed + straight);
            if hip_at(leg, mid)? > hip_q {
                flexed = mid;
            } else {
                straight = mid;
            }
        }
        0.5 * (flexed + straight)
    };
    let ankle_q = Coupling::AnkleFollowsKnee.follower_q(knee_q);
    leg.set_posture(&[(knee, knee_q), (ankle, ankle_q)])?;
    Ok(knee_q)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_knee_found_for_a_hip_angle_is_the_one_balance_puts_the_hip_there_for() {
        let description =
            softleg_leg::description::parse_urdf(crate::shipped::LEG_URDF, "leg.urdf").unwrap();
        let config = LegConfig {
            payload_kg: Positive::new(45.0).ok(),
            ..LegConfig::default()
        };
        let mut leg = Leg::new(description, &config).unwrap();
        let (knee, ankle) = (leg.joint("knee").unwrap(), leg.joint("ankle").unwrap());
        let balance = Balance::for_leg(&leg).unwrap();
        // From deep (alpha 50 deg) to nearly straight (170 deg): put the knee there, read where
        // balance puts the hip, and ask for the knee back from that hip angle alone.
        for alpha_deg in [50.0_f64, 80.0, 110.0, 140.0, 170.0] {
            let knee_q = ThetaMap::KNEE.q(alpha_deg.to_radians());
            let ankle_q = Coupling::AnkleFollowsKnee.follower_q(knee_q);
            leg.set_posture(&[(knee, knee_q), (ankle, ankle_q)])
                .unwrap();
            let hip_q = balance.hip_target(&leg).q_rad;
            let found = knee_for_hip_q(&mut leg, hip_q).unwrap();
            assert!(
                (found - knee_q).abs() < 1e-6,
                "alpha {alpha_deg} deg: hip {:.2} deg gives knee {:.4} rad, not {knee_q:.4}",
                hip_q.to_degrees(),
                found
            );
        }
    }
}
