//! The human wearer of a scenario: its intended movement from the file's actuators, and the
//! wearer built from `[wearer.human]`.

use softleg_leg::paper::Coupling;
use softleg_leg::wearer::strength::Subject;
use softleg_leg::wearer::{FeedbackGains, Human, HumanConfig, HumanJoint, Intrinsic, Movement};
use softleg_leg::{Leg, LegConfig, LegDescription, ThetaMap};
use softleg_units::Positive;

use crate::ScenarioError;
use crate::file::{HumanJointSpec, ScenarioFile};

/// The wearer's intended movement: the knee from its actuator's start angle to its command's
/// target (or the ankle's, through the paper's coupling), minimum-jerk over `wearer.movement_s`
/// from `wearer.human.movement_start_s`. The same in every condition of the protocol.
pub(crate) fn movement(f: &ScenarioFile) -> Result<Movement, ScenarioError> {
    let own = |joint: &str| {
        f.actuators
            .iter()
            .find(|a| a.joint == joint)
            .and_then(|a| a.command.own_target().map(|(t, _)| (a.start_deg.get(), t)))
    };
    let (from_deg, to_deg) = match (own("knee"), own("ankle")) {
        (Some(k), _) => k,
        (None, Some((a0, a1))) => (
            Coupling::KneeFollowsAnkle.follower_deg(a0),
            Coupling::KneeFollowsAnkle.follower_deg(a1),
        ),
        (None, None) => {
            return Err(ScenarioError::Invalid {
                field: "wearer.kind".into(),
                message: "the human wearer takes its movement from the knee's (or the \
                          ankle's) actuator command; the file has none"
                    .into(),
            });
        }
    };
    Ok(Movement {
        knee_from_q_rad: ThetaMap::KNEE.q(from_deg.to_radians()),
        knee_to_q_rad: ThetaMap::KNEE.q(to_deg.to_radians()),
        start_s: f.wearer.human.movement_start_s.get(),
        duration_s: f.wearer.movement_s.get(),
    })
}

fn joint(s: &HumanJointSpec) -> HumanJoint {
    HumanJoint {
        feedback: FeedbackGains {
            kp_per_s2: s.kp_per_s2.get(),
            kd_per_s: s.kd_per_s.get(),
            ki_per_s3: s.ki_per_s3.get(),
        },
        intrinsic: Intrinsic {
            stiffness_nm_per_rad: s.stiffness_nm_per_rad.get(),
            damping_nm_s_per_rad: s.damping_nm_s_per_rad.get(),
        },
    }
}

/// The human wearer of `leg` (built from `description` with `config`): its internal model is a
/// copy of the leg without joint limits whose payload is the true one times the file's
/// estimate factor.
pub(crate) fn wearer(
    f: &ScenarioFile,
    description: &LegDescription,
    config: &LegConfig,
    leg: &mut Leg,
    movement: Movement,
) -> Result<Human, ScenarioError> {
    let h = &f.wearer.human;
    let believed = (f.payload_kg.get() * h.payload_estimate_factor.get()).max(1e-3);
    let model_config = LegConfig {
        payload_kg: Some(Positive::new(believed).map_err(|e| ScenarioError::Invalid {
            field: "wearer.human.payload_estimate_factor".into(),
            message: format!("the payload it believes it carries {e}"),
        })?),
        limits: false,
        ..config.clone()
    };
    let model = Leg::new(description.clone(), &model_config)?;
    Ok(Human::new(
        leg,
        model,
        HumanConfig {
            subject: Subject {
                mass_kg: h.body_mass_kg.get(),
                height_m: h.height_m.get(),
                strength_scale: h.strength_scale.get(),
            },
            delay_s: h.delay_s.get(),
            ankle: joint(&h.ankle),
            knee: joint(&h.knee),
            hip: joint(&h.hip),
            model_period_s: f.control.period_s.get(),
            movement,
        },
    )?)
}
