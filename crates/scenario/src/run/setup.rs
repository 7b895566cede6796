//! Building a run's channels from the scenario file: for each actuator its joint range, its
//! set-point, its plant, the actuator, the estimator and the controller.

use std::sync::Arc;

use softleg_actuator::{
    Command, Controller, Estimator, PidController, PidGains, Plant, PlantModel, Prediction,
    SensorErrors, SoftActuator, SoftActuatorConfig, ValveConfig,
};
use softleg_bench::{Actuator, GasConditions};
use softleg_leg::ThetaMap;
use softleg_nets::OutsidePolicy;
use softleg_pneumatics::units::{celsius_to_kelvin, dm3_min_to_m3_s};

use crate::channel::{Channel, ChannelSpec, JointStats, LoopState, Setpoint};
use crate::file::{
    ActuatorSpec, CommandSpec, ControlSpec, LoadMode, OutsidePolicySpec, PlantKind, PredictionSpec,
    ScenarioFile,
};
use crate::scenario::Assets;
use crate::{ScenarioError, theta_map};

fn invalid(field: String, message: String) -> ScenarioError {
    ScenarioError::Invalid { field, message }
}

/// What every channel of a run shares.
struct Shared {
    gas: GasConditions,
    policy: OutsidePolicy,
    prediction: Prediction,
    model: PlantModel,
    errors: SensorErrors,
}

fn shared(f: &ScenarioFile, assets: &Assets) -> Shared {
    let s = &f.sensors;
    Shared {
        gas: GasConditions {
            temp_k: celsius_to_kelvin(f.gas.temp_c),
            p_atm_pa: f.gas.p_atm_kpa * 1e3,
        },
        policy: match f.nets.outside_policy {
            OutsidePolicySpec::Clamp => OutsidePolicy::Clamp,
            OutsidePolicySpec::Flag => OutsidePolicy::Flag,
            OutsidePolicySpec::Error => OutsidePolicy::Error,
        },
        prediction: match f.nets.prediction {
            PredictionSpec::Direct => Prediction::Direct,
            PredictionSpec::BackwardDifference => Prediction::BackwardDifference,
        },
        model: match f.plant {
            PlantKind::Nn => PlantModel::Nets {
                net_a: Arc::clone(&assets.net_a.net),
                net_b: Arc::clone(&assets.net_b.net),
            },
            PlantKind::Bench => PlantModel::Surrogate(Actuator::default_calibrated()),
        },
        errors: SensorErrors {
            pressure_noise_pa: s.pressure_noise_kpa * 1e3,
            pressure_bias_pa: s.pressure_bias_kpa * 1e3,
            pressure_drift_pa_s: s.pressure_drift_kpa_s * 1e3,
            flow_noise_m3_s: dm3_min_to_m3_s(s.flow_noise_dm3_min),
            flow_bias_m3_s: dm3_min_to_m3_s(s.flow_bias_dm3_min),
            flow_drift_m3_s2: dm3_min_to_m3_s(s.flow_drift_dm3_min_s),
        },
    }
}

/// Every actuator of the file as a channel. In closed-form mode the actuators see the bending
/// angle as their joint coordinate.
pub(crate) fn channels(f: &ScenarioFile, assets: &Assets) -> Result<Vec<Channel>, ScenarioError> {
    let shared = shared(f, assets);
    let mut channels = Vec::with_capacity(f.actuators.len());
    for (i, a) in f.actuators.iter().enumerate() {
        channels.push(channel(f, assets, &shared, i, a)?);
    }
    Ok(channels)
}

/// The joint's range as bending angles within the actuator's own 0..180 deg.
fn range_deg(
    assets: &Assets,
    a: &ActuatorSpec,
    map: ThetaMap,
    field: &dyn Fn(&str) -> String,
) -> Result<[f64; 2], ScenarioError> {
    let joint = assets.description.joint(&a.joint).ok_or_else(|| {
        invalid(
            field("joint"),
            format!("the leg has no joint '{}'", a.joint),
        )
    })?;
    let mut range_deg = [0.0f64, 180.0];
    if let Some([lo, hi]) = joint.limits {
        let (t1, t2) = (map.theta(lo).to_degrees(), map.theta(hi).to_degrees());
        range_deg = [
            range_deg[0].max(t1.min(t2)) - 1e-6,
            range_deg[1].min(t1.max(t2)) + 1e-6,
        ];
    }
    Ok(range_deg)
}

fn channel(
    f: &ScenarioFile,
    assets: &Assets,
    shared: &Shared,
    i: usize,
    a: &ActuatorSpec,
) -> Result<Channel, ScenarioError> {
    let field = |name: &str| format!("actuators[{i}].{name}");
    let map = theta_map(&a.joint).ok_or_else(|| {
        invalid(
            field("joint"),
            format!(
                "no actuator mount on joint '{}' (there are: knee, ankle)",
                a.joint
            ),
        )
    })?;
    let range = range_deg(assets, a, map, &field)?;
    let within = |name: &str, deg: f64| {
        if (range[0]..=range[1]).contains(&deg) {
            Ok(())
        } else {
            Err(invalid(
                field(name),
                format!(
                    "{deg} deg is outside the range of joint '{}', {:.1}..{:.1} deg",
                    a.joint, range[0], range[1]
                ),
            ))
        }
    };
    within("start_deg", a.start_deg)?;
    let start_rad = a.start_deg.to_radians();
    let (setpoint, target_deg, settled) = setpoint(f, a, start_rad, &within)?;
    within("command.target_deg", target_deg)?;
    let plant = Plant::new(
        shared.model.clone(),
        shared.gas,
        shared.policy,
        shared.prediction,
    )
    .map_err(|e| invalid(field("joint"), e.to_string()))?;
    let initial_mass_kg = match a.initial_mass_g {
        Some(m) => m * 1e-3,
        None => plant
            .free_mass_kg(start_rad)
            .map_err(|e| invalid(field("initial_mass_g"), e.to_string()))?,
    };
    let actuator = actuator(f, assets, a, map, plant, initial_mass_kg)
        .map_err(|e| invalid(field("valve"), e.to_string()))?;
    let estimator = Estimator::new(
        Arc::clone(&assets.net_c.net),
        Arc::clone(&assets.net_b.net),
        initial_mass_kg,
        shared.gas.temp_k,
        shared.gas.p_atm_pa,
        shared.errors,
        shared.policy,
        f.seed.wrapping_add(i as u64),
    )
    .map_err(|e| invalid("sensors".into(), e.to_string()))?;
    let controller = controller(f.load, a).map_err(|(name, e)| invalid(field(name), e))?;
    let intent = match &setpoint {
        Setpoint::Own(Command::Step { target_rad }) => Some(Command::ramp(
            start_rad,
            *target_rad,
            0.0,
            f.wearer.movement_s,
        )),
        Setpoint::Own(cmd) => Some(cmd.clone()),
        Setpoint::Coupled { .. } => None,
    };
    Ok(Channel {
        spec: ChannelSpec {
            joint: a.joint.clone(),
            map,
            joint_id: None,
            start_rad,
            target_rad: target_deg.to_radians(),
            settled_from_s: settled,
            extension_stop_rad: range[1].to_radians(),
            mass_limit_kg: assets.net_c.net.inputs()[0].max * 1e-3,
        },
        setpoint,
        intent,
        actuator,
        estimator,
        controller,
        state: LoopState::at_rest(start_rad),
        stats: JointStats::default(),
        ticks: Vec::new(),
    })
}

/// The set-point's source, the command's final target (deg) and when it holds it (s).
fn setpoint(
    f: &ScenarioFile,
    a: &ActuatorSpec,
    start_rad: f64,
    within: &dyn Fn(&str, f64) -> Result<(), ScenarioError>,
) -> Result<(Setpoint, f64, f64), ScenarioError> {
    Ok(match &a.command {
        CommandSpec::Step { target_deg } => (
            Setpoint::Own(Command::Step {
                target_rad: target_deg.to_radians(),
            }),
            *target_deg,
            0.0,
        ),
        CommandSpec::Ramp {
            target_deg,
            start_s,
            duration_s,
        } => (
            Setpoint::Own(Command::ramp(
                start_rad,
                target_deg.to_radians(),
                *start_s,
                *duration_s,
            )),
            *target_deg,
            start_s + duration_s,
        ),
        CommandSpec::Waypoints { points } => {
            for (k, p) in points.iter().enumerate() {
                within(&format!("command.points[{k}]"), p[1])?;
            }
            let last = points.last().map_or([0.0, a.start_deg], |p| *p);
            (
                Setpoint::Own(Command::Waypoints {
                    points: points.iter().map(|p| (p[0], p[1].to_radians())).collect(),
                }),
                last[1],
                last[0],
            )
        }
        CommandSpec::Coupled { to, follows } => {
            // Validation made sure the leader has a command of its own, on the other of knee
            // and ankle.
            let leader = f.actuators.iter().position(|b| &b.joint == to).unwrap_or(0);
            let (lead_target, lead_settled) = f.actuators[leader]
                .command
                .own_target()
                .unwrap_or((f.actuators[leader].start_deg, 0.0));
            let coupling =
                softleg_leg::paper::Coupling::between(&a.joint, to).ok_or_else(|| {
                    let i = f.actuators.iter().position(|b| b.joint == a.joint);
                    invalid(
                        format!("actuators[{}].command.to", i.unwrap_or(0)),
                        format!(
                            "the paper couples knee and ankle, not '{}' to '{to}'",
                            a.joint
                        ),
                    )
                })?;
            (
                Setpoint::Coupled {
                    leader,
                    source: *follows,
                    coupling,
                },
                coupling.follower_rad(lead_target.to_radians()).to_degrees(),
                lead_settled,
            )
        }
    })
}

fn actuator(
    f: &ScenarioFile,
    assets: &Assets,
    a: &ActuatorSpec,
    map: ThetaMap,
    plant: Plant,
    initial_mass_kg: f64,
) -> Result<SoftActuator, softleg_actuator::ActuatorError> {
    let config = SoftActuatorConfig {
        // In closed-form mode the joint coordinate is the bending angle itself.
        theta_map: match f.load {
            LoadMode::Multibody => map,
            LoadMode::ClosedForm => ThetaMap::IDENTITY,
        },
        valve: ValveConfig {
            delay_s: a.valve.delay_s,
            max_flow_m3_s: dm3_min_to_m3_s(a.valve.max_flow_dm3_min),
            min_flow_m3_s: dm3_min_to_m3_s(a.valve.min_flow_dm3_min),
        },
        relief_gauge_pa: a.relief_kpa * 1e3,
        leak_m3_s_per_pa: dm3_min_to_m3_s(a.leak_dm3_min_per_kpa) * 1e-3,
        initial_mass_kg,
        // A neural plant knows nothing past its largest training mass: its bag is full
        // there. The surrogate has no such edge; for both, the run also stops inflating
        // when the estimate reaches that mass.
        max_mass_kg: match f.plant {
            PlantKind::Nn => Some(assets.net_a.net.inputs()[0].max * 1e-3),
            PlantKind::Bench => None,
        },
    };
    SoftActuator::new(config, plant)
}

/// The controller the file selects, or the field and what is wrong with it.
fn controller(
    load: LoadMode,
    a: &ActuatorSpec,
) -> Result<Box<dyn Controller>, (&'static str, String)> {
    match a.control() {
        ControlSpec::Pid(spec) => {
            let gains = spec.gains(load);
            // Gains per degree and dm^3/min become SI: (m^3/s) per rad.
            let per_deg = dm3_min_to_m3_s(1.0) / 1f64.to_radians();
            let pid = PidController::new(PidGains {
                kp: gains.kp_dm3_min_per_deg * per_deg,
                ki: gains.ki_dm3_min_per_deg_s * per_deg,
                kd: gains.kd_dm3_min_s_per_deg * per_deg,
                derivative_filter_s: gains.derivative_filter_s,
                out_min: dm3_min_to_m3_s(a.valve.min_flow_dm3_min),
                out_max: dm3_min_to_m3_s(a.valve.max_flow_dm3_min),
            })
            .map_err(|e| ("pid", e.to_string()))?;
            Ok(Box::new(pid))
        }
    }
}
