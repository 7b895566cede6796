//! What a run cannot honour, said before it starts: the person's holding torques at the start
//! squat (from the multibody's statics, without the device) against their strength there.

use softleg_leg::paper::Coupling;
use softleg_leg::wearer::Balance;
use softleg_leg::wearer::strength::{BodyJoint, JointStrength, Subject};
use softleg_leg::{Leg, LegConfig, ThetaMap, statics};
use softleg_units::Positive;

use crate::ScenarioError;
use crate::file::{LoadMode, ScenarioFile, WearerKind};
use crate::scenario::Assets;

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
    let movement = super::movement(f)?;
    let knee_deg = ThetaMap::KNEE.theta(movement.start_q_rad()).to_degrees();
    let ankle_deg = Coupling::AnkleFollowsKnee.follower_deg(knee_deg);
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
    let names = ["ankle", "knee", "hip"];
    let mut posture = Vec::with_capacity(names.len());
    for name in names {
        let id = leg.joint(name)?;
        posture.push((id, leg.joint_state(id, 0.0).q_rad));
    }
    let tau = statics::holding_torques(&mut leg, &posture)?;
    let h = &f.wearer.human;
    let subject = Subject {
        mass_kg: h.body_mass_kg.get(),
        height_m: h.height_m.get(),
        strength_scale: h.strength_scale.get(),
    };
    Ok(names
        .iter()
        .zip(posture.iter().zip(&tau))
        .filter_map(|(name, ((_, q), t))| {
            let joint = BodyJoint::from_name(name)?;
            let limits = JointStrength::of(joint, &subject).limits(*q, 0.0);
            Some(HoldDemand {
                joint: name.to_string(),
                holding_nm: t.abs(),
                strength_nm: limits.toward(*t),
            })
        })
        .collect())
}
