//! The time series of a run, and the one declaration of what a run records.
//!
//! [`ACTUATOR_SERIES`] lists every per-actuator quantity once: its name (the CSV column is
//! `JOINT_NAME`), label, unit, how it is read from an [`ActuatorFrame`], and where it goes (the
//! CSV, the Rerun recording, the run figure). [`WEARER_SERIES`] does the same for the wearer's
//! torque on each joint without an actuator. The CSV ([`Series`]), `softleg-record`'s
//! recording and its figure all read these lists; adding a quantity is one entry.

use std::path::Path;

use crate::observe::ActuatorFrame;

/// Why a run's CSV cannot be read back.
#[derive(Debug, thiserror::Error)]
pub enum SeriesError {
    /// The file cannot be read.
    #[error("cannot read {path}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The text is not a run's CSV: the message names the line and the column.
    #[error("{path}: {message}")]
    Csv {
        /// File.
        path: String,
        /// What is wrong, and where.
        message: String,
    },
}

/// The panel a quantity is drawn in: the paper's Fig. 9/10 panels, and flow.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Panel {
    /// Bending angle, deg.
    Angle,
    /// Air mass, g.
    Mass,
    /// Torque, N m.
    Torque,
    /// Gauge pressure, kPa.
    Pressure,
    /// Flow, dm^3/min.
    Flow,
    /// The valve's dead time, s.
    DeadTime,
}

impl Panel {
    /// Every panel, top to bottom.
    pub const ALL: [Panel; 6] = [
        Panel::Angle,
        Panel::Mass,
        Panel::Torque,
        Panel::Pressure,
        Panel::Flow,
        Panel::DeadTime,
    ];

    /// The first part of the entity path of its quantities in a recording
    /// (`plots/JOINT/KEY/...`).
    pub fn key(self) -> &'static str {
        match self {
            Panel::Angle => "angle",
            Panel::Mass => "mass",
            Panel::Torque => "torque",
            Panel::Pressure => "pressure",
            Panel::Flow => "flow",
            Panel::DeadTime => "dead_time",
        }
    }

    /// Its unit.
    pub fn unit(self) -> &'static str {
        match self {
            Panel::Angle => "deg",
            Panel::Mass => "g",
            Panel::Torque => "N m",
            Panel::Pressure => "kPa",
            Panel::Flow => "dm3/min",
            Panel::DeadTime => "s",
        }
    }

    /// Its title.
    pub fn title(self) -> &'static str {
        match self {
            Panel::Angle => "Bending angle",
            Panel::Mass => "Air mass",
            Panel::Torque => "Torque",
            Panel::Pressure => "Gauge pressure",
            Panel::Flow => "Flow",
            Panel::DeadTime => "Valve dead time",
        }
    }

    /// Its y axis, with the unit.
    pub fn axis_label(self) -> &'static str {
        match self {
            Panel::Angle => "angle (deg)",
            Panel::Mass => "mass (g)",
            Panel::Torque => "torque (N m)",
            Panel::Pressure => "pressure (kPa)",
            Panel::Flow => "flow (dm3/min)",
            Panel::DeadTime => "dead time (s)",
        }
    }
}

/// How a line is drawn in the run figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A reference (a command): thin and grey.
    Command,
    /// A true quantity: the joint's colour.
    Truth,
    /// The estimator's view: the joint's colour, lighter.
    Estimate,
}

/// Where a quantity goes in a Rerun recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Recorded {
    /// Entity path below `plots/JOINT/`; its first part is the panel.
    pub path: &'static str,
    /// Line colour.
    pub color: [u8; 3],
}

/// Where a quantity goes in the run figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Figured {
    /// The legend, after the joint's name.
    pub legend: &'static str,
    /// How it is drawn.
    pub role: Role,
}

/// One per-actuator quantity of a run.
#[derive(Debug, Clone, Copy)]
pub struct Quantity {
    /// Name, with its unit; the CSV column is `JOINT_NAME`.
    pub name: &'static str,
    /// What it is, in words (the recording's legend adds the unit).
    pub label: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// The panel it belongs to.
    pub panel: Panel,
    /// How it is read from a frame.
    pub read: fn(&ActuatorFrame) -> f64,
    /// A column of the CSV.
    pub csv: bool,
    /// In the Rerun recording.
    pub recorded: Option<Recorded>,
    /// In the run figure.
    pub figured: Option<Figured>,
}

const GREY: [u8; 3] = [150, 150, 150];
const BLUE: [u8; 3] = [31, 119, 180];
const ORANGE: [u8; 3] = [255, 127, 14];

const fn rec(path: &'static str, color: [u8; 3]) -> Option<Recorded> {
    Some(Recorded { path, color })
}

const fn fig(legend: &'static str, role: Role) -> Option<Figured> {
    Some(Figured { legend, role })
}

/// Every per-actuator quantity, in CSV column order.
#[rustfmt::skip]
pub const ACTUATOR_SERIES: &[Quantity] = &[
    Quantity { name: "command_deg", label: "command", unit: "deg", panel: Panel::Angle, read: |a| a.command_deg, csv: true, recorded: rec("angle/command", GREY), figured: fig("command", Role::Command) },
    Quantity { name: "angle_deg", label: "true angle", unit: "deg", panel: Panel::Angle, read: |a| a.angle_deg, csv: true, recorded: rec("angle/true", BLUE), figured: fig("true", Role::Truth) },
    Quantity { name: "estimate_deg", label: "estimated angle", unit: "deg", panel: Panel::Angle, read: |a| a.estimate_deg, csv: true, recorded: rec("angle/estimate", ORANGE), figured: fig("estimated", Role::Estimate) },
    Quantity { name: "mass_g", label: "air mass", unit: "g", panel: Panel::Mass, read: |a| a.mass_g, csv: true, recorded: rec("mass/true", BLUE), figured: fig("true", Role::Truth) },
    Quantity { name: "mass_estimate_g", label: "estimated air mass", unit: "g", panel: Panel::Mass, read: |a| a.mass_estimate_g, csv: true, recorded: rec("mass/estimate", ORANGE), figured: fig("estimated", Role::Estimate) },
    Quantity { name: "pressure_kpa", label: "gauge pressure", unit: "kPa", panel: Panel::Pressure, read: |a| a.pressure_kpa, csv: true, recorded: rec("pressure", [148, 103, 189]), figured: fig("pressure", Role::Truth) },
    Quantity { name: "pressure_measured_kpa", label: "measured gauge pressure", unit: "kPa", panel: Panel::Pressure, read: |a| a.pressure_measured_kpa, csv: true, recorded: None, figured: None },
    Quantity { name: "torque_nm", label: "actuator torque", unit: "N m", panel: Panel::Torque, read: |a| a.torque_nm, csv: true, recorded: rec("torque/applied", BLUE), figured: fig("actuator", Role::Truth) },
    Quantity { name: "torque_command_nm", label: "torque command", unit: "N m", panel: Panel::Torque, read: |a| a.torque_command_nm, csv: true, recorded: rec("torque/command", GREY), figured: fig("command", Role::Command) },
    Quantity { name: "torque_estimate_nm", label: "estimated torque", unit: "N m", panel: Panel::Torque, read: |a| a.torque_estimate_nm, csv: true, recorded: rec("torque/estimate", ORANGE), figured: fig("estimated", Role::Estimate) },
    Quantity { name: "flow_command_dm3_min", label: "commanded flow", unit: "dm3/min", panel: Panel::Flow, read: |a| a.flow_command_dm3_min, csv: true, recorded: rec("flow/command", GREY), figured: None },
    Quantity { name: "flow_dm3_min", label: "delivered flow, mean over the control period", unit: "dm3/min", panel: Panel::Flow, read: |a| a.flow_mean_dm3_min, csv: true, recorded: None, figured: None },
    Quantity { name: "load_nm", label: "load torque", unit: "N m", panel: Panel::Torque, read: |a| a.load_nm, csv: true, recorded: rec("torque/load", [214, 39, 40]), figured: None },
    Quantity { name: "wearer_torque_nm", label: "wearer torque", unit: "N m", panel: Panel::Torque, read: |a| a.wearer_torque_nm, csv: false, recorded: rec("torque/wearer", [44, 160, 44]), figured: None },
    Quantity { name: "dead_time_s", label: "true valve dead time", unit: "s", panel: Panel::DeadTime, read: |a| a.dead_time_s, csv: true, recorded: rec("dead_time/true", BLUE), figured: None },
    Quantity { name: "identified_delay_s", label: "identified valve dead time", unit: "s", panel: Panel::DeadTime, read: |a| a.identified_delay_s, csv: true, recorded: rec("dead_time/identified", ORANGE), figured: None },
    Quantity { name: "delay_confidence", label: "confidence in the identified dead time", unit: "1", panel: Panel::DeadTime, read: |a| a.delay_confidence, csv: true, recorded: None, figured: None },
    Quantity { name: "flow_delivered_dm3_min", label: "delivered flow", unit: "dm3/min", panel: Panel::Flow, read: |a| a.flow_delivered_dm3_min, csv: false, recorded: rec("flow/delivered", [23, 190, 207]), figured: None },
];

/// The wearer's torque on a joint without an actuator (multibody).
#[derive(Debug, Clone, Copy)]
pub struct WearerQuantity {
    /// Name, with its unit; the CSV column is `JOINT_NAME`.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Entity path in the recording is `plots/wearer/JOINT`; its colour.
    pub color: [u8; 3],
}

/// The wearer's quantities per joint without an actuator.
pub const WEARER_SERIES: &[WearerQuantity] = &[WearerQuantity {
    name: "wearer_torque_nm",
    unit: "N m",
    color: [44, 160, 44],
}];

/// The per-joint columns of a run on the leg, for every joint: its coordinate in the URDF's
/// convention, the wearer's torque and the device's torque on it (the URDF's signs), and the
/// coordinate the wearer means it to have (empty for a wearer without a movement of its own).
pub const JOINT_COLUMNS: [&str; 4] = [
    "q_rad",
    "wearer_torque_nm",
    "device_torque_nm",
    "intent_q_rad",
];

/// The CSV columns of a run with these actuated joints and these leg joints (each gets
/// [`JOINT_COLUMNS`]).
pub fn columns(actuated: &[String], leg_joints: &[String]) -> Vec<String> {
    let mut c = vec!["time_s".to_string()];
    for joint in actuated {
        c.extend(
            ACTUATOR_SERIES
                .iter()
                .filter(|q| q.csv)
                .map(|q| format!("{joint}_{}", q.name)),
        );
    }
    for joint in leg_joints {
        c.extend(JOINT_COLUMNS.iter().map(|q| format!("{joint}_{q}")));
    }
    c
}

/// One CSV row from the state at `time_s`: the actuators' frames and the leg joints' values
/// (joint after joint, [`JOINT_COLUMNS`] each), in the order of [`columns`].
pub fn row(time_s: f64, actuators: &[ActuatorFrame], joints: &[f64], row: &mut Vec<f64>) {
    row.clear();
    row.push(time_s);
    for frame in actuators {
        row.extend(
            ACTUATOR_SERIES
                .iter()
                .filter(|q| q.csv)
                .map(|q| (q.read)(frame)),
        );
    }
    row.extend_from_slice(joints);
}

/// Columns and rows of numbers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    columns: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Series {
    /// An empty series with these columns.
    pub fn new(columns: Vec<String>) -> Series {
        Series {
            columns,
            rows: Vec::new(),
        }
    }

    /// The column names.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The rows.
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Appends a row; a row whose length is not the number of columns is refused (its length
    /// is returned), never written out of line.
    pub fn push(&mut self, row: &[f64]) -> Result<(), usize> {
        if row.len() != self.columns.len() {
            return Err(row.len());
        }
        self.rows.push(row.to_vec());
        Ok(())
    }

    /// A column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }

    /// Reads the CSV text [`Series::to_csv`] writes (`name` labels errors: a file name): a
    /// header of column names, then rows of numbers, an empty cell a value that does not apply
    /// (NaN). Refused: no header, a repeated column, a row of another width, a cell that is not
    /// a number, naming the line and the column.
    pub fn parse_csv(text: &str, name: &str) -> Result<Series, SeriesError> {
        let fail = |message: String| SeriesError::Csv {
            path: name.to_string(),
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let Some((_, header)) = lines.next() else {
            return Err(fail("no header line".into()));
        };
        let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
        if let Some((k, c)) = columns
            .iter()
            .enumerate()
            .find(|(k, c)| c.is_empty() || columns[..*k].contains(c))
        {
            return Err(fail(format!(
                "header: column {} ('{c}') is empty or repeated",
                k + 1
            )));
        }
        let mut series = Series::new(columns);
        for (index, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != series.columns.len() {
                return Err(fail(format!(
                    "line {}: {} cells for {} columns",
                    index + 1,
                    cells.len(),
                    series.columns.len()
                )));
            }
            let row = cells
                .iter()
                .zip(&series.columns)
                .map(|(cell, column)| {
                    if cell.is_empty() {
                        return Ok(f64::NAN);
                    }
                    cell.parse::<f64>().map_err(|_| {
                        fail(format!(
                            "line {}, column {column}: '{cell}' is not a number",
                            index + 1
                        ))
                    })
                })
                .collect::<Result<Vec<f64>, _>>()?;
            series.rows.push(row);
        }
        Ok(series)
    }

    /// Reads a run's CSV file (see [`Series::parse_csv`]).
    pub fn read_csv(path: &Path) -> Result<Series, SeriesError> {
        let text = std::fs::read_to_string(path).map_err(|source| SeriesError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse_csv(&text, &path.display().to_string())
    }

    /// CSV text: a header, then rows with 6 decimals; a value that does not apply (NaN) is empty.
    pub fn to_csv(&self) -> String {
        let mut out = self.columns.join(",");
        out.push('\n');
        for row in &self.rows {
            let cells: Vec<String> = row
                .iter()
                .map(|v| {
                    if v.is_finite() {
                        format!("{v:.6}")
                    } else {
                        String::new()
                    }
                })
                .collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_carries_its_unit_and_names_are_unique() {
        let mut names: Vec<&str> = ACTUATOR_SERIES.iter().map(|q| q.name).collect();
        for q in ACTUATOR_SERIES {
            let suffix = match q.unit {
                "deg" => "_deg",
                "g" => "_g",
                "kPa" => "_kpa",
                "N m" => "_nm",
                "dm3/min" => "_dm3_min",
                "s" => "_s",
                "1" => "_confidence",
                other => panic!("unit {other} of {} has no suffix rule", q.name),
            };
            assert!(q.name.ends_with(suffix), "{} in {}", q.name, q.unit);
        }
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), ACTUATOR_SERIES.len());
    }

    #[test]
    fn each_quantity_sits_in_its_panel_everywhere_and_the_figure_draws_only_csv_columns() {
        for q in ACTUATOR_SERIES {
            // A CSV-only figure without a unit (a confidence) sits beside its panel's series.
            let plotted = q.recorded.is_some() || q.figured.is_some();
            assert!(q.unit == q.panel.unit() || !plotted, "{}", q.name);
            if let Some(r) = q.recorded {
                let first = r.path.split('/').next().unwrap_or_default();
                assert_eq!(first, q.panel.key(), "{} is recorded at {}", q.name, r.path);
            }
            // The figure is drawn from the CSV's series.
            assert!(
                q.figured.is_none() || q.csv,
                "{} is figured but not in the CSV",
                q.name
            );
        }
    }

    #[test]
    fn the_csv_reads_back_and_bad_text_is_refused_by_line_and_column() {
        let mut series = Series::new(vec!["time_s".into(), "knee_angle_deg".into()]);
        series.push(&[0.0, 40.25]).unwrap();
        series.push(&[0.002, f64::NAN]).unwrap();
        let back = Series::parse_csv(&series.to_csv(), "run.csv").unwrap();
        assert_eq!(back.columns(), series.columns());
        assert_eq!(back.column("time_s"), Some(vec![0.0, 0.002]));
        let angle = back.column("knee_angle_deg").unwrap();
        assert_eq!(angle[0], 40.25);
        assert!(angle[1].is_nan(), "an empty cell does not apply");
        for (text, expected) in [
            ("", "run.csv: no header line"),
            (
                "a,b,a\n1,2,3\n",
                "run.csv: header: column 3 ('a') is empty or repeated",
            ),
            ("a,b\n1,2\n3\n", "run.csv: line 3: 1 cells for 2 columns"),
            (
                "a,b\n1,x\n",
                "run.csv: line 2, column b: 'x' is not a number",
            ),
        ] {
            let err = Series::parse_csv(text, "run.csv").unwrap_err();
            assert_eq!(err.to_string(), expected);
        }
    }

    #[test]
    fn a_row_follows_the_columns_and_a_short_row_is_refused() {
        let frames = [
            ActuatorFrame {
                angle_deg: 1.5,
                ..ActuatorFrame::default()
            },
            ActuatorFrame {
                angle_deg: 2.5,
                ..ActuatorFrame::default()
            },
        ];
        let joints = ["knee".to_string(), "ankle".to_string()];
        let columns = columns(&joints, &["hip".to_string()]);
        let mut series = Series::new(columns.clone());
        let mut r = Vec::new();
        row(0.25, &frames, &[0.5, 7.0, 0.0, 0.25], &mut r);
        series.push(&r).unwrap();
        assert_eq!(series.column("time_s"), Some(vec![0.25]));
        assert_eq!(series.column("knee_angle_deg"), Some(vec![1.5]));
        assert_eq!(series.column("ankle_angle_deg"), Some(vec![2.5]));
        assert_eq!(series.column("hip_q_rad"), Some(vec![0.5]));
        assert_eq!(series.column("hip_wearer_torque_nm"), Some(vec![7.0]));
        assert_eq!(series.column("hip_device_torque_nm"), Some(vec![0.0]));
        assert_eq!(series.column("hip_intent_q_rad"), Some(vec![0.25]));
        assert_eq!(series.push(&r[1..]), Err(columns.len() - 1));
    }
}
