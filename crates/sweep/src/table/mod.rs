//! The results table: one row per grid point, written whole, read back leniently.

mod cells;
mod per_cap;
mod run;

pub use cells::{BaselineResult, OUTSIDE_BOX, Outcome, WEARER_JOINTS, protocol_columns};
pub use per_cap::{
    CapNeed, CapSummary, FULL_REDUCTION_POINTS, Heaviest, cap_summaries, largest_payloads,
    lowest_caps, summaries_by,
};
pub use run::run_baseline;

use std::path::Path;

use softleg_scenario::summary::{ACTUATOR_METRICS, RUN_METRICS};

use crate::Sweep;
use crate::error::{SweepError, io};
use cells::FAULT_COLUMNS;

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

impl Row {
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
                    .map(|m| format!("{}_{}", a.name(), m.name)),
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
