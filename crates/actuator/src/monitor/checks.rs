//! The residual checks of one period, each on the monitor's own state: a restart's pressure, a
//! frozen reading, a pressure jump, the flow against the commands, and the estimate past the
//! joint's range (numbered as in the parent module's docs).

use softleg_units::convert::{m3_to_dm3, pa_to_kpa};

use super::classify::FlowPoint;
use super::config::MonitorSample;
use super::detection::{Detection, FaultGuess};
use super::{FaultMonitor, HISTORY};

/// Consecutive identical readings that mean a frozen sensor.
const FROZEN_READINGS: usize = 4;

/// How far under the relief cap the pressure must stay for the flow to be predictable, Pa.
const RELIEF_MARGIN_PA: f64 = 3000.0;

/// The part of the constant-volume pressure change of the measured air that the pressure bend
/// may have on a healthy device (the bag's compliance takes most of it up).
const AIR_EXPLAINED_MARGIN: f64 = 0.5;

impl FaultMonitor {
    pub(super) fn restart_check(&mut self, s: &MonitorSample) -> Option<Detection> {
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
    pub(super) fn frozen(&mut self, s: &MonitorSample) -> Option<Detection> {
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
    pub(super) fn pressure_jump(&mut self, s: &MonitorSample) -> Option<Detection> {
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
    pub(super) fn flow_residual(&mut self, s: &MonitorSample) -> Option<Detection> {
        let c = self.config;
        let expected = self.judged_m3_s(s.time_s, s.flow_m3_s)?;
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
    pub(super) fn range(&mut self, s: &MonitorSample) -> Option<Detection> {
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
