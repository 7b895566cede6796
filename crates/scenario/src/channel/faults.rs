//! A channel's faults: what was injected into it, the control box's monitor looking for them,
//! the box's safe response, and the simulation's account of what each fault changed (to tell
//! a missed fault from one that changed nothing).

use softleg_actuator::monitor::{FaultGuess, FaultMonitor, MonitorConfig, MonitorSample};
use softleg_actuator::{ActuatorSignals, Estimate};
use softleg_units::convert::m3_to_dm3;

use crate::file::{FaultKind, FaultSpec, Response, Safety};
use crate::summary::{Event, FaultReport, Level};

/// A fault of one channel, resolved: its onset in seconds and its size in SI.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Injected {
    pub kind: FaultKind,
    pub onset_s: f64,
    pub spec: FaultSpec,
    pub applied: bool,
    /// Its onset has been marked with an event.
    pub announced: bool,
}

/// What the box does after a detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Responding {
    pub from_s: f64,
    /// The estimated torque when the fault was found, N m.
    pub torque_nm: f64,
}

/// A channel's faults, its monitor and the account of both.
#[derive(Debug, Clone)]
pub(crate) struct ChannelFaults {
    pub monitor: FaultMonitor,
    pub injected: Vec<Injected>,
    /// When an injected fault first changed what the sensors read or what the plant does by
    /// more than a healthy device of its class could (the simulation's knowledge).
    pub effective_s: Option<f64>,
    pub responding: Option<Responding>,
    /// The box is off until then (a restart).
    pub off_until_s: Option<f64>,
    /// What a healthy device of this class may show, for the account.
    band: Band,
    leaked_before_kg: f64,
    /// Consecutive periods a stuck reading has held.
    held_periods: usize,
    /// The monitor's guess last told in an event.
    told: Option<FaultGuess>,
}

/// What a healthy device of a channel's class may show: a reading off by up to `gain x
/// |reading| + floor`, and a flow (a leak, a valve's error) up to the flow floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Band {
    pub flow_gain: f64,
    pub flow_floor_dm3_s: f64,
    pub gauge_gain: f64,
    pub gauge_floor_kpa: f64,
    /// Whether each sensor's noise shows (over ten resolutions): a frozen reading of a
    /// noiseless one changes nothing.
    pub flow_noisy: bool,
    pub gauge_noisy: bool,
}

/// Tolerance on times that fall on the control grid.
pub(crate) const EPS_S: f64 = 1e-9;

impl ChannelFaults {
    /// A monitor with nothing injected.
    pub fn new((config, band): (MonitorConfig, Band)) -> ChannelFaults {
        ChannelFaults {
            band,
            monitor: FaultMonitor::new(config),
            injected: Vec::new(),
            effective_s: None,
            responding: None,
            off_until_s: None,
            leaked_before_kg: 0.0,
            held_periods: 0,
            told: None,
        }
    }

    /// Whether the box is off at `t`.
    pub fn is_off(&self, t: f64) -> bool {
        self.off_until_s.is_some_and(|until| t < until - EPS_S)
    }

    /// The report of this channel: `None` for a healthy channel whose monitor found nothing.
    pub fn report(&self, response: Response) -> Option<FaultReport> {
        let first = self.injected.first();
        let detection = self.monitor.detection();
        if first.is_none() && detection.is_none() {
            return None;
        }
        let detected_s = detection.map(|d| d.time_s);
        let onset_s = first.map(|f| f.onset_s);
        let effective = self.effective_s.is_some();
        Some(FaultReport {
            kind: first.map(|f| f.kind.name().to_string()),
            onset_s,
            effective_s: self.effective_s,
            detected_s,
            kind_guess: detection.map(|d| d.guess.name().to_string()),
            why: detection.map(|d| d.why.clone()),
            latency_s: match (onset_s, detected_s) {
                (Some(o), Some(d)) if d >= o - EPS_S => Some(d - o),
                _ => None,
            },
            // A detection before the onset is a false alarm, and leaves the fault unfound.
            guessed_right: match (first, detection) {
                (Some(f), Some(d)) if d.time_s >= f.onset_s - EPS_S => {
                    Some(guess_matches(f.kind, d.guess.name()))
                }
                _ => None,
            },
            missed: effective
                && !detected_s.is_some_and(|d| onset_s.is_some_and(|o| d >= o - EPS_S)),
            false_alarm: detected_s.is_some_and(|d| onset_s.is_none_or(|o| d < o - EPS_S)),
            response: response.name().to_string(),
        })
    }
}

/// Whether the monitor's guess names the fault injected: the same name, or a leak's and a
/// puncture's hole (one residual finds both).
fn guess_matches(kind: FaultKind, guess: &str) -> bool {
    kind.name() == guess || (kind == FaultKind::Puncture && guess == "leak")
}

impl ChannelFaults {
    /// The simulation's account after channel `ch`'s sample at `t`: whether an injected fault
    /// has by now changed a reading by more than a healthy sensor of its class may be off, let
    /// out more air than a healthy device's flow band, made the valve deliver other than
    /// commanded by more than that band, or frozen a noisy reading.
    pub fn note_effect(
        &mut self,
        t: f64,
        deviation: [[f64; 2]; 2],
        leaked_kg: f64,
        valve_deviation_m3: f64,
        density_kg_m3: f64,
        period_s: f64,
    ) {
        let leak_m3_s = (leaked_kg - self.leaked_before_kg) / density_kg_m3 / period_s;
        self.leaked_before_kg = leaked_kg;
        if self.effective_s.is_some() {
            return;
        }
        let started = self.injected.iter().any(|f| t >= f.onset_s - EPS_S);
        if !started {
            return;
        }
        let noisy = |k: FaultKind| match k {
            FaultKind::GaugeStuck => self.band.gauge_noisy,
            _ => self.band.flow_noisy,
        };
        let stuck = self.injected.iter().any(|f| {
            t >= f.onset_s - EPS_S
                && matches!(
                    f.kind,
                    FaultKind::FlowStuck | FaultKind::FlowZero | FaultKind::GaugeStuck
                )
                && noisy(f.kind)
        });
        self.held_periods += usize::from(stuck);
        // A frozen reading of a noisy sensor has lost its noise: past the frozen test's
        // persistence, it reads unlike any healthy sensor of its class.
        let frozen = stuck && self.held_periods >= 4;
        let b = &self.band;
        let [flow, gauge] = deviation;
        let changed = flow[0] > b.flow_gain * flow[1].abs() + b.flow_floor_dm3_s
            || gauge[0] > b.gauge_gain * gauge[1].abs() + b.gauge_floor_kpa
            || m3_to_dm3(leak_m3_s) > b.flow_floor_dm3_s
            || m3_to_dm3(valve_deviation_m3 / period_s) > b.flow_floor_dm3_s
            || frozen;
        if changed {
            self.effective_s = Some(t);
        }
    }

    /// The flow the box commands instead of its controller's once it has found a fault, or
    /// `None` to leave it to the controller (no detection, or `ignore`).
    pub fn response_flow_m3_s(
        &self,
        t: f64,
        safety: &Safety,
        signals: &ActuatorSignals,
        max_outflow_m3_s: f64,
    ) -> Option<f64> {
        let r = self.responding?;
        let vent = max_outflow_m3_s;
        let flow = match safety.response {
            Response::Ignore => return None,
            Response::Hold => 0.0,
            Response::Vent => vent,
            Response::Ramp => {
                let ramp_s = safety.ramp_s.get();
                let into = (t - r.from_s) / ramp_s;
                if into >= 1.0 {
                    vent
                } else {
                    let target = r.torque_nm * (1.0 - into);
                    // Full outflow when the estimate is RAMP_BAND_NM above the line.
                    let gain = -vent / RAMP_BAND_NM;
                    (gain * (target - signals.estimate.torque_nm)).clamp(vent, 0.0)
                }
            }
        };
        Some(flow.clamp(signals.flow_min_m3_s, signals.flow_max_m3_s))
    }

    /// Takes this period's estimate into the monitor; a detection starts the response and
    /// gives the run's ERROR event.
    pub fn observe(&mut self, joint: &str, est: &Estimate) -> Option<Event> {
        let found = self.monitor.observe(MonitorSample {
            time_s: est.time_s,
            flow_m3_s: est.flow_m3_s,
            p_gauge_pa: est.p_gauge_pa,
            mass_kg: est.mass_kg,
            angle_deg: est.angle_deg,
        });
        let event = |what: String| Event {
            time_s: est.time_s,
            joint: joint.to_string(),
            level: Level::Error,
            what,
        };
        if let Some(d) = found {
            self.responding = Some(Responding {
                from_s: d.time_s,
                torque_nm: est.torque_nm.max(0.0),
            });
            self.told = Some(d.guess);
            return Some(event(match d.guess {
                FaultGuess::FlowUnexplained => format!(
                    "fault detected: {}; its kind is guessed from the next periods",
                    d.why
                ),
                guess => format!("fault detected: {} ({})", guess.name(), d.why),
            }));
        }
        // A flow fault's kind, once guessed.
        let guess = self.monitor.detection().map(|d| d.guess)?;
        if self.told == Some(guess) {
            return None;
        }
        self.told = Some(guess);
        Some(event(format!("fault identified: {}", guess.name())))
    }
}

/// The ramp's band: the box vents at full outflow when the estimated torque is this far above
/// its falling target, N m.
const RAMP_BAND_NM: f64 = 20.0;
