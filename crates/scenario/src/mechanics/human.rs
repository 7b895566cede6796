//! The human wearer of a scenario: its intended movement from the file's actuators, and the
//! wearer built from `[wearer.human]`.

use softleg_leg::paper::Coupling;
use softleg_leg::{Leg, LegConfig, LegDescription, ThetaMap};
use softleg_units::Positive;
use softleg_wearer::strength::Subject;
use softleg_wearer::{
    Adaptation, FeedbackGains, Human, HumanConfig, HumanJoint, Intrinsic, LearningConfig,
    LearningRates, Movement, Pacing,
};

use crate::ScenarioError;
use crate::file::{CommandSpec, HumanJointSpec, ScenarioFile};

/// The wearer's intended movement, the same in every condition of the protocol. From the
/// knee's actuator command (or the ankle's, through the paper's coupling): a step or a ramp
/// makes one minimum-jerk segment from the actuator's start angle to the command's target over
/// `wearer.movement_s` from `wearer.human.movement_start_s`; waypoints make a segment between
/// each point and the next, from the start angle at time zero (the two `wearer` keys do not
/// apply to them).
pub(crate) fn movement(f: &ScenarioFile) -> Result<Movement, ScenarioError> {
    let own = |joint: &str| {
        f.actuators
            .iter()
            .find(|a| a.joint == joint && a.command.own_target().is_some())
    };
    let (actuator, to_knee): (_, fn(f64) -> f64) = match (own("knee"), own("ankle")) {
        (Some(k), _) => (k, |deg| deg),
        (None, Some(a)) => (a, |deg| Coupling::KneeFollowsAnkle.follower_deg(deg)),
        (None, None) => {
            return Err(ScenarioError::Invalid {
                field: "wearer.kind".into(),
                message: "the human wearer takes its movement from the knee's (or the \
                          ankle's) actuator command; the file has none"
                    .into(),
            });
        }
    };
    let q = |deg: f64| ThetaMap::KNEE.q(to_knee(deg).to_radians());
    let start_deg = actuator.start_deg.get();
    let points = match &actuator.command {
        CommandSpec::Waypoints { points } => {
            let mut knee: Vec<(f64, f64)> = Vec::with_capacity(points.points().len() + 1);
            if points.points().first().is_some_and(|&(t, _)| t > 0.0) {
                knee.push((0.0, q(start_deg)));
            }
            knee.extend(points.points().iter().map(|&(t, deg)| (t, q(deg))));
            knee
        }
        other => {
            let target_deg = other.own_target().map_or(start_deg, |(t, _)| t);
            let start_s = f.wearer.human.movement_start_s.get();
            vec![
                (start_s, q(start_deg)),
                (start_s + f.wearer.movement_s.get(), q(target_deg)),
            ]
        }
    };
    Movement::through(points).map_err(|e| ScenarioError::Invalid {
        field: "wearer.movement_s".into(),
        message: e.to_string(),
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
    learned: Option<Adaptation>,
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
            learned: learned.unwrap_or_else(|| Adaptation::naive(f.control.period_s.get(), 3)),
            learning: learning(f),
            pacing: pacing(f),
        },
    )?)
}

/// How the person learns from one trial for the next (`[wearer.human.learning]`).
pub(crate) fn learning(f: &ScenarioFile) -> LearningConfig {
    let l = &f.wearer.human.learning;
    let period = f.control.period_s.get();
    LearningConfig {
        rates: LearningRates {
            fast_retention: l.fast_retention.get(),
            fast_rate: l.fast_rate.get(),
            slow_retention: l.slow_retention.get(),
            slow_rate: l.slow_rate.get(),
        }
        .compressed(l.compression.get()),
        smoothing_periods: l.smoothing_s.get() / period,
        shift_periods: (f.wearer.human.delay_s.get() / period).round() as usize,
    }
}

/// How the person paces the movement (`[wearer.human.pacing]`).
pub(crate) fn pacing(f: &ScenarioFile) -> Pacing {
    let p = &f.wearer.human.pacing;
    if !p.enabled {
        return Pacing::OFF;
    }
    Pacing {
        slow_lag_rad: p.slow_lag_deg.get().to_radians(),
        stop_lag_rad: p.stop_lag_deg.get().to_radians(),
        time_constant_s: p.time_constant_s.get(),
        give_up_s: p.give_up_s.get(),
        return_s: p.return_s.get(),
    }
}
