//! What the monitor reports: its guess of a fault, the detection, and how close a run came to
//! each threshold.

/// What the monitor's guess of the fault is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultGuess {
    /// The flow meter holds one reading.
    FlowStuck,
    /// The flow meter reads zero.
    FlowZero,
    /// The flow meter's offset stepped.
    FlowOffset,
    /// The flow meter's gain stepped.
    FlowGain,
    /// The flow meter spiked.
    FlowSpikes,
    /// The gauge holds one reading.
    GaugeStuck,
    /// The gauge's offset stepped.
    GaugeOffset,
    /// The gauge spiked.
    GaugeSpikes,
    /// Air leaves the bag unseen.
    Leak,
    /// The valve does not open.
    ValveStuckClosed,
    /// The valve does not close.
    ValveStuckOpen,
    /// The valve's dead time changed.
    DeadTime,
    /// The supply gives less inflow than commanded.
    SupplyDrop,
    /// The control box restarted mid-use.
    BoxRestart,
    /// The flow disagrees with the commands in no way the models explain.
    FlowUnexplained,
}

impl FaultGuess {
    /// Its name as the scenario file and the reports spell it.
    pub fn name(self) -> &'static str {
        match self {
            FaultGuess::FlowStuck => "flow-stuck",
            FaultGuess::FlowZero => "flow-zero",
            FaultGuess::FlowOffset => "flow-offset",
            FaultGuess::FlowGain => "flow-gain",
            FaultGuess::FlowSpikes => "flow-spikes",
            FaultGuess::GaugeStuck => "gauge-stuck",
            FaultGuess::GaugeOffset => "gauge-offset",
            FaultGuess::GaugeSpikes => "gauge-spikes",
            FaultGuess::Leak => "leak",
            FaultGuess::ValveStuckClosed => "valve-stuck-closed",
            FaultGuess::ValveStuckOpen => "valve-stuck-open",
            FaultGuess::DeadTime => "dead-time",
            FaultGuess::SupplyDrop => "supply-drop",
            FaultGuess::BoxRestart => "box-restart",
            FaultGuess::FlowUnexplained => "flow-unexplained",
        }
    }
}

/// A fault found.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// When, s.
    pub time_s: f64,
    /// What it is taken for.
    pub guess: FaultGuess,
    /// Which residual, and its value against its threshold.
    pub why: String,
}

/// How close a run came to each threshold: the largest value of each residual over the run
/// (the flow residual as a ratio to its threshold). On a healthy run these are what the
/// thresholds are set against.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct MonitorPeaks {
    /// The largest |flow read - flow commanded| over its threshold, where predictable.
    pub flow_ratio: f64,
    /// The largest pressure bend beyond the air-explained part, kPa.
    pub pressure_jump_kpa: f64,
    /// The largest estimated angle past the joint's extension stop, deg (negative: it stayed
    /// that far inside).
    pub angle_past_stop_deg: f64,
    /// The longest run of identical flow readings.
    pub flow_repeats: usize,
    /// The longest run of identical gauge readings.
    pub gauge_repeats: usize,
}
