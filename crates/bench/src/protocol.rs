//! Bench protocols made of segments: the envelope a leg visits, not only the paper's holds.
//!
//! The paper's protocol ([`crate::BenchConfig`] without segments) holds a few angles and
//! inflates each to the top of its confidence box. A leg does more: a descending squat opens
//! the bag at a held mass (high mass at low, even sub-atmospheric, pressure), the valve runs at
//! any rate up to its limit, the air warms and cools, and the bag is inflated up to its relief
//! cap. A segment protocol describes a session as a list of [`Segment`]s, run in order:
//!
//! * [`Segment::Hold`]: the lever held at one angle; the bag equalised to the atmosphere,
//!   inflated at a set line flow to a gauge pressure (by default the relief cap), rested with
//!   the valve shut (the thermal transient), and vented back to zero gauge;
//! * [`Segment::Sweep`]: the valve shut at a held mass while the lever moves between two
//!   angles (the descents and rises of a squat);
//! * [`Segment::Rest`]: nothing moves; the air relaxes to room temperature;
//! * [`Segment::Replay`]: the lever and the valve follow a joint's angle and air mass from a
//!   softleg run CSV (a load-following segment: the brake replays what the leg did).
//!
//! Between segments the lever moves to the next start angle with the valve shut at
//! `lever_rate_deg_s`. Every row is held under the relief cap: where a state would exceed
//! `cap_kpa` the bench's relief valve lets the excess out (the target mass is cut to the cap's
//! mass at that angle). The schedule is built from the true model at room temperature; the
//! plant then steps through it with the thermal transient (see [`crate::bench`]).

use serde::{Deserialize, Serialize};
use std::num::NonZeroUsize;

use softleg_pneumatics::gas::density_kg_m3;
use softleg_units::convert::{dm3_min_to_m3_s, dm3_to_m3, g_to_kg, kpa_to_pa};
use softleg_units::{BendingDeg, NonNegative, Positive};

use crate::BenchError;
use crate::actuator::{Actuator, GasConditions};

/// The largest number of rows a protocol may make (a guard against a rate of zero in effect:
/// 10^6 rows is 14 hours at 0.05 s).
pub const MAX_ROWS: usize = 1_000_000;

/// One part of a segment protocol. In a protocol file each is a `[[segments]]` table with one
/// key naming the variant and holding its fields:
///
/// ```toml
/// [[segments]]
/// hold = { angle_deg = 40, inflate_dm3_min = 35, vent_dm3_min = 70, rest_s = 1 }
/// [[segments]]
/// sweep = { from_deg = 60, to_deg = 180, rate_deg_s = 30, mass_g = 3.5 }
/// [[segments]]
/// stroke = { angle_deg = 40, volume_dm3 = 1.0, duration_s = 2 }
/// [[segments]]
/// rest = { duration_s = 2 }
/// [[segments]]
/// replay = { csv = "out/squat_cycles_45kg.csv", actuator = "knee", every = 2 }
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Segment {
    /// The lever held at `angle_deg`: equalise to zero gauge, inflate at `inflate_dm3_min`
    /// (line flow) to `to_kpa` (default: the protocol's `cap_kpa`), rest `rest_s` with the
    /// valve shut, vent at `vent_dm3_min` to zero gauge.
    Hold {
        /// The held bending angle.
        angle_deg: BendingDeg,
        /// Inflation flow at line pressure, dm^3/min.
        inflate_dm3_min: Positive,
        /// Venting flow at line pressure, dm^3/min.
        vent_dm3_min: Positive,
        /// Gauge pressure at the top of the inflation (default: the relief cap).
        #[serde(default)]
        to_kpa: Option<Positive>,
        /// Rest at the top with the valve shut.
        #[serde(default)]
        rest_s: NonNegative,
    },
    /// The valve shut at a held mass while the lever moves from `from_deg` to `to_deg` at
    /// `rate_deg_s`. With `mass_g`, the valve first brings the bag to zero gauge at `from_deg`
    /// and then fills it to that mass (both at `fill_dm3_min`).
    Sweep {
        /// Start angle.
        from_deg: BendingDeg,
        /// End angle.
        to_deg: BendingDeg,
        /// Lever speed.
        rate_deg_s: Positive,
        /// The held mass (default: whatever the bag holds when the sweep starts).
        #[serde(default)]
        mass_g: Option<Positive>,
        /// Line flow that sets `mass_g`, dm^3/min.
        #[serde(default = "default_fill_dm3_min")]
        fill_dm3_min: Positive,
    },
    /// A calibration syringe: with the lever at `angle_deg` and the bag brought to zero gauge
    /// (an anchor), `volume_dm3` of room air (at the true atmosphere and room temperature) is
    /// pushed through the flow meter into the bag over `duration_s`: a known mass step.
    Stroke {
        /// The held bending angle.
        angle_deg: BendingDeg,
        /// The syringe's volume at room conditions, dm^3.
        volume_dm3: Positive,
        /// How long the stroke takes.
        duration_s: Positive,
    },
    /// Nothing moves for `duration_s`.
    Rest {
        /// How long.
        duration_s: Positive,
    },
    /// The lever and the valve follow `actuator`'s true angle (`{actuator}_angle_deg`) and air
    /// mass (`{actuator}_mass_g`) from a softleg run CSV, one bench row per `every` CSV rows.
    /// A relative path is read from the directory the protocol is run in (`softleg bench`
    /// resolves it against the protocol file's directory).
    Replay {
        /// The run CSV.
        csv: String,
        /// The actuator's name in the CSV's columns (`knee`, `ankle`, `hip`, ...).
        actuator: String,
        /// CSV rows per bench row.
        #[serde(default = "default_every")]
        every: NonZeroUsize,
    },
}

fn default_fill_dm3_min() -> Positive {
    Positive::constant(70.0)
}

fn default_every() -> NonZeroUsize {
    NonZeroUsize::MIN
}

/// What a segment protocol shares: the relief cap and the lever's speed between segments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduleLimits {
    /// Sample period, s.
    pub period_s: f64,
    /// The bench's relief cap, Pa gauge.
    pub cap_pa: f64,
    /// Lever speed between segments, rad/s.
    pub lever_rate_rad_s: f64,
}

/// A (lever angle, delivered mass) per row, built from the true model at room temperature.
pub struct Scheduler<'a> {
    actuator: &'a Actuator,
    gas: GasConditions,
    limits: ScheduleLimits,
    /// The rows so far: (angle, rad; mass, kg).
    pub rows: Vec<(f64, f64)>,
    /// Rows at which the bag is vented at a held angle with the valve shut (each hold's start,
    /// and each sweep's that sets its mass):
    /// where a lab re-zeroes its gauge and flow meter and restarts the integrated mass at the
    /// bag's known vented mass.
    pub anchors: Vec<usize>,
}

impl<'a> Scheduler<'a> {
    /// A schedule that opens with the vented bag (zero gauge) at `start_rad`.
    pub fn new(
        actuator: &'a Actuator,
        gas: GasConditions,
        limits: ScheduleLimits,
        start_rad: f64,
    ) -> Self {
        let mass_kg = actuator.mass_kg(start_rad, 0.0, gas);
        Scheduler {
            actuator,
            gas,
            limits,
            rows: vec![(start_rad, mass_kg)],
            anchors: Vec::new(),
        }
    }

    fn last(&self) -> (f64, f64) {
        // The schedule opens with a row and only grows.
        self.rows.last().copied().unwrap_or((1.0, 0.0))
    }

    fn push(&mut self, angle_rad: f64, mass_kg: f64) -> Result<(), BenchError> {
        if self.rows.len() >= MAX_ROWS {
            return Err(BenchError::TooManyRows { limit: MAX_ROWS });
        }
        let cap_kg = self
            .actuator
            .mass_kg(angle_rad, self.limits.cap_pa, self.gas);
        self.rows.push((angle_rad, mass_kg.min(cap_kg)));
        Ok(())
    }

    /// The line density of `mass_kg` in the bag at `angle_rad`, at room temperature.
    fn density_at(&self, angle_rad: f64, mass_kg: f64) -> Result<f64, BenchError> {
        let p_pa = self
            .actuator
            .state(mass_kg, angle_rad, self.gas)?
            .p_gauge_pa;
        Ok(density_kg_m3(p_pa + self.gas.p_atm_pa, self.gas.temp_k))
    }

    /// One period's step from `mass_kg` toward `target_kg` at `mass_flow_kg_s`, not past it.
    fn toward(&self, mass_kg: f64, target_kg: f64, mass_flow_kg_s: f64) -> f64 {
        let step_kg = mass_flow_kg_s * self.limits.period_s;
        if target_kg > mass_kg {
            (mass_kg + step_kg).min(target_kg)
        } else {
            (mass_kg - step_kg).max(target_kg)
        }
    }

    /// Moves the lever to `to_rad` at `rate_rad_s` with the valve shut.
    pub fn move_lever(&mut self, to_rad: f64, rate_rad_s: f64) -> Result<(), BenchError> {
        let (from_rad, mass_kg) = self.last();
        let step = rate_rad_s * self.limits.period_s;
        let n = ((to_rad - from_rad).abs() / step).ceil() as usize;
        for j in 1..=n {
            let angle = from_rad + (to_rad - from_rad) * j as f64 / n as f64;
            // The relief cap may have cut the mass on the way: carry the row's own mass.
            let held = self.last().1.min(mass_kg);
            self.push(angle, held)?;
        }
        Ok(())
    }

    /// Fills or vents at the last row's angle to `target_kg` at `flow_m3_s` of line flow.
    pub fn flow_to(&mut self, target_kg: f64, flow_m3_s: f64) -> Result<(), BenchError> {
        let (angle_rad, _) = self.last();
        loop {
            let (_, mass_kg) = self.last();
            if (mass_kg - target_kg).abs() <= 1e-12 {
                return Ok(());
            }
            // The step at the mean of the start's and the predicted end's line density, so
            // that the meter sees the set flow over the period.
            let rho_start = self.density_at(angle_rad, mass_kg)?;
            let predicted = self.toward(mass_kg, target_kg, rho_start * flow_m3_s);
            let rho_end = self.density_at(angle_rad, predicted)?;
            let next = self.toward(mass_kg, target_kg, 0.5 * (rho_start + rho_end) * flow_m3_s);
            self.push(angle_rad, next)?;
            if self.last().1 < next {
                // The relief cap holds the bag below the target.
                return Ok(());
            }
        }
    }

    /// `rows` more rows of the last state.
    pub fn rest(&mut self, rows: usize) -> Result<(), BenchError> {
        let (angle_rad, mass_kg) = self.last();
        for _ in 0..rows {
            self.push(angle_rad, mass_kg)?;
        }
        Ok(())
    }

    /// The lever to `angle_rad` (valve shut), then the bag to zero gauge at `flow_m3_s`: a
    /// known state, marked as an anchor. Returns the vented mass.
    fn vent_at(&mut self, angle_rad: f64, flow_m3_s: f64) -> Result<f64, BenchError> {
        self.move_lever(angle_rad, self.limits.lever_rate_rad_s)?;
        let vented_kg = self.actuator.mass_kg(angle_rad, 0.0, self.gas);
        self.flow_to(vented_kg, flow_m3_s)?;
        self.anchors.push(self.rows.len() - 1);
        Ok(vented_kg)
    }

    /// Rows for `duration_s` at the sample period, rounded (zero for a duration under half a
    /// period; the stroke asks for at least one itself).
    fn rows_for(&self, duration_s: f64) -> usize {
        (duration_s / self.limits.period_s).round() as usize
    }

    /// The segment's rows, the lever moving to its start first.
    pub fn segment(&mut self, segment: &Segment, replay: &[(f64, f64)]) -> Result<(), BenchError> {
        let full_flow = dm3_min_to_m3_s(default_fill_dm3_min().get());
        match segment {
            Segment::Hold {
                angle_deg,
                inflate_dm3_min,
                vent_dm3_min,
                to_kpa,
                rest_s,
            } => {
                let angle = angle_deg.get().to_radians();
                let vent = dm3_min_to_m3_s(vent_dm3_min.get());
                let vented_kg = self.vent_at(angle, vent)?;
                let top_pa = to_kpa.map_or(self.limits.cap_pa, |p| kpa_to_pa(p.get()));
                let top_kg = self
                    .actuator
                    .mass_kg(angle, top_pa.min(self.limits.cap_pa), self.gas);
                self.flow_to(top_kg, dm3_min_to_m3_s(inflate_dm3_min.get()))?;
                self.rest(self.rows_for(rest_s.get()))?;
                self.flow_to(vented_kg, vent)
            }
            Segment::Sweep {
                from_deg,
                to_deg,
                rate_deg_s,
                mass_g,
                fill_dm3_min,
            } => {
                let from = from_deg.get().to_radians();
                self.move_lever(from, self.limits.lever_rate_rad_s)?;
                if let Some(m) = mass_g {
                    let fill = dm3_min_to_m3_s(fill_dm3_min.get());
                    self.vent_at(from, fill)?;
                    self.flow_to(g_to_kg(m.get()), fill)?;
                }
                self.move_lever(to_deg.get().to_radians(), rate_deg_s.get().to_radians())
            }
            Segment::Stroke {
                angle_deg,
                volume_dm3,
                duration_s,
            } => {
                let angle = angle_deg.get().to_radians();
                let start_kg = self.vent_at(angle, full_flow)?;
                let step_kg =
                    density_kg_m3(self.gas.p_atm_pa, self.gas.temp_k) * dm3_to_m3(volume_dm3.get());
                let rows = self.rows_for(duration_s.get()).max(1);
                for j in 1..=rows {
                    self.push(angle, start_kg + step_kg * j as f64 / rows as f64)?;
                }
                Ok(())
            }
            Segment::Rest { duration_s } => self.rest(self.rows_for(duration_s.get())),
            Segment::Replay { .. } => {
                let Some(&(a0, m0)) = replay.first() else {
                    return Ok(());
                };
                self.move_lever(a0, self.limits.lever_rate_rad_s)?;
                self.flow_to(m0, full_flow)?;
                for &(angle, mass) in &replay[1..] {
                    self.push(angle, mass)?;
                }
                Ok(())
            }
        }
    }
}

/// The angle a segment starts at (the session opens vented at the first one's).
pub fn start_angle_rad(segment: &Segment, replay: &[(f64, f64)]) -> f64 {
    match segment {
        Segment::Hold { angle_deg, .. } | Segment::Stroke { angle_deg, .. } => {
            angle_deg.get().to_radians()
        }
        Segment::Sweep { from_deg, .. } => from_deg.get().to_radians(),
        Segment::Rest { .. } => std::f64::consts::FRAC_PI_2,
        Segment::Replay { .. } => replay.first().map_or(std::f64::consts::FRAC_PI_2, |r| r.0),
    }
}

/// Reads a replay segment's (angle, rad; mass, kg) rows from a softleg run CSV: the columns
/// `{actuator}_angle_deg` and `{actuator}_mass_g`, every `every`-th row.
pub fn read_replay(
    csv: &str,
    actuator: &str,
    every: NonZeroUsize,
) -> Result<Vec<(f64, f64)>, BenchError> {
    let replay_error = |message: String| BenchError::Replay {
        path: csv.to_string(),
        message,
    };
    let text = std::fs::read_to_string(csv).map_err(|source| BenchError::Io {
        path: csv.to_string(),
        source,
    })?;
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| replay_error(format!("header: {e}")))?
        .clone();
    let column = |name: String| {
        headers.iter().position(|h| h == name).ok_or_else(|| {
            replay_error(format!(
                "no column {name} (is '{actuator}' an actuator of that run?)"
            ))
        })
    };
    let angle_col = column(format!("{actuator}_angle_deg"))?;
    let mass_col = column(format!("{actuator}_mass_g"))?;
    let mut rows = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let line = k + 2;
        let record = record.map_err(|e| replay_error(format!("line {line}: {e}")))?;
        if k % every.get() != 0 {
            continue;
        }
        let cell = |c: usize, name: &str| -> Result<f64, BenchError> {
            record
                .get(c)
                .and_then(|s| s.trim().parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    replay_error(format!(
                        "line {line}: {actuator}_{name} is not a finite number"
                    ))
                })
        };
        let angle_deg = cell(angle_col, "angle_deg")?;
        let mass_g = cell(mass_col, "mass_g")?;
        if !(angle_deg > 0.0 && angle_deg <= 180.0) || mass_g <= 0.0 {
            return Err(replay_error(format!(
                "line {line}: {angle_deg} deg, {mass_g} g is outside the actuator model ((0, 180] deg, above 0 g)"
            )));
        }
        rows.push((angle_deg.to_radians(), g_to_kg(mass_g)));
    }
    if rows.is_empty() {
        return Err(replay_error("no rows".to_string()));
    }
    Ok(rows)
}
