//! The bench-log CSV schema: one row per sample, unit-suffixed columns.
//!
//! | column | meaning |
//! |---|---|
//! | `time_s` | sample time, strictly increasing |
//! | `flow_dm3_s` | flow into the actuator at line pressure (negative: drawn out) |
//! | `p_gauge_kpa` | actuator pressure above atmosphere |
//! | `p_atm_kpa` | barometer reading |
//! | `temp_c` | air temperature at the actuator inlet |
//! | `angle_deg` | bending angle from the lever's angle meter |
//! | `torque_nm` | torque from the rope's tension meter |
//! | `mass_g` | air mass integrated from the columns above with Eq. 5 (derived) |
//!
//! Reading accepts the columns in any order and ignores extra ones; it rejects a missing
//! column, a cell that is not a finite number, time that does not increase, and values outside
//! physical bounds ([`BOUNDS`]), naming the line and the column.

use softleg_units::convert::{celsius_to_kelvin, dm3_to_m3, kpa_to_pa};
use std::fmt::Write as _;
use std::path::Path;

use crate::BenchError;

/// One sample of a bench log, in the log's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchRow {
    /// Sample time.
    pub time_s: f64,
    /// Flow into the actuator at line pressure.
    pub flow_dm3_s: f64,
    /// Gauge pressure.
    pub p_gauge_kpa: f64,
    /// Atmospheric pressure.
    pub p_atm_kpa: f64,
    /// Air temperature.
    pub temp_c: f64,
    /// Bending angle.
    pub angle_deg: f64,
    /// Output torque.
    pub torque_nm: f64,
    /// Air mass (integrated).
    pub mass_g: f64,
}

/// The columns, in the order they are written, with the decimals they are written with.
pub const COLUMNS: [(&str, usize); 8] = [
    ("time_s", 3),
    ("flow_dm3_s", 5),
    ("p_gauge_kpa", 3),
    ("p_atm_kpa", 3),
    ("temp_c", 3),
    ("angle_deg", 3),
    ("torque_nm", 3),
    ("mass_g", 6),
];

/// Physical bounds a reading must lie in (inclusive), per column. Gauge pressure must also stay
/// above minus the row's atmospheric pressure (no absolute pressure below vacuum).
pub const BOUNDS: [(&str, f64, f64); 8] = [
    ("time_s", 0.0, 1e7),
    ("flow_dm3_s", -50.0, 50.0),
    ("p_gauge_kpa", -120.0, 1000.0),
    ("p_atm_kpa", 30.0, 120.0),
    ("temp_c", -50.0, 150.0),
    ("angle_deg", -360.0, 360.0),
    ("torque_nm", -1000.0, 1000.0),
    ("mass_g", 0.0, 1000.0),
];

impl BenchRow {
    /// This row's pneumatic readings in SI, as the air-mass integrator takes them.
    pub fn flow_sample(&self) -> softleg_pneumatics::FlowSample {
        softleg_pneumatics::FlowSample {
            time_s: self.time_s,
            flow_m3_s: dm3_to_m3(self.flow_dm3_s),
            p_gauge_pa: kpa_to_pa(self.p_gauge_kpa),
            p_atm_pa: kpa_to_pa(self.p_atm_kpa),
            temp_k: celsius_to_kelvin(self.temp_c),
        }
    }

    fn values(&self) -> [f64; 8] {
        [
            self.time_s,
            self.flow_dm3_s,
            self.p_gauge_kpa,
            self.p_atm_kpa,
            self.temp_c,
            self.angle_deg,
            self.torque_nm,
            self.mass_g,
        ]
    }

    fn from_values(v: [f64; 8]) -> Self {
        BenchRow {
            time_s: v[0],
            flow_dm3_s: v[1],
            p_gauge_kpa: v[2],
            p_atm_kpa: v[3],
            temp_c: v[4],
            angle_deg: v[5],
            torque_nm: v[6],
            mass_g: v[7],
        }
    }
}

/// A whole bench log.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BenchLog {
    /// The samples, in time order.
    pub rows: Vec<BenchRow>,
}

impl BenchLog {
    /// The log as CSV text: a header line, then one line per row with fixed decimals, so the
    /// same log always gives the same bytes.
    pub fn to_csv_string(&self) -> String {
        let mut out = String::with_capacity(80 * (self.rows.len() + 1));
        let header: Vec<&str> = COLUMNS.iter().map(|(name, _)| *name).collect();
        out.push_str(&header.join(","));
        out.push('\n');
        for row in &self.rows {
            for (k, (value, (_, decimals))) in row.values().iter().zip(COLUMNS).enumerate() {
                if k > 0 {
                    out.push(',');
                }
                // Writing to a String cannot fail.
                let _ = write!(out, "{value:.decimals$}");
            }
            out.push('\n');
        }
        out
    }

    /// Writes the log to `path`.
    pub fn write_csv(&self, path: &Path) -> Result<(), BenchError> {
        std::fs::write(path, self.to_csv_string()).map_err(|source| BenchError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Reads and validates a log file.
    pub fn read_csv(path: &Path) -> Result<Self, BenchError> {
        let text = std::fs::read_to_string(path).map_err(|source| BenchError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse_csv(&text, &path.display().to_string())
    }

    /// Parses and validates CSV text; `name` labels the errors (a file name).
    pub fn parse_csv(text: &str, name: &str) -> Result<Self, BenchError> {
        let fail = |message: String| BenchError::Log {
            path: name.to_string(),
            message,
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .flexible(false)
            .from_reader(text.as_bytes());
        let headers = reader
            .headers()
            .map_err(|e| fail(format!("cannot read the header line: {e}")))?
            .clone();
        let mut index = [0usize; 8];
        for (k, (column, _)) in COLUMNS.iter().enumerate() {
            index[k] = headers.iter().position(|h| h == *column).ok_or_else(|| {
                fail(format!(
                    "missing column {column} (the header line has: {})",
                    headers.iter().collect::<Vec<_>>().join(",")
                ))
            })?;
        }
        let mut rows = Vec::new();
        let mut previous: Option<(f64, u64)> = None;
        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map_or(0, |p| p.line());
                fail(format!("line {line}: {e}"))
            })?;
            let line = record.position().map_or(0, |p| p.line());
            let mut values = [0.0; 8];
            for (k, (column, _)) in COLUMNS.iter().enumerate() {
                let cell = record.get(index[k]).unwrap_or("");
                let value: f64 = cell.parse().map_err(|_| {
                    fail(format!(
                        "line {line}, column {column}: '{cell}' is not a number"
                    ))
                })?;
                if !value.is_finite() {
                    return Err(fail(format!(
                        "line {line}, column {column}: '{cell}' is not a finite number"
                    )));
                }
                let (_, lo, hi) = BOUNDS[k];
                if value < lo || value > hi {
                    return Err(fail(format!(
                        "line {line}, column {column}: {value} is outside the physical bounds [{lo}, {hi}]"
                    )));
                }
                values[k] = value;
            }
            let row = BenchRow::from_values(values);
            if row.p_gauge_kpa + row.p_atm_kpa <= 0.0 {
                return Err(fail(format!(
                    "line {line}, column p_gauge_kpa: {} kPa gauge is below vacuum at {} kPa atmospheric",
                    row.p_gauge_kpa, row.p_atm_kpa
                )));
            }
            if let Some((previous_s, previous_line)) = previous
                && row.time_s <= previous_s
            {
                return Err(fail(format!(
                    "line {line}, column time_s: {} does not increase (line {previous_line} has {previous_s})",
                    row.time_s
                )));
            }
            previous = Some((row.time_s, line));
            rows.push(row);
        }
        if rows.is_empty() {
            return Err(fail("no data rows after the header".into()));
        }
        Ok(BenchLog { rows })
    }
}
