//! Faults in a run: their onsets, injecting them into the plant and the sensors when they are
//! due, each channel's monitor set up from its device, and the fault columns of the CSV. What
//! one channel keeps of its faults is `crate::channel::faults`.

use softleg_actuator::fault::{FaultyReading, ReadingFault, ValveFault};
use softleg_actuator::monitor::MonitorConfig;
use softleg_units::convert::m3_to_dm3;

use crate::channel::Channel;
use crate::channel::faults::{Band, EPS_S, Injected};
use crate::file::{FaultKind, FaultSpec, ScenarioFile};
use crate::summary::{Event, Level};

/// The default flow meter offset step, dm^3/min.
const FLOW_OFFSET_DM3_MIN: f64 = 10.0;

/// The default gauge step and spike, kPa.
const GAUGE_STEP_KPA: f64 = 20.0;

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
        let Some(ch) = channels.iter_mut().find(|c| c.spec.name == fault.joint) else {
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
    let joint = ch.spec.name.clone();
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
        delay_s: ch_valve.dead_time.inflate_s.get(),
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
/// healthy device may show, kPa: half as much again as the worst of the shipped runs (the
/// figures are in docs/08-faults.md).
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
