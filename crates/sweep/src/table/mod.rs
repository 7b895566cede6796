//! The results table: one row per grid point, written whole, read back leniently.

use softleg_units::toml_file::one_line;
use std::path::Path;

use softleg_scenario::summary::{ACTUATOR_METRICS, Cell, RUN_METRICS};
use softleg_scenario::{Condition, ConditionSummary, RunOutput, Scenario, Summary, Unobserved};
use softleg_scenario::{observe::Observer, practice::PracticeCache, protocol::reductions};

use crate::{Baseline, Point, Sweep, SweepError, io};

/// The joints the human wearer drives, whose effort a protocol sweep's table reports.
pub const WEARER_JOINTS: [&str; 3] = ["ankle", "knee", "hip"];

/// The no-exo figures of a baseline run, or why it failed.
pub type BaselineResult = Result<ConditionSummary, String>;

/// Runs a scenario; in a protocol sweep through the protocol (one condition), so that its
/// summary carries the condition's figures.
fn run_one<O: Observer + ?Sized>(
    scenario: &Scenario,
    protocol: bool,
    observer: &mut O,
    cache: Option<&PracticeCache>,
) -> Result<RunOutput, String> {
    if protocol {
        // The sweep runs its points on every core: a point's practice stays on its thread.
        let mut out = scenario
            .run_protocol_with(observer, 1, cache)
            .map_err(|e| one_line(&e))?;
        let main = out.main;
        Ok(out.runs.swap_remove(main).1)
    } else {
        scenario.run_observed(observer).map_err(|e| one_line(&e))
    }
}

/// Runs a baseline: the person's figures without the device.
pub fn run_baseline(baseline: &Baseline) -> BaselineResult {
    let out = run_one(&baseline.scenario, true, &mut Unobserved, None)?;
    out.summary
        .condition
        .ok_or_else(|| "the no-exo run has no figures of the wearer's effort".to_string())
}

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
fn outside_box(s: &Summary) -> String {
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

/// One row: its grid index and its cells, one per column.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Grid index.
    pub index: usize,
    /// The cells (as written), one per column.
    pub cells: Vec<String>,
}

/// A results table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows in grid order.
    pub rows: Vec<Row>,
}

fn clean(text: &str) -> String {
    text.replace([',', '\n', '\r'], ";")
}

fn value_cell(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => clean(s),
        toml::Value::Float(f) => f.cell(),
        other => clean(&other.to_string()),
    }
}

impl Row {
    /// Runs a point and makes its row (an error becomes a row, not a failed batch). In a
    /// protocol sweep, `baseline` is the no-exo run of the point's payload, and `cache` holds
    /// the practice of points that differ only in their faults.
    pub fn run(
        point: &Point,
        baseline: Option<&BaselineResult>,
        (dir, rrd): (&Path, bool),
        columns: &[String],
        cache: &PracticeCache,
    ) -> Row {
        let protocol = point.baseline.is_some();
        let result = if rrd {
            let path = dir.join(format!("run_{:05}.rrd", point.index));
            softleg_record::RrdRecorder::to_file(&path, softleg_record::RecordConfig::default())
                .map_err(|e| one_line(&e))
                .and_then(|mut rec| {
                    let out = run_one(&point.scenario, protocol, &mut rec, Some(cache));
                    rec.close().map_err(|e| one_line(&e))?;
                    out
                })
        } else {
            run_one(&point.scenario, protocol, &mut Unobserved, Some(cache))
        };
        let mut cells = vec![point.index.to_string()];
        cells.extend(point.params.iter().map(|(_, v)| value_cell(v)));
        let joints: Vec<String> = point
            .scenario
            .file()
            .actuators
            .iter()
            .map(|a| a.joint.clone())
            .collect();
        match result {
            Ok(out) => {
                let (extra, failed) = if protocol {
                    protocol_cells(&out.summary, baseline)
                } else {
                    (Vec::new(), None)
                };
                let error = failed.as_deref().map(clean).unwrap_or_default();
                cells.extend(Self::metric_cells(&out.summary, &joints, error));
                cells.extend(extra);
                if !point.scenario.file().faults.is_empty() {
                    cells.extend(fault_cells(&out.summary, point));
                }
                cells.push(out.summary.wall_s.cell());
            }
            Err(message) => {
                cells.push(Outcome::Error.as_str().into());
                cells.push(clean(&message));
                let blanks = columns.len().saturating_sub(cells.len());
                cells.extend(std::iter::repeat_n(String::new(), blanks));
            }
        }
        Row {
            index: point.index,
            cells,
        }
    }

    /// The outcome, the error text, the run's and each actuator's metrics (the wall time
    /// apart).
    fn metric_cells(s: &Summary, joints: &[String], error: String) -> Vec<String> {
        let outcome = if s.completed {
            Outcome::Completed
        } else {
            Outcome::NotCompleted
        };
        let mut cells = vec![format!("{}{}", outcome.as_str(), outside_box(s)), error];
        cells.extend(
            RUN_METRICS
                .iter()
                .filter(|m| m.in_table)
                .map(|m| (m.cell)(s)),
        );
        for j in joints {
            let a = s.actuators.get(j);
            cells.extend(
                ACTUATOR_METRICS
                    .iter()
                    .filter(|m| m.in_table)
                    .map(|m| a.map_or(String::new(), |a| (m.cell)(a))),
            );
        }
        cells
    }

    /// The row as one CSV line with its newline.
    pub fn to_line(&self, _columns: &[String]) -> String {
        let mut line = self.cells.join(",");
        line.push('\n');
        line
    }

    /// A cell by column name.
    pub fn get<'a>(&'a self, columns: &[String], name: &str) -> Option<&'a str> {
        let k = columns.iter().position(|c| c == name)?;
        self.cells.get(k).map(String::as_str)
    }
}

impl Table {
    /// The columns of a sweep's table: index, the axes, the outcome and error, the run's
    /// metrics, per-actuator metrics, and the wall time last (the only column that differs
    /// between identical runs).
    pub fn columns(sweep: &Sweep) -> Vec<String> {
        let mut c = vec!["index".to_string()];
        c.extend(sweep.axes.iter().cloned());
        c.push("outcome".into());
        c.push("error".into());
        c.extend(
            RUN_METRICS
                .iter()
                .filter(|m| m.in_table)
                .map(|m| m.name.to_string()),
        );
        for a in &sweep.base.file().actuators {
            c.extend(
                ACTUATOR_METRICS
                    .iter()
                    .filter(|m| m.in_table)
                    .map(|m| format!("{}_{}", a.joint, m.name)),
            );
        }
        if sweep.protocol.is_some() {
            c.extend(protocol_columns());
        }
        if !sweep.base.file().faults.is_empty() {
            c.extend(FAULT_COLUMNS.map(String::from));
        }
        c.push("wall_s".into());
        c
    }

    /// An empty table.
    pub fn empty(columns: &[String]) -> Table {
        Table {
            columns: columns.to_vec(),
            rows: Vec::new(),
        }
    }

    /// The header of a results file.
    pub fn header(path: &Path) -> Result<Vec<String>, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|e| io(path, e))?;
        Ok(text
            .lines()
            .next()
            .unwrap_or_default()
            .split(',')
            .map(str::to_string)
            .collect())
    }

    /// Reads a results file: complete lines only (a kill can leave a cut last line), rows with
    /// the right number of cells, each index once (the first wins), sorted into grid order.
    pub fn read(path: &Path, columns: &[String]) -> Result<Table, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|e| io(path, e))?;
        let mut lines = text.split_inclusive('\n');
        let header: Vec<String> = lines
            .next()
            .unwrap_or_default()
            .trim_end()
            .split(',')
            .map(str::to_string)
            .collect();
        if header != columns {
            return Err(SweepError::Mismatch(format!(
                "{}: its columns are not this sweep's",
                path.display()
            )));
        }
        let mut rows: Vec<Row> = Vec::new();
        for line in lines {
            let Some(body) = line.strip_suffix('\n') else {
                continue;
            };
            let cells: Vec<String> = body.split(',').map(str::to_string).collect();
            let Ok(index) = cells[0].parse::<usize>() else {
                continue;
            };
            if cells.len() == columns.len() && !rows.iter().any(|r| r.index == index) {
                rows.push(Row { index, cells });
            }
        }
        rows.sort_by_key(|r| r.index);
        Ok(Table {
            columns: columns.to_vec(),
            rows,
        })
    }

    /// Writes the table (via a temporary file and a rename, so a kill leaves the old or the
    /// new file, whole).
    pub fn write(&self, path: &Path) -> Result<(), SweepError> {
        let mut text = self.columns.join(",");
        text.push('\n');
        for r in &self.rows {
            text.push_str(&r.to_line(&self.columns));
        }
        let tmp = path.with_extension("csv.tmp");
        std::fs::write(&tmp, text).map_err(|e| io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| io(path, e))
    }

    /// The table without its timing column, as text (what must be the same whatever the thread
    /// count).
    pub fn without_timing(&self) -> String {
        let keep = self.columns.len().saturating_sub(1);
        let mut text = self.columns[..keep].join(",");
        for r in &self.rows {
            text.push('\n');
            text.push_str(&r.cells[..keep.min(r.cells.len())].join(","));
        }
        text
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
fn fault_cells(s: &Summary, point: &Point) -> Vec<String> {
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
fn protocol_cells(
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

/// For each pressure cap, the largest payload whose run completed: `(cap, Some(payload))`, in
/// the table's order of caps.
pub fn largest_payloads(table: &Table) -> Vec<(String, Option<f64>)> {
    let c = &table.columns;
    let mut caps: Vec<String> = Vec::new();
    let mut best: Vec<Option<f64>> = Vec::new();
    for r in &table.rows {
        let (Some(cap), Some(payload), Some(done)) = (
            r.get(c, crate::CAP_AXIS),
            r.get(c, "payload_kg").and_then(|p| p.parse::<f64>().ok()),
            r.get(c, "completed"),
        ) else {
            continue;
        };
        let k = match caps.iter().position(|x| x == cap) {
            Some(k) => k,
            None => {
                caps.push(cap.to_string());
                best.push(None);
                caps.len() - 1
            }
        };
        if done == "true" {
            best[k] = Some(best[k].map_or(payload, |b: f64| b.max(payload)));
        }
    }
    caps.into_iter().zip(best).collect()
}

/// The heaviest payload completed at one pressure cap, and the joint that limits it.
#[derive(Debug, Clone, PartialEq)]
pub struct Heaviest {
    /// The heaviest payload whose run completed, kg (`None`: none did).
    pub payload_kg: Option<f64>,
    /// The lightest payload above it that did not complete, kg.
    pub first_failed_kg: Option<f64>,
    /// The wearer's limiting joint (smallest strength margin) there; `None` when every payload
    /// completed (nothing limited the sweep's range) or the table does not say.
    pub limiting_joint: Option<String>,
    /// Whether every payload of the sweep completed (the heaviest is the sweep's edge, not the
    /// person's).
    pub all_completed: bool,
}

/// What a protocol sweep says at one pressure cap: the heaviest payload the wearer stands up
/// with, with the device (habituated, and on first contact) and without it.
#[derive(Debug, Clone, PartialEq)]
pub struct CapSummary {
    /// The cap, as in the table, kPa.
    pub cap_kpa: String,
    /// With the device, after practice.
    pub with_device: Heaviest,
    /// With the device, on the first assisted trial (`None` in a sweep without practice).
    pub naive: Option<Heaviest>,
    /// Without it (the no-exo baselines, the same at every cap).
    pub without_device: Heaviest,
}

/// The heaviest completed payload among `(payload, completed, limiting joint)` rows.
fn heaviest(mut rows: Vec<(f64, bool, String)>) -> Heaviest {
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let best = rows.iter().filter(|r| r.1).map(|r| r.0).next_back();
    let above = rows.iter().find(|r| !r.1 && best.is_none_or(|b| r.0 > b));
    Heaviest {
        payload_kg: best,
        first_failed_kg: above.map(|r| r.0),
        limiting_joint: above.map(|r| r.2.clone()).filter(|j| !j.is_empty()),
        all_completed: !rows.is_empty() && rows.iter().all(|r| r.1),
    }
}

/// Per pressure cap, in the table's order of caps, for a protocol sweep's table (empty when the
/// table lacks the protocol's columns).
pub fn cap_summaries(table: &Table) -> Vec<CapSummary> {
    let c = &table.columns;
    if !c.iter().any(|x| x == "no_exo_completed") {
        return Vec::new();
    }
    let mut caps: Vec<String> = Vec::new();
    for r in &table.rows {
        if let Some(cap) = r.get(c, crate::CAP_AXIS)
            && !caps.iter().any(|x| x == cap)
        {
            caps.push(cap.to_string());
        }
    }
    let pick = |cap: &str, done: &str, limit: &str| {
        let rows = table
            .rows
            .iter()
            .filter(|r| r.get(c, crate::CAP_AXIS) == Some(cap))
            .filter_map(|r| {
                let payload = r.get(c, "payload_kg")?.parse::<f64>().ok()?;
                let completed = r.get(c, done)? == "true";
                Some((payload, completed, r.get(c, limit)?.to_string()))
            })
            .collect();
        heaviest(rows)
    };
    let with_naive = table
        .rows
        .iter()
        .any(|r| r.get(c, "naive_completed").is_some_and(|v| !v.is_empty()));
    caps.iter()
        .map(|cap| CapSummary {
            cap_kpa: cap.clone(),
            with_device: pick(cap, "completed", "limiting_joint"),
            naive: with_naive.then(|| pick(cap, "naive_completed", "naive_limiting_joint")),
            without_device: pick(cap, "no_exo_completed", "no_exo_limiting_joint"),
        })
        .collect()
}

/// How many percentage points under the best cap's reduction still count as the full one.
pub const FULL_REDUCTION_POINTS: f64 = 2.0;

/// At one payload, for one joint with a bag: what the cap buys in the person's peak moment.
#[derive(Debug, Clone, PartialEq)]
pub struct CapNeed {
    /// The payload, as in the table, kg.
    pub payload_kg: String,
    /// The values of the sweep's other axes (not the payload, not the cap) these rows share.
    pub others: Vec<(String, String)>,
    /// The joint.
    pub joint: String,
    /// Each cap (as in the table, kPa) and the reduction of the joint's peak extension moment
    /// there, percent; in the table's order of caps.
    pub by_cap: Vec<(String, f64)>,
    /// The lowest cap within [`FULL_REDUCTION_POINTS`] of the best reduction, and its
    /// reduction.
    pub lowest_full: (String, f64),
    /// The lowest cap from which the bag's inflow was held back at the nets' top before the
    /// pressure reached the cap (its `JOINT_at_nets_top_s` over 0): raising the cap past it
    /// buys nothing the nets can show; with that time there, s.
    pub nets_top_from: Option<(String, f64)>,
}

fn number(cell: Option<&str>) -> Option<f64> {
    cell.and_then(|c| c.parse::<f64>().ok())
        .filter(|v| v.is_finite())
}

/// Per payload (and combination of the other axes) and bagged joint, in the table's order, the
/// lowest cap that gives the full reduction of a protocol sweep (empty without the cap axis or
/// the reductions). The axes are the columns between `index` and `outcome`.
pub fn lowest_caps(table: &Table, joints: &[String]) -> Vec<CapNeed> {
    let c = &table.columns;
    let cap_axis = crate::CAP_AXIS;
    let end = c.iter().position(|x| x == "outcome").unwrap_or(0);
    let group_axes: Vec<&String> = c
        .iter()
        .take(end)
        .skip(1)
        .filter(|a| *a != cap_axis)
        .collect();
    let key = |r: &Row| -> Vec<String> {
        group_axes
            .iter()
            .map(|a| r.get(c, a).unwrap_or_default().to_string())
            .collect()
    };
    let mut groups: Vec<Vec<String>> = Vec::new();
    for r in &table.rows {
        let k = key(r);
        if !groups.contains(&k) {
            groups.push(k);
        }
    }
    let mut needs = Vec::new();
    for group in groups {
        let value_of = |axis: &str| {
            group_axes
                .iter()
                .position(|a| *a == axis)
                .map(|i| group[i].clone())
        };
        let Some(payload) = value_of("payload_kg") else {
            continue;
        };
        let others: Vec<(String, String)> = group_axes
            .iter()
            .zip(&group)
            .filter(|(a, _)| a.as_str() != "payload_kg")
            .map(|(a, v)| (a.to_string(), v.clone()))
            .collect();
        for joint in joints {
            let reduction = format!("{joint}_peak_reduction_pct");
            let top = format!("{joint}_at_nets_top_s");
            let rows: Vec<(String, f64, Option<f64>)> = table
                .rows
                .iter()
                .filter(|r| key(r) == group)
                .filter_map(|r| {
                    Some((
                        r.get(c, cap_axis)?.to_string(),
                        number(r.get(c, &reduction))?,
                        number(r.get(c, &top)),
                    ))
                })
                .collect();
            let Some(best) = rows.iter().map(|r| r.1).reduce(f64::max) else {
                continue;
            };
            let by_cap_value = |r: &&(String, f64, Option<f64>)| number(Some(&r.0));
            let lowest = rows
                .iter()
                .filter(|r| r.1 >= best - FULL_REDUCTION_POINTS)
                .min_by(|a, b| {
                    by_cap_value(a)
                        .unwrap_or(f64::INFINITY)
                        .total_cmp(&by_cap_value(b).unwrap_or(f64::INFINITY))
                });
            let Some(lowest) = lowest else { continue };
            let nets_top_from = rows
                .iter()
                .filter(|r| r.2.is_some_and(|t| t > 0.0))
                .min_by(|a, b| {
                    by_cap_value(a)
                        .unwrap_or(f64::INFINITY)
                        .total_cmp(&by_cap_value(b).unwrap_or(f64::INFINITY))
                })
                .map(|r| (r.0.clone(), r.2.unwrap_or(0.0)));
            needs.push(CapNeed {
                payload_kg: payload.clone(),
                others: others.clone(),
                joint: joint.clone(),
                by_cap: rows.iter().map(|r| (r.0.clone(), r.1)).collect(),
                lowest_full: (lowest.0.clone(), lowest.1),
                nets_top_from,
            });
        }
    }
    needs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(rows: &[(&str, &str, &str, &str, &str, &str)]) -> Table {
        let columns: Vec<String> = [
            "index",
            "payload_kg",
            crate::CAP_AXIS,
            "completed",
            "limiting_joint",
            "no_exo_completed",
            "no_exo_limiting_joint",
        ]
        .map(String::from)
        .to_vec();
        let rows = rows
            .iter()
            .enumerate()
            .map(|(index, r)| Row {
                index,
                cells: [index.to_string().as_str(), r.0, r.1, r.2, r.3, r.4, r.5]
                    .map(String::from)
                    .to_vec(),
            })
            .collect();
        Table { columns, rows }
    }

    #[test]
    fn the_heaviest_payload_and_the_joint_that_stops_the_next() {
        let t = table(&[
            ("0", "30", "true", "hip", "true", "hip"),
            ("40", "30", "true", "hip", "true", "hip"),
            ("80", "30", "false", "knee", "false", "ankle"),
            ("120", "30", "false", "ankle", "false", "ankle"),
            ("0", "72", "true", "hip", "true", "hip"),
            ("40", "72", "true", "knee", "true", "hip"),
            ("80", "72", "true", "knee", "false", "ankle"),
            ("120", "72", "true", "hip", "false", "ankle"),
        ]);
        let caps = cap_summaries(&t);
        assert_eq!(caps.len(), 2);
        assert_eq!(caps[0].cap_kpa, "30");
        // At 30 kPa: 40 kg with the device, stopped at 80 kg by the knee.
        assert_eq!(caps[0].with_device.payload_kg, Some(40.0));
        assert_eq!(caps[0].with_device.limiting_joint.as_deref(), Some("knee"));
        assert_eq!(caps[0].without_device.payload_kg, Some(40.0));
        assert_eq!(
            caps[0].without_device.limiting_joint.as_deref(),
            Some("ankle")
        );
        // At 72 kPa everything completed: nothing limited it within the sweep.
        assert_eq!(caps[1].with_device.payload_kg, Some(120.0));
        assert_eq!(caps[1].with_device.limiting_joint, None);
        assert!(caps[1].with_device.all_completed);
        assert!(!caps[0].with_device.all_completed);
        // A table without the protocol's columns has no per-cap summary.
        let mut plain = t.clone();
        plain.columns[5] = "other".into();
        assert!(cap_summaries(&plain).is_empty());
    }

    #[test]
    fn nothing_completed_says_none_and_the_lightest_failure_s_joint() {
        let t = table(&[
            ("0", "30", "false", "ankle", "false", "hip"),
            ("40", "30", "false", "knee", "false", "hip"),
        ]);
        let c = &cap_summaries(&t)[0];
        assert_eq!(c.with_device.payload_kg, None);
        assert_eq!(c.with_device.limiting_joint.as_deref(), Some("ankle"));
    }

    #[test]
    fn the_lowest_cap_within_two_points_of_the_best_and_where_the_nets_top_binds() {
        let columns: Vec<String> = [
            "index",
            "payload_kg",
            "feedback",
            "cap_kpa",
            "outcome",
            "knee_peak_reduction_pct",
            "knee_at_nets_top_s",
        ]
        .map(String::from)
        .to_vec();
        let rows = [
            ("60", "estimated", "20", "6.3", "0"),
            ("60", "measured", "20", "30.0", "0"),
            ("60", "estimated", "40", "18.9", "0"),
            ("60", "measured", "40", "31.0", "0"),
            ("60", "estimated", "60", "20.5", "1.2"),
            ("60", "measured", "60", "12.0", "0"),
            ("60", "estimated", "72", "20.4", "2.5"),
            ("60", "measured", "72", "12.0", "0"),
            ("0", "estimated", "20", "", "0"),
        ]
        .iter()
        .enumerate()
        .map(|(index, r)| Row {
            index,
            cells: [&index.to_string(), r.0, r.1, r.2, "completed", r.3, r.4]
                .map(|x| x.to_string())
                .to_vec(),
        })
        .collect();
        let t = Table { columns, rows };
        let needs = lowest_caps(&t, &["knee".to_string()]);
        // One line per payload and feedback; 0 kg has no reduction (blank): no line for it.
        assert_eq!(needs.len(), 2);
        let measured = &needs[1];
        assert_eq!(
            measured.others,
            vec![("feedback".to_string(), "measured".to_string())]
        );
        // Its own best (31.0 at 40 kPa) within 2 points from its lowest cap: 20 kPa, 30.0.
        assert_eq!(measured.lowest_full, ("20".to_string(), 30.0));
        assert_eq!(measured.nets_top_from, None);
        let n = &needs[0];
        assert_eq!(n.payload_kg, "60");
        assert_eq!(n.others[0].1, "estimated");
        // 18.9 is 1.6 points under the best 20.5: 40 kPa gives the full reduction.
        assert_eq!(n.lowest_full, ("40".to_string(), 18.9));
        assert_eq!(n.nets_top_from, Some(("60".to_string(), 1.2)));
        assert_eq!(n.by_cap.len(), 4);
    }
}
