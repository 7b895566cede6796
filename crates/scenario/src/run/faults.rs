//! Faults in a run: injecting them into the plant and the sensors at their onsets, the control
//! box's monitor looking for them, its safe response, and the simulation's own account of what
//! each fault changed (to tell a missed fault from one that changed nothing).

use softleg_actuator::fault::{FaultyReading, ReadingFault, ValveFault};
use softleg_actuator::monitor::{FaultGuess, FaultMonitor, MonitorConfig, MonitorSample};
use softleg_actuator::{ActuatorSignals, Estimate};
use softleg_units::convert::m3_to_dm3;

use crate::channel::Channel;
use crate::file::{FaultKind, FaultSpec, Response, Safety, ScenarioFile};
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

/// The default flow meter offset step, dm^3/min.
const FLOW_OFFSET_DM3_MIN: f64 = 10.0;

/// The default gauge step and spike, kPa.
const GAUGE_STEP_KPA: f64 = 20.0;

/// Tolerance on times that fall on the control grid.
const EPS_S: f64 = 1e-9;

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

/// The onset of each `[[faults]]` entry, s: its own `onset_s`, or its phase of the movement.
pub(crate) fn onsets(
    f: &ScenarioFile,
    movement: Option<(f64, f64)>,
) -> Result<Vec<f64>, crate::ScenarioError> {
    f.faults
        .iter()
        .enumerate()
        .map(|(i, fault)| match (fault.onset_s, fault.onset, movement) {
            (Some(t), _, _) => Ok(t.get()),
            (None, Some(phase), Some((start, end))) => {
                let t = phase.time_s(start, end);
                if t < f.duration_s.get() {
                    Ok(t)
                } else {
                    Err(crate::ScenarioError::Invalid {
                        field: format!("faults[{i}].onset"),
                        message: format!(
                            "'{}' falls at {t:.2} s, not before the run's end ({} s)",
                            phase.name(),
                            f.duration_s.get()
                        ),
                    })
                }
            }
            (None, Some(_), None) => Err(crate::ScenarioError::Invalid {
                field: format!("faults[{i}].onset"),
                message: "a phase needs the human wearer's movement ([wearer] kind = \"human\"); give onset_s".into(),
            }),
            (None, None, _) => Err(crate::ScenarioError::Invalid {
                field: format!("faults[{i}].onset_s"),
                message: "a fault needs onset_s or onset".into(),
            }),
        })
        .collect()
}

/// Injects each fault into its channel: a reading's fault now (it waits for its onset
/// itself), the others at their onsets ([`apply_due`]).
pub(crate) fn inject(f: &ScenarioFile, onsets: &[f64], channels: &mut [Channel]) {
    for (fault, &onset_s) in f.faults.iter().zip(onsets) {
        let Some(ch) = channels.iter_mut().find(|c| c.spec.joint == fault.joint) else {
            continue;
        };
        let reading = match fault.kind {
            FaultKind::FlowStuck | FaultKind::GaugeStuck => Some(ReadingFault::Stuck),
            FaultKind::FlowZero => Some(ReadingFault::Zero),
            FaultKind::FlowOffset => Some(ReadingFault::Offset(
                fault
                    .offset_dm3_min
                    .map_or(FLOW_OFFSET_DM3_MIN, |x| x.get())
                    / 60.0,
            )),
            FaultKind::FlowGain => Some(ReadingFault::Gain(fault.gain.map_or(0.3, |x| x.get()))),
            FaultKind::FlowSpikes => Some(ReadingFault::Spikes {
                size: fault.spike_dm3_min.map_or(30.0, |x| x.get()) / 60.0,
                every_s: fault.every_s.map_or(0.5, |x| x.get()),
            }),
            FaultKind::GaugeOffset => Some(ReadingFault::Offset(
                fault.offset_kpa.map_or(GAUGE_STEP_KPA, |x| x.get()),
            )),
            FaultKind::GaugeSpikes => Some(ReadingFault::Spikes {
                size: fault.spike_kpa.map_or(GAUGE_STEP_KPA, |x| x.get()),
                every_s: fault.every_s.map_or(0.5, |x| x.get()),
            }),
            _ => None,
        };
        if let Some(r) = reading {
            let faulty = FaultyReading::new(r, onset_s);
            if fault.kind.name().starts_with("gauge") {
                ch.estimator.inject_gauge_fault(faulty);
            } else {
                ch.estimator.inject_flow_fault(faulty);
            }
        }
        ch.faults.injected.push(Injected {
            kind: fault.kind,
            onset_s,
            spec: fault.clone(),
            applied: reading.is_some(),
            announced: false,
        });
    }
}

/// What happens to channel `ch` at `t` from the faults due by then: a valve's fault, a hole,
/// the box going off and coming back; returns the events (the simulation marks a fault's onset
/// on the timeline: the plant's side, not the box's).
pub(crate) fn apply_due(t: f64, ch: &mut Channel) -> Vec<Event> {
    let mut events = Vec::new();
    let joint = ch.spec.joint.clone();
    for k in 0..ch.faults.injected.len() {
        let fault = &ch.faults.injected[k];
        if t < fault.onset_s - EPS_S {
            continue;
        }
        if !fault.announced {
            events.push(Event {
                time_s: t,
                joint: joint.clone(),
                level: Level::Warning,
                what: format!("fault injected: {}", describe(&fault.spec)),
            });
        }
        let spec = fault.spec.clone();
        let applied = fault.applied;
        ch.faults.injected[k].announced = true;
        if applied {
            continue;
        }
        let valve_max = ch.actuator.valve().config().max_flow_m3_s.get();
        match spec.kind {
            FaultKind::Leak | FaultKind::Puncture => {
                ch.actuator.open_hole(spec.area_or_default_mm2() * 1e-6);
            }
            FaultKind::ValveStuckClosed => ch.actuator.valve_mut().inject(ValveFault::StuckClosed),
            FaultKind::ValveStuckOpen => ch.actuator.valve_mut().inject(ValveFault::StuckOpen),
            FaultKind::DeadTime => ch
                .actuator
                .valve_mut()
                .inject(ValveFault::DeadTime(spec.delay_s.map_or(0.4, |x| x.get()))),
            FaultKind::SupplyDrop => ch.actuator.valve_mut().inject(ValveFault::Supply(
                valve_max * spec.inflow_fraction.map_or(0.3, |x| x.get()),
            )),
            FaultKind::BoxRestart => {
                ch.actuator.valve_mut().shut();
                ch.faults.off_until_s = Some(t + spec.outage_s.map_or(0.5, |x| x.get()));
                ch.faults.effective_s.get_or_insert(t);
            }
            _ => {}
        }
        ch.faults.injected[k].applied = true;
    }
    events
}

/// The fault's one-line description: kind, size, onset.
pub(crate) fn describe(spec: &FaultSpec) -> String {
    let size = match spec.kind {
        FaultKind::FlowOffset => format!(
            " {:+} dm^3/min",
            spec.offset_dm3_min.map_or(FLOW_OFFSET_DM3_MIN, |x| x.get())
        ),
        FaultKind::FlowGain => format!(" {:+}", spec.gain.map_or(0.3, |x| x.get())),
        FaultKind::FlowSpikes => format!(
            " {} dm^3/min every {} s",
            spec.spike_dm3_min.map_or(30.0, |x| x.get()),
            spec.every_s.map_or(0.5, |x| x.get())
        ),
        FaultKind::GaugeOffset => format!(
            " {:+} kPa",
            spec.offset_kpa.map_or(GAUGE_STEP_KPA, |x| x.get())
        ),
        FaultKind::GaugeSpikes => format!(
            " {} kPa every {} s",
            spec.spike_kpa.map_or(GAUGE_STEP_KPA, |x| x.get()),
            spec.every_s.map_or(0.5, |x| x.get())
        ),
        FaultKind::Leak | FaultKind::Puncture => format!(" {} mm^2", spec.area_or_default_mm2()),
        FaultKind::DeadTime => format!(" to {} s", spec.delay_s.map_or(0.4, |x| x.get())),
        FaultKind::SupplyDrop => format!(
            " to {} of the valve's inflow",
            spec.inflow_fraction.map_or(0.3, |x| x.get())
        ),
        FaultKind::BoxRestart => format!(", off {} s", spec.outage_s.map_or(0.5, |x| x.get())),
        _ => String::new(),
    };
    format!("{}{size}", spec.kind.name())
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

/// The monitor's settings for a channel: its valve and relief valve, its nets' top and floor,
/// its sensors' classes and the thresholds set from them.
pub(crate) fn monitor_config(
    f: &ScenarioFile,
    (actuator, estimator): (
        &softleg_actuator::SoftActuator,
        &softleg_actuator::Estimator,
    ),
    limits: (f64, f64, f64),
    start_rad: f64,
) -> (MonitorConfig, Band) {
    let ch_valve = actuator.valve().config();
    let relief_gauge_pa = actuator.config().relief_gauge_pa.get();
    let sensors = estimator.instruments();
    let start_pressure_pa = actuator.peek(start_rad).0;
    let (mass_top_kg, pressure_floor_pa, extension_stop_deg) = limits;
    let flow = sensors.map(|s| *s.flow.spec());
    let gauge = sensors.map(|s| *s.pressure.spec());
    let field = |s: Option<softleg_bench::sensors::SensorSpec>,
                 get: fn(&softleg_bench::sensors::SensorSpec) -> f64| {
        s.as_ref().map_or(0.0, get)
    };
    let config = MonitorConfig {
        period_s: f.control.period_s.get(),
        delay_s: ch_valve.delay_s.get(),
        max_inflow_m3_s: ch_valve.max_flow_m3_s.get(),
        max_outflow_m3_s: ch_valve.min_flow_m3_s.get(),
        relief_gauge_pa,
        mass_top_kg,
        pressure_floor_pa,
        // A gain the spec fixes (the bench's calibration of this unit) is an error the box
        // does not correct: it widens the band like the class's bound.
        flow_gain_bound: field(flow, |s| {
            s.gain_bound.get() + s.gain.map_or(0.0, |g| g.get().abs())
        }),
        flow_noise_dm3_s: field(flow, |s| s.noise_sd.get()),
        flow_drift_dm3_s_per_s: field(flow, |s| s.drift_bound_per_s.get()),
        flow_resolution_dm3_s: field(flow, |s| s.resolution.get()).max(1e-9),
        gauge_noise_kpa: field(gauge, |s| s.noise_sd.get()),
        gauge_resolution_kpa: field(gauge, |s| s.resolution.get()).max(1e-9),
        pressure_jump_kpa: PRESSURE_JUMP_KPA,
        extension_stop_deg,
        angle_margin_deg: ANGLE_MARGIN_DEG,
        start_pressure_pa,
    };
    // A healthy device's band: the class's gain and offset bounds, four noise sd, and (for
    // flow) the valve's tolerance of 2 % of its full scale.
    let floor = |s: Option<softleg_bench::sensors::SensorSpec>| {
        s.as_ref().map_or(0.0, |s| {
            s.offset_bound.get() + 4.0 * s.noise_sd.get() + 10.0 * s.resolution.get()
        })
    };
    let band = Band {
        flow_gain: config.flow_gain_bound,
        flow_floor_dm3_s: floor(flow) + 0.02 * m3_to_dm3(config.max_inflow_m3_s),
        gauge_gain: gauge.map_or(0.0, |g| {
            g.gain_bound.get() + g.gain.map_or(0.0, |x| x.get().abs())
        }),
        gauge_floor_kpa: floor(gauge),
        flow_noisy: config.flow_noise_dm3_s > 10.0 * config.flow_resolution_dm3_s,
        gauge_noisy: config.gauge_noise_kpa > 10.0 * config.gauge_resolution_kpa,
    };
    (config, band)
}

/// The largest bend of the gauge's reading, beyond half what the measured air explains, that a
/// healthy device may show, kPa: half as much again as the worst of the shipped runs (see the README's fault
/// section for the figures).
pub(crate) const PRESSURE_JUMP_KPA: f64 = 12.0;

/// How far past the extension stop a healthy estimate may go, deg. Over seeds 0-99 of every
/// shipped scenario, both plants, the worst is 13.1 deg (the ankle in squat cycles on the
/// surrogate, where its nets extrapolate); 20 deg clears it by half again.
pub(crate) const ANGLE_MARGIN_DEG: f64 = 20.0;

/// The CSV columns of a run with faults, per actuator: whether a fault has struck it (the
/// simulation's side), whether its box has found one, and whether its safe response is on.
pub(crate) fn columns(actuated: &[String]) -> Vec<String> {
    actuated
        .iter()
        .flat_map(|j| [format!("{j}_fault_injected"), format!("{j}_fault_detected")])
        .collect()
}

/// This sample's values of [`columns`].
pub(crate) fn row(t: f64, channels: &[Channel], row: &mut Vec<f64>) {
    for ch in channels {
        let struck = ch.faults.injected.iter().any(|f| t >= f.onset_s - EPS_S);
        let found = ch
            .faults
            .monitor
            .detection()
            .is_some_and(|d| t >= d.time_s - EPS_S);
        row.push(f64::from(u8::from(struck)));
        row.push(f64::from(u8::from(found)));
    }
}
