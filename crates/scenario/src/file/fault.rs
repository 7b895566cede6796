//! `[[faults]]` (what breaks, where, when, how much) and `[safety]` (what the control box does
//! when it finds a fault).

use serde::{Deserialize, Serialize};
use softleg_units::{Finite, NonNegative, Positive};

/// What breaks. Each kind has one size (or none), with a default; see [`FaultSpec`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultKind {
    /// The flow meter holds its last reading.
    FlowStuck,
    /// The flow meter reads zero.
    FlowZero,
    /// The flow meter's offset steps by `offset_dm3_min` (default 10, twenty times its class's
    /// offset bound and twice the residual's band at the valve's full flow).
    FlowOffset,
    /// The flow meter's gain steps by `gain` (default +0.3, ten times its class).
    FlowGain,
    /// Spikes of `spike_dm3_min` (default 30) on one reading every `every_s` (default 0.5).
    FlowSpikes,
    /// The gauge holds its last reading.
    GaugeStuck,
    /// The gauge's offset steps by `offset_kpa` (default 20: twenty times its class's offset
    /// bound, and over the pressure-bend threshold, 12 kPa plus up to 5 kPa at full inflow,
    /// under which a step goes unseen).
    GaugeOffset,
    /// Spikes of `spike_kpa` (default 20) on one reading every `every_s` (default 0.5).
    GaugeSpikes,
    /// The thermistor holds its last reading. The leg's estimator assumes a fixed gas
    /// temperature (the simulated gas is isothermal) and reads none: this fault changes nothing,
    /// and the runs say so.
    ThermistorStuck,
    /// A slow leak: a hole of `area_mm2` (default 1: 7.2 dm^3/min at 30 kPa) the flow meter
    /// does not see.
    Leak,
    /// A puncture: a hole of `area_mm2` (default 10: 72 dm^3/min at 30 kPa, the valve's full
    /// flow).
    Puncture,
    /// The valve stays shut.
    ValveStuckClosed,
    /// The valve stays open at its full inflow.
    ValveStuckOpen,
    /// The line's dead time jumps to `delay_s` (default 0.4).
    DeadTime,
    /// The supply pressure falls: the valve's largest inflow drops to `inflow_fraction`
    /// (default 0.3) of its own.
    SupplyDrop,
    /// The control box restarts: it is off for `outage_s` (default 0.5; valve shut, its
    /// commands in the line lost), then starts again with its integrated mass back at the
    /// run's start mass and its controller at rest.
    BoxRestart,
}

impl FaultKind {
    /// Every kind, in the order above.
    pub const ALL: [FaultKind; 16] = [
        FaultKind::FlowStuck,
        FaultKind::FlowZero,
        FaultKind::FlowOffset,
        FaultKind::FlowGain,
        FaultKind::FlowSpikes,
        FaultKind::GaugeStuck,
        FaultKind::GaugeOffset,
        FaultKind::GaugeSpikes,
        FaultKind::ThermistorStuck,
        FaultKind::Leak,
        FaultKind::Puncture,
        FaultKind::ValveStuckClosed,
        FaultKind::ValveStuckOpen,
        FaultKind::DeadTime,
        FaultKind::SupplyDrop,
        FaultKind::BoxRestart,
    ];

    /// Its name as the file spells it.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::FlowStuck => "flow-stuck",
            FaultKind::FlowZero => "flow-zero",
            FaultKind::FlowOffset => "flow-offset",
            FaultKind::FlowGain => "flow-gain",
            FaultKind::FlowSpikes => "flow-spikes",
            FaultKind::GaugeStuck => "gauge-stuck",
            FaultKind::GaugeOffset => "gauge-offset",
            FaultKind::GaugeSpikes => "gauge-spikes",
            FaultKind::ThermistorStuck => "thermistor-stuck",
            FaultKind::Leak => "leak",
            FaultKind::Puncture => "puncture",
            FaultKind::ValveStuckClosed => "valve-stuck-closed",
            FaultKind::ValveStuckOpen => "valve-stuck-open",
            FaultKind::DeadTime => "dead-time",
            FaultKind::SupplyDrop => "supply-drop",
            FaultKind::BoxRestart => "box-restart",
        }
    }

    /// The size fields this kind takes (none for the stuck ones).
    pub fn sizes(self) -> &'static [&'static str] {
        match self {
            FaultKind::FlowOffset => &["offset_dm3_min"],
            FaultKind::FlowGain => &["gain"],
            FaultKind::FlowSpikes => &["spike_dm3_min", "every_s"],
            FaultKind::GaugeOffset => &["offset_kpa"],
            FaultKind::GaugeSpikes => &["spike_kpa", "every_s"],
            FaultKind::Leak | FaultKind::Puncture => &["area_mm2"],
            FaultKind::DeadTime => &["delay_s"],
            FaultKind::SupplyDrop => &["inflow_fraction"],
            FaultKind::BoxRestart => &["outage_s"],
            FaultKind::FlowStuck
            | FaultKind::FlowZero
            | FaultKind::GaugeStuck
            | FaultKind::ThermistorStuck
            | FaultKind::ValveStuckClosed
            | FaultKind::ValveStuckOpen => &[],
        }
    }
}

/// When a fault starts, by the wearer's movement (`[wearer] movement_s` from
/// `[wearer.human] movement_start_s`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// Half a second before the movement starts (in the squat, the bags loaded on the stop).
    Hold,
    /// Half-way between the movement's start and end.
    MidRise,
    /// One second after the movement ends (standing).
    Standing,
}

impl Phase {
    /// Its name as the file spells it.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Hold => "hold",
            Phase::MidRise => "mid-rise",
            Phase::Standing => "standing",
        }
    }

    /// Its time for a movement from `start_s` to `end_s`.
    pub fn time_s(self, start_s: f64, end_s: f64) -> f64 {
        match self {
            Phase::Hold => (start_s - 0.5).max(0.0),
            Phase::MidRise => 0.5 * (start_s + end_s),
            Phase::Standing => end_s + 1.0,
        }
    }
}

/// `[[faults]]`: one fault of one actuator, its onset and its size. Exactly one of `onset_s`
/// and `onset`; only the size fields of its kind ([`FaultKind::sizes`]), each with a default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// The joint whose actuator breaks.
    pub joint: String,
    /// What breaks.
    pub kind: FaultKind,
    /// When, s from the run's start.
    pub onset_s: Option<NonNegative>,
    /// When, by the movement's phase.
    pub onset: Option<Phase>,
    /// Flow meter offset step, dm^3/min (default 10).
    pub offset_dm3_min: Option<Finite>,
    /// Flow meter gain step, a fraction (default 0.3).
    pub gain: Option<Finite>,
    /// Flow meter spike, dm^3/min (default 30).
    pub spike_dm3_min: Option<Finite>,
    /// Gauge offset step, kPa (default 20).
    pub offset_kpa: Option<Finite>,
    /// Gauge spike, kPa (default 20).
    pub spike_kpa: Option<Finite>,
    /// Time between spikes, s (default 0.5).
    pub every_s: Option<Positive>,
    /// Hole area, mm^2 (default 1 for a leak, 10 for a puncture).
    pub area_mm2: Option<Positive>,
    /// The dead time after the jump, s (default 0.4).
    pub delay_s: Option<NonNegative>,
    /// The part of the valve's inflow the falling supply still gives, 0..=1 (default 0.3).
    pub inflow_fraction: Option<NonNegative>,
    /// How long the box is off, s (default 0.5).
    pub outage_s: Option<NonNegative>,
}

impl FaultSpec {
    /// The size fields given, by name.
    pub fn given_sizes(&self) -> Vec<&'static str> {
        [
            ("offset_dm3_min", self.offset_dm3_min.is_some()),
            ("gain", self.gain.is_some()),
            ("spike_dm3_min", self.spike_dm3_min.is_some()),
            ("offset_kpa", self.offset_kpa.is_some()),
            ("spike_kpa", self.spike_kpa.is_some()),
            ("every_s", self.every_s.is_some()),
            ("area_mm2", self.area_mm2.is_some()),
            ("delay_s", self.delay_s.is_some()),
            ("inflow_fraction", self.inflow_fraction.is_some()),
            ("outage_s", self.outage_s.is_some()),
        ]
        .into_iter()
        .filter_map(|(name, given)| given.then_some(name))
        .collect()
    }

    /// The hole's area, mm^2, as given or by default.
    pub fn area_or_default_mm2(&self) -> f64 {
        self.area_mm2.map_or(
            if self.kind == FaultKind::Puncture {
                10.0
            } else {
                1.0
            },
            Positive::get,
        )
    }
}

/// What the control box does once it has found a fault.
///
/// The default is `hold`: over the shipped fault sweep (every kind, phase, joint, at 0 and
/// 45 kg where the person stands up without the device), holding completed 157 of 180 rows,
/// against 142 for a 1 s ramp, 149 for a 5 s ramp and 141 for venting; the smallest strength
/// margin fell more than 0.02 under the no-exo person's (or under 1) in 9 rows against 25, 12
/// and 24. A person used to the bag's help in a deep squat copes worse with losing it, however
/// slowly, than with a bag that stops following them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Response {
    /// Shut the valve: the bag keeps the air it has (and loses what a leak lets out).
    #[default]
    Hold,
    /// Bring the estimated torque down to zero along a straight line over `ramp_s`, drawing
    /// air out only, then vent what is left.
    Ramp,
    /// Open the valve to full outflow at once.
    Vent,
    /// Report the fault and carry on as if nothing were wrong (for comparison only).
    Ignore,
}

impl Response {
    /// Its name as the file spells it.
    pub fn name(self) -> &'static str {
        match self {
            Response::Hold => "hold",
            Response::Ramp => "ramp",
            Response::Vent => "vent",
            Response::Ignore => "ignore",
        }
    }
}

/// `[safety]`: the response to a fault found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Safety {
    /// What to do (default `hold`; see [`Response`] for why).
    pub response: Response,
    /// The ramp's length for `ramp`, s (default 1.0: ten times the wearer's 0.1 s feedback
    /// delay).
    pub ramp_s: Positive,
}

impl Default for Safety {
    fn default() -> Self {
        Safety {
            response: Response::Hold,
            ramp_s: Positive::constant(1.0),
        }
    }
}
