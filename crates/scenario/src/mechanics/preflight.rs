//! What a run cannot honour, said before it starts, from the multibody's statics (without the
//! device): the person's holding torques at the start squat against their strength there, and a
//! torque-assist ratio the bag cannot give at the movement's end under its cap.

use std::sync::Arc;

use softleg_actuator::{Plant, PlantModel, Prediction};
use softleg_bench::GasConditions;
use softleg_leg::paper::Coupling;
use softleg_leg::{Leg, LegConfig, ThetaMap, statics};
use softleg_nets::{OutOfBoxCount, OutsidePolicy};
use softleg_units::Positive;
use softleg_units::convert::{g_to_kg, kpa_to_pa};
use softleg_wearer::Balance;
use softleg_wearer::strength::{BodyJoint, JointStrength, Subject};

use crate::ScenarioError;
use crate::assets::Assets;
use crate::file::{ControlSpec, LoadMode, ScenarioFile, WearerKind};

/// One joint's holding torque at the start squat and the person's strength there.
#[derive(Debug, Clone, PartialEq)]
pub struct HoldDemand {
    /// The joint (`ankle`, `knee`, `hip`).
    pub joint: String,
    /// The torque that holds the squat still, N m (its magnitude).
    pub holding_nm: f64,
    /// The person's strength at that angle, at rest, in the torque's sense, N m.
    pub strength_nm: f64,
}

impl HoldDemand {
    /// Holding torque over strength: over 1, the person cannot hold the squat unaided.
    pub fn ratio(&self) -> f64 {
        self.holding_nm / self.strength_nm.max(f64::MIN_POSITIVE)
    }
}

/// The joints of the leg the statics reports, in order.
const JOINTS: [&str; 3] = ["ankle", "knee", "hip"];

/// Each joint's coordinate (rad) and the torque that holds the leg still (N m, URDF sign) at
/// a knee and ankle posture, the hip balanced, without the device.
fn holding(
    f: &ScenarioFile,
    assets: &Assets,
    knee_deg: f64,
    ankle_deg: f64,
) -> Result<Vec<(f64, f64)>, ScenarioError> {
    let config = LegConfig {
        payload_kg: Positive::new(f.payload_kg.get().max(1e-3)).ok(),
        gravity_m_s2: f.physics.gravity_m_s2.into(),
        limits: false,
        initial_q: vec![
            ("knee".into(), ThetaMap::KNEE.q(knee_deg.to_radians())),
            ("ankle".into(), ThetaMap::ANKLE.q(ankle_deg.to_radians())),
        ],
        ..LegConfig::default()
    };
    let mut leg = Leg::new(assets.description.clone(), &config)?;
    let balance = Balance::for_leg(&leg)?;
    let hip_q = balance.hip_target(&leg).q_rad;
    leg.set_posture(&[(balance.hip, hip_q)])?;
    let mut posture = Vec::with_capacity(JOINTS.len());
    for name in JOINTS {
        let id = leg.joint(name)?;
        posture.push((id, leg.joint_state(id, 0.0).q_rad));
    }
    let tau = statics::holding_torques(&mut leg, &posture)?;
    Ok(posture.iter().map(|(_, q)| *q).zip(tau).collect())
}

/// Each joint's holding torque and strength at the human wearer's start squat with the file's
/// payload, without the device (its mass and torque left out); empty without the human wearer
/// on the leg.
pub(crate) fn hold_demands(
    f: &ScenarioFile,
    assets: &Assets,
) -> Result<Vec<HoldDemand>, ScenarioError> {
    if f.load != LoadMode::Multibody || f.wearer.kind != WearerKind::Human {
        return Ok(Vec::new());
    }
    let knee_deg = ThetaMap::KNEE
        .theta(super::movement(f)?.start_q_rad())
        .to_degrees();
    let ankle_deg = Coupling::AnkleFollowsKnee.follower_deg(knee_deg);
    let h = &f.wearer.human;
    let subject = Subject {
        mass_kg: h.body_mass_kg.get(),
        height_m: h.height_m.get(),
        strength_scale: h.strength_scale.get(),
    };
    Ok(JOINTS
        .iter()
        .zip(holding(f, assets, knee_deg, ankle_deg)?)
        .filter_map(|(name, (q, t))| {
            let joint = BodyJoint::from_name(name)?;
            let limits = JointStrength::of(joint, &subject).limits(q, 0.0);
            Some(HoldDemand {
                joint: name.to_string(),
                holding_nm: t.abs(),
                strength_nm: limits.toward(t),
            })
        })
        .collect())
}

/// The knee and ankle angles at the movement's end, deg: the human wearer's movement, or the
/// actuators' own targets (a joint without one where the coupling puts it).
fn end_posture_deg(f: &ScenarioFile) -> Result<(f64, f64), ScenarioError> {
    if f.wearer.kind == WearerKind::Human {
        let knee = ThetaMap::KNEE
            .theta(super::movement(f)?.end_q_rad())
            .to_degrees();
        return Ok((knee, Coupling::AnkleFollowsKnee.follower_deg(knee)));
    }
    Ok(super::multibody::knee_ankle_deg(
        |joint| {
            f.actuators
                .iter()
                .find(|a| a.joint == joint)
                .and_then(|a| a.command.own_target())
                .map(|(deg, _)| deg)
        },
        (180.0, 90.0),
    ))
}

/// A torque-assist bag that cannot give its share of the load at the movement's end under its
/// cap (or the nets' top), as its own model of the bag (the nets) says.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ShortReach {
    /// The actuator's index.
    pub index: usize,
    /// Its joint.
    pub joint: String,
    /// Its bending angle there, deg.
    pub angle_deg: f64,
    /// What its ratio asks there, N m.
    pub asked_nm: f64,
    /// The most it gives there, N m.
    pub reach_nm: f64,
    /// The part of the load that is.
    pub holdable_ratio: f64,
}

/// The torque-assist bags on the leg whose ratio asks more at the movement's end than they
/// give there (the shipped knee at standing: the load is small, the bag near its top).
pub(crate) fn short_reaches(
    f: &ScenarioFile,
    assets: &Assets,
) -> Result<Vec<ShortReach>, ScenarioError> {
    let assisted: Vec<(usize, f64)> = f
        .actuators
        .iter()
        .enumerate()
        .filter_map(|(i, a)| match &a.control {
            Some(ControlSpec::TorqueAssist(t)) if a.worn => Some((i, t.assist_ratio.get())),
            _ => None,
        })
        .collect();
    if f.load != LoadMode::Multibody || assisted.is_empty() {
        return Ok(Vec::new());
    }
    let (knee_deg, ankle_deg) = end_posture_deg(f)?;
    let at_rest = holding(f, assets, knee_deg, ankle_deg)?;
    let model = Plant::new(
        PlantModel::Nets {
            net_a: Arc::clone(&assets.net_a.net),
            net_b: Arc::clone(&assets.net_b.net),
        },
        GasConditions {
            temp_k: f.gas.temp_c.kelvin(),
            p_atm_pa: kpa_to_pa(f.gas.p_atm_kpa.get()),
        },
        OutsidePolicy::Clamp,
        Prediction::Direct,
    )
    .map_err(|e| setup_error("nets.dir", e))?;
    let top_kg = assets
        .net_a
        .net
        .inputs()
        .first()
        .map_or(0.0, |m| g_to_kg(m.max));
    let mut short = Vec::new();
    for (index, ratio) in assisted {
        let a = &f.actuators[index];
        let (map, angle_deg, k) = match a.joint.as_str() {
            "knee" => (ThetaMap::KNEE, knee_deg, 1),
            "ankle" => (ThetaMap::ANKLE, ankle_deg, 0),
            _ => continue,
        };
        // The bag's share of the holding torque, in its bending sense (it only pushes).
        let load_nm = (map.sign * at_rest[k].1).max(0.0);
        let theta = angle_deg.to_radians();
        let field = format!("actuators[{index}].cap_kpa");
        let capped_kg = model
            .mass_at_pressure_kg(theta, kpa_to_pa(f.supply.bag_cap_kpa(a).get()), top_kg)
            .map_err(|e| setup_error(&field, e))?;
        let reach_nm = model
            .evaluate(capped_kg.min(top_kg), theta, &mut OutOfBoxCount::default())
            .map_err(|e| setup_error(&field, e))?
            .1;
        let asked_nm = ratio * load_nm;
        if asked_nm > reach_nm.max(0.0) {
            short.push(ShortReach {
                index,
                joint: a.joint.clone(),
                angle_deg,
                asked_nm,
                reach_nm,
                holdable_ratio: reach_nm.max(0.0) / load_nm.max(f64::MIN_POSITIVE),
            });
        }
    }
    Ok(short)
}

fn setup_error(field: &str, e: softleg_actuator::ActuatorError) -> ScenarioError {
    ScenarioError::Setup {
        field: field.to_string(),
        source: Box::new(e),
    }
}
