//! The scenario file: a TOML document, every field with its unit in its name.
//!
//! Unknown fields, missing required ones and values a field's checked type refuses
//! (`softleg_units`) are refused by the parser, with the file, the line and the dotted path of the
//! field; the rules between fields by `ScenarioFile::check_consistency` (in `validate.rs`), when
//! the file becomes a [`crate::Scenario`]. The actuators' part is in [`ActuatorSpec`].

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use softleg_actuator::Prediction;
use softleg_bench::sensors::LineSensors;
use softleg_nets::OutsidePolicy;
use softleg_units::{NonNegative, Positive, TemperatureC};

use crate::ScenarioError;

mod actuator;
mod fault;
mod modes;
mod ranges;
mod rated_fields;
mod supply;
mod validate;

pub use ranges::{CAP_KPA, FieldRange, P_ATM_KPA, PAYLOAD_KG, RangeError, Rated, TEMP_C, shown};

pub use fault::{FaultKind, FaultSpec, Phase, Response, Safety};

pub use modes::{Feedback, LoadMode, PlantKind, Segments};

pub use supply::{Supply, SupplyRule};

pub use actuator::{
    ActuatorSpec, ClosedFormSpec, CommandSpec, Compensation, ControlSpec, CouplingSource,
    DEFAULT_CAP_KPA, IdentifySpec, PidControlSpec, PidSpec, TorqueAssistSpec, ValveSpec,
};

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name of the run (output file names); default: the file's stem.
    pub name: Option<String>,
    /// One line on what it shows.
    #[serde(default)]
    pub description: String,
    /// Simulated time, s.
    pub duration_s: Positive,
    /// Seed of the sensor noise.
    #[serde(default)]
    pub seed: u64,
    /// Payload on this leg, kg (the paper: 45 kg on one leg).
    pub payload_kg: NonNegative,
    /// `multibody` (default) or `closed-form`.
    #[serde(default)]
    pub load: LoadMode,
    /// `estimated` (default) or `measured`.
    #[serde(default)]
    pub feedback: Feedback,
    /// What plays the actuator: `bench` (the calibrated surrogate, the nets only estimate) or
    /// `nn` (the paper's Net_A and Net_B). Unset: [`PlantKind::for_load`] of `load`, the
    /// surrogate on the leg and the nets in closed-form mode, as in the paper. Read it through
    /// [`ScenarioFile::plant_kind`].
    #[serde(default)]
    pub plant: Option<PlantKind>,
    /// Physics settings.
    #[serde(default)]
    pub physics: Physics,
    /// Control settings.
    #[serde(default)]
    pub control: Control,
    /// Which nets, and how they are used.
    #[serde(default)]
    pub nets: NetsSpec,
    /// The gas in the actuators.
    #[serde(default)]
    pub gas: Gas,
    /// The controller's flow meter and gauge, and their tare (`[sensors]`: the same fields as a
    /// bench protocol's `[sensors]`; default: the bench's data-sheet classes, tared with 20
    /// readings). Each actuator draws its own sensors' errors from `seed` plus its index.
    #[serde(default)]
    pub sensors: LineSensors,
    /// The wearer's servos (multibody mode).
    #[serde(default)]
    pub wearer: Wearer,
    /// When the run counts as completed.
    #[serde(default)]
    pub completion: Completion,
    /// The actuators, one per joint; none is a run without the device.
    #[serde(default)]
    pub actuators: Vec<ActuatorSpec>,
    /// Which of the protocol's conditions to run (`[protocol]`; default: the device assisting).
    #[serde(default)]
    pub protocol: Protocol,
    /// Faults injected into the device (`[[faults]]`; default: none). They strike the
    /// recorded runs with the device assisting, never the practice trials: the person has got
    /// used to a healthy device.
    #[serde(default)]
    pub faults: Vec<FaultSpec>,
    /// What the control box does when it finds a fault (`[safety]`).
    #[serde(default)]
    pub safety: Safety,
    /// The air supply every valve draws on (`[supply]`; default: no shared limit).
    #[serde(default)]
    pub supply: Supply,
}

/// One condition of the exoskeleton field's protocol: the same intended movement without the
/// device, with it worn but passive, and with it assisting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Condition {
    /// No device: no actuators, and their mass taken off.
    NoExo,
    /// The device worn and vented: its mass, and each bag's elastic torque at zero gauge
    /// pressure; no air, no controller.
    ZeroTorque,
    /// The device on, the person's first trial with it: what they do before they have learned
    /// it.
    AssistNaive,
    /// The device on: the scenario's actuators and controllers, the person habituated to it
    /// (after `[protocol] habituation_trials` trials with it).
    Assist,
}

/// What of the device a condition has on the leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Device {
    /// None: no actuators, no mass.
    Absent,
    /// Worn and vented: its mass and the bags' elastic torque.
    Vented,
    /// Worn and assisting.
    Assisting,
}

impl Condition {
    /// Its key in the summary and in file names (`no_exo`, `zero_torque`, `assist_naive`,
    /// `assist`).
    pub fn key(self) -> &'static str {
        match self {
            Condition::NoExo => "no_exo",
            Condition::ZeroTorque => "zero_torque",
            Condition::AssistNaive => "assist_naive",
            Condition::Assist => "assist",
        }
    }

    /// Its name in files and on the command line (`no-exo`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Condition::NoExo => "no-exo",
            Condition::ZeroTorque => "zero-torque",
            Condition::AssistNaive => "assist-naive",
            Condition::Assist => "assist",
        }
    }

    /// What of the device is on the leg.
    pub fn device(self) -> Device {
        match self {
            Condition::NoExo => Device::Absent,
            Condition::ZeroTorque => Device::Vented,
            Condition::AssistNaive | Condition::Assist => Device::Assisting,
        }
    }

    /// The condition whose practice trials lead to this one: the naive trial is the first of
    /// the assisted practice.
    pub fn practised_as(self) -> Condition {
        match self {
            Condition::AssistNaive => Condition::Assist,
            other => other,
        }
    }
}

/// `[protocol]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Protocol {
    /// The conditions, each recorded once on the same movement and seed, in this order.
    pub conditions: Vec<Condition>,
    /// Trials of the same movement the human wearer practises in each condition before it is
    /// recorded (assist-naive is the first of the assisted ones); 0: everyone is recorded on
    /// first contact. Each practice trial draws its own sensor noise from the seed. Default:
    /// [`DEFAULT_HABITUATION_TRIALS`] with the human wearer, none with the cooperative one
    /// (which does not learn).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub habituation_trials: Option<u32>,
}

/// The practice before a recorded trial with the human wearer: where the learning curve of the
/// main job has come within 10 % of its asymptote in tracking (see docs/06-wearer.md's learning
/// curve).
pub const DEFAULT_HABITUATION_TRIALS: u32 = 30;

impl Default for Protocol {
    fn default() -> Self {
        Protocol {
            conditions: vec![Condition::Assist],
            habituation_trials: None,
        }
    }
}

impl ScenarioFile {
    /// The practice trials before each recorded condition (the file's, or the default for its
    /// wearer).
    pub fn habituation_trials(&self) -> u32 {
        self.protocol
            .habituation_trials
            .unwrap_or(match self.wearer.kind {
                WearerKind::Human => DEFAULT_HABITUATION_TRIALS,
                WearerKind::Cooperative => 0,
            })
    }

    /// What plays the actuator: the file's `plant`, or the default of its load mode
    /// ([`PlantKind::for_load`]).
    pub fn plant_kind(&self) -> PlantKind {
        self.plant.unwrap_or(PlantKind::for_load(self.load))
    }
}

/// `[physics]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Physics {
    /// Physics time step, s; the control period must be a whole number of steps.
    pub dt_s: Positive,
    /// Gravity, m/s^2.
    pub gravity_m_s2: Positive,
    /// The leg; default: the shipped `assets/leg.urdf`. Relative to the scenario file.
    pub urdf: Option<PathBuf>,
    /// `urdf` (default) or `near-massless`.
    pub segments: Segments,
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            dt_s: Positive::constant(0.002),
            gravity_m_s2: Positive::constant(9.81),
            urdf: None,
            segments: Segments::Urdf,
        }
    }
}

/// `[control]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Control {
    /// Sample period of sensors, estimator and PID, s (the paper: 0.05).
    pub period_s: Positive,
    /// Re-zeroing the flow meter with the valve shut while the posture is held
    /// (`[control.rezero]`; default off, the paper's estimator).
    pub rezero: RezeroSpec,
    /// An alpha-beta tracker on every estimator's angle (`[control.tracker]`; default none:
    /// Net_C's output as it is, the paper's estimator).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracker: Option<TrackerSpec>,
}

impl Default for Control {
    fn default() -> Self {
        Control {
            period_s: Positive::constant(0.05),
            rezero: RezeroSpec::default(),
            tracker: None,
        }
    }
}

/// `[control.tracker]`: the gains of the alpha-beta tracker that smooths each estimator's angle
/// (see [`softleg_actuator::tracker`]), per control period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackerSpec {
    /// The share of each residual the angle takes, `(0, 1]` (1: no smoothing).
    pub alpha: f64,
    /// The share of each residual, per period, the rate takes, `0..=1` (0: a low-pass).
    pub beta: f64,
}

impl TrackerSpec {
    /// The tracker these gains make, or why they are refused.
    pub fn tracker(
        &self,
    ) -> Result<softleg_actuator::AngleTracker, softleg_actuator::TrackerError> {
        softleg_actuator::AngleTracker::new(self.alpha, self.beta)
    }
}

/// `[control.rezero]`: when the box shuts a valve to read its flow meter's zero (see
/// [`softleg_actuator::zero`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RezeroSpec {
    /// Shut the valve while the estimated posture is held, take the flow meter's readings then
    /// as its zero, and integrate no flow while shut. Default: on for a torque-assist bag on
    /// the leg (multibody), where the person holds the posture; off for the angle PID (the
    /// paper's controller positions the joint itself, and its integrator would wind up over a
    /// pause) and in closed-form mode (the paper's estimator integrates from the start alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub when_held: Option<bool>,
    /// Length of each of the two windows of estimated angle compared, s.
    pub window_s: Positive,
    /// Held: the two windows' mean estimated angles differ by less than this, deg.
    pub held_deg: Positive,
    /// How long the valve stays shut for one zero, s.
    pub shut_s: Positive,
    /// Least time from one zero's end to the next one's start, s.
    pub every_s: Positive,
    /// A torque controller is settled (and may be paused) when its command and the estimated
    /// torque differ by less than this on the mean over a window, N m.
    pub settled_nm: Positive,
}

impl RezeroSpec {
    /// Whether the re-zeroing is on for actuator `a` under `load` (see `when_held`).
    pub fn is_on(&self, load: LoadMode, a: &ActuatorSpec) -> bool {
        self.when_held.unwrap_or(
            load == LoadMode::Multibody && matches!(a.control, Some(ControlSpec::TorqueAssist(_))),
        )
    }
}

impl Default for RezeroSpec {
    fn default() -> Self {
        let zero = softleg_actuator::ZeroConfig::default();
        let positive = |v: f64| Positive::new(v).unwrap_or(Positive::constant(1.0));
        RezeroSpec {
            when_held: None,
            window_s: positive(zero.hold_window_s),
            held_deg: positive(zero.held_deg),
            shut_s: positive(zero.shut_s),
            every_s: positive(zero.every_s),
            settled_nm: positive(zero.settled_nm),
        }
    }
}

/// `[nets]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct NetsSpec {
    /// Directory with `net_a.json`, `net_b.json`, `net_c.json`; default: the shipped nets.
    /// Relative to the scenario file.
    pub dir: Option<PathBuf>,
    /// What a net does with an input outside its confidence box: `clamp` (default: evaluate at
    /// the box's nearest edge, and count it), `flag` (extrapolate, and count it) or `error`.
    pub outside_policy: OutsidePolicy,
    /// How the plant's pressure and torque are stepped: `direct` (default: at the current
    /// state) or `backward-difference` (the paper's Eq. 14-15).
    pub prediction: Prediction,
}

/// `[gas]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gas {
    /// Air temperature (isothermal), °C.
    pub temp_c: TemperatureC,
    /// Atmospheric pressure, kPa.
    pub p_atm_kpa: Positive,
}

impl Default for Gas {
    fn default() -> Self {
        Gas {
            temp_c: TemperatureC::constant(25.0),
            p_atm_kpa: Positive::constant(101.325),
        }
    }
}

/// Who wears the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WearerKind {
    /// The cooperative stand-in for a person (`softleg_wearer::Cooperative`): it balances
    /// at the hip, follows the coupling on a joint no actuator drives, and steers the actuated
    /// joints toward its intent with the assist PD below.
    #[default]
    Cooperative,
    /// A person (`softleg_wearer::Human`): torque generators of limited strength at the
    /// ankle, knee and hip, a sensorimotor delay, tissue stiffness and damping, and an
    /// internal model that misjudges the payload; it moves along its own intended movement
    /// (`[wearer.human]`).
    Human,
}

/// `[wearer]`: the servos on the joints no actuator drives, and the hip's balance servo.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Wearer {
    /// Which wearer (`cooperative`, the default).
    pub kind: WearerKind,
    /// Stiffness of the knee or ankle servo, N m/rad.
    pub servo_kp_nm_per_rad: NonNegative,
    /// Damping of the knee or ankle servo, N m s/rad.
    pub servo_kd_nm_s_per_rad: NonNegative,
    /// Stiffness of the hip's balance servo, N m/rad.
    pub hip_kp_nm_per_rad: NonNegative,
    /// Damping of the hip's balance servo, N m s/rad.
    pub hip_kd_nm_s_per_rad: NonNegative,
    /// The wearer's reaction time: a coupled servo follows the other joint's angle through a
    /// first-order lag of this time constant, s.
    pub reaction_lag_s: NonNegative,
    /// The wearer's own effort on an actuated joint: stiffness of a PD toward the actuator's
    /// set-point, N m/rad. It has no gravity compensation, so once the actuator's integral action
    /// holds the joint on target it carries nothing; it steadies the transients, which a
    /// push-only actuator behind a 0.2 s valve delay cannot do alone on the multibody leg.
    pub assist_kp_nm_per_rad: NonNegative,
    /// Damping of that PD, N m s/rad.
    pub assist_kd_nm_s_per_rad: NonNegative,
    /// The wearer's own movement: the assist aims at the command, except that a step becomes a
    /// minimum-jerk movement over this many seconds (nobody stands up in an instant), s.
    pub movement_s: Positive,
    /// What a coupled wearer servo follows on the actuated joint: the wearer's intent
    /// (`command`, default: the command, smoothed as above) or its angle (`feedback`).
    pub coupling_follows: CouplingSource,
    /// The human wearer's settings (`kind = "human"`).
    pub human: HumanSpec,
}

/// `[wearer.human]`: the person. See docs/06-wearer.md, "The human wearer", for the sources.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HumanSpec {
    /// Body mass, kg (the strength curves scale with body weight times height).
    pub body_mass_kg: Positive,
    /// Height, m.
    pub height_m: Positive,
    /// Factor on every strength curve (1: Anderson et al.'s mean young man).
    pub strength_scale: NonNegative,
    /// Sensorimotor delay on everything it feels, s.
    pub delay_s: NonNegative,
    /// Its internal model's payload over the true payload (0.9: it believes the load 10 %
    /// lighter than it is).
    pub payload_estimate_factor: NonNegative,
    /// When its movement from the squat starts, s (it lasts `wearer.movement_s`).
    pub movement_start_s: NonNegative,
    /// Ankle: feedback gains and tissue.
    pub ankle: HumanJointSpec,
    /// Knee.
    pub knee: HumanJointSpec,
    /// Hip.
    pub hip: HumanJointSpec,
    /// How it learns from one trial of the movement for the next.
    pub learning: LearningSpec,
    /// How it paces the movement to its strength.
    pub pacing: PacingSpec,
}

/// `[wearer.human.pacing]`: the person slows the movement when a joint nears its strength,
/// stops when it is over, and gives up when it cannot hold where it stopped (see
/// `softleg_wearer::Pacing`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PacingSpec {
    /// Whether it paces at all (`false`: the plan runs on the clock, as before pacing).
    pub enabled: bool,
    /// Lag of a joint at its strength behind where it pushes, as felt, from which the movement
    /// slows, deg (3).
    pub slow_lag_deg: NonNegative,
    /// Lag at which it stops, deg (8).
    pub stop_lag_deg: NonNegative,
    /// Time constant of the pace, s (0.2).
    pub time_constant_s: NonNegative,
    /// Time at its strength with the movement stopped before it gives up, s (0.5).
    pub give_up_s: NonNegative,
    /// Time to go back to the start after giving up, s (2.0).
    pub return_s: Positive,
}

impl Default for PacingSpec {
    fn default() -> Self {
        PacingSpec {
            enabled: true,
            slow_lag_deg: NonNegative::constant(5.0),
            stop_lag_deg: NonNegative::constant(12.0),
            time_constant_s: NonNegative::constant(0.2),
            give_up_s: NonNegative::constant(0.5),
            return_s: Positive::constant(2.0),
        }
    }
}

/// `[wearer.human.learning]`: the two-state model of trial-to-trial adaptation (Smith,
/// Ghazizadeh & Shadmehr 2006), per trial; see `softleg_wearer::adaptation`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearningSpec {
    /// Retention of the fast process per trial (0.59).
    pub fast_retention: NonNegative,
    /// Learning rate of the fast process (0.21).
    pub fast_rate: NonNegative,
    /// Retention of the slow process (0.992).
    pub slow_retention: NonNegative,
    /// Learning rate of the slow process (0.02).
    pub slow_rate: NonNegative,
    /// Standard deviation of the Gaussian that smooths the torque it learns from over the
    /// movement's time, s (0.2: it passes 45 % of what changes at 1 Hz, under 1 % at 2.5 Hz).
    pub smoothing_s: NonNegative,
    /// How many of the published model's trials one practice trial stands for in the slow
    /// process (5): its retention becomes `1 - c (1 - slow_retention)` and its rate
    /// `c slow_rate`, which leaves the habituated state (the model's fixed point) where it
    /// is and reaches it in `1/c` of the trials. 1: the published time course.
    pub compression: Positive,
}

impl Default for LearningSpec {
    fn default() -> Self {
        let r = softleg_wearer::LearningRates::SMITH_2006;
        LearningSpec {
            fast_retention: NonNegative::constant(r.fast_retention),
            fast_rate: NonNegative::constant(r.fast_rate),
            slow_retention: NonNegative::constant(r.slow_retention),
            slow_rate: NonNegative::constant(r.slow_rate),
            smoothing_s: NonNegative::constant(0.2),
            compression: Positive::constant(5.0),
        }
    }
}

/// One joint of the human wearer: its delayed feedback and its undelayed tissue.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanJointSpec {
    /// Delayed feedback on the angle error per unit of the joint's inertia, 1/s^2.
    pub kp_per_s2: NonNegative,
    /// Delayed feedback on the rate error per unit of inertia, 1/s.
    pub kd_per_s: NonNegative,
    /// Delayed feedback on the integral of the angle error per unit of inertia, 1/s^3.
    pub ki_per_s3: NonNegative,
    /// Tissue stiffness toward the intended angle, N m/rad (undelayed).
    pub stiffness_nm_per_rad: NonNegative,
    /// Tissue damping, N m s/rad (undelayed).
    pub damping_nm_s_per_rad: NonNegative,
}

impl HumanJointSpec {
    const fn new(kp: f64, kd: f64, ki: f64, k: f64, c: f64) -> HumanJointSpec {
        HumanJointSpec {
            kp_per_s2: NonNegative::constant(kp),
            kd_per_s: NonNegative::constant(kd),
            ki_per_s3: NonNegative::constant(ki),
            stiffness_nm_per_rad: NonNegative::constant(k),
            damping_nm_s_per_rad: NonNegative::constant(c),
        }
    }
}

impl Default for HumanSpec {
    fn default() -> Self {
        HumanSpec {
            body_mass_kg: Positive::constant(75.0),
            height_m: Positive::constant(1.75),
            strength_scale: NonNegative::constant(1.0),
            delay_s: NonNegative::constant(0.1),
            payload_estimate_factor: NonNegative::constant(0.9),
            movement_start_s: NonNegative::constant(0.5),
            ankle: HumanJointSpec::new(22.0, 5.0, 11.0, 300.0, 5.0),
            knee: HumanJointSpec::new(22.0, 5.0, 11.0, 150.0, 3.0),
            hip: HumanJointSpec::new(22.0, 5.0, 11.0, 150.0, 3.0),
            learning: LearningSpec::default(),
            pacing: PacingSpec::default(),
        }
    }
}

impl Default for Wearer {
    fn default() -> Self {
        Wearer {
            kind: WearerKind::Cooperative,
            servo_kp_nm_per_rad: NonNegative::constant(1000.0),
            servo_kd_nm_s_per_rad: NonNegative::constant(200.0),
            hip_kp_nm_per_rad: NonNegative::constant(3000.0),
            hip_kd_nm_s_per_rad: NonNegative::constant(150.0),
            reaction_lag_s: NonNegative::ZERO,
            assist_kp_nm_per_rad: NonNegative::constant(300.0),
            assist_kd_nm_s_per_rad: NonNegative::constant(600.0),
            movement_s: Positive::constant(3.0),
            coupling_follows: CouplingSource::Command,
            human: HumanSpec::default(),
        }
    }
}

/// `[completion]`: a run is completed when every actuator's true angle is within
/// `tolerance_deg` of its final target (or, with `extension_stop_counts`, past the target and
/// within 1 deg of the joint's extension stop) for `hold_s` without a break, after its command
/// has reached that target. With the human wearer the knee and the ankle must be so at the
/// movement's final posture after the movement's end, the person must not have given up, and
/// no joint's torque may oscillate or its tracking exceed the bounds below.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Completion {
    /// Band around the target, deg.
    pub tolerance_deg: Positive,
    /// How long the band must be held, s.
    pub hold_s: NonNegative,
    /// Resting on the extension stop past the target counts too (a push-only knee past its
    /// zero-load angle extends to its stop).
    pub extension_stop_counts: bool,
    /// With the human wearer: the largest RMS of any joint's torque above 2 Hz over the
    /// movement for it to count, N m (a smooth rise has under 1 N m; the bags' ripple puts 2-4
    /// on an assisted ankle; a delayed feedback that limit-cycles, 30-90).
    pub max_oscillation_rms_nm: Positive,
    /// With the human wearer: the largest RMS tracking error of any joint over the movement, deg.
    pub max_tracking_rms_deg: Positive,
}

impl Default for Completion {
    fn default() -> Self {
        Completion {
            tolerance_deg: Positive::constant(2.0),
            hold_s: NonNegative::constant(1.0),
            extension_stop_counts: true,
            max_oscillation_rms_nm: Positive::constant(10.0),
            max_tracking_rms_deg: Positive::constant(5.0),
        }
    }
}

impl ScenarioFile {
    /// Parses a scenario and checks the rules between its fields; `source` names it in
    /// messages.
    pub fn parse(text: &str, source: &str) -> Result<ScenarioFile, ScenarioError> {
        let file: ScenarioFile = from_toml(text, source)?;
        file.check_consistency()
            .map_err(|cause| ScenarioError::InFile {
                file: source.to_string(),
                cause: Box::new(cause),
            })?;
        Ok(file)
    }

    /// The scenario as TOML text (what a run with overrides actually ran).
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        toml::to_string(self).map_err(ScenarioError::Serialize)
    }
}

pub use softleg_units::toml_file::{TomlError, from_toml};
