//! The valve's dead time: how long a command takes to show as flow, by flow direction, with the
//! bag's gauge pressure, and at a base the run may step on a schedule.
//!
//! A command issued at `t` takes effect at `t + d`, where `d` is [`DeadTimeModel::dead_time_s`]
//! for the command's direction at the pressure the box last read. No command overtakes one
//! issued before it: when the dead time shrinks, a new command takes effect no earlier than the
//! one before it ([`no_overtaking`]), and the earlier one then lasts no time at all. The dead
//! time is the line's transport of the command (the spool's travel, the line's fill), not a
//! volume of air kept in the line: what the valve delivers is counted once, at the bag, by the
//! actuator's air ledger, and the flow meter reads the same delivered flow.

use softleg_units::NonNegative;

/// The longest dead time the model gives, s: a pressure slope or a schedule cannot push it past
/// this (a valve that takes longer is a broken one, [`crate::fault::ValveFault::DeadTime`]).
pub const MAX_DEAD_TIME_S: f64 = 2.0;

/// Which way a command moves air.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlowDirection {
    /// Into the bag (a positive flow).
    Inflate,
    /// Out of it (a negative flow).
    Vent,
}

impl FlowDirection {
    /// The direction of a flow; a zero flow (the valve shut) has the direction of the flow it
    /// stops, `previous`.
    pub fn of(flow_m3_s: f64, previous: FlowDirection) -> FlowDirection {
        if flow_m3_s > 0.0 {
            FlowDirection::Inflate
        } else if flow_m3_s < 0.0 {
            FlowDirection::Vent
        } else {
            previous
        }
    }
}

/// One dead time per flow direction, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadTimes {
    /// Inflating.
    pub inflate_s: f64,
    /// Venting.
    pub vent_s: f64,
}

impl DeadTimes {
    /// The same dead time both ways.
    pub const fn both(delay_s: f64) -> DeadTimes {
        DeadTimes {
            inflate_s: delay_s,
            vent_s: delay_s,
        }
    }

    /// The dead time of a direction.
    pub fn of(&self, direction: FlowDirection) -> f64 {
        match direction {
            FlowDirection::Inflate => self.inflate_s,
            FlowDirection::Vent => self.vent_s,
        }
    }
}

/// How the dead time varies. The default is the paper's fixed 0.2 s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadTimeModel {
    /// Inflating, at zero gauge pressure, s (the paper: 0.2).
    pub inflate_s: NonNegative,
    /// Venting, at zero gauge pressure, s; `None`: the same as inflating.
    pub vent_s: Option<NonNegative>,
    /// Change of both per kPa of the bag's gauge pressure, s/kPa (signed; 0: none).
    pub per_kpa_s: f64,
}

impl Default for DeadTimeModel {
    fn default() -> Self {
        DeadTimeModel::fixed(NonNegative::constant(0.2))
    }
}

impl DeadTimeModel {
    /// The same dead time at every pressure, both ways.
    pub const fn fixed(delay_s: NonNegative) -> DeadTimeModel {
        DeadTimeModel {
            inflate_s: delay_s,
            vent_s: None,
            per_kpa_s: 0.0,
        }
    }

    /// Whether it is one fixed dead time (both ways, at every pressure).
    pub fn is_fixed(&self) -> bool {
        self.per_kpa_s == 0.0 && self.vent_s.is_none_or(|v| v == self.inflate_s)
    }

    /// The model with its base moved to `inflate_s` (a schedule's step): venting keeps its
    /// difference from inflating.
    pub fn with_base(&self, inflate_s: NonNegative) -> DeadTimeModel {
        let vent_s = self.vent_s.map(|v| {
            NonNegative::new((inflate_s.get() + v.get() - self.inflate_s.get()).max(0.0))
                .unwrap_or(NonNegative::ZERO)
        });
        DeadTimeModel {
            inflate_s,
            vent_s,
            per_kpa_s: self.per_kpa_s,
        }
    }

    /// The dead time of a command in `direction` with the bag at `p_gauge_pa`, s, within
    /// `0..=MAX_DEAD_TIME_S`.
    pub fn dead_time_s(&self, direction: FlowDirection, p_gauge_pa: f64) -> f64 {
        let base = match direction {
            FlowDirection::Inflate => self.inflate_s.get(),
            FlowDirection::Vent => self.vent_s.unwrap_or(self.inflate_s).get(),
        };
        if self.per_kpa_s == 0.0 {
            return base;
        }
        let p_kpa = if p_gauge_pa.is_finite() {
            p_gauge_pa / 1000.0
        } else {
            0.0
        };
        (base + self.per_kpa_s * p_kpa).clamp(0.0, MAX_DEAD_TIME_S)
    }

    /// Both directions' dead times at `p_gauge_pa`.
    pub fn dead_times(&self, p_gauge_pa: f64) -> DeadTimes {
        DeadTimes {
            inflate_s: self.dead_time_s(FlowDirection::Inflate, p_gauge_pa),
            vent_s: self.dead_time_s(FlowDirection::Vent, p_gauge_pa),
        }
    }
}

/// When a command issued at `time_s` with dead time `delay_s` takes effect, given that the
/// command before it takes effect at `previous_s`: never before it.
pub fn no_overtaking(time_s: f64, delay_s: f64, previous_s: Option<f64>) -> f64 {
    let due = time_s + delay_s;
    previous_s.map_or(due, |p| due.max(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dead_time_follows_direction_pressure_and_base() {
        let m = DeadTimeModel {
            inflate_s: NonNegative::constant(0.2),
            vent_s: Some(NonNegative::constant(0.3)),
            per_kpa_s: 0.001,
        };
        assert!(!m.is_fixed());
        assert!((m.dead_time_s(FlowDirection::Inflate, 50_000.0) - 0.25).abs() < 1e-15);
        assert!((m.dead_time_s(FlowDirection::Vent, 0.0) - 0.3).abs() < 1e-15);
        // A schedule's step moves both, venting keeping its 0.1 s more.
        let stepped = m.with_base(NonNegative::constant(0.35));
        assert!((stepped.dead_time_s(FlowDirection::Vent, 0.0) - 0.45).abs() < 1e-12);
        // Held within its range.
        let steep = DeadTimeModel {
            per_kpa_s: -1.0,
            ..m
        };
        assert_eq!(steep.dead_time_s(FlowDirection::Inflate, 10_000.0), 0.0);
        assert!(DeadTimeModel::default().is_fixed());
        assert_eq!(
            FlowDirection::of(0.0, FlowDirection::Vent),
            FlowDirection::Vent
        );
        assert_eq!(no_overtaking(1.0, 0.1, Some(1.25)), 1.25);
        assert_eq!(no_overtaking(1.0, 0.3, Some(1.25)), 1.3);
    }
}
