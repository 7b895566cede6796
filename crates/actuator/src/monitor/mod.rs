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

mod checks;
mod classify;
mod config;
mod detection;

pub use config::{MonitorConfig, MonitorSample};
pub use detection::{Detection, FaultGuess, MonitorPeaks};

use std::collections::VecDeque;

use softleg_units::convert::m3_to_dm3;

use classify::{CLASSIFY_PERIODS, FlowPoint, classify, expected};

/// Readings kept for the residuals.
const HISTORY: usize = 16;

/// A proportional valve's flow tolerance, as a part of its full scale: the simulated valve is
/// exact, a real one is not, and a box that trips on a valve within its data sheet trips on
/// every unit.
const VALVE_TOLERANCE: f64 = 0.02;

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
    /// With a box that identifies its valve's dead time: the range of dead times any of which
    /// explains a flow reading, s.
    delay_band_s: Option<[f64; 2]>,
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
            delay_band_s: None,
        }
    }

    /// Judges the flow meter under any dead time in `lo_s..=hi_s`, the one that explains a
    /// reading best (a box that identifies its dead time online: a dead time that moves within
    /// the band is the identifier's to follow, not a fault). A flow no dead time in the band
    /// explains (a stuck or shut valve, a meter gone wrong) is still found.
    pub fn follow_dead_time(&mut self, lo_s: f64, hi_s: f64) {
        self.delay_band_s = Some([lo_s.min(hi_s), hi_s.max(lo_s)]);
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
        let longest_s = self
            .delay_band_s
            .map_or(self.config.delay_s, |[_, hi]| hi.max(self.config.delay_s));
        let keep_s = longest_s + (HISTORY as f64 + 2.0) * self.config.period_s;
        while self.commands.len() > 2 && self.commands[1].0 < time_s - keep_s {
            self.commands.pop_front();
        }
    }

    /// The box restarted at `time_s`: what it knew is gone (its readings, its commands), and it
    /// knows it restarted.
    pub fn restart(&mut self, time_s: f64) {
        let (config, detection, peaks) = (self.config, self.detection.take(), self.peaks);
        let band = self.delay_band_s;
        let (classify_at_s, rise_s, flow) = (
            self.classify_at_s,
            self.rise_s,
            std::mem::take(&mut self.flow),
        );
        *self = FaultMonitor::new(config);
        self.delay_band_s = band;
        // A detection made before the restart keeps its evidence and its pending guess.
        self.detection = detection;
        self.peaks = peaks;
        if classify_at_s.is_some() {
            (self.classify_at_s, self.rise_s, self.flow) = (classify_at_s, rise_s, flow);
        }
        self.restarted_at_s = Some(time_s);
    }

    /// The mean flow (m^3/s) the commands deliver over the period that ends at `to_s` as the
    /// monitor judges it: under the known dead time, or, following a band, under the dead time
    /// in it (every 5 ms) that comes nearest `read_m3_s`.
    fn judged_m3_s(&self, to_s: f64, read_m3_s: f64) -> Option<f64> {
        let from_s = to_s - self.config.period_s;
        let Some([lo, hi]) = self.delay_band_s else {
            return self.expected_m3_s(from_s, to_s, self.config.delay_s);
        };
        let steps = ((hi - lo) / 0.005).ceil().max(0.0) as usize;
        (0..=steps)
            .filter_map(|k| self.expected_m3_s(from_s, to_s, (lo + k as f64 * 0.005).min(hi)))
            .min_by(|a, b| (a - read_m3_s).abs().total_cmp(&(b - read_m3_s).abs()))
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
            delay_s: valve.dead_time.inflate_s.get(),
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
                    .map(|s| valve.delivered_m3_s(from + s as f64 * DT_S, DT_S))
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
            let issued = valve.command(t, command, 30_000.0);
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
