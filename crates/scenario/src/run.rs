//! Running a scenario: the control loop around the actuators and their mechanics.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use sha2::{Digest, Sha256};
use softleg_actuator::{
    ActuatorEvent, Command, Estimator, Pid, PidGains, Plant, PlantModel, Prediction, SensorErrors,
    SoftActuator, SoftActuatorConfig, ValveConfig,
};
use softleg_bench::{Actuator, GasConditions};
use softleg_leg::wearer::Servo;
use softleg_leg::{JointId, Leg, LegConfig, LegDescription, ThetaMap, paper};
use softleg_nets::{Net, NetFile, OutsidePolicy};
use softleg_pneumatics::units::{celsius_to_kelvin, dm3_min_to_m3_s, m3_s_to_dm3_min};

use crate::file::{
    CommandSpec, CouplingSource, Feedback, LoadMode, OutsidePolicySpec, PlantKind, PredictionSpec,
    ScenarioFile, Segments,
};
use crate::mechanics::{ClosedFormJoint, LoadLaw, Multibody};
use crate::observe::{ActuatorFrame, Frame, Observer, Start, Unobserved};
use crate::series::Series;
use crate::summary::{ActuatorSummary, Event, Provenance, Summary};
use crate::{ScenarioError, shipped};

/// A scenario ready to run: the parsed file, where it came from, and its hash.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The parsed (and possibly overridden) file.
    pub file: ScenarioFile,
    /// Name of the run.
    pub name: String,
    /// SHA-256 of the file's bytes as read.
    pub source_sha256: String,
    /// Directory relative paths in the file are taken from (`None`: the current directory).
    pub base_dir: Option<PathBuf>,
}

/// Hex SHA-256 of some bytes.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn from_path(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let stem = path
            .file_stem()
            .map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
        Scenario::from_text(
            &text,
            &stem,
            path.parent().map(Path::to_path_buf),
            &path.display().to_string(),
        )
    }

    /// A scenario from its text; `default_name` is used when the file has no `name`.
    pub fn from_text(
        text: &str,
        default_name: &str,
        base_dir: Option<PathBuf>,
        source: &str,
    ) -> Result<Scenario, ScenarioError> {
        let file = ScenarioFile::parse(text, source)?;
        Ok(Scenario {
            name: file
                .name
                .clone()
                .unwrap_or_else(|| default_name.to_string()),
            file,
            source_sha256: sha256_hex(text.as_bytes()),
            base_dir,
        })
    }

    /// One of the shipped scenarios, built in (see [`shipped::SCENARIOS`]).
    pub fn shipped(name: &str) -> Result<Scenario, ScenarioError> {
        let text = shipped::scenario(name).ok_or_else(|| ScenarioError::Invalid {
            field: "scenario".into(),
            message: format!(
                "no shipped scenario '{name}' (there are: {})",
                shipped::SCENARIOS.map(|s| s.0).join(", ")
            ),
        })?;
        Scenario::from_text(text, name, None, &format!("shipped scenario {name}"))
    }

    fn resolve(&self, p: &Path) -> PathBuf {
        match &self.base_dir {
            Some(dir) if p.is_relative() => dir.join(p),
            _ => p.to_path_buf(),
        }
    }

    /// Loads the leg description and the nets the scenario names (or the shipped ones).
    pub fn assets(&self) -> Result<Assets, ScenarioError> {
        let read = |p: &Path| {
            std::fs::read_to_string(p).map_err(|source| ScenarioError::Io {
                path: p.display().to_string(),
                source,
            })
        };
        let (urdf_text, urdf_name) = match &self.file.physics.urdf {
            Some(p) => {
                let p = self.resolve(p);
                (read(&p)?, p.display().to_string())
            }
            None => (
                shipped::LEG_URDF.to_string(),
                "assets/leg.urdf (shipped)".into(),
            ),
        };
        let description = softleg_leg::parse_urdf(&urdf_text, &urdf_name)
            .map_err(|e| ScenarioError::Asset(e.to_string()))?;
        let mut nets = Vec::new();
        for (file, shipped_text) in [
            ("net_a.json", shipped::NET_A),
            ("net_b.json", shipped::NET_B),
            ("net_c.json", shipped::NET_C),
        ] {
            let (text, name) = match &self.file.nets.dir {
                Some(dir) => {
                    let p = self.resolve(dir).join(file);
                    (read(&p)?, p.display().to_string())
                }
                None => (
                    shipped_text.to_string(),
                    format!("assets/nets/{file} (shipped)"),
                ),
            };
            let (_, net) =
                NetFile::parse(&text, &name).map_err(|e| ScenarioError::Asset(e.to_string()))?;
            nets.push((file.to_string(), Arc::new(net), sha256_hex(text.as_bytes())));
        }
        Ok(Assets {
            urdf_sha256: sha256_hex(urdf_text.as_bytes()),
            description,
            nets,
        })
    }

    /// Runs the scenario.
    pub fn run(&self) -> Result<RunOutput, ScenarioError> {
        self.run_observed(&mut Unobserved)
    }

    /// Runs the scenario with an observer (a recorder) watching.
    pub fn run_observed(&self, observer: &mut dyn Observer) -> Result<RunOutput, ScenarioError> {
        let assets = self.assets()?;
        Runner::new(self, &assets)?.run(observer)
    }
}

/// The leg description and the nets of a run, with their hashes.
#[derive(Debug, Clone)]
pub struct Assets {
    /// The parsed URDF.
    pub description: LegDescription,
    /// SHA-256 of the URDF text.
    pub urdf_sha256: String,
    /// `(file name, net, SHA-256 of its text)` for Net_A, Net_B, Net_C.
    pub nets: Vec<(String, Arc<Net>, String)>,
}

/// What a run produces.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The time series, one row per control period.
    pub series: Series,
    /// The summary.
    pub summary: Summary,
}

/// The bending-angle map of a joint of the shipped leg.
pub fn theta_map(joint: &str) -> Option<ThetaMap> {
    match joint {
        "knee" => Some(ThetaMap::KNEE),
        "ankle" => Some(ThetaMap::ANKLE),
        _ => None,
    }
}

enum Setpoint {
    Own(Command),
    /// Follows channel `leader` through the paper's coupling.
    Coupled {
        leader: usize,
        source: CouplingSource,
    },
}

/// The paper's coupling (Eq. 25) from one joint's bending angle to the other's, rad.
fn couple(leader_joint: &str, leader_rad: f64) -> f64 {
    let deg = leader_rad.to_degrees();
    let follower = if leader_joint == "knee" {
        paper::coupled_ankle_deg(deg)
    } else {
        paper::coupled_knee_deg(deg)
    };
    follower.to_radians()
}

struct Channel {
    joint: String,
    map: ThetaMap,
    joint_id: Option<JointId>,
    start_rad: f64,
    target_rad: f64,
    settled_from_s: f64,
    setpoint: Setpoint,
    actuator: SoftActuator,
    estimator: Estimator,
    pid: Pid,
    setpoint_rad: f64,
    /// The wearer's own intent for this joint (the assist's target): the command, with a step
    /// replaced by a minimum-jerk movement of `[wearer] movement_s`. `None` for coupled ones.
    intent: Option<Command>,
    intent_rad: f64,
    feedback_rad: f64,
    /// The largest bending angle the joint can reach (its extension stop), rad.
    extension_stop_rad: f64,
    /// The controller stops inflating when its estimated mass reaches this (the nets' top).
    mass_limit_kg: f64,
    at_mass_limit: bool,
    // Statistics over physics steps.
    peak_p_pa: f64,
    max_flow_m3_s: f64,
    min_flow_m3_s: f64,
    work_j: f64,
    /// Work of the wearer's assist on this joint, J, and the two torques' |impulses|, N m s.
    wearer_work_j: f64,
    actuator_impulse_nm_s: f64,
    wearer_impulse_nm_s: f64,
    // Control-tick trajectory.
    ticks: Vec<Tick>,
    outside_before: u64,
    outside_active: bool,
}

#[derive(Debug, Clone, Copy)]
struct Tick {
    time_s: f64,
    theta_rad: f64,
    estimate_rad: f64,
    mass_kg: f64,
    p_pa: f64,
}

enum Mechanics {
    Multibody(Box<Multibody>),
    ClosedForm(Vec<ClosedFormJoint>),
}

struct Runner<'a> {
    scenario: &'a Scenario,
    assets: &'a Assets,
    channels: Vec<Channel>,
    mechanics: Mechanics,
    dt_s: f64,
    substeps: usize,
    wearer_work_j: f64,
    events: Vec<Event>,
    balance_short: bool,
    /// Events handed to the observer so far: the runner's own, and each actuator's.
    emitted: usize,
    emitted_per_channel: Vec<usize>,
}

/// The event of a completed run: the targets reached at `time_s` and held.
fn completion_event(time_s: f64, hold_s: f64) -> Event {
    Event {
        time_s,
        joint: String::new(),
        what: format!("target reached and held for {hold_s} s"),
    }
}

/// An actuator's event as a run event.
fn actuator_event(joint: &str, e: &ActuatorEvent) -> Event {
    let (time_s, what) = match e {
        ActuatorEvent::ReliefOpened { time_s, p_gauge_pa } => (
            *time_s,
            format!("relief valve opened at {:.2} kPa", p_gauge_pa * 1e-3),
        ),
        ActuatorEvent::ReliefClosed { time_s, vented_kg } => (
            *time_s,
            format!("relief valve closed after venting {:.4} g", vented_kg * 1e3),
        ),
        ActuatorEvent::Empty { time_s } => (
            *time_s,
            "the valve drew the actuator empty; outflow cut".into(),
        ),
        ActuatorEvent::Full { time_s } => (
            *time_s,
            "the bag is full (the nets' largest mass); inflow cut".into(),
        ),
    };
    Event {
        time_s,
        joint: joint.to_string(),
        what,
    }
}

fn policy(spec: OutsidePolicySpec) -> OutsidePolicy {
    match spec {
        OutsidePolicySpec::Clamp => OutsidePolicy::Clamp,
        OutsidePolicySpec::Flag => OutsidePolicy::Flag,
        OutsidePolicySpec::Error => OutsidePolicy::Error,
    }
}

fn invalid(field: String, message: String) -> ScenarioError {
    ScenarioError::Invalid { field, message }
}

/// The paper's mechanics for each actuator's joint.
fn closed_form_mechanics(
    f: &ScenarioFile,
    channels: &[Channel],
) -> Result<Mechanics, ScenarioError> {
    let mut joints = Vec::new();
    for (i, (a, ch)) in f.actuators.iter().zip(channels).enumerate() {
        let (law, c, k) = match a.joint.as_str() {
            "ankle" => (LoadLaw::Ankle, 1.0, 0.05),
            "knee" => (LoadLaw::Knee, 2.5, 0.02),
            other => {
                return Err(invalid(
                    format!("actuators[{i}].joint"),
                    format!(
                        "closed-form mode has the paper's loads for knee and ankle only, not '{other}'"
                    ),
                ));
            }
        };
        let stop_rad = a.closed_form.stop_deg.unwrap_or(a.start_deg).to_radians();
        joints.push(ClosedFormJoint {
            law,
            payload_kg: f.payload_kg,
            damping_nm_s_per_rad: a.closed_form.damping_nm_s_per_rad.unwrap_or(c),
            stiffness_nm_per_rad: a.closed_form.stiffness_nm_per_rad.unwrap_or(k),
            stop_rad,
            upper_stop_rad: std::f64::consts::PI,
            theta_rad: ch.start_rad.max(stop_rad),
            omega_rad_s: 0.0,
        });
    }
    Ok(Mechanics::ClosedForm(joints))
}

/// The Rapier leg in its start posture, with the wearer; sets each channel's joint.
fn multibody_mechanics(
    f: &ScenarioFile,
    assets: &Assets,
    channels: &mut [Channel],
) -> Result<Mechanics, ScenarioError> {
    let mut config = LegConfig {
        // Rapier needs mass on every link: a 1 g payload stands in for none.
        payload_kg: Some(f.payload_kg.max(1e-3)),
        dt_s: f.physics.dt_s,
        gravity_m_s2: f.physics.gravity_m_s2,
        ..LegConfig::default()
    };
    if f.physics.segments == Segments::NearMassless {
        config.segment_mass_fraction_of_payload = Some(1e-3);
    }
    // The start posture: actuated joints at their start angles, the coupled joint
    // where the coupling puts it, the hip where balance puts it.
    let start = |name: &str| {
        channels
            .iter()
            .find(|c| c.joint == name)
            .map(|c| c.start_rad)
    };
    let knee_deg = start("knee").map(f64::to_degrees);
    let ankle_deg = start("ankle").map(f64::to_degrees);
    let (knee_deg, ankle_deg) = match (knee_deg, ankle_deg) {
        (Some(k), Some(a)) => (k, a),
        (Some(k), None) => (k, paper::coupled_ankle_deg(k)),
        (None, Some(a)) => (paper::coupled_knee_deg(a), a),
        (None, None) => (40.0, 60.0),
    };
    config.initial_q = vec![
        ("knee".into(), ThetaMap::KNEE.q(knee_deg.to_radians())),
        ("ankle".into(), ThetaMap::ANKLE.q(ankle_deg.to_radians())),
    ];
    let leg_error = |e: softleg_leg::LegError| ScenarioError::Asset(e.to_string());
    let mut leg = Leg::new(assets.description.clone(), &config).map_err(leg_error)?;
    let balance = softleg_leg::wearer::Balance::for_leg(&leg).map_err(leg_error)?;
    let hip_q = balance.hip_target(&leg).q_rad;
    leg.set_posture(&[(balance.hip, hip_q)])
        .map_err(leg_error)?;
    for ch in channels.iter_mut() {
        ch.joint_id = Some(leg.joint(&ch.joint).map_err(leg_error)?);
    }
    let w = &f.wearer;
    let servo = Servo {
        kp: w.servo_kp_nm_per_rad,
        kd: w.servo_kd_nm_s_per_rad,
        effort_limit_nm: f64::INFINITY,
    };
    let hip_servo = Servo {
        kp: w.hip_kp_nm_per_rad,
        kd: w.hip_kd_nm_s_per_rad,
        effort_limit_nm: f64::INFINITY,
    };
    let names: Vec<&str> = channels.iter().map(|c| c.joint.as_str()).collect();
    Ok(Mechanics::Multibody(Box::new(Multibody::new(
        leg,
        &names,
        servo,
        hip_servo,
        w.reaction_lag_s,
        Servo {
            kp: w.assist_kp_nm_per_rad,
            kd: w.assist_kd_nm_s_per_rad,
            effort_limit_nm: f64::INFINITY,
        },
        w.coupling_follows == CouplingSource::Command,
    )?)))
}

impl<'a> Runner<'a> {
    fn new(scenario: &'a Scenario, assets: &'a Assets) -> Result<Runner<'a>, ScenarioError> {
        let f = &scenario.file;
        let gas = GasConditions {
            temp_k: celsius_to_kelvin(f.gas.temp_c),
            p_atm_pa: f.gas.p_atm_kpa * 1e3,
        };
        let policy = policy(f.nets.outside_policy);
        let prediction = match f.nets.prediction {
            PredictionSpec::Direct => Prediction::Direct,
            PredictionSpec::BackwardDifference => Prediction::BackwardDifference,
        };
        let net = |k: usize| Arc::clone(&assets.nets[k].1);
        let model = match f.plant {
            PlantKind::Nn => PlantModel::Nets {
                net_a: net(0),
                net_b: net(1),
            },
            PlantKind::Bench => PlantModel::Surrogate(Actuator::default_calibrated()),
        };
        let dt_s = f.physics.dt_s;
        let substeps = (f.control.period_s / dt_s).round() as usize;
        let description = &assets.description;
        let s = &f.sensors;
        let errors = SensorErrors {
            pressure_noise_pa: s.pressure_noise_kpa * 1e3,
            pressure_bias_pa: s.pressure_bias_kpa * 1e3,
            pressure_drift_pa_s: s.pressure_drift_kpa_s * 1e3,
            flow_noise_m3_s: dm3_min_to_m3_s(s.flow_noise_dm3_min),
            flow_bias_m3_s: dm3_min_to_m3_s(s.flow_bias_dm3_min),
            flow_drift_m3_s2: dm3_min_to_m3_s(s.flow_drift_dm3_min_s),
        };
        let mut channels = Vec::new();
        for (i, a) in f.actuators.iter().enumerate() {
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
            let joint = description.joint(&a.joint).ok_or_else(|| {
                invalid(
                    field("joint"),
                    format!("the leg has no joint '{}'", a.joint),
                )
            })?;
            // The joint's range as bending angles, and the actuator's own 0..180 deg.
            let mut range_deg = [0.0f64, 180.0];
            if let Some([lo, hi]) = joint.limits {
                let (t1, t2) = (map.theta(lo).to_degrees(), map.theta(hi).to_degrees());
                range_deg = [
                    range_deg[0].max(t1.min(t2)) - 1e-6,
                    range_deg[1].min(t1.max(t2)) + 1e-6,
                ];
            }
            let within = |name: &str, deg: f64| {
                if (range_deg[0]..=range_deg[1]).contains(&deg) {
                    Ok(())
                } else {
                    Err(invalid(
                        field(name),
                        format!(
                            "{deg} deg is outside the range of joint '{}', {:.1}..{:.1} deg",
                            a.joint, range_deg[0], range_deg[1]
                        ),
                    ))
                }
            };
            within("start_deg", a.start_deg)?;
            let start_rad = a.start_deg.to_radians();
            let (setpoint, target_deg, settled) = match &a.command {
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
                    // Validation made sure the leader has a command of its own.
                    let leader = f.actuators.iter().position(|b| &b.joint == to).unwrap_or(0);
                    let (lead_target, lead_settled) = f.actuators[leader]
                        .command
                        .own_target()
                        .unwrap_or((f.actuators[leader].start_deg, 0.0));
                    (
                        Setpoint::Coupled {
                            leader,
                            source: *follows,
                        },
                        couple(to, lead_target.to_radians()).to_degrees(),
                        lead_settled,
                    )
                }
            };
            within("command.target_deg", target_deg)?;
            let plant = Plant::new(model.clone(), gas, policy, prediction)
                .map_err(|e| invalid(field("joint"), e.to_string()))?;
            let initial_mass_kg = match a.initial_mass_g {
                Some(m) => m * 1e-3,
                None => plant
                    .free_mass_kg(start_rad)
                    .map_err(|e| invalid(field("initial_mass_g"), e.to_string()))?,
            };
            let config = SoftActuatorConfig {
                theta_map: map,
                valve: ValveConfig {
                    delay_s: a.valve.delay_s,
                    max_flow_m3_s: dm3_min_to_m3_s(a.valve.max_flow_dm3_min),
                    min_flow_m3_s: dm3_min_to_m3_s(a.valve.min_flow_dm3_min),
                },
                relief_gauge_pa: a.relief_kpa * 1e3,
                leak_m3_s_per_pa: dm3_min_to_m3_s(a.leak_dm3_min_per_kpa) * 1e-3,
                initial_mass_kg,
                // A neural plant knows nothing past its largest training mass: its bag is full
                // there. The surrogate has no such edge; for both, the controller also stops
                // inflating when its estimate reaches that mass (below).
                max_mass_kg: match f.plant {
                    PlantKind::Nn => Some(assets.nets[0].1.inputs()[0].max * 1e-3),
                    PlantKind::Bench => None,
                },
            };
            let actuator = SoftActuator::new(config, plant)
                .map_err(|e| invalid(field("valve"), e.to_string()))?;
            let estimator = Estimator::new(
                net(2),
                net(1),
                initial_mass_kg,
                gas.temp_k,
                gas.p_atm_pa,
                errors,
                policy,
                f.seed.wrapping_add(i as u64),
            )
            .map_err(|e| invalid("sensors".into(), e.to_string()))?;
            // Gains per degree and dm^3/min become SI: (m^3/s) per rad.
            let per_deg = dm3_min_to_m3_s(1.0) / 1f64.to_radians();
            let gains = match (f.load, &a.pid_multibody) {
                (LoadMode::Multibody, Some(p)) => p,
                _ => &a.pid,
            };
            let pid = Pid::new(PidGains {
                kp: gains.kp_dm3_min_per_deg * per_deg,
                ki: gains.ki_dm3_min_per_deg_s * per_deg,
                kd: gains.kd_dm3_min_s_per_deg * per_deg,
                derivative_filter_s: gains.derivative_filter_s,
                out_min: dm3_min_to_m3_s(a.valve.min_flow_dm3_min),
                out_max: dm3_min_to_m3_s(a.valve.max_flow_dm3_min),
            })
            .map_err(|e| invalid(field("pid"), e.to_string()))?;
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
            channels.push(Channel {
                joint: a.joint.clone(),
                map,
                joint_id: None,
                start_rad,
                target_rad: target_deg.to_radians(),
                settled_from_s: settled,
                setpoint,
                actuator,
                estimator,
                pid,
                setpoint_rad: start_rad,
                intent,
                intent_rad: start_rad,
                feedback_rad: start_rad,
                extension_stop_rad: range_deg[1].to_radians(),
                mass_limit_kg: assets.nets[2].1.inputs()[0].max * 1e-3,
                at_mass_limit: false,
                peak_p_pa: f64::NEG_INFINITY,
                max_flow_m3_s: 0.0,
                min_flow_m3_s: 0.0,
                work_j: 0.0,
                wearer_work_j: 0.0,
                actuator_impulse_nm_s: 0.0,
                wearer_impulse_nm_s: 0.0,
                ticks: Vec::new(),
                outside_before: 0,
                outside_active: false,
            });
        }
        let channels_len = channels.len();
        let mechanics = match f.load {
            LoadMode::ClosedForm => closed_form_mechanics(f, &channels)?,
            LoadMode::Multibody => multibody_mechanics(f, assets, &mut channels)?,
        };
        Ok(Runner {
            scenario,
            assets,
            channels,
            mechanics,
            dt_s,
            substeps,
            wearer_work_j: 0.0,
            events: Vec::new(),
            balance_short: false,
            emitted: 0,
            emitted_per_channel: vec![0; channels_len],
        })
    }

    fn theta(&self, i: usize) -> f64 {
        match &self.mechanics {
            Mechanics::ClosedForm(joints) => joints[i].theta_rad,
            Mechanics::Multibody(m) => {
                let ch = &self.channels[i];
                ch.joint_id
                    .map_or(ch.start_rad, |j| ch.map.theta(m.leg.q(j)))
            }
        }
    }

    fn run(mut self, observer: &mut dyn Observer) -> Result<RunOutput, ScenarioError> {
        let clock = Instant::now();
        let f = &self.scenario.file;
        let period = f.control.period_s;
        let ticks = (f.duration_s / period).round() as usize;
        let mut series = Series::new(self.columns());
        let mut row = Vec::with_capacity(series.columns().len());
        let mut steps: u64 = 0;
        let provenance = self.provenance();
        let (actuated, wearer_joints) = self.joint_names();
        observer.start(&Start {
            name: &self.scenario.name,
            scenario: f,
            provenance: &provenance,
            description: &self.assets.description,
            actuated,
            wearer_joints,
        })?;
        let frame_period = observer.period_s();
        let mut next_frame_s = 0.0;
        let mut frames = vec![ActuatorFrame::default(); self.channels.len()];
        let mut wearer = Vec::new();
        for k in 0..=ticks {
            let t = k as f64 * period;
            row.clear();
            row.push(t);
            self.control(t, &mut row)?;
            series.push(&row);
            self.emit_events(observer)?;
            for s in 0..=self.substeps {
                let ts = t + s as f64 * self.dt_s;
                if ts >= next_frame_s - 1e-9 && (s < self.substeps || k == ticks) {
                    self.frames(&mut frames, &mut wearer);
                    observer.frame(&Frame {
                        time_s: ts,
                        step: steps,
                        actuators: &frames,
                        wearer_torques_nm: &wearer,
                        leg: match &self.mechanics {
                            Mechanics::Multibody(m) => Some(&m.leg),
                            Mechanics::ClosedForm(_) => None,
                        },
                    })?;
                    next_frame_s += frame_period;
                }
                if k == ticks || s == self.substeps {
                    break;
                }
                self.physics_step(ts)?;
                steps += 1;
            }
        }
        let wall_s = clock.elapsed().as_secs_f64();
        let summary = self.summarize(steps, wall_s);
        self.emit_events(observer)?;
        // The completion is known only now.
        if let Some(t) = summary.completed_at_s {
            observer.event(&completion_event(t, f.completion.hold_s))?;
        }
        observer.finish(&summary)?;
        Ok(RunOutput { series, summary })
    }

    /// The actuated joints and the wearer's other joints, by name.
    fn joint_names(&self) -> (Vec<String>, Vec<String>) {
        let actuated = self.channels.iter().map(|c| c.joint.clone()).collect();
        let wearer = match &self.mechanics {
            Mechanics::Multibody(m) => {
                let names = m.leg.joint_names();
                m.servos
                    .iter()
                    .map(|s| s.joint)
                    .chain([m.balance.hip])
                    .map(|j| names[j.0].to_string())
                    .collect()
            }
            Mechanics::ClosedForm(_) => Vec::new(),
        };
        (actuated, wearer)
    }

    /// The load on actuator `i`'s joint in its bending sense, N m: the paper's closed-form
    /// load, or on the leg the quasi-static gravity load (the torque that would hold the joint
    /// still, from the weight of everything beyond it; motion adds to it).
    fn load_nm(&self, i: usize) -> f64 {
        match &self.mechanics {
            Mechanics::ClosedForm(j) => j[i].load_nm(),
            Mechanics::Multibody(m) => {
                let ch = &self.channels[i];
                ch.joint_id
                    .map_or(f64::NAN, |id| ch.map.sign * -m.leg.gravity_torque_nm(id))
            }
        }
    }

    /// The state now, for an observer.
    fn frames(&self, frames: &mut [ActuatorFrame], wearer: &mut Vec<f64>) {
        for (i, (ch, fr)) in self.channels.iter().zip(frames.iter_mut()).enumerate() {
            let r = ch.actuator.readout();
            let est = ch.estimator.last().copied().unwrap_or_default();
            let load = self.load_nm(i);
            let wearer_torque = match &self.mechanics {
                Mechanics::ClosedForm(_) => 0.0,
                Mechanics::Multibody(m) => ch
                    .joint_id
                    .map_or(0.0, |id| m.leg.spring_damper_torque_nm(id)),
            };
            *fr = ActuatorFrame {
                command_deg: ch.setpoint_rad.to_degrees(),
                angle_deg: self.theta(i).to_degrees(),
                estimate_deg: est.theta_rad.to_degrees(),
                mass_g: ch.actuator.mass_kg() * 1e3,
                mass_estimate_g: est.mass_kg * 1e3,
                pressure_kpa: r.p_gauge_pa * 1e-3,
                torque_nm: r.torque_nm,
                torque_estimate_nm: est.torque_nm,
                flow_command_dm3_min: m3_s_to_dm3_min(ch.actuator.valve().commanded_m3_s()),
                flow_dm3_min: m3_s_to_dm3_min(r.flow_m3_s),
                load_nm: load,
                wearer_torque_nm: wearer_torque,
            };
        }
        wearer.clear();
        if let Mechanics::Multibody(m) = &self.mechanics {
            for s in &m.servos {
                wearer.push(m.wearer_torque_nm(s.joint));
            }
            wearer.push(m.wearer_torque_nm(m.balance.hip));
        }
    }

    /// Hands the events that happened since the last call to the observer, in time order.
    fn emit_events(&mut self, observer: &mut dyn Observer) -> Result<(), ScenarioError> {
        let mut fresh: Vec<Event> = self.events[self.emitted..].to_vec();
        self.emitted = self.events.len();
        for (ch, seen) in self
            .channels
            .iter()
            .zip(self.emitted_per_channel.iter_mut())
        {
            let all = ch.actuator.events();
            fresh.extend(all[*seen..].iter().map(|e| actuator_event(&ch.joint, e)));
            *seen = all.len();
        }
        fresh.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        for e in &fresh {
            observer.event(e)?;
        }
        Ok(())
    }

    fn columns(&self) -> Vec<String> {
        let mut c = vec!["time_s".to_string()];
        for ch in &self.channels {
            for name in [
                "command_deg",
                "angle_deg",
                "estimate_deg",
                "mass_g",
                "mass_estimate_g",
                "pressure_kpa",
                "pressure_measured_kpa",
                "torque_nm",
                "torque_estimate_nm",
                "flow_command_dm3_min",
                "flow_dm3_min",
                "load_nm",
            ] {
                c.push(format!("{}_{name}", ch.joint));
            }
        }
        if let Mechanics::Multibody(m) = &self.mechanics {
            for s in &m.servos {
                c.push(format!(
                    "{}_wearer_torque_nm",
                    m.leg.joint_names()[s.joint.0]
                ));
            }
            c.push("hip_wearer_torque_nm".into());
        }
        c
    }

    /// One control period's work at time `t`: sensors, estimator, PID, valve; one row of data.
    fn control(&mut self, t: f64, row: &mut Vec<f64>) -> Result<(), ScenarioError> {
        let at = |time_s: f64, e: &dyn std::fmt::Display| ScenarioError::Run {
            time_s,
            message: e.to_string(),
        };
        // Each channel's own set-point now, and the angle it fed back last period (for the
        // coupled ones; at most 4 channels).
        let mut own = [None; 4];
        let mut fed_back = [None; 4];
        let mut intent = [None; 4];
        for (k, c) in self.channels.iter().enumerate().take(4) {
            if let Setpoint::Own(cmd) = &c.setpoint {
                own[k] = Some(cmd.setpoint_rad(t, c.start_rad));
            }
            intent[k] = c
                .intent
                .as_ref()
                .map(|cmd| cmd.setpoint_rad(t, c.start_rad));
            fed_back[k] = Some(c.feedback_rad);
        }
        let period = self.scenario.file.control.period_s;
        let feedback = self.scenario.file.feedback;
        for i in 0..self.channels.len() {
            let theta = self.theta(i);
            let load = self.load_nm(i);
            let ch = &mut self.channels[i];
            if let Some(e) = ch.actuator.fault() {
                return Err(at(t, &format!("actuator on '{}': {e}", ch.joint)));
            }
            let (p_true, plant_torque) = ch
                .actuator
                .sense(theta)
                .map_err(|e| at(t, &format!("actuator on '{}': {e}", ch.joint)))?;
            let flow_mean = ch.actuator.take_mean_flow_m3_s();
            let est = ch
                .estimator
                .sample(t, flow_mean, p_true)
                .map_err(|e| at(t, &format!("estimator of '{}': {e}", ch.joint)))?;
            let setpoint = match &ch.setpoint {
                Setpoint::Own(cmd) => cmd.setpoint_rad(t, ch.start_rad),
                Setpoint::Coupled { leader, source } => {
                    let lead = match source {
                        CouplingSource::Command => own.get(*leader).copied().flatten(),
                        CouplingSource::Feedback => fed_back.get(*leader).copied().flatten(),
                    };
                    let lead_joint = self.scenario.file.actuators[*leader].joint.as_str();
                    lead.map_or(ch.start_rad, |a| couple(lead_joint, a))
                }
            };
            let measured = match feedback {
                Feedback::Measured => theta,
                Feedback::Estimated => est.theta_rad,
            };
            ch.feedback_rad = measured;
            // The controller's own limit: past the largest mass its nets were fitted on, its
            // estimate is blind, so it stops adding air (and says so once).
            let at_top = est.mass_kg >= ch.mass_limit_kg;
            if at_top && !ch.at_mass_limit {
                self.events.push(Event {
                    time_s: t,
                    joint: ch.joint.clone(),
                    what: format!(
                        "estimated air mass at the nets' top ({:.2} g): inflow stopped",
                        ch.mass_limit_kg * 1e3
                    ),
                });
            }
            ch.at_mass_limit = at_top;
            let hi = if at_top || ch.actuator.is_full() {
                0.0
            } else {
                f64::INFINITY
            };
            let lo = if ch.actuator.is_empty() {
                0.0
            } else {
                f64::NEG_INFINITY
            };
            let u = ch.pid.update_within(setpoint, measured, period, lo, hi);
            ch.setpoint_rad = setpoint;
            ch.intent_rad = match (&ch.setpoint, intent.get(i).copied().flatten()) {
                (_, Some(own_intent)) => own_intent,
                (Setpoint::Coupled { leader, .. }, None) => {
                    let lead_joint = self.scenario.file.actuators[*leader].joint.as_str();
                    intent
                        .get(*leader)
                        .copied()
                        .flatten()
                        .map_or(setpoint, |a| couple(lead_joint, a))
                }
                (Setpoint::Own(_), None) => setpoint,
            };
            let commanded = ch.actuator.command_flow(t, u);
            let outside = ch.actuator.out_of_box().outside + ch.estimator.out_of_box().outside;
            let growing = outside > ch.outside_before;
            if growing && !ch.outside_active {
                self.events.push(Event {
                    time_s: t,
                    joint: ch.joint.clone(),
                    what: "a net was evaluated outside its confidence box".into(),
                });
            }
            ch.outside_active = growing;
            ch.outside_before = outside;
            let mass = ch.actuator.mass_kg();
            ch.peak_p_pa = ch.peak_p_pa.max(p_true);
            ch.ticks.push(Tick {
                time_s: t,
                theta_rad: theta,
                estimate_rad: est.theta_rad,
                mass_kg: mass,
                p_pa: p_true,
            });
            let torque = plant_torque.max(0.0);
            row.extend_from_slice(&[
                setpoint.to_degrees(),
                theta.to_degrees(),
                est.theta_rad.to_degrees(),
                mass * 1e3,
                est.mass_kg * 1e3,
                p_true * 1e-3,
                est.p_gauge_pa * 1e-3,
                torque,
                est.torque_nm,
                m3_s_to_dm3_min(commanded),
                m3_s_to_dm3_min(flow_mean),
                load,
            ]);
        }
        if let Mechanics::Multibody(m) = &self.mechanics {
            for s in &m.servos {
                row.push(m.wearer_torque_nm(s.joint));
            }
            row.push(m.wearer_torque_nm(m.balance.hip));
        }
        Ok(())
    }

    fn physics_step(&mut self, t: f64) -> Result<(), ScenarioError> {
        let dt = self.dt_s;
        let run_error = |e: &dyn std::fmt::Display| ScenarioError::Run {
            time_s: t,
            message: e.to_string(),
        };
        match &mut self.mechanics {
            Mechanics::ClosedForm(joints) => {
                for (ch, j) in self.channels.iter_mut().zip(joints.iter_mut()) {
                    let before = j.theta_rad;
                    let tau = ch
                        .actuator
                        .step(before, t, dt)
                        .map_err(|e| run_error(&format!("actuator on '{}': {e}", ch.joint)))?;
                    j.step(tau, dt);
                    ch.work_j += tau * (j.theta_rad - before);
                    ch.note_step();
                }
            }
            Mechanics::Multibody(m) => {
                m.torques.clear();
                // The set-points of the actuated joints (for the wearer's assist), at most 4.
                let mut setpoints_q = [0.0; 4];
                for (k, ch) in self.channels.iter_mut().enumerate() {
                    let Some(id) = ch.joint_id else { continue };
                    let tau = ch
                        .actuator
                        .step(ch.map.theta(m.leg.q(id)), t, dt)
                        .map_err(|e| run_error(&format!("actuator on '{}': {e}", ch.joint)))?;
                    m.torques.push((id, ch.map.joint_torque(tau)));
                    if let Some(q) = setpoints_q.get_mut(k) {
                        *q = ch.map.q(ch.intent_rad);
                    }
                    ch.note_step();
                }
                let n = self.channels.len().min(setpoints_q.len());
                m.prepare_wearer(&setpoints_q[..n], dt);
                if m.balance_shortfall.is_some() != self.balance_short {
                    self.balance_short = m.balance_shortfall.is_some();
                    self.events.push(Event {
                        time_s: t,
                        joint: "hip".into(),
                        what: match &m.balance_shortfall {
                            Some(why) => format!("balance out of reach: {why}"),
                            None => "balance restored".into(),
                        },
                    });
                }
                // Joint angles before the step, for the work done over it (on the stack: the
                // leg has a handful of joints).
                let joints = m.wearer_joints();
                let mut q_before = [0.0; 8];
                for (q0, (j, _)) in q_before.iter_mut().zip(&m.torques) {
                    *q0 = m.leg.q(*j);
                }
                let mut wearer_q_before = [0.0; 8];
                for (q0, j) in wearer_q_before.iter_mut().zip(&joints) {
                    *q0 = m.leg.q(*j);
                }
                m.leg.step(&m.torques);
                for (k, ch) in self.channels.iter_mut().enumerate() {
                    if let (Some((j, tau)), Some(q0)) = (m.torques.get(k), q_before.get(k)) {
                        let dq = m.leg.q(*j) - q0;
                        let wearer = m.leg.spring_damper_torque_nm(*j);
                        ch.work_j += tau * dq;
                        ch.wearer_work_j += wearer * dq;
                        ch.actuator_impulse_nm_s += tau.abs() * dt;
                        ch.wearer_impulse_nm_s += wearer.abs() * dt;
                    }
                }
                for (j, q0) in joints.iter().zip(&wearer_q_before) {
                    self.wearer_work_j += m.wearer_torque_nm(*j) * (m.leg.q(*j) - q0);
                }
                if !m.leg.q(m.balance.hip).is_finite() {
                    return Err(run_error(
                        &"the multibody diverged (non-finite joint angle)",
                    ));
                }
            }
        }
        Ok(())
    }

    fn provenance(&self) -> Provenance {
        Provenance {
            softleg_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario_sha256: self.scenario.source_sha256.clone(),
            urdf_sha256: self.assets.urdf_sha256.clone(),
            nets_sha256: self
                .assets
                .nets
                .iter()
                .map(|(name, _, sha)| (name.clone(), sha.clone()))
                .collect(),
            seed: self.scenario.file.seed,
        }
    }

    fn summarize(&self, steps: u64, wall_s: f64) -> Summary {
        let f = &self.scenario.file;
        let c = &f.completion;
        let tol = c.tolerance_deg.to_radians();
        let ok = |ch: &Channel, tick: &Tick| {
            tick.time_s >= ch.settled_from_s - 1e-9
                && ((tick.theta_rad - ch.target_rad).abs() <= tol
                    || (c.extension_stop_counts
                        && tick.theta_rad > ch.target_rad
                        && tick.theta_rad >= ch.extension_stop_rad - 1f64.to_radians()))
        };
        // Completed: every actuator inside its band for hold_s without a break.
        let n = self.channels.first().map_or(0, |ch| ch.ticks.len());
        let mut window_start: Option<f64> = None;
        let mut completed_at = None;
        for k in 0..n {
            let all = self.channels.iter().all(|ch| ok(ch, &ch.ticks[k]));
            let t = self.channels[0].ticks[k].time_s;
            if all {
                let start = *window_start.get_or_insert(t);
                if t - start >= c.hold_s - 1e-9 {
                    completed_at = Some(start);
                    break;
                }
            } else {
                window_start = None;
            }
        }
        let mut events = self.events.clone();
        let mut actuators = BTreeMap::new();
        for ch in &self.channels {
            for e in ch.actuator.events() {
                events.push(actuator_event(&ch.joint, e));
            }
            actuators.insert(ch.joint.clone(), ch.summary(tol));
        }
        if let Some(t) = completed_at {
            events.push(completion_event(t, c.hold_s));
        }
        events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        let outside: u64 = self
            .channels
            .iter()
            .map(|ch| ch.actuator.out_of_box().outside + ch.estimator.out_of_box().outside)
            .sum();
        let evaluations: u64 = self
            .channels
            .iter()
            .map(|ch| ch.actuator.out_of_box().evaluations + ch.estimator.out_of_box().evaluations)
            .sum();
        Summary {
            name: self.scenario.name.clone(),
            completed: completed_at.is_some(),
            completed_at_s: completed_at,
            duration_s: f.duration_s,
            payload_kg: f.payload_kg,
            load: f.load,
            feedback: f.feedback,
            plant: f.plant,
            wearer_work_j: self.wearer_work_j,
            out_of_box_evals: outside,
            guarded_evals: evaluations,
            steps,
            physics_dt_s: self.dt_s,
            control_period_s: f.control.period_s,
            wall_s,
            actuators,
            events,
            provenance: self.provenance(),
        }
    }
}

impl Channel {
    fn note_step(&mut self) {
        let r = self.actuator.readout();
        self.peak_p_pa = self.peak_p_pa.max(r.p_gauge_pa);
        self.max_flow_m3_s = self.max_flow_m3_s.max(r.flow_m3_s);
        self.min_flow_m3_s = self.min_flow_m3_s.min(r.flow_m3_s);
    }

    fn summary(&self, tol_rad: f64) -> ActuatorSummary {
        let last = self.ticks.last().copied().unwrap_or(Tick {
            time_s: 0.0,
            theta_rad: self.start_rad,
            estimate_rad: self.start_rad,
            mass_kg: self.actuator.mass_kg(),
            p_pa: 0.0,
        });
        let span = self.target_rad - self.start_rad;
        let direction = if span.abs() < 1f64.to_radians() {
            0.0
        } else {
            span.signum()
        };
        let time_to_95_s = (direction != 0.0)
            .then(|| {
                self.ticks
                    .iter()
                    .find(|t| (t.theta_rad - self.start_rad) / span >= 0.95)
                    .map(|t| t.time_s)
            })
            .flatten();
        let overshoot = self
            .ticks
            .iter()
            .map(|t| (t.theta_rad - self.target_rad) * direction)
            .fold(0.0f64, f64::max);
        let errors: Vec<f64> = self
            .ticks
            .iter()
            .map(|t| (t.estimate_rad - t.theta_rad).to_degrees())
            .collect();
        let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len().max(1) as f64).sqrt();
        let max_err = errors.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        // Stage 1: the leg rests on its stop until the torque has grown to the load.
        let leaves = self
            .ticks
            .iter()
            .position(|t| (t.theta_rad - self.start_rad) * direction > 0.5f64.to_radians());
        let stage1 = leaves.map(|k| self.ticks[k.saturating_sub(1)]);
        let at_target = self
            .ticks
            .iter()
            .find(|t| {
                (t.theta_rad - self.target_rad).abs() <= tol_rad
                    || (direction != 0.0 && (t.theta_rad - self.target_rad) * direction > 0.0)
            })
            .copied();
        // Settled: from this tick on the angle stays within the band of the target.
        let mut settle = None;
        for t in self.ticks.iter().rev() {
            if (t.theta_rad - self.target_rad).abs() <= tol_rad {
                settle = Some(t.time_s);
            } else {
                break;
            }
        }
        let ledger = self.actuator.ledger();
        ActuatorSummary {
            start_deg: self.start_rad.to_degrees(),
            target_deg: self.target_rad.to_degrees(),
            final_angle_deg: last.theta_rad.to_degrees(),
            final_estimate_deg: last.estimate_rad.to_degrees(),
            time_to_95_s,
            settle_s: settle,
            overshoot_deg: overshoot.to_degrees(),
            stage1_end_s: stage1.map(|t| t.time_s),
            stage1_mass_g: stage1.map(|t| t.mass_kg * 1e3),
            stage1_pressure_kpa: stage1.map(|t| t.p_pa * 1e-3),
            at_target_s: at_target.map(|t| t.time_s),
            at_target_mass_g: at_target.map(|t| t.mass_kg * 1e3),
            at_target_pressure_kpa: at_target.map(|t| t.p_pa * 1e-3),
            peak_pressure_kpa: self.peak_p_pa * 1e-3,
            final_pressure_kpa: last.p_pa * 1e-3,
            final_mass_g: last.mass_kg * 1e3,
            max_flow_dm3_min: m3_s_to_dm3_min(self.max_flow_m3_s),
            min_flow_dm3_min: m3_s_to_dm3_min(self.min_flow_m3_s),
            rms_estimate_error_deg: rms,
            max_estimate_error_deg: max_err,
            actuator_work_j: self.work_j,
            wearer_work_j: self.wearer_work_j,
            actuator_share: {
                let total = self.actuator_impulse_nm_s + self.wearer_impulse_nm_s;
                if total > 0.0 {
                    self.actuator_impulse_nm_s / total
                } else {
                    1.0
                }
            },
            air_initial_g: ledger.initial_kg * 1e3,
            air_supplied_g: ledger.supplied_kg * 1e3,
            air_drawn_g: ledger.drawn_kg * 1e3,
            air_vented_g: ledger.vented_kg * 1e3,
            air_leaked_g: ledger.leaked_kg * 1e3,
            relief_openings: self
                .actuator
                .events()
                .iter()
                .filter(|e| matches!(e, ActuatorEvent::ReliefOpened { .. }))
                .count(),
        }
    }
}
