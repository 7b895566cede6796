//! Running one point: its scenario (through the protocol in a protocol sweep), and the row it
//! makes.

use softleg_units::toml_file::one_line;
use std::path::Path;

use softleg_scenario::summary::{ACTUATOR_METRICS, Cell, RUN_METRICS};
use softleg_scenario::{RunOutput, Scenario, Summary, Unobserved};
use softleg_scenario::{observe::Observer, practice::PracticeCache};

use super::Row;
use super::cells::{
    BaselineResult, Outcome, clean, fault_cells, outside_box, protocol_cells, value_cell,
};
use crate::{Baseline, Point};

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
        // The table has a column group per actuator of the base scenario: a point's actuator
        // without one (a bag a layout stacks on) is in the run's figures, not in its own columns.
        let first_metric = ACTUATOR_METRICS.iter().find(|m| m.in_table).map(|m| m.name);
        let has_columns =
            |name: &str| first_metric.is_some_and(|m| columns.contains(&format!("{name}_{m}")));
        let joints: Vec<String> = point
            .scenario
            .file()
            .actuators
            .iter()
            .map(|a| a.name().to_string())
            .filter(|name| has_columns(name))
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
}
