//! The run's summary: a stable JSON schema.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::file::{Feedback, LoadMode, PlantKind};

/// One actuator's figures. Angles are bending angles (the paper's alpha for the knee, beta for
/// the ankle); `None` serializes as `null` when a figure does not apply (no movement, never
/// left the stop).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ActuatorSummary {
    /// Start angle, deg.
    pub start_deg: f64,
    /// Final target of the command, deg.
    pub target_deg: f64,
    /// True angle at the end, deg.
    pub final_angle_deg: f64,
    /// Estimated angle at the end, deg.
    pub final_estimate_deg: f64,
    /// First time the angle covered 95 % of the way from start to target, s.
    pub time_to_95_s: Option<f64>,
    /// From when the angle stays within the completion band of the target to the end, s.
    pub settle_s: Option<f64>,
    /// Largest excursion past the target in the direction of motion, deg (>= 0).
    pub overshoot_deg: f64,
    /// End of stage 1, when the joint leaves its stop (0.5 deg off the start), s.
    pub stage1_end_s: Option<f64>,
    /// Air mass at the end of stage 1, g.
    pub stage1_mass_g: Option<f64>,
    /// Gauge pressure at the end of stage 1, kPa.
    pub stage1_pressure_kpa: Option<f64>,
    /// First control sample at the target (within the completion band) or past it, s.
    pub at_target_s: Option<f64>,
    /// Air mass then, g.
    pub at_target_mass_g: Option<f64>,
    /// Gauge pressure then, kPa.
    pub at_target_pressure_kpa: Option<f64>,
    /// Highest gauge pressure, kPa.
    pub peak_pressure_kpa: f64,
    /// Gauge pressure at the end, kPa.
    pub final_pressure_kpa: f64,
    /// Air mass at the end, g.
    pub final_mass_g: f64,
    /// Largest delivered flow into the actuator, dm^3/min.
    pub max_flow_dm3_min: f64,
    /// Largest delivered flow out of it (negative), dm^3/min.
    pub min_flow_dm3_min: f64,
    /// RMS of estimated minus true angle over the control samples, deg.
    pub rms_estimate_error_deg: f64,
    /// Largest absolute estimate error, deg.
    pub max_estimate_error_deg: f64,
    /// Work the actuator did on the joint, J.
    pub actuator_work_j: f64,
    /// Work the wearer's assist did on the same joint, J (multibody; 0 in closed-form mode).
    pub wearer_work_j: f64,
    /// The actuator's part of the torque on its joint: its |torque| impulse over the sum of its
    /// own and the wearer's assist's (1: the actuator alone).
    pub actuator_share: f64,
    /// Air at the start, g.
    pub air_initial_g: f64,
    /// Air the valve brought in, g.
    pub air_supplied_g: f64,
    /// Air the valve drew out, g.
    pub air_drawn_g: f64,
    /// Air the relief valve let out, g.
    pub air_vented_g: f64,
    /// Air lost through the leak, g.
    pub air_leaked_g: f64,
    /// How often the relief valve opened.
    pub relief_openings: usize,
}

/// Something that happened during the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// When, s.
    pub time_s: f64,
    /// Which actuator's joint (empty: the whole run).
    pub joint: String,
    /// What.
    pub what: String,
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
    /// Whether the targets were reached and held (see the README's definition).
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
    /// Net evaluations whose input was outside the confidence box.
    pub out_of_box_evals: u64,
    /// All guarded net evaluations.
    pub guarded_evals: u64,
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
    /// Relief valve, confidence box and completion events, in time order.
    pub events: Vec<Event>,
    /// Versions and hashes.
    pub provenance: Provenance,
}

impl Summary {
    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        // Serializing plain structs of numbers and strings cannot fail; NaN becomes null.
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}
