//! The run's summary: a stable JSON schema, and the declaration of its metrics.
//!
//! Each actuator's figures are declared once, in the `actuator_metrics!` table below: name, type,
//! unit, whether the sweep table shows it, and how it is computed from the actuator's record.
//! That one table makes [`ActuatorSummary`] (the summary JSON's `actuators` entries),
//! [`ACTUATOR_METRICS`] (what the sweep table reads) and the computation; adding a figure is
//! one entry. The run's own figures in the sweep table are [`RUN_METRICS`].

use std::collections::BTreeMap;

use serde::Serialize;
use softleg_actuator::ActuatorEvent;
use softleg_bench::sensors::SensorErrors;
use softleg_bench::unit::SensorFactors;

pub use crate::channel::RezeroFigures;
use softleg_units::convert::{kg_to_g, m3_s_to_dm3_min, pa_to_kpa};

use crate::channel::ActuatorRecord;
use crate::condition::{ConditionSummary, Habituation, Reduction};
use crate::file::{Feedback, LoadMode, PlantKind};

/// A summary figure as the sweep table shows it: its name (with its unit) and how its cell is
/// written from the summary.
#[derive(Debug, Clone, Copy)]
pub struct Metric<S> {
    /// Name, with its unit; for an actuator the table's column is `JOINT_NAME`.
    pub name: &'static str,
    /// Unit (empty for counts and flags).
    pub unit: &'static str,
    /// Shown in the sweep table.
    pub in_table: bool,
    /// The cell: 6 decimals, empty where the figure does not apply.
    pub cell: fn(&S) -> String,
}

/// How a figure is written in a table cell.
pub trait Cell {
    /// The cell's text.
    fn cell(&self) -> String;
}

impl Cell for f64 {
    fn cell(&self) -> String {
        if self.is_finite() {
            format!("{self:.6}")
        } else {
            String::new()
        }
    }
}

impl Cell for Option<f64> {
    fn cell(&self) -> String {
        self.map_or(String::new(), |v| v.cell())
    }
}

impl Cell for usize {
    fn cell(&self) -> String {
        self.to_string()
    }
}

impl Cell for u64 {
    fn cell(&self) -> String {
        self.to_string()
    }
}

impl Cell for bool {
    fn cell(&self) -> String {
        self.to_string()
    }
}

macro_rules! actuator_metrics {
    ($(
        $(#[doc = $doc:literal])*
        $name:ident: $ty:ty, unit = $unit:literal, table = $table:literal, |$r:ident| $e:expr;
    )*) => {
        /// One actuator's figures. Angles are bending angles (the paper's alpha for the knee,
        /// beta for the ankle); `None` serializes as `null` when a figure does not apply (no
        /// movement, never left the stop).
        #[derive(Debug, Clone, PartialEq, Serialize)]
        pub struct ActuatorSummary {
            $( $(#[doc = $doc])* pub $name: $ty, )*
            /// Figures the actuator's controller adds (the PID adds none; left out of the JSON
            /// when empty).
            #[serde(skip_serializing_if = "BTreeMap::is_empty")]
            pub controller: BTreeMap<String, f64>,
            /// What the estimator's flow meter (`flow_dm3_s`) and gauge (`p_gauge_kpa`) drew for
            /// the run and what their tare took off, in their units (with `gains = "bench"`, the
            /// gains are the bench session's).
            #[serde(skip_serializing_if = "BTreeMap::is_empty")]
            pub sensors: BTreeMap<String, SensorErrors>,
            /// The unit calibration's factors the estimator applied to those readings
            /// (`actuators[].calibration`; left out without one).
            #[serde(skip_serializing_if = "Option::is_none")]
            pub calibration: Option<SensorFactors>,
            /// The flow meter's re-zeroing (`[control.rezero] when_held`; left out when off).
            #[serde(skip_serializing_if = "Option::is_none")]
            pub rezero: Option<RezeroFigures>,
        }

        /// Every figure of [`ActuatorSummary`], in its order.
        pub const ACTUATOR_METRICS: &[Metric<ActuatorSummary>] = &[$(
            Metric {
                name: stringify!($name),
                unit: $unit,
                in_table: $table,
                cell: |s| Cell::cell(&s.$name),
            },
        )*];

        impl ActuatorSummary {
            /// The figures of one actuator's run.
            pub(crate) fn compute(record: &ActuatorRecord) -> ActuatorSummary {
                ActuatorSummary {
                    $( $name: { let $r = record; $e }, )*
                    controller: record.controller.iter().cloned().collect(),
                    sensors: record.sensors.clone(),
                    calibration: record.calibration,
                    rezero: record.rezero,
                }
            }
        }
    };
}

actuator_metrics! {
    /// Start angle, deg.
    start_deg: f64, unit = "deg", table = false, |r| r.start_rad.to_degrees();
    /// Final target of the command, deg.
    target_deg: f64, unit = "deg", table = false, |r| r.target_rad.to_degrees();
    /// True angle at the end, deg.
    final_angle_deg: f64, unit = "deg", table = true, |r| r.last().theta_rad.to_degrees();
    /// Estimated angle at the end, deg.
    final_estimate_deg: f64, unit = "deg", table = false, |r| r.last().estimate_rad.to_degrees();
    /// First time the angle covered 95 % of the way from start to target, s.
    time_to_95_s: Option<f64>, unit = "s", table = true, |r| r.time_to_95_s();
    /// From when the angle stays within the completion band of the target to the end, s.
    settle_s: Option<f64>, unit = "s", table = false, |r| r.settle_s();
    /// Largest excursion past the target in the direction of motion, deg (>= 0).
    overshoot_deg: f64, unit = "deg", table = false, |r| r.overshoot_rad().to_degrees();
    /// End of stage 1, when the joint leaves its stop (0.5 deg off the start), s.
    stage1_end_s: Option<f64>, unit = "s", table = false, |r| r.stage1().map(|t| t.time_s);
    /// Air mass at the end of stage 1, g.
    stage1_mass_g: Option<f64>, unit = "g", table = false, |r| r.stage1().map(|t| kg_to_g(t.mass_kg));
    /// Gauge pressure at the end of stage 1, kPa.
    stage1_pressure_kpa: Option<f64>, unit = "kPa", table = false, |r| r.stage1().map(|t| pa_to_kpa(t.p_pa));
    /// First control sample at the target (within the completion band) or past it, s.
    at_target_s: Option<f64>, unit = "s", table = false, |r| r.at_target().map(|t| t.time_s);
    /// Air mass then, g.
    at_target_mass_g: Option<f64>, unit = "g", table = false, |r| r.at_target().map(|t| kg_to_g(t.mass_kg));
    /// Gauge pressure then, kPa.
    at_target_pressure_kpa: Option<f64>, unit = "kPa", table = false, |r| r.at_target().map(|t| pa_to_kpa(t.p_pa));
    /// Highest gauge pressure over every physics step, kPa.
    peak_pressure_kpa: f64, unit = "kPa", table = true, |r| pa_to_kpa(r.stats.peak_p_pa);
    /// Time the estimated mass and the air on its way were at the nets' top, so that the inflow
    /// was held back there, with the pressure still at least 1 kPa under the cap, s.
    at_nets_top_s: f64, unit = "s", table = true, |r| r.stats.at_nets_top_s;
    /// Gauge pressure at the end, kPa.
    final_pressure_kpa: f64, unit = "kPa", table = false, |r| pa_to_kpa(r.last().p_pa);
    /// Air mass at the end, g.
    final_mass_g: f64, unit = "g", table = true, |r| kg_to_g(r.last().mass_kg);
    /// Largest delivered flow into the actuator, dm^3/min.
    max_flow_dm3_min: f64, unit = "dm3/min", table = false, |r| m3_s_to_dm3_min(r.stats.max_flow_m3_s);
    /// Largest delivered flow out of it (negative), dm^3/min.
    min_flow_dm3_min: f64, unit = "dm3/min", table = false, |r| m3_s_to_dm3_min(r.stats.min_flow_m3_s);
    /// RMS of estimated minus true angle over the control samples, deg.
    rms_estimate_error_deg: f64, unit = "deg", table = true, |r| r.rms_estimate_error_deg();
    /// RMS of the controller's torque command minus the bag's true torque over the control
    /// samples, N m (`null` for a controller without a torque command, such as the PID).
    rms_command_minus_torque_nm: Option<f64>, unit = "N m", table = false, |r| r.rms_command_minus_torque_nm(0.0);
    /// The same over the wearer's movement (from its start; the whole run without one): the
    /// bag's tracking once it has filled, N m.
    rms_command_minus_torque_movement_nm: Option<f64>, unit = "N m", table = true, |r| r.rms_command_minus_torque_nm(r.movement_start_s);
    /// RMS of the true angle minus the set-point over the control samples, deg: the angle
    /// PID's tracking error (with torque assistance, the person's and the bag's together).
    rms_tracking_error_deg: f64, unit = "deg", table = true, |r| r.rms_tracking_error_deg();
    /// Largest absolute estimate error, deg.
    max_estimate_error_deg: f64, unit = "deg", table = false, |r| r.max_estimate_error_deg();
    /// Work the actuator did on the joint, J.
    actuator_work_j: f64, unit = "J", table = true, |r| r.stats.work_j;
    /// Work the wearer did on the same joint, J (multibody; 0 in closed-form mode).
    wearer_work_j: f64, unit = "J", table = false, |r| r.stats.wearer_work_j;
    /// The actuator's part of the torque on its joint: its |torque| impulse over the sum of its
    /// own and the wearer's (1: the actuator alone).
    actuator_share: f64, unit = "", table = true, |r| r.stats.actuator_share();
    /// Air at the start, g.
    air_initial_g: f64, unit = "g", table = false, |r| kg_to_g(r.ledger.initial_kg);
    /// Air the valve brought in, g.
    air_supplied_g: f64, unit = "g", table = true, |r| kg_to_g(r.ledger.supplied_kg);
    /// Air the valve drew out, g.
    air_drawn_g: f64, unit = "g", table = false, |r| kg_to_g(r.ledger.drawn_kg);
    /// Air the relief valve let out, g.
    air_vented_g: f64, unit = "g", table = false, |r| kg_to_g(r.ledger.vented_kg);
    /// Air lost through the leak, g.
    air_leaked_g: f64, unit = "g", table = false, |r| kg_to_g(r.ledger.leaked_kg);
    /// How often the relief valve opened.
    relief_openings: usize, unit = "", table = false, |r| r.events.iter().filter(|e| matches!(e, ActuatorEvent::ReliefOpened { .. })).count();
    /// The plant's guarded net evaluations (Net_A and Net_B each physics step and each sensor
    /// reading; 0 for the surrogate, which has no nets).
    plant_evals: u64, unit = "", table = false, |r| r.plant_count.evaluations;
    /// Of those, how many had an input outside the nets' confidence box.
    plant_outside_box_evals: u64, unit = "", table = false, |r| r.plant_count.outside;
    /// Of those, the part outside the nets' confidence box, percent (`null` with none).
    plant_outside_box_pct: Option<f64>, unit = "%", table = true, |r| r.plant_count.outside_box_pct();
    /// Of those, the part outside the hull of the nets' training inputs, percent (`null` with
    /// none, or nets without a hull).
    plant_outside_hull_pct: Option<f64>, unit = "%", table = true, |r| r.plant_count.outside_hull_pct();
    /// The estimator's guarded net evaluations (Net_C and Net_B each control sample).
    estimator_evals: u64, unit = "", table = false, |r| r.estimator_count.evaluations;
    /// Of those, how many had an input outside the nets' confidence box.
    estimator_outside_box_evals: u64, unit = "", table = false, |r| r.estimator_count.outside;
    /// Of those, the part outside the nets' confidence box, percent.
    estimator_outside_box_pct: Option<f64>, unit = "%", table = true, |r| r.estimator_count.outside_box_pct();
    /// Of those, the part outside the hull of the nets' training (mass, pressure), percent.
    estimator_outside_hull_pct: Option<f64>, unit = "%", table = true, |r| r.estimator_count.outside_hull_pct();
    /// The valve's dead time as the box identified it at the end, s: inflating, or both ways
    /// with one estimate (`[actuators.identify] per_direction`).
    identified_delay_s: f64, unit = "s", table = true, |r| r.delay.identified_s;
    /// Venting's identified dead time at the end, s (`null` with one estimate both ways).
    identified_vent_delay_s: Option<f64>, unit = "s", table = false, |r| r.delay.identified_vent_s;
    /// RMS of the identified minus the true dead time over the control periods whose command
    /// moved air (at least 1 dm^3/min), in the command's direction, s.
    delay_error_rms_s: Option<f64>, unit = "s", table = true, |r| r.delay.error_rms_s;
    /// Largest |identified - true| dead time over those periods, from 2 s after the start and
    /// after each change of the true dead time on, s.
    delay_error_max_settled_s: Option<f64>, unit = "s", table = true, |r| r.delay.error_max_settled_s;
}

/// The run's figures in the sweep table (after its `outcome` and `error` columns).
#[rustfmt::skip]
pub const RUN_METRICS: &[Metric<Summary>] = &[
    Metric { name: "completed", unit: "", in_table: true, cell: |s| s.completed.cell() },
    Metric { name: "completed_at_s", unit: "s", in_table: true, cell: |s| s.completed_at_s.cell() },
    Metric { name: "out_of_box_evals", unit: "", in_table: true, cell: |s| s.out_of_box_evals().cell() },
    Metric { name: "wearer_work_j", unit: "J", in_table: true, cell: |s| s.wearer_work_j.cell() },
    Metric { name: "air_supplied_g", unit: "g", in_table: true, cell: |s| s.supply.map(|x| x.air_supplied_g).cell() },
    Metric { name: "air_supplied_sl", unit: "standard litres", in_table: true, cell: |s| s.supply.map(|x| x.air_supplied_sl).cell() },
    Metric { name: "supply_peak_flow_dm3_min", unit: "dm^3/min", in_table: true, cell: |s| s.supply.map(|x| x.peak_flow_dm3_min).cell() },
    Metric { name: "supply_limited_s", unit: "s", in_table: true, cell: |s| s.supply.map(|x| x.limited_s).cell() },
];

/// How much an event matters to the run's reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    /// The run going as designed (the targets reached, the balance restored).
    Info,
    /// Something a reader of the results must know: a limit reached (the relief valve, the
    /// nets' top, an empty bag), a net evaluated outside what it was fitted on, the balance out
    /// of reach; a fault injected (the simulation marks its onset).
    Warning,
    /// The control box found a fault, or a fault changed the device and the box never found
    /// it.
    Error,
}

/// Something that happened during the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// When, s.
    pub time_s: f64,
    /// Which actuator's joint (empty: the whole run).
    pub joint: String,
    /// How much it matters.
    pub level: Level,
    /// What.
    pub what: String,
}

impl Event {
    /// The event of a completed run: the targets reached at `time_s` and held for `hold_s`.
    pub(crate) fn completion(time_s: f64, hold_s: f64) -> Event {
        Event {
            time_s,
            joint: String::new(),
            level: Level::Info,
            what: format!("target reached and held for {hold_s} s"),
        }
    }
}

/// Where the numbers came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Provenance {
    /// softleg's version.
    pub softleg_version: String,
    /// SHA-256 of the scenario file's bytes.
    pub scenario_sha256: String,
    /// SHA-256 of the URDF's bytes.
    pub urdf_sha256: String,
    /// SHA-256 of each net file's bytes.
    pub nets_sha256: BTreeMap<String, String>,
    /// The seed of the sensor noise.
    pub seed: u64,
}

/// The summary of a run (`NAME.summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The run's name.
    pub name: String,
    /// Whether the targets were reached and held (see docs/06-wearer.md, "Pacing, giving up, and what `completed` means").
    pub completed: bool,
    /// When the held band was entered, s.
    pub completed_at_s: Option<f64>,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Payload, kg.
    pub payload_kg: f64,
    /// Load mode.
    pub load: LoadMode,
    /// Feedback.
    pub feedback: Feedback,
    /// Plant.
    pub plant: PlantKind,
    /// Work the wearer's servos did (hip, and a coupled knee or ankle), J.
    pub wearer_work_j: f64,
    /// Physics steps.
    pub steps: u64,
    /// Physics time step, s.
    pub physics_dt_s: f64,
    /// Control period, s.
    pub control_period_s: f64,
    /// Wall time of the simulation loop, s (the only field that differs between identical runs).
    pub wall_s: f64,
    /// Per actuator, keyed by joint name.
    pub actuators: BTreeMap<String, ActuatorSummary>,
    /// How many of the events are warnings (`softleg run` prints them on stderr).
    pub warnings: usize,
    /// Relief valve, confidence box and completion events, in time order.
    pub events: Vec<Event>,
    /// Versions and hashes.
    pub provenance: Provenance,
    /// This run's own protocol figures (on the leg); the JSON carries them in `conditions`.
    #[serde(skip)]
    pub condition: Option<ConditionSummary>,
    /// Each condition's figures, keyed `no_exo`, `zero_torque`, `assist` (the conditions run).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub conditions: BTreeMap<String, ConditionSummary>,
    /// Per wearer joint, what the device took off: assist (habituated) against no-exo (both
    /// run).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub reductions: BTreeMap<String, Reduction>,
    /// The same for the naive trial: assist-naive against no-exo (both run).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub reductions_naive: BTreeMap<String, Reduction>,
    /// The practice before the recorded trials, with each condition's learning curve (`null`
    /// without practice).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub habituation: Option<Habituation>,
    /// Faults injected and faults found, the safe response, and how close each actuator's
    /// fault monitor came to its thresholds (absent for a run without the device).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub safety: Option<SafetyReport>,
    /// The air supply every valve drew on: its peak and the air it gave (absent for a run
    /// without the device).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub supply: Option<SupplySummary>,
}

/// What the device's one air supply did over a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SupplySummary {
    /// The largest inflow the valves were commanded together in one control period, dm^3/min
    /// (volume at the bags' pressure, the valves' unit), after the supply's limit.
    pub peak_flow_dm3_min: f64,
    /// How long the valves together asked for more than the supply's limit, s.
    pub limited_s: f64,
    /// The air every valve brought in, g (the sum of the actuators' `air_supplied_g`).
    pub air_supplied_g: f64,
    /// The same as standard litres: at 0 degC and 101.325 kPa (DIN 1343), where air weighs
    /// 1.294 g per litre (the gas module's molar mass and gas constant).
    pub air_supplied_sl: f64,
}

/// Air's density at 0 degC and 101.325 kPa, g per litre (kg/m^3, the gas module's).
pub fn standard_air_g_per_l() -> f64 {
    softleg_pneumatics::gas::density_kg_m3(101_325.0, 273.15)
}

/// One actuator's fault: what was injected (the simulation's side) and what the control box
/// found (its own).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultReport {
    /// The fault injected (`null`: none; a detection then is a false alarm).
    pub kind: Option<String>,
    /// Its onset, s.
    pub onset_s: Option<f64>,
    /// When it first changed a reading by more than the sensor's noise, or what the plant does
    /// (the simulation's knowledge; `null`: it never changed anything, e.g. a valve stuck shut
    /// while no flow was commanded).
    pub effective_s: Option<f64>,
    /// When the box found it, s.
    pub detected_s: Option<f64>,
    /// What the box took it for.
    pub kind_guess: Option<String>,
    /// Which residual found it, against its threshold.
    pub why: Option<String>,
    /// Detection minus onset, s.
    pub latency_s: Option<f64>,
    /// Whether the guess names the fault injected.
    pub guessed_right: Option<bool>,
    /// The fault changed the device and the box never found it.
    pub missed: bool,
    /// The box found a fault where none was injected (or before its onset).
    pub false_alarm: bool,
    /// The box's response (`[safety] response`).
    pub response: String,
}

/// `safety` in the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SafetyReport {
    /// Per actuator with a fault injected or found, keyed by joint (empty: a healthy run
    /// without a false alarm).
    pub faults: BTreeMap<String, FaultReport>,
    /// Per actuator, the largest value of each of its monitor's residuals over the run: how
    /// close it came to a detection.
    pub monitor: BTreeMap<String, softleg_actuator::monitor::MonitorPeaks>,
    /// Per leg joint, how far it went past its URDF limits, deg (0: it stayed in range).
    pub range_exceeded_deg: BTreeMap<String, f64>,
    /// Air lost through injected holes (a leak, a puncture), per actuator, g (the scenario's
    /// own `leak_dm3_min_per_kpa` is not in it; the ledger's `air_leaked_g` has both).
    pub leaked_g: BTreeMap<String, f64>,
}

impl Summary {
    /// Net evaluations outside the confidence box, the plant's and the estimators' of every
    /// actuator together (the sweep's `outcome` cell names each net that had some).
    pub fn out_of_box_evals(&self) -> u64 {
        self.actuators
            .values()
            .map(|a| a.plant_outside_box_evals + a.estimator_outside_box_evals)
            .sum()
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        // Serializing plain structs of numbers and strings cannot fail; NaN becomes null.
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}
