//! The results table: one row per grid point, written whole, read back leniently.

use softleg_units::toml_file::one_line;
use std::path::Path;

use softleg_scenario::summary::{ACTUATOR_METRICS, Cell, RUN_METRICS};
use softleg_scenario::{Summary, Unobserved};

use crate::{Point, Sweep, SweepError, io};

/// How one run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Completed, with every net evaluation inside its confidence box.
    Completed,
    /// Ran to the end without completing.
    NotCompleted,
    /// Some net evaluations were outside their confidence box: the numbers are extrapolation
    /// (whether or not it completed; see the `completed` column).
    OutsideModelRange,
    /// The run failed (the message is in the `error` column).
    Error,
}

impl Outcome {
    /// The word in the table.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Completed => "completed",
            Outcome::NotCompleted => "not completed",
            Outcome::OutsideModelRange => "outside model range",
            Outcome::Error => "error",
        }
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
    /// Runs a point and makes its row (an error becomes a row, not a failed batch).
    pub fn run(point: &Point, dir: &Path, rrd: bool, columns: &[String]) -> Row {
        let result = if rrd {
            let path = dir.join(format!("run_{:05}.rrd", point.index));
            softleg_record::RrdRecorder::to_file(&path, softleg_record::RecordConfig::default())
                .map_err(|e| one_line(&e))
                .and_then(|mut rec| {
                    let out = point
                        .scenario
                        .run_observed(&mut rec)
                        .map_err(|e| one_line(&e));
                    rec.close().map_err(|e| one_line(&e))?;
                    out
                })
        } else {
            point
                .scenario
                .run_observed(&mut Unobserved)
                .map_err(|e| one_line(&e))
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
            Ok(out) => cells.extend(Self::metric_cells(&out.summary, &joints)),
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

    fn metric_cells(s: &Summary, joints: &[String]) -> Vec<String> {
        let outcome = if s.out_of_box_evals() > 0 {
            Outcome::OutsideModelRange
        } else if s.completed {
            Outcome::Completed
        } else {
            Outcome::NotCompleted
        };
        let mut cells = vec![outcome.as_str().to_string(), String::new()];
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
        cells.push(s.wall_s.cell());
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

/// For each pressure cap, the largest payload whose run completed: `(cap, Some(payload))`, in
/// the table's order of caps.
pub fn largest_payloads(table: &Table) -> Vec<(String, Option<f64>)> {
    let c = &table.columns;
    let mut caps: Vec<String> = Vec::new();
    let mut best: Vec<Option<f64>> = Vec::new();
    for r in &table.rows {
        let (Some(cap), Some(payload), Some(done)) = (
            r.get(c, "pressure_cap_kpa"),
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
