//! The quantities of a bench log a net takes or gives, and the trends between them: the words
//! both the paper's nets and their evaluation are written in.

use serde::Serialize;
use softleg_bench::BenchRow;

/// A quantity of the bench log a net can take or give.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Air mass, g.
    Mass,
    /// Bending angle, deg.
    Angle,
    /// Gauge pressure, kPa.
    Pressure,
    /// Torque, N m.
    Torque,
    /// Air temperature, °C.
    Temperature,
}

impl Quantity {
    /// Column name (with unit suffix) and unit.
    pub fn name_unit(self) -> (&'static str, &'static str) {
        match self {
            Quantity::Mass => ("mass_g", "g"),
            Quantity::Angle => ("angle_deg", "deg"),
            Quantity::Pressure => ("pressure_kpa", "kPa"),
            Quantity::Torque => ("torque_nm", "N m"),
            Quantity::Temperature => ("temp_c", "°C"),
        }
    }
    /// Its value in a bench-log row.
    pub fn of(self, row: &BenchRow) -> f64 {
        match self {
            Quantity::Mass => row.mass_g,
            Quantity::Angle => row.angle_deg,
            Quantity::Pressure => row.p_gauge_kpa,
            Quantity::Torque => row.torque_nm,
            Quantity::Temperature => row.temp_c,
        }
    }

    /// The quantity a signal name stands for (`mass_g`, `angle_deg`, `pressure_kpa`,
    /// `torque_nm`, `temp_c`).
    pub fn from_name(name: &str) -> Option<Quantity> {
        [
            Quantity::Mass,
            Quantity::Angle,
            Quantity::Pressure,
            Quantity::Torque,
            Quantity::Temperature,
        ]
        .into_iter()
        .find(|q| q.name_unit().0 == name)
    }
}

/// The direction a fitted function should move in: output `output` against input `input`,
/// the others held fixed. Every trend the surrogate physics implies is listed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Trend {
    /// Output.
    pub output: Quantity,
    /// Input varied.
    pub input: Quantity,
    /// +1: rises with the input; -1: falls.
    pub sign: i8,
}
