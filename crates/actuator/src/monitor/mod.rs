//! Fault detection from what a control box knows: its own flow commands, its flow meter's and
//! gauge's readings, its integrated air mass and its nets. No angle, no torque, no knowledge of
//! what was injected.
//!
//! Every control period [`FaultMonitor::observe`] checks five residuals; each has a threshold
//! set from the sensors' accuracy classes (so that a healthy device of the same class does not
//! trip it) and a persistence:
//!
//! 1. **Flow against the commands.** The valve delivers, over a period, the command issued one
//!    dead time earlier: the flow meter's mean over the period must match it within the meter's
//!    class and the valve's tolerance (`gain bound x |flow| + 2 % of the valve's full scale + 5
//!    noise sd + drift`), except where the box itself cannot
//!    predict the flow: the relief valve venting through the meter (the pressure at either end
//!    of the period, or where its rise was heading, within 3 kPa of the cap), the bag at the
//!    nets' top or at the pressure floor. Two periods in a row over
//!    the threshold, or one period over three times it that falls back the next (a spike),
//!    raise a detection. The kind is guessed by which model explains the readings since the
//!    residual first rose: the meter at the valve's full inflow (valve stuck open), a shut
//!    valve while flow was commanded (stuck closed), the commands under another dead time
//!    (dead time), a constant offset, a constant ratio (gain), inflow capped but outflow
//!    intact (supply).
//! 2. **Flow that cannot be**: a reading past the valve's limits by more than the threshold.
//! 3. **A frozen reading.** A healthy meter's noise (its sd above ten resolutions) never gives
//!    four identical readings in a row: the chance for the flow meter's class is about 1e-10
//!    per sample. Four in a row mean stuck (zero: dropped to zero). Not checked for sensors
//!    without noise.
//! 4. **A pressure jump**: the gauge's reading bending (its second difference over two
//!    periods) further than the bag can. The joint's motion is smooth; the air the meter
//!    measured bends the pressure by at most its change at constant volume (`p_abs dm / m`),
//!    of which the bag's compliance takes most up. Over [`MonitorConfig::pressure_jump_kpa`]
//!    plus half that change, and away from the relief cap (whose opening bends the pressure),
//!    it is a gauge fault: a step in offset if the next period bends back as far (0.7 to 1.4
//!    times), else a spike (twice or half as far is a spike's pattern).
//! 5. **The estimate past the joint's range**: air the meter did not see leaving the bag (a
//!    leak) leaves the integrated mass too high for the pressure, which the angle net reads as
//!    a joint more open than it is; past the joint's extension stop by more than the net's
//!    error, for two periods, the estimate cannot be a posture: a leak.
//!
//! A control box that restarts knows it did (its reset flag); it then finds a pressure its
//! start state cannot have, and raises [`FaultGuess::BoxRestart`].

use std::collections::VecDeque;

use softleg_units::convert::{m3_to_dm3, pa_to_kpa};

/// What the monitor knows of its device, fixed at set-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorConfig {
    /// The control period, s.
    pub period_s: f64,
    /// The valve's dead time as the box knows it, s.
    pub delay_s: f64,
    /// The valve's largest inflow and outflow, m^3/s.
    pub max_inflow_m3_s: f64,
    /// The valve's largest outflow (<= 0), m^3/s.
    pub max_outflow_m3_s: f64,
    /// The relief valve's cap, gauge Pa.
    pub relief_gauge_pa: f64,
    /// The nets' top mass, kg: inflow is cut near it.
    pub mass_top_kg: f64,
    /// The pressure under which no air is drawn out, Pa.
    pub pressure_floor_pa: f64,
    /// The flow meter's class: gain bound, noise sd (dm^3/s), drift bound (dm^3/s per s),
    /// resolution (dm^3/s).
    pub flow_gain_bound: f64,
    /// The flow meter's noise sd, dm^3/s.
    pub flow_noise_dm3_s: f64,
    /// The flow meter's drift bound, dm^3/s per s.
    pub flow_drift_dm3_s_per_s: f64,
    /// The flow meter's resolution, dm^3/s.
    pub flow_resolution_dm3_s: f64,
    /// The gauge's noise sd, kPa.
    pub gauge_noise_kpa: f64,
    /// The gauge's resolution, kPa.
    pub gauge_resolution_kpa: f64,
    /// The largest bend (second difference) of the gauge's reading over two periods, beyond
    /// what the measured air explains, that a healthy device shows, kPa.
    pub pressure_jump_kpa: f64,
    /// The joint's extension stop as a bending angle, deg.
    pub extension_stop_deg: f64,
    /// How far past the stop the estimated angle may go on a healthy device (the angle net's
    /// error and the gauge's), deg.
    pub angle_margin_deg: f64,
    /// The gauge pressure at power-on (the run's start state), Pa.
    pub start_pressure_pa: f64,
}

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

/// One control period's readings, as the box has them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorSample {
    /// Sample time, s.
    pub time_s: f64,
    /// The flow meter's mean over the period that ends now, m^3/s.
    pub flow_m3_s: f64,
    /// The gauge's reading, Pa.
    pub p_gauge_pa: f64,
    /// The integrated air mass, kg.
    pub mass_kg: f64,
    /// The angle net's estimate, deg.
    pub angle_deg: f64,
}

/// Readings kept for the residuals.
const HISTORY: usize = 16;

/// Consecutive identical readings that mean a frozen sensor.
const FROZEN_READINGS: usize = 4;

/// Periods after a flow detection over which its kind is guessed (the detection itself is
/// raised at once).
const CLASSIFY_PERIODS: usize = 8;

/// A proportional valve's flow tolerance, as a part of its full scale: the simulated valve is
/// exact, a real one is not, and a box that trips on a valve within its data sheet trips on
/// every unit.
const VALVE_TOLERANCE: f64 = 0.02;

/// How far under the relief cap the pressure must stay for the flow to be predictable, Pa.
const RELIEF_MARGIN_PA: f64 = 3000.0;

/// The part of the constant-volume pressure change of the measured air that the pressure bend
/// may have on a healthy device (the bag's compliance takes most of it up).
const AIR_EXPLAINED_MARGIN: f64 = 0.5;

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

/// The flow residual's sample: expected and read flow, dm^3/s, and whether the box can
/// predict it.
#[derive(Debug, Clone, Copy)]
struct FlowPoint {
    time_s: f64,
    expected_dm3_s: f64,
    read_dm3_s: f64,
    predictable: bool,
    threshold_dm3_s: f64,
}

/// The fault monitor of one actuator; see the module docs.
#[derive(Debug, Clone)]
pub struct FaultMonitor {
    config: MonitorConfig,
    /// Commands as issued: (time, saturated flow m^3/s), oldest first.
    commands: VecDeque<(f64, f64)>,
    last: Option<MonitorSample>,
    flow: VecDeque<FlowPoint>,
    /// Consecutive periods over the flow threshold, and when the first was.
    over: usize,
    rise_s: f64,
    /// A flow reading far off or past the valve's limits, waiting for the next period.
    spike: Option<f64>,
    /// The last period's pressure change and the part the measured air explains, kPa, and the
    /// pressure before it, Pa.
    bend: Option<(f64, f64, f64)>,
    /// A pending pressure bend: its time and size, kPa.
    jump: Option<(f64, f64)>,
    /// Consecutive periods the estimated angle has been past the range.
    past_range: usize,
    repeats: [usize; 2],
    restarted_at_s: Option<f64>,
    detection: Option<Detection>,
    /// When to guess the kind of a flow detection.
    classify_at_s: Option<f64>,
    peaks: MonitorPeaks,
}

impl FaultMonitor {
    /// A monitor that has seen nothing.
    pub fn new(config: MonitorConfig) -> FaultMonitor {
        FaultMonitor {
            config,
            commands: VecDeque::with_capacity(HISTORY + 8),
            last: None,
            flow: VecDeque::with_capacity(HISTORY + 1),
            over: 0,
            rise_s: 0.0,
            spike: None,
            bend: None,
            jump: None,
            past_range: 0,
            repeats: [1, 1],
            restarted_at_s: None,
            detection: None,
            classify_at_s: None,
            peaks: MonitorPeaks {
                angle_past_stop_deg: f64::NEG_INFINITY,
                ..MonitorPeaks::default()
            },
        }
    }

    /// Its configuration.
    pub fn config(&self) -> &MonitorConfig {
        &self.config
    }

    /// The first detection, if any (its kind as guessed once the guess is made).
    pub fn detection(&self) -> Option<&Detection> {
        self.detection.as_ref()
    }

    /// How close the run has come to each threshold.
    pub fn peaks(&self) -> MonitorPeaks {
        self.peaks
    }

    /// The box issued this (saturated) flow command at `time_s`.
    pub fn note_command(&mut self, time_s: f64, flow_m3_s: f64) {
        self.commands.push_back((time_s, flow_m3_s));
        let keep_s = self.config.delay_s + (HISTORY as f64 + 2.0) * self.config.period_s;
        while self.commands.len() > 2 && self.commands[1].0 < time_s - keep_s {
            self.commands.pop_front();
        }
    }

    /// The box restarted at `time_s`: what it knew is gone (its readings, its commands), and it
    /// knows it restarted.
    pub fn restart(&mut self, time_s: f64) {
        let (config, detection, peaks) = (self.config, self.detection.take(), self.peaks);
        let (classify_at_s, rise_s, flow) = (
            self.classify_at_s,
            self.rise_s,
            std::mem::take(&mut self.flow),
        );
        *self = FaultMonitor::new(config);
        // A detection made before the restart keeps its evidence and its pending guess.
        self.detection = detection;
        self.peaks = peaks;
        if classify_at_s.is_some() {
            (self.classify_at_s, self.rise_s, self.flow) = (classify_at_s, rise_s, flow);
        }
        self.restarted_at_s = Some(time_s);
    }

    /// The mean flow (m^3/s) the issued commands deliver over `from_s..to_s` under the dead
    /// time `delay_s` ([`expected`]).
    fn expected_m3_s(&self, from_s: f64, to_s: f64, delay_s: f64) -> Option<f64> {
        expected(&self.commands, from_s, to_s, delay_s)
    }

    /// The flow threshold at an expected flow, dm^3/s.
    fn flow_threshold_dm3_s(&self, expected_dm3_s: f64, time_s: f64) -> f64 {
        let c = &self.config;
        c.flow_gain_bound * expected_dm3_s.abs()
            + VALVE_TOLERANCE * m3_to_dm3(c.max_inflow_m3_s)
            + 5.0 * c.flow_noise_dm3_s
            + c.flow_drift_dm3_s_per_s * time_s
            + 10.0 * c.flow_resolution_dm3_s
    }

    /// Takes one period's readings; returns a detection the first time one is made (later
    /// periods go on refining its guess and the peaks).
    pub fn observe(&mut self, s: MonitorSample) -> Option<Detection> {
        let restart = self.restart_check(&s);
        let frozen = self.frozen(&s);
        let jump = self.pressure_jump(&s);
        let flow = self.flow_residual(&s);
        let range = self.range(&s);
        self.last = Some(s);
        if let (Some(t), Some(d)) = (self.classify_at_s, self.detection.as_mut())
            && s.time_s >= t - 1e-9
        {
            self.classify_at_s = None;
            let guess = classify(&self.config, &self.flow, self.rise_s, |from, to, delay| {
                expected(&self.commands, from, to, delay)
            });
            d.why = format!("{}; taken for {}", d.why, guess.name());
            d.guess = guess;
        }
        if self.detection.is_some() {
            return None;
        }
        let found = restart.or(frozen).or(jump).or(flow).or(range)?;
        if found.guess == FaultGuess::FlowUnexplained {
            self.classify_at_s = Some(s.time_s + CLASSIFY_PERIODS as f64 * self.config.period_s);
        }
        self.detection = Some(found.clone());
        Some(found)
    }

    fn restart_check(&mut self, s: &MonitorSample) -> Option<Detection> {
        let t = self.restarted_at_s.take()?;
        let c = &self.config;
        let step = (s.p_gauge_pa - c.start_pressure_pa).abs();
        let allowed = 1000.0 * (5.0 * c.gauge_noise_kpa + 1.0);
        (step > allowed).then(|| Detection {
            time_s: s.time_s,
            guess: FaultGuess::BoxRestart,
            why: format!(
                "restarted at {t:.2} s and reads {:.1} kPa, {:.1} kPa from its start state",
                pa_to_kpa(s.p_gauge_pa),
                pa_to_kpa(step)
            ),
        })
    }

    /// Residual 3: a sensor whose reading does not change at all.
    fn frozen(&mut self, s: &MonitorSample) -> Option<Detection> {
        let c = self.config;
        let last = self.last?;
        for (k, same) in [
            s.flow_m3_s == last.flow_m3_s,
            s.p_gauge_pa == last.p_gauge_pa,
        ]
        .into_iter()
        .enumerate()
        {
            self.repeats[k] = if same { self.repeats[k] + 1 } else { 1 };
        }
        self.peaks.flow_repeats = self.peaks.flow_repeats.max(self.repeats[0]);
        self.peaks.gauge_repeats = self.peaks.gauge_repeats.max(self.repeats[1]);
        let found = |guess, what: &str| {
            Some(Detection {
                time_s: s.time_s,
                guess,
                why: format!("{what}: {FROZEN_READINGS} identical readings in a row"),
            })
        };
        if c.flow_noise_dm3_s > 10.0 * c.flow_resolution_dm3_s && self.repeats[0] >= FROZEN_READINGS
        {
            return if s.flow_m3_s == 0.0 {
                found(FaultGuess::FlowZero, "flow meter reads exactly 0")
            } else {
                found(FaultGuess::FlowStuck, "flow meter frozen")
            };
        }
        if c.gauge_noise_kpa > 10.0 * c.gauge_resolution_kpa && self.repeats[1] >= FROZEN_READINGS {
            return found(FaultGuess::GaugeStuck, "gauge frozen");
        }
        None
    }

    /// Residual 4: the gauge bending further than the bag can.
    fn pressure_jump(&mut self, s: &MonitorSample) -> Option<Detection> {
        let c = self.config;
        let last = self.last?;
        let p_abs_kpa = pa_to_kpa(last.p_gauge_pa) + 101.325;
        let explained = if last.mass_kg > 0.0 {
            (p_abs_kpa * (s.mass_kg - last.mass_kg) / last.mass_kg).abs()
        } else {
            0.0
        };
        let change_kpa = pa_to_kpa(s.p_gauge_pa - last.p_gauge_pa);
        let (change_before, explained_before, p_before) =
            self.bend
                .replace((change_kpa, explained, last.p_gauge_pa))?;
        let second = change_kpa - change_before;
        // The relief valve bends the pressure where it opens: no judgement near the cap.
        let highest = s.p_gauge_pa.max(last.p_gauge_pa).max(p_before);
        if highest > c.relief_gauge_pa - RELIEF_MARGIN_PA {
            self.jump = None;
            return None;
        }
        let over = second.abs() - AIR_EXPLAINED_MARGIN * (explained + explained_before);
        self.peaks.pressure_jump_kpa = self.peaks.pressure_jump_kpa.max(over);
        if let Some((t, size)) = self.jump.take() {
            // A step bends the reading by +b then -b; a spike by +b, -2b, +b, caught at its
            // first or its second bend.
            let ratio = -second / size;
            let (guess, what) = if (0.7..1.4).contains(&ratio) {
                (FaultGuess::GaugeOffset, "and bent back as far (a step)")
            } else {
                (
                    FaultGuess::GaugeSpikes,
                    "and did not bend back as far (taken for a spike)",
                )
            };
            return Some(Detection {
                time_s: s.time_s,
                guess,
                why: format!(
                    "gauge reading bent {size:+.1} kPa at {t:.2} s, over the limit {:.1} kPa and half the bend the measured air explains, {what}",
                    c.pressure_jump_kpa
                ),
            });
        }
        if over > c.pressure_jump_kpa {
            self.jump = Some((s.time_s, second));
        }
        None
    }

    /// Residuals 1 and 2: the flow meter against the commands.
    fn flow_residual(&mut self, s: &MonitorSample) -> Option<Detection> {
        let c = self.config;
        let expected = self.expected_m3_s(s.time_s - c.period_s, s.time_s, c.delay_s)?;
        let (expected_dm3_s, read_dm3_s) = (m3_to_dm3(expected), m3_to_dm3(s.flow_m3_s));
        // The relief valve may have vented through the meter during the period if the
        // pressure, at either end of it or where its rise was heading, came near the cap.
        let p_last = self.last.map_or(s.p_gauge_pa, |l| l.p_gauge_pa);
        let heading = s.p_gauge_pa.max(p_last) + (s.p_gauge_pa - p_last).abs();
        let predictable = heading < c.relief_gauge_pa - RELIEF_MARGIN_PA
            && s.mass_kg < 0.95 * c.mass_top_kg
            && s.p_gauge_pa.min(p_last) > c.pressure_floor_pa + 1000.0;
        let threshold = self.flow_threshold_dm3_s(expected_dm3_s, s.time_s);
        self.flow.push_back(FlowPoint {
            time_s: s.time_s,
            expected_dm3_s,
            read_dm3_s,
            predictable,
            threshold_dm3_s: threshold,
        });
        if self.flow.len() > HISTORY {
            self.flow.pop_front();
        }
        let residual = read_dm3_s - expected_dm3_s;
        let (lo, hi) = (
            m3_to_dm3(c.max_outflow_m3_s) - threshold,
            m3_to_dm3(c.max_inflow_m3_s) + threshold,
        );
        // More inflow than the valve gives is impossible; more outflow only where the relief
        // valve cannot have added to it.
        let impossible = read_dm3_s > hi || (predictable && read_dm3_s < lo);
        if predictable {
            self.peaks.flow_ratio = self.peaks.flow_ratio.max(residual.abs() / threshold);
        }
        let why = |what: String| {
            format!(
                "flow meter {read_dm3_s:.3} dm^3/s against {expected_dm3_s:.3} commanded (threshold {threshold:.3}): {what}"
            )
        };
        if let Some(t) = self.spike.take()
            && residual.abs() < threshold
            && self.detection.is_none()
        {
            self.over = 0;
            self.rise_s = t;
            return Some(Detection {
                time_s: s.time_s,
                guess: FaultGuess::FlowUnexplained,
                why: why(format!("one reading off at {t:.2} s, then back")),
            });
        }
        if !(predictable || impossible) || residual.abs() <= threshold {
            self.over = 0;
            return None;
        }
        if self.over == 0 && self.detection.is_none() {
            self.rise_s = s.time_s;
        }
        self.over += 1;
        if self.over >= 2 {
            let what = if impossible {
                format!("past the valve's limits {lo:.3}..{hi:.3}, two periods in a row")
            } else {
                "two periods in a row".to_string()
            };
            return Some(Detection {
                time_s: s.time_s,
                guess: FaultGuess::FlowUnexplained,
                why: why(what),
            });
        }
        if impossible || residual.abs() > 3.0 * threshold {
            self.spike = Some(s.time_s);
        }
        None
    }

    /// Residual 5: the estimated angle past the joint's extension stop.
    fn range(&mut self, s: &MonitorSample) -> Option<Detection> {
        let c = &self.config;
        let beyond = s.angle_deg - c.extension_stop_deg;
        self.peaks.angle_past_stop_deg = self.peaks.angle_past_stop_deg.max(beyond);
        if beyond > c.angle_margin_deg {
            self.past_range += 1;
        } else {
            self.past_range = 0;
        }
        (self.past_range >= 2).then(|| Detection {
            time_s: s.time_s,
            guess: FaultGuess::Leak,
            why: format!(
                "estimated angle {:.1} deg, {beyond:.1} deg past the extension stop {:.1} deg (margin {:.1}): more air counted than the bag holds",
                s.angle_deg, c.extension_stop_deg, c.angle_margin_deg
            ),
        })
    }
}

/// The mean flow (m^3/s) that `commands` ((time, flow), oldest first) deliver over
/// `from_s..to_s` under the dead time `delay_s`: the command in force at each instant is the
/// last one issued at or before it minus the dead time (before the first: shut). `None` when
/// the commands kept do not reach back that far.
fn expected(commands: &VecDeque<(f64, f64)>, from_s: f64, to_s: f64, delay_s: f64) -> Option<f64> {
    const EPS_S: f64 = 1e-9;
    let (a, b) = (from_s - delay_s, to_s - delay_s);
    let first = commands.front()?;
    if first.0 > a + EPS_S && a > EPS_S {
        return None;
    }
    let mut volume = 0.0;
    for (k, &(start, flow)) in commands.iter().enumerate() {
        let end = commands.get(k + 1).map_or(f64::INFINITY, |n| n.0);
        let (lo, hi) = (start.max(a), end.min(b));
        if hi > lo + EPS_S {
            volume += flow * (hi - lo);
        }
    }
    Some(volume / (b - a))
}

/// Which fault explains the flow readings since the residual rose at `rise_s` (at most nine
/// periods): all of them zero or all the same (the meter dropped out or froze); else each
/// model's misfit, its largest |read - model| over the threshold with its parameter fitted: a
/// valve held open or shut if it fits within the threshold; else the best fit among another
/// dead time, capped inflow, an offset and a gain if within it; else one reading off and the
/// rest as commanded (a spike); else that best fit if within twice the threshold.
fn classify(
    c: &MonitorConfig,
    flow: &VecDeque<FlowPoint>,
    rise_s: f64,
    expected_under: impl Fn(f64, f64, f64) -> Option<f64>,
) -> FaultGuess {
    let since: Vec<FlowPoint> = flow
        .iter()
        .filter(|p| p.time_s >= rise_s - 1e-9)
        .take(CLASSIFY_PERIODS + 1)
        .copied()
        .collect();
    if since.len() >= 2 && since.iter().all(|p| p.read_dm3_s == 0.0) {
        return FaultGuess::FlowZero;
    }
    if since.len() >= 2 && since.iter().all(|p| p.read_dm3_s == since[0].read_dm3_s) {
        return FaultGuess::FlowStuck;
    }
    let window: Vec<FlowPoint> = since.into_iter().filter(|p| p.predictable).collect();
    if window.is_empty() {
        return FaultGuess::FlowUnexplained;
    }
    let misfit = |model: &dyn Fn(&FlowPoint) -> Option<f64>| -> f64 {
        window
            .iter()
            .map(|p| {
                model(p).map_or(f64::INFINITY, |m| {
                    (p.read_dm3_s - m).abs() / p.threshold_dm3_s.max(1e-12)
                })
            })
            .fold(0.0, f64::max)
    };
    let max_in = m3_to_dm3(c.max_inflow_m3_s);
    let n = window.len() as f64;
    let offset = window
        .iter()
        .map(|p| p.read_dm3_s - p.expected_dm3_s)
        .sum::<f64>()
        / n;
    let (sxy, sxx) = window.iter().fold((0.0, 0.0), |(xy, xx), p| {
        (
            xy + p.read_dm3_s * p.expected_dm3_s,
            xx + p.expected_dm3_s.powi(2),
        )
    });
    let ratio = if sxx > 0.0 { sxy / sxx } else { 1.0 };
    let cap = window
        .iter()
        .filter(|p| p.read_dm3_s < p.expected_dm3_s - p.threshold_dm3_s)
        .map(|p| p.read_dm3_s)
        .fold(f64::NEG_INFINITY, f64::max);
    let delay = other_delay_misfit(c, &window, rise_s, &expected_under);
    let candidates = [
        (FaultGuess::ValveStuckOpen, misfit(&|_| Some(max_in))),
        (FaultGuess::ValveStuckClosed, misfit(&|_| Some(0.0))),
        (FaultGuess::DeadTime, delay),
        (
            FaultGuess::SupplyDrop,
            if cap.is_finite() && cap > 0.0 {
                misfit(&|p: &FlowPoint| Some(p.expected_dm3_s.min(cap)))
            } else {
                f64::INFINITY
            },
        ),
        (
            FaultGuess::FlowOffset,
            misfit(&|p: &FlowPoint| Some(p.expected_dm3_s + offset)),
        ),
        (
            FaultGuess::FlowGain,
            misfit(&|p: &FlowPoint| Some(ratio * p.expected_dm3_s)),
        ),
    ];
    // A valve held open or shut, if it fits within the threshold; else the fitted model that
    // fits best within it; else one reading off and the rest as commanded (a spike); else the
    // best fit within twice the threshold.
    if let Some((g, _)) = candidates[..2].iter().find(|(_, m)| *m < 1.0) {
        return *g;
    }
    let best = candidates[2..]
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .copied();
    if let Some((g, m)) = best
        && m < 1.0
    {
        return g;
    }
    let off = window
        .iter()
        .filter(|p| (p.read_dm3_s - p.expected_dm3_s).abs() > p.threshold_dm3_s)
        .count();
    if off == 1 && window.len() >= 3 {
        return FaultGuess::FlowSpikes;
    }
    best.filter(|(_, m)| *m < 2.0)
        .map_or(FaultGuess::FlowUnexplained, |(g, _)| g)
}

/// The best misfit of the flow readings in `window` under a dead time other than the known
/// one (0.05-0.6 s): judged on the periods from one change of dead time after the rise on
/// (commands issued before the change keep the old one), and only where the known dead time
/// leaves some period unexplained.
fn other_delay_misfit(
    c: &MonitorConfig,
    window: &[FlowPoint],
    rise_s: f64,
    expected_under: &impl Fn(f64, f64, f64) -> Option<f64>,
) -> f64 {
    (1..=12)
        .map(|k| k as f64 * c.period_s)
        .filter(|d| (d - c.delay_s).abs() > 0.5 * c.period_s)
        .map(|d| {
            let settled = rise_s + (d - c.delay_s).max(0.0);
            let late: Vec<&FlowPoint> = window.iter().filter(|p| p.time_s >= settled).collect();
            let unexplained = late
                .iter()
                .any(|p| (p.read_dm3_s - p.expected_dm3_s).abs() > p.threshold_dm3_s);
            if late.len() < 2 || !unexplained {
                return f64::INFINITY;
            }
            late.iter()
                .map(|p| {
                    expected_under(p.time_s - c.period_s, p.time_s, d).map_or(f64::INFINITY, |e| {
                        (p.read_dm3_s - m3_to_dm3(e)).abs() / p.threshold_dm3_s.max(1e-12)
                    })
                })
                .fold(0.0, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;
    use crate::fault::{FaultyReading, ReadingFault, ValveFault};
    use crate::{Valve, ValveConfig};
    use softleg_bench::rng::SeededRng;

    const PERIOD_S: f64 = 0.05;
    const DT_S: f64 = 0.002;

    fn config() -> MonitorConfig {
        let valve = ValveConfig::default();
        MonitorConfig {
            period_s: PERIOD_S,
            delay_s: valve.delay_s.get(),
            max_inflow_m3_s: valve.max_flow_m3_s.get(),
            max_outflow_m3_s: valve.min_flow_m3_s.get(),
            relief_gauge_pa: 72_000.0,
            mass_top_kg: 4e-3,
            pressure_floor_pa: 0.0,
            flow_gain_bound: 0.03,
            flow_noise_dm3_s: 0.005,
            flow_drift_dm3_s_per_s: 1e-4,
            flow_resolution_dm3_s: 1e-5,
            gauge_noise_kpa: 0.27,
            gauge_resolution_kpa: 1e-3,
            pressure_jump_kpa: 12.0,
            extension_stop_deg: 160.0,
            angle_margin_deg: 20.0,
            start_pressure_pa: 5_000.0,
        }
    }

    /// Eight seconds of a valve under smoothly varying commands, read by a noisy meter of the
    /// bench's class, a fault striking at 4 s; the pressure and mass are plausible constants
    /// (the flow residuals do not read them). Returns the first detection.
    fn detect(valve_fault: Option<ValveFault>, reading: Option<ReadingFault>) -> Option<Detection> {
        let mut valve = Valve::new(ValveConfig::default());
        let mut monitor = FaultMonitor::new(config());
        let mut rng = SeededRng::new(7);
        let mut faulty = reading.map(|r| FaultyReading::new(r, 4.0));
        let mut found = None;
        let mut previous = None;
        for k in 0..160 {
            let t = k as f64 * PERIOD_S;
            if k == 80
                && let Some(f) = valve_fault
            {
                valve.inject(f);
            }
            // The mean flow delivered over the period that ends now.
            if let Some(from) = previous {
                let steps = (PERIOD_S / DT_S).round() as usize;
                let mean: f64 = (0..steps)
                    .map(|s| valve.delivered_m3_s(from + s as f64 * DT_S))
                    .sum::<f64>()
                    / steps as f64;
                let healthy = m3_to_dm3(mean) + 0.005 * rng.normal();
                let read = faulty.as_mut().map_or(healthy, |f| f.apply(healthy, t));
                let d = monitor.observe(MonitorSample {
                    time_s: t,
                    flow_m3_s: read / 1000.0,
                    p_gauge_pa: 30_000.0 + 270.0 * rng.normal(),
                    mass_kg: 2.5e-3,
                    angle_deg: 90.0,
                });
                found = found.or(d);
            }
            let command = 0.4e-3 + 0.4e-3 * (1.3 * t).sin() + 0.3e-3 * (7.1 * t + 2.0).cos();
            let issued = valve.command(t, command);
            monitor.note_command(t, issued);
            previous = Some(t);
        }
        found.map(|d| monitor.detection().cloned().unwrap_or(d))
    }

    #[test]
    fn a_healthy_valve_and_meter_raise_nothing() {
        assert_eq!(detect(None, None), None);
    }

    #[test]
    fn each_flow_fault_is_found_within_half_a_second_and_named() {
        let cases = [
            (
                Some(ValveFault::StuckOpen),
                None,
                FaultGuess::ValveStuckOpen,
            ),
            (
                Some(ValveFault::StuckClosed),
                None,
                FaultGuess::ValveStuckClosed,
            ),
            (Some(ValveFault::DeadTime(0.4)), None, FaultGuess::DeadTime),
            (
                Some(ValveFault::Supply(0.15e-3)),
                None,
                FaultGuess::SupplyDrop,
            ),
            (
                None,
                Some(ReadingFault::Offset(0.167)),
                FaultGuess::FlowOffset,
            ),
            (None, Some(ReadingFault::Gain(0.3)), FaultGuess::FlowGain),
            (None, Some(ReadingFault::Zero), FaultGuess::FlowZero),
            (None, Some(ReadingFault::Stuck), FaultGuess::FlowStuck),
            (
                None,
                Some(ReadingFault::Spikes {
                    size: 0.5,
                    every_s: 0.5,
                }),
                FaultGuess::FlowSpikes,
            ),
        ];
        for (valve, reading, want) in cases {
            let d = detect(valve, reading).unwrap_or_else(|| panic!("{want:?} not found"));
            assert!(
                (4.0..=4.5 + 1e-9).contains(&d.time_s),
                "{want:?} found at {} s",
                d.time_s
            );
            assert_eq!(d.guess, want, "{}", d.why);
        }
    }
}
