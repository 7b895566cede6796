//! Building a run's channels from the scenario file: for each actuator its joint range, its
//! set-point, its plant, the actuator, the estimator and the controller.

use std::sync::Arc;

use softleg_actuator::{
    Command, Controller, DeadTimeModel, Estimator, PidController, PidGains, Plant, PlantModel,
    Prediction, SoftActuator, SoftActuatorConfig, Stops, TorqueAssist, TorqueAssistConfig,
    TorqueSign, ValveConfig, ZeroSchedule,
};
use softleg_bench::sensors::LineSensors;
use softleg_bench::{Actuator, GasConditions};
use softleg_leg::ThetaMap;
use softleg_nets::OutsidePolicy;
use softleg_pneumatics::Thermal;
use softleg_units::convert::{deg_to_rad, dm3_min_to_m3_s, g_to_kg, kpa_to_pa, per_kpa_to_per_pa};
use softleg_units::{BendingDeg, Finite, NonNegative, Positive, Quantity};

use crate::assets::Assets;
use crate::channel::{
    Channel, ChannelFaults, ChannelSpec, JointStats, LoopState, Setpoint, ValveTiming,
};
use crate::file::{ActuatorSpec, CommandSpec, ControlSpec, LoadMode, PlantKind, ScenarioFile};
use crate::{ScenarioError, theta_map};

fn invalid(field: String, message: String) -> ScenarioError {
    ScenarioError::Invalid { field, message }
}

/// The actuator's refusal of what a field set up, kept as the cause.
fn refused(field: String) -> impl FnOnce(softleg_actuator::ActuatorError) -> ScenarioError {
    move |e| ScenarioError::Setup {
        field,
        source: Box::new(e),
    }
}

/// A quantity from the file's unit to SI, refused (naming the field) if the change breaks its
/// rule (a huge value overflowing to infinity).
fn to_si<Q: Quantity>(field: &str, q: Q, f: impl FnOnce(f64) -> f64) -> Result<Q, ScenarioError> {
    q.map(f)
        .map_err(|e| invalid(field.to_string(), format!("in SI units: {e}")))
}

/// A flow from dm^3/min to m^3/s.
fn flow_si<Q: Quantity>(field: &str, q: Q) -> Result<Q, ScenarioError> {
    to_si(field, q, dm3_min_to_m3_s)
}

/// The run stops inflating at this fraction of the largest mass Net_C was fitted on (1 % under
/// it, 98 mg for the shipped nets): with the valve shut the flow meter's noise and drift still
/// integrate into the estimated mass, a few milligrams over a run (3 to 8 mg in the shipped
/// runs), and the margin keeps the estimate inside the data it was fitted on.
const TOP_FRACTION: f64 = 0.99;

/// The run stops drawing air out when the measured pressure is this far above the higher of
/// zero gauge and the lowest pressure Net_C was fitted on. The valve vents to the atmosphere: it
/// draws no air out of a bag at or below atmospheric pressure (a bag goes below it only when
/// the joint opens it at a held mass), and the nets know nothing under their data.
const FLOOR_MARGIN_KPA: f64 = 0.5;

/// What every channel of a run shares.
struct Shared {
    gas: GasConditions,
    policy: OutsidePolicy,
    prediction: Prediction,
    model: PlantModel,
    /// The run's line sensors, with the bench's gains fixed in them where the file asks.
    sensors: LineSensors,
}

fn shared(f: &ScenarioFile, assets: &Assets) -> Result<Shared, ScenarioError> {
    Ok(Shared {
        sensors: super::sensors::line_sensors(f, assets)?,
        gas: GasConditions {
            temp_k: f.gas.temp_c.kelvin(),
            p_atm_pa: kpa_to_pa(f.gas.p_atm_kpa.get()),
        },
        policy: f.nets.outside_policy,
        prediction: f.nets.prediction,
        model: match f.plant_kind() {
            PlantKind::Nn => PlantModel::Nets {
                net_a: Arc::clone(&assets.net_a.net),
                net_b: Arc::clone(&assets.net_b.net),
            },
            PlantKind::Bench => PlantModel::Surrogate(Actuator::default_calibrated()),
        },
    })
}

/// Every actuator of the file as a channel. In closed-form mode the actuators see the bending
/// angle as their joint coordinate.
pub(crate) fn channels(
    f: &ScenarioFile,
    assets: &Assets,
    seed: u64,
) -> Result<Vec<Channel>, ScenarioError> {
    let shared = shared(f, assets)?;
    let mut channels = Vec::with_capacity(f.actuators.len());
    let hip_start = hip_start(f, assets)?;
    for (i, a) in f.actuators.iter().enumerate().filter(|(_, a)| a.worn) {
        match hip_start {
            Some(deg) if a.joint == "hip" => {
                let mut a = a.clone();
                a.start_deg = hip_in_nets(assets, deg, &|name| format!("actuators[{i}].{name}"))?;
                channels.push(channel(f, assets, &shared, (i, seed), &a)?);
            }
            _ => channels.push(channel(f, assets, &shared, (i, seed), a)?),
        }
    }
    Ok(channels)
}

/// Where a worn hip bag starts on the leg (deg; `None` without one, or in closed-form mode,
/// which has no hip): where the person's balance puts the hip.
fn hip_start(f: &ScenarioFile, assets: &Assets) -> Result<Option<f64>, ScenarioError> {
    let worn_hip = f.actuators.iter().any(|a| a.worn && a.joint == "hip");
    if !worn_hip || f.load != LoadMode::Multibody {
        return Ok(None);
    }
    crate::mechanics::hip_bag_start_deg(f, assets).map(Some)
}

/// How far below the nets' smallest angle a hip bag may start, deg: the shipped squat puts the
/// hip at 29.3 deg, 0.14 deg under the data's 29.44, and 28.1 deg at 30 kg.
const NETS_ANGLE_SLACK_DEG: f64 = 2.0;

/// The hip's start angle as a bending angle, refused (naming the joint) where the nets' angle
/// range cannot serve it.
fn hip_in_nets(
    assets: &Assets,
    deg: f64,
    field: &dyn Fn(&str) -> String,
) -> Result<BendingDeg, ScenarioError> {
    let (lo, hi) = assets
        .net_c
        .net
        .outputs()
        .first()
        .map_or((0.0, 180.0), |r| (r.min, r.max));
    if deg < lo - NETS_ANGLE_SLACK_DEG || deg > hi + NETS_ANGLE_SLACK_DEG {
        return Err(invalid(
            field("joint"),
            format!(
                "the person's balance puts the hip at {deg:.1} deg in the start squat with this payload, outside the nets' angle range {lo:.1}..{hi:.1} deg"
            ),
        ));
    }
    BendingDeg::new(deg.clamp(0.0, 180.0))
        .map_err(|e| invalid(field("start_deg"), format!("the hip's start {e}")))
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
    (i, seed): (usize, u64),
    a: &ActuatorSpec,
) -> Result<Channel, ScenarioError> {
    let field = |name: &str| format!("actuators[{i}].{name}");
    let map = theta_map(&a.joint).ok_or_else(|| {
        invalid(
            field("joint"),
            format!(
                "no actuator mount on joint '{}' (there are: knee, ankle, hip)",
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
    within("start_deg", a.start_deg.get())?;
    let start_rad = a.start_deg.radians().get();
    let (setpoint, target_deg, settled) = setpoint(f, a, &field, &within)?;
    within("command.target_deg", target_deg)?;
    let plant = Plant::new(
        shared.model.clone(),
        shared.gas,
        shared.policy,
        shared.prediction,
    )
    .map_err(refused(field("joint")))?;
    let initial_mass_kg = initial_mass_kg(a, &plant, start_rad, &field)?;
    let actuator = actuator(f, assets, a, (map, range), plant, initial_mass_kg, &field)?;
    let (estimator, zero) = channel_estimator(
        (f, assets, shared),
        (i, seed),
        a,
        (initial_mass_kg.get(), &actuator),
        &field,
    )?;
    let controller = controller(f, a, assets, shared.gas, &field)?;
    let nets_top_kg = TOP_FRACTION * g_to_kg(assets.net_c.net.inputs()[0].max);
    let (mass_limit_kg, mass_limit_from) = match a.max_air_g {
        Some(m) if g_to_kg(m.get()) < nets_top_kg => {
            (g_to_kg(m.get()), "its air budget (max_air_g)")
        }
        _ => (nets_top_kg, "the nets' top"),
    };
    let pressure_floor_pa = kpa_to_pa(assets.net_c.net.inputs()[1].min.max(0.0) + FLOOR_MARGIN_KPA);
    let (timing, faults) = timing_and_faults(
        f,
        a,
        (&actuator, &estimator),
        (mass_limit_kg, pressure_floor_pa, range[1]),
        start_rad,
    );
    let intent = match &setpoint {
        Setpoint::Own(Command::Step { target_rad }) => Some(
            Command::ramp(
                a.start_deg.radians(),
                *target_rad,
                NonNegative::ZERO,
                f.wearer.movement_s,
            )
            .map_err(|e| invalid("wearer.movement_s".into(), e.to_string()))?,
        ),
        Setpoint::Own(cmd) => Some(cmd.clone()),
        Setpoint::Coupled { .. } => None,
    };
    Ok(Channel {
        spec: ChannelSpec {
            name: a.name().to_string(),
            joint: a.joint.clone(),
            map,
            joint_id: None,
            start_rad,
            target_rad: deg_to_rad(target_deg),
            settled_from_s: settled,
            extension_stop_rad: range[1].to_radians(),
            mass_limit_kg,
            mass_limit_from,
            pressure_floor_pa,
        },
        setpoint,
        intent,
        actuator,
        estimator,
        controller,
        state: LoopState::at_rest(start_rad),
        stats: JointStats::default(),
        ticks: Vec::new(),
        faults,
        timing,
        zero,
    })
}

/// The air mass actuator `a` starts with: the file's, or the plant's free state at the start
/// angle.
fn initial_mass_kg(
    a: &ActuatorSpec,
    plant: &Plant,
    start_rad: f64,
    field: &dyn Fn(&str) -> String,
) -> Result<Positive, ScenarioError> {
    match a.initial_mass_g {
        Some(m) => to_si(&field("initial_mass_g"), m, g_to_kg),
        None => plant
            .free_mass_kg(start_rad)
            .map_err(refused(field("initial_mass_g")))
            .and_then(|m| {
                Positive::new(m).map_err(|e| {
                    invalid(
                        field("initial_mass_g"),
                        format!("the plant's free mass at the start angle {e}"),
                    )
                })
            }),
    }
}

/// The valve timing of actuator `a` (its schedule and the box's identifier) and its faults'
/// account with the box's monitor, which knows the dead time the box assumes, not the valve's
/// true one, and follows the identified one where the box identifies it.
fn timing_and_faults(
    f: &ScenarioFile,
    a: &ActuatorSpec,
    (actuator, estimator): (&SoftActuator, &Estimator),
    limits: (f64, f64, f64),
    start_rad: f64,
) -> (ValveTiming, ChannelFaults) {
    // The flow meter's noise on a period's mean, m^3/s (dm^3/s in its spec).
    let noise_m3_s = estimator
        .instruments()
        .map_or(0.0, |line| line.flow.spec().noise_sd.get() * 1e-3);
    let timing = ValveTiming::new(a, f.control.period_s.get(), noise_m3_s);
    let mut monitor = super::faults::monitor_config(f, (actuator, estimator), limits, start_rad);
    monitor.0.delay_s = timing.assumed_s();
    let mut faults = ChannelFaults::new(monitor);
    if let Some([lo, hi]) = timing.monitor_band_s() {
        faults.monitor.follow_dead_time(lo, hi);
    }
    (timing, faults)
}

/// Actuator `i`'s estimator for a trial of sensor seed `seed`, with its unit calibration and its
/// flow meter's re-zeroing. The unit (its instruments' gains) is the file's seed's; a practice
/// trial is another power-up of the same unit, with offsets, drift and noise of its own seed.
fn channel_estimator(
    (f, assets, shared): (&ScenarioFile, &Assets, &Shared),
    (i, seed): (usize, u64),
    a: &ActuatorSpec,
    (initial_mass_kg, actuator): (f64, &SoftActuator),
    field: &dyn Fn(&str) -> String,
) -> Result<(Estimator, Option<ZeroSchedule>), ScenarioError> {
    let unit_seed = f.seed.wrapping_add(i as u64);
    let sensors = super::sensors::unit_sensors(&shared.sensors, unit_seed);
    let trial_seed = seed.wrapping_add(i as u64);
    let mut estimator = estimator(assets, (shared, &sensors), initial_mass_kg, trial_seed)?;
    if let Some(spec) = f.control.tracker {
        let tracker = spec
            .tracker()
            .map_err(|e| invalid("control.tracker".into(), e.to_string()))?;
        estimator = estimator.with_angle_tracker(tracker);
    }
    let estimator =
        super::sensors::calibrated(estimator, assets, a, (sensors.gains, f.seed), field)?;
    Ok(super::sensors::rezero(f, a, &sensors, estimator, actuator))
}

/// The sensorless estimator of one actuator, starting from `initial_mass_kg`, its sensors'
/// errors drawn from `seed`.
fn estimator(
    assets: &Assets,
    (shared, sensors): (&Shared, &LineSensors),
    initial_mass_kg: f64,
    seed: u64,
) -> Result<Estimator, ScenarioError> {
    Ok(Estimator::new(
        Arc::clone(&assets.net_c.net),
        Arc::clone(&assets.net_b.net),
        initial_mass_kg,
        Thermal::Isothermal {
            temp_k: shared.gas.temp_k,
        },
        shared.gas.p_atm_pa,
        shared.policy,
    )
    .map_err(refused("nets".into()))?
    .with_sensors(sensors, seed))
}

/// A fresh controller for channel `channel` (the file's worn actuators, in order), at rest (a
/// control box that restarts).
pub(crate) fn fresh_controller(
    f: &ScenarioFile,
    assets: &Assets,
    channel: usize,
) -> Result<Box<dyn Controller>, ScenarioError> {
    let (index, a) = f
        .actuators
        .iter()
        .enumerate()
        .filter(|(_, a)| a.worn)
        .nth(channel)
        .ok_or_else(|| {
            invalid(
                "actuators".into(),
                format!(
                    "no worn actuator {channel} in a file of {}",
                    f.actuators.len()
                ),
            )
        })?;
    let gas = GasConditions {
        temp_k: f.gas.temp_c.kelvin(),
        p_atm_pa: kpa_to_pa(f.gas.p_atm_kpa.get()),
    };
    controller(f, a, assets, gas, &|name| {
        format!("actuators[{index}].{name}")
    })
}

/// The set-point's source, the command's final target (deg) and when it holds it (s).
fn setpoint(
    f: &ScenarioFile,
    a: &ActuatorSpec,
    field: &dyn Fn(&str) -> String,
    within: &dyn Fn(&str, f64) -> Result<(), ScenarioError>,
) -> Result<(Setpoint, f64, f64), ScenarioError> {
    let radians =
        |name: &str, deg: Finite| to_si(&field(&format!("command.{name}")), deg, deg_to_rad);
    Ok(match &a.command {
        CommandSpec::Step { target_deg } => (
            Setpoint::Own(Command::Step {
                target_rad: radians("target_deg", *target_deg)?,
            }),
            target_deg.get(),
            0.0,
        ),
        CommandSpec::Ramp {
            target_deg,
            start_s,
            duration_s,
        } => (
            Setpoint::Own(
                Command::ramp(
                    a.start_deg.radians(),
                    radians("target_deg", *target_deg)?,
                    *start_s,
                    *duration_s,
                )
                .map_err(|e| invalid(field("command.duration_s"), e.to_string()))?,
            ),
            target_deg.get(),
            start_s.get() + duration_s.get(),
        ),
        CommandSpec::Waypoints { points } => {
            for (k, &(_, angle_deg)) in points.points().iter().enumerate() {
                within(&format!("command.points[{k}]"), angle_deg)?;
            }
            let (last_s, last_deg) = points.last();
            (
                Setpoint::Own(Command::Waypoints {
                    points: points
                        .map_values(deg_to_rad)
                        .map_err(|e| invalid(field("command.points"), e.to_string()))?,
                }),
                last_deg,
                last_s,
            )
        }
        CommandSpec::Coupled { to, follows } => {
            // The file's rule (checked when it was read) names the leader.
            let leader = f.leader(a).ok_or_else(|| {
                invalid(
                    field("command.to"),
                    format!("'{to}' is not an actuator with a command of its own"),
                )
            })?;
            let (lead_target, lead_settled) = f.actuators[leader]
                .command
                .own_target()
                .unwrap_or((f.actuators[leader].start_deg.get(), 0.0));
            let coupling =
                softleg_leg::paper::Coupling::between(&a.joint, to).ok_or_else(|| {
                    invalid(
                        field("command.to"),
                        format!(
                            "the paper couples knee and ankle, not '{}' to '{to}'",
                            a.joint
                        ),
                    )
                })?;
            if !f.actuators[leader].worn {
                // The leader is not worn: its command, through the coupling, is this bag's own.
                let mut own = a.clone();
                own.command = f.actuators[leader]
                    .command
                    .mapped(|deg| coupling.follower_deg(deg))
                    .ok_or_else(|| {
                        invalid(
                            field("command.to"),
                            format!("'{to}' (not worn) has a command the coupling cannot follow"),
                        )
                    })?;
                return setpoint(f, &own, field, within);
            }
            // The channels are the worn actuators, in the file's order.
            let leader = f.actuators[..leader].iter().filter(|b| b.worn).count();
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

/// The joint's range as the actuator's stops (the range's slack of 1e-6 deg cut off).
fn stops(range_deg: [f64; 2]) -> Option<Stops> {
    let bending = |deg: f64| BendingDeg::new(deg.clamp(0.0, 180.0)).ok();
    Stops::new(bending(range_deg[0] + 1e-6)?, bending(range_deg[1] - 1e-6)?)
}

fn actuator(
    f: &ScenarioFile,
    assets: &Assets,
    a: &ActuatorSpec,
    (map, range_deg): (ThetaMap, [f64; 2]),
    plant: Plant,
    initial_mass_kg: Positive,
    field: &dyn Fn(&str) -> String,
) -> Result<SoftActuator, ScenarioError> {
    let stops = stops(range_deg).ok_or_else(|| {
        invalid(
            field("joint"),
            format!("the joint's range {range_deg:?} deg holds no bending angle"),
        )
    })?;
    let max_mass_kg = match f.plant_kind() {
        // A neural plant knows nothing past its largest training mass: its bag is full there.
        // The surrogate has no such edge; for both, the run also stops inflating when the
        // estimate reaches that mass.
        PlantKind::Nn => Some(
            Positive::new(g_to_kg(assets.net_a.net.inputs()[0].max))
                .map_err(|e| invalid("nets".into(), format!("Net_A's largest mass {e}")))?,
        ),
        PlantKind::Bench => None,
    };
    let config = SoftActuatorConfig {
        // In closed-form mode the joint coordinate is the bending angle itself.
        theta_map: match f.load {
            LoadMode::Multibody => map,
            LoadMode::ClosedForm => ThetaMap::IDENTITY,
        },
        stops,
        valve: ValveConfig {
            dead_time: DeadTimeModel {
                inflate_s: a.valve.delay_s,
                vent_s: a.valve.vent_delay_s,
                per_kpa_s: a.valve.delay_per_kpa_s.map_or(0.0, |x| x.get()),
            },
            lag_s: a.valve.lag_s.unwrap_or(NonNegative::ZERO),
            max_flow_m3_s: flow_si(&field("valve.max_flow_dm3_min"), a.valve.max_flow_dm3_min)?,
            min_flow_m3_s: flow_si(&field("valve.min_flow_dm3_min"), a.valve.min_flow_dm3_min)?,
        },
        relief_gauge_pa: to_si(&field("cap_kpa"), f.supply.bag_cap_kpa(a), kpa_to_pa)?,
        leak_m3_s_per_pa: to_si(
            &field("leak_dm3_min_per_kpa"),
            a.leak_dm3_min_per_kpa,
            |x| per_kpa_to_per_pa(dm3_min_to_m3_s(x)),
        )?,
        initial_mass_kg,
        max_mass_kg,
        // The paper's readings are for its closed-form mode; on the leg an airbag only pushes.
        torque_sign: match f.load {
            LoadMode::Multibody => TorqueSign::PushOnly,
            LoadMode::ClosedForm => a.closed_form.torque,
        },
    };
    Ok(SoftActuator::new(config, plant))
}

/// The controller the file selects.
fn controller(
    f: &ScenarioFile,
    a: &ActuatorSpec,
    assets: &Assets,
    gas: GasConditions,
    field: &dyn Fn(&str) -> String,
) -> Result<Box<dyn Controller>, ScenarioError> {
    match a.control() {
        ControlSpec::TorqueAssist(spec) => Ok(Box::new(
            TorqueAssist::new(
                TorqueAssistConfig {
                    assist_ratio: spec.assist_ratio.get(),
                    gain_m3_s_per_nm: dm3_min_to_m3_s(spec.gain_dm3_min_per_nm.get()),
                    relief_gauge_pa: kpa_to_pa(f.supply.bag_cap_kpa(a).get()),
                },
                Arc::clone(&assets.net_a.net),
                Arc::clone(&assets.net_b.net),
                gas,
            )
            .map_err(refused(field("control")))?,
        )),
        ControlSpec::Pid(spec) => {
            let gains = spec.gains(f.load);
            // Gains per degree and dm^3/min become SI: (m^3/s) per rad.
            let per_deg = dm3_min_to_m3_s(1.0) / deg_to_rad(1.0);
            let si = |name: &str, q| to_si(&field(&format!("control.{name}")), q, |x| x * per_deg);
            Ok(Box::new(PidController::new(PidGains {
                kp: si("kp_dm3_min_per_deg", gains.kp_dm3_min_per_deg)?,
                ki: si("ki_dm3_min_per_deg_s", gains.ki_dm3_min_per_deg_s)?,
                kd: si("kd_dm3_min_s_per_deg", gains.kd_dm3_min_s_per_deg)?,
                derivative_filter_s: gains.derivative_filter_s,
                out_min: flow_si(&field("valve.min_flow_dm3_min"), a.valve.min_flow_dm3_min)?,
                out_max: flow_si(&field("valve.max_flow_dm3_min"), a.valve.max_flow_dm3_min)?,
            })))
        }
    }
}
