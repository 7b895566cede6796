//! The cells of a run's row beyond the metrics: its outcome, the protocol's columns (the
//! wearer's effort with and without the device, the naive trial) and the fault columns.

use softleg_scenario::protocol::reductions;
use softleg_scenario::summary::Cell;
use softleg_scenario::{Condition, ConditionSummary, Summary};

use crate::Point;

/// The joints the human wearer drives, whose effort a protocol sweep's table reports.
pub const WEARER_JOINTS: [&str; 3] = ["ankle", "knee", "hip"];

/// The no-exo figures of a baseline run, or why it failed.
pub type BaselineResult = Result<ConditionSummary, String>;

/// The smallest strength margin over the joints, and its joint.
fn weakest(c: &ConditionSummary) -> (Option<f64>, Option<String>) {
    let limiting = c.limiting_joint.clone();
    let margin = limiting
        .as_ref()
        .and_then(|j| c.joints.get(j))
        .and_then(|e| e.strength_margin);
    (margin, limiting)
}

/// How one run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Completed.
    Completed,
    /// Ran to the end without completing.
    NotCompleted,
    /// The run failed (the message is in the `error` column).
    Error,
}

impl Outcome {
    /// The word in the table (the `outcome` cell starts with it).
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Completed => "completed",
            Outcome::NotCompleted => "not completed",
            Outcome::Error => "error",
        }
    }
}

/// The words the `outcome` cell adds after the outcome when some net was evaluated outside its
/// confidence box: `"; outside the box: knee estimator 0.4 % + ankle plant 2.0 %"` (the parts
/// of each net's evaluations; the numbers there are extrapolation or clamped).
pub const OUTSIDE_BOX: &str = "; outside the box: ";

/// Which nets left their box in a run, and for what part of their evaluations.
pub(super) fn outside_box(s: &Summary) -> String {
    let mut parts = Vec::new();
    for (joint, a) in &s.actuators {
        for (part, n, pct) in [
            ("plant", a.plant_outside_box_evals, a.plant_outside_box_pct),
            (
                "estimator",
                a.estimator_outside_box_evals,
                a.estimator_outside_box_pct,
            ),
        ] {
            if n > 0 {
                parts.push(match pct {
                    Some(p) => format!("{joint} {part} {p:.1} %"),
                    None => format!("{joint} {part}"),
                });
            }
        }
    }
    if parts.is_empty() {
        String::new()
    } else {
        format!("{OUTSIDE_BOX}{}", parts.join(" + "))
    }
}

pub(super) fn clean(text: &str) -> String {
    text.replace([',', '\n', '\r'], ";")
}

pub(super) fn value_cell(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => clean(s),
        toml::Value::Float(f) => f.cell(),
        other => clean(&other.to_string()),
    }
}

/// The columns a protocol sweep adds: the wearer's limiting joint and smallest strength margin
/// with the device and without it (the baseline), then per wearer joint its peak extension
/// moment with and without the device and the reductions of the peak and the positive work,
/// percent of no-exo (blank where no-exo did not complete).
pub fn protocol_columns() -> Vec<String> {
    let mut c: Vec<String> = [
        "failure",
        "limiting_joint",
        "strength_margin",
        "no_exo_completed",
        "no_exo_failure",
        "no_exo_limiting_joint",
        "no_exo_strength_margin",
    ]
    .map(String::from)
    .to_vec();
    for j in WEARER_JOINTS {
        c.push(format!("{j}_wearer_peak_nm"));
        c.push(format!("no_exo_{j}_wearer_peak_nm"));
        c.push(format!("{j}_peak_reduction_pct"));
        c.push(format!("{j}_work_reduction_pct"));
    }
    c.extend(NAIVE_COLUMNS.map(String::from));
    c
}

/// The naive trial's columns of a protocol sweep with practice: whether the person's first
/// trial with the device completed, why not, its limiting joint, and its knee and ankle peak
/// reductions against (practised) no-exo.
const NAIVE_COLUMNS: [&str; 5] = [
    "naive_completed",
    "naive_failure",
    "naive_limiting_joint",
    "naive_knee_peak_reduction_pct",
    "naive_ankle_peak_reduction_pct",
];

/// The columns of a sweep whose base scenario injects a fault: the first fault's joint and
/// kind, its onset, when it first changed the device (the simulation's knowledge), when and as
/// what the control box found it, whether the guess was right, whether it was missed, the
/// false alarms on other actuators, how far the leg's joints went past their limits (the
/// largest, deg) and the air the holes let out (g, all actuators).
pub const FAULT_COLUMNS: [&str; 12] = [
    "fault_joint",
    "fault_kind",
    "fault_onset_s",
    "fault_effective_s",
    "fault_detected_s",
    "fault_latency_s",
    "fault_kind_guess",
    "fault_guessed_right",
    "fault_missed",
    "false_alarms",
    "range_exceeded_deg",
    "air_leaked_g",
];

/// The cells of [`FAULT_COLUMNS`] for a point's run.
pub(super) fn fault_cells(s: &Summary, point: &Point) -> Vec<String> {
    let joint = point
        .scenario
        .file()
        .faults
        .first()
        .map(|f| f.joint.clone())
        .unwrap_or_default();
    let Some(safety) = &s.safety else {
        return FAULT_COLUMNS.map(|_| String::new()).to_vec();
    };
    let report = safety.faults.get(&joint);
    let text = |v: Option<String>| v.map(|x| clean(&x)).unwrap_or_default();
    let flag = |v: Option<bool>| v.map_or(String::new(), |b| b.to_string());
    let false_alarms = safety
        .faults
        .iter()
        .filter(|(j, r)| **j != joint && r.false_alarm)
        .count();
    vec![
        joint.clone(),
        text(report.and_then(|r| r.kind.clone())),
        report.and_then(|r| r.onset_s).cell(),
        report.and_then(|r| r.effective_s).cell(),
        report.and_then(|r| r.detected_s).cell(),
        report.and_then(|r| r.latency_s).cell(),
        text(report.and_then(|r| r.kind_guess.clone())),
        flag(report.and_then(|r| r.guessed_right)),
        flag(report.map(|r| r.missed)),
        false_alarms.to_string(),
        safety
            .range_exceeded_deg
            .values()
            .copied()
            .fold(0.0, f64::max)
            .cell(),
        safety.leaked_g.values().sum::<f64>().cell(),
    ]
}

/// A failure as one cell: `joint at T s: what`.
fn failure_cell(c: Option<&ConditionSummary>) -> String {
    c.and_then(|c| c.failure.as_ref())
        .map(|f| clean(&format!("{} at {:.2} s: {}", f.joint, f.time_s, f.what)))
        .unwrap_or_default()
}

/// The cells of [`protocol_columns`] for a run and its baseline, and the baseline's error when
/// it failed (its cells are then blank). The reductions are blank where no-exo did not
/// complete.
pub(super) fn protocol_cells(
    run: &Summary,
    baseline: Option<&BaselineResult>,
) -> (Vec<String>, Option<String>) {
    let blank = String::new;
    let with = run.condition.as_ref();
    let (margin, limiting) = with.map_or((None, None), weakest);
    let mut cells = vec![
        failure_cell(with),
        limiting.unwrap_or_default(),
        margin.cell(),
    ];
    let (base, failed) = match baseline {
        Some(Ok(b)) => (Some(b), None),
        Some(Err(e)) => (None, Some(format!("no-exo baseline: {e}"))),
        None => (None, Some("no-exo baseline: not run".to_string())),
    };
    match base {
        Some(b) => {
            let (m, l) = weakest(b);
            cells.extend([
                b.completed.cell(),
                failure_cell(Some(b)),
                l.unwrap_or_default(),
                m.cell(),
            ]);
        }
        None => cells.extend([blank(), blank(), blank(), blank()]),
    }
    // A reduction is against a person who made the movement: where no-exo did not complete,
    // the two runs are two different failures and their ratio says nothing about the device.
    let cut = match (base, with) {
        (Some(b), Some(w)) if b.completed => reductions(b, w),
        _ => Default::default(),
    };
    for j in WEARER_JOINTS {
        let peak = |c: Option<&ConditionSummary>| {
            c.and_then(|c| c.joints.get(j))
                .map_or_else(blank, |e| e.peak_extension_nm.cell())
        };
        let r = cut.get(j);
        cells.extend([
            peak(with),
            peak(base),
            r.and_then(|r| r.peak_extension_pct).cell(),
            r.and_then(|r| r.positive_work_pct).cell(),
        ]);
    }
    let naive = run.conditions.get(Condition::AssistNaive.key());
    let naive_cut = match (base, naive) {
        (Some(b), Some(n)) if b.completed => reductions(b, n),
        _ => Default::default(),
    };
    let naive_peak = |j: &str| naive_cut.get(j).and_then(|r| r.peak_extension_pct).cell();
    match naive {
        Some(n) => cells.extend([
            n.completed.cell(),
            failure_cell(Some(n)),
            weakest(n).1.unwrap_or_default(),
            naive_peak("knee"),
            naive_peak("ankle"),
        ]),
        None => cells.extend(NAIVE_COLUMNS.map(|_| blank())),
    }
    (cells, failed)
}
