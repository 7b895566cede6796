//! A run's events as they happen, and its summary at the end.

use softleg_units::convert::{deg_to_rad, kg_to_g, pa_to_kpa};
use std::collections::BTreeMap;

use softleg_actuator::ActuatorEvent;

use softleg_leg::ThetaMap;
use softleg_wearer::{Failure, Movement};

use super::Simulation;
use crate::ScenarioError;
use crate::condition::ConditionSummary;
use crate::mechanics::Mechanics;
use crate::observe::Observer;
use crate::series::Series;
use crate::summary::{ActuatorSummary, Event, Level, Provenance, Summary};

/// An actuator's event as a run event.
fn actuator_event(joint: &str, e: &ActuatorEvent) -> Event {
    let (time_s, what) = match e {
        ActuatorEvent::ReliefOpened { time_s, p_gauge_pa } => (
            *time_s,
            format!("relief valve opened at {:.2} kPa", pa_to_kpa(*p_gauge_pa)),
        ),
        ActuatorEvent::ReliefClosed { time_s, vented_kg } => (
            *time_s,
            format!(
                "relief valve closed after venting {:.4} g",
                kg_to_g(*vented_kg)
            ),
        ),
        ActuatorEvent::Empty { time_s } => (
            *time_s,
            "the valve drew the actuator empty; outflow cut".into(),
        ),
        ActuatorEvent::Full { time_s } => (
            *time_s,
            "the bag is full (the nets' largest mass); inflow cut".into(),
        ),
    };
    // Every actuator event is a limit reached: the relief valve, an empty or a full bag.
    Event {
        time_s,
        joint: joint.to_string(),
        level: Level::Warning,
        what,
    }
}

impl Simulation<'_> {
    /// Versions and hashes of what the run ran on.
    pub(super) fn provenance(&self) -> Provenance {
        Provenance {
            softleg_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario_sha256: self.scenario.source_sha256.clone(),
            urdf_sha256: self.assets.urdf_sha256.clone(),
            nets_sha256: self
                .assets
                .nets()
                .iter()
                .map(|n| (n.file.clone(), n.sha256.clone()))
                .collect(),
            seed: self.scenario.file.seed,
        }
    }

    /// Hands the events that happened since the last call to the observer, in time order.
    pub(super) fn emit_events<O: Observer + ?Sized>(
        &mut self,
        observer: &mut O,
    ) -> Result<(), ScenarioError> {
        let mut fresh: Vec<Event> = self.events[self.emitted..].to_vec();
        self.emitted = self.events.len();
        for (ch, seen) in self
            .channels
            .iter()
            .zip(self.emitted_per_channel.iter_mut())
        {
            let all = ch.actuator.events();
            fresh.extend(
                all[*seen..]
                    .iter()
                    .map(|e| actuator_event(&ch.spec.name, e)),
            );
            *seen = all.len();
        }
        fresh.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        for e in &fresh {
            observer.event(e).map_err(super::observed(e.time_s))?;
        }
        Ok(())
    }

    /// When every actuator was first inside its band for `hold_s` without a break (the start of
    /// that window), if ever.
    fn completed_at_s(&self) -> Option<f64> {
        let c = &self.scenario.file.completion;
        let tol = deg_to_rad(c.tolerance_deg.get());
        let ok = |k: usize| {
            self.channels.iter().all(|ch| {
                let tick = &ch.ticks[k];
                let s = &ch.spec;
                tick.time_s >= s.settled_from_s - 1e-9
                    && ((tick.theta_rad - s.target_rad).abs() <= tol
                        || (c.extension_stop_counts
                            && tick.theta_rad > s.target_rad
                            && tick.theta_rad >= s.extension_stop_rad - 1f64.to_radians()))
            })
        };
        let n = self.channels.first().map_or(0, |ch| ch.ticks.len());
        let mut window_start: Option<f64> = None;
        for k in 0..n {
            let t = self.channels[0].ticks[k].time_s;
            if ok(k) {
                let start = *window_start.get_or_insert(t);
                if t - start >= c.hold_s.get() - 1e-9 {
                    return Some(start);
                }
            } else {
                window_start = None;
            }
        }
        None
    }

    /// With the human wearer: when the knee and the ankle were first within the band of the
    /// movement's final posture (the knee also past it on its extension stop, when that
    /// counts) for `hold_s` without a break, from the movement's end.
    fn movement_completed_at_s(&self, m: &Movement, series: &Series) -> Option<f64> {
        let c = &self.scenario.file.completion;
        let tol = deg_to_rad(c.tolerance_deg.get());
        let (knee_to, ankle_to) = (m.end_q_rad(), m.ankle(m.end_s()).0);
        let leg = self.mechanics.leg()?;
        let stop = leg
            .joint("knee")
            .ok()
            .and_then(|knee| leg.limits(knee))
            .map_or(f64::INFINITY, |[_, hi]| hi);
        // The series carries every joint's coordinate at each control sample.
        let (time, knee, ankle) = (
            series.column("time_s")?,
            series.column("knee_q_rad")?,
            series.column("ankle_q_rad")?,
        );
        let mut window_start: Option<f64> = None;
        for ((t, kq), aq) in time.iter().zip(&knee).zip(&ankle) {
            let knee_ok = (kq - knee_to).abs() <= tol
                || (c.extension_stop_counts && *kq > knee_to && *kq >= stop - 1f64.to_radians());
            let ok = *t >= m.end_s() - 1e-9 && knee_ok && (aq - ankle_to).abs() <= tol;
            if ok {
                let start = *window_start.get_or_insert(*t);
                if t - start >= c.hold_s.get() - 1e-9 {
                    return Some(start);
                }
            } else {
                window_start = None;
            }
        }
        None
    }

    /// With the human wearer, why the movement does not count as completed, if it does not:
    /// the person gave up; or did not stand (the knee or the ankle outside the band of the
    /// final posture for `hold_s` after the movement's end); or a joint's torque oscillated;
    /// or a joint tracked worse than the bound.
    fn movement_failure(
        &self,
        m: &Movement,
        series: &Series,
        condition: &ConditionSummary,
        standing_at_s: Option<f64>,
    ) -> Option<Failure> {
        let c = &self.scenario.file.completion;
        let multibody = match &self.mechanics {
            Mechanics::Multibody(mb) => mb,
            Mechanics::ClosedForm(_) => return None,
        };
        if let Some(f) = multibody.wearer.failure() {
            return Some(f.clone());
        }
        let end_s = self.scenario.file.duration_s.get();
        if standing_at_s.is_none() {
            let last = |name: &str| series.column(name).and_then(|v| v.last().copied());
            let knee = last("knee_q_rad").map(|q| ThetaMap::KNEE.theta(q).to_degrees());
            let ankle = last("ankle_q_rad").map(|q| ThetaMap::ANKLE.theta(q).to_degrees());
            let knee_to = ThetaMap::KNEE.theta(m.end_q_rad()).to_degrees();
            let ankle_to = ThetaMap::ANKLE.theta(m.ankle(m.end_s()).0).to_degrees();
            let (joint, at, to) = match (knee, ankle) {
                (Some(k), Some(a)) if (a - ankle_to).abs() > (k - knee_to).abs() => {
                    ("ankle", a, ankle_to)
                }
                (Some(k), _) => ("knee", k, knee_to),
                _ => ("knee", f64::NAN, knee_to),
            };
            return Some(Failure {
                joint: joint.into(),
                time_s: end_s,
                what: format!(
                    "did not hold standing: within {} deg of the final posture for {} s after the movement's end at {:.2} s; it ended at {at:.1} deg ({:+.1} deg from {to:.1})",
                    c.tolerance_deg.get(),
                    c.hold_s.get(),
                    m.end_s(),
                    at - to
                ),
            });
        }
        let start_s = m.start_s();
        let worst = |value: &dyn Fn(&str) -> Option<f64>| {
            condition
                .joints
                .keys()
                .filter_map(|j| value(j).map(|v| (j.clone(), v)))
                .max_by(|a, b| a.1.total_cmp(&b.1))
        };
        // The worst joint's figure over its bound, as a failure at the movement's start.
        let over = |worst: Option<(String, f64)>, bound: f64, what: &dyn Fn(f64) -> String| {
            worst.filter(|(_, v)| *v > bound).map(|(joint, v)| Failure {
                joint,
                time_s: start_s,
                what: what(v),
            })
        };
        let (osc_bound, tracking_bound) =
            (c.max_oscillation_rms_nm.get(), c.max_tracking_rms_deg.get());
        over(
            worst(&|j| condition.joints[j].oscillation_rms_nm),
            osc_bound,
            &|rms| {
                format!(
                    "its torque oscillated: {rms:.1} N m RMS above {} Hz over the movement (at most {osc_bound} N m)",
                    crate::mechanics::OSCILLATION_HZ,
                )
            },
        )
        .or_else(|| {
            over(
                worst(&|j| condition.rms_tracking_error_deg.get(j).copied().flatten()),
                tracking_bound,
                &|rms| {
                    format!(
                        "tracked its movement at {rms:.2} deg RMS (at most {tracking_bound} deg)"
                    )
                },
            )
        })
    }

    /// The run's summary after `steps` physics steps in `wall_s` of wall time.
    pub(super) fn summarize(&self, steps: u64, wall_s: f64, series: &Series) -> Summary {
        let f = &self.scenario.file;
        let tol = deg_to_rad(f.completion.tolerance_deg.get());
        let movement = match &self.mechanics {
            Mechanics::Multibody(m) => m.movement.clone(),
            Mechanics::ClosedForm(_) => None,
        };
        let standing_at = match &movement {
            Some(m) => self.movement_completed_at_s(m, series),
            None => self.completed_at_s(),
        };
        let condition = match &self.mechanics {
            Mechanics::Multibody(mb) => {
                let mut c =
                    ConditionSummary::of(&self.mechanics.joint_names(), &mb.effort, standing_at);
                c.failure = movement
                    .as_ref()
                    .and_then(|m| self.movement_failure(m, series, &c, standing_at));
                c.completed &= c.failure.is_none();
                Some(c)
            }
            Mechanics::ClosedForm(_) => None,
        };
        let completed_at = match &condition {
            Some(c) if movement.is_some() => c.completed.then_some(standing_at).flatten(),
            _ => standing_at,
        };
        let mut events = self.events.clone();
        let mut actuators = BTreeMap::new();
        let movement_start_s = movement.as_ref().map_or(0.0, Movement::start_s);
        for ch in &self.channels {
            for e in ch.actuator.events() {
                events.push(actuator_event(&ch.spec.name, e));
            }
            actuators.insert(
                ch.spec.name.clone(),
                ActuatorSummary::compute(&ch.record(tol, movement_start_s)),
            );
        }
        if let Some(t) = completed_at {
            events.push(Event::completion(t, f.completion.hold_s.get()));
        }
        events.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        Summary {
            name: self.scenario.name.clone(),
            completed: completed_at.is_some(),
            completed_at_s: completed_at,
            duration_s: f.duration_s.get(),
            payload_kg: f.payload_kg.get(),
            load: f.load,
            feedback: f.feedback,
            plant: f.plant_kind(),
            wearer_work_j: self.wearer_work_j,
            steps,
            physics_dt_s: self.dt_s,
            control_period_s: f.control.period_s.get(),
            wall_s,
            actuators,
            warnings: events.iter().filter(|e| e.level == Level::Warning).count(),
            events,
            provenance: self.provenance(),
            condition,
            conditions: BTreeMap::new(),
            reductions: BTreeMap::new(),
            reductions_naive: BTreeMap::new(),
            habituation: None,
            safety: self.safety_report(series),
            supply: self.supply_summary(),
        }
    }
}

impl Simulation<'_> {
    /// The `supply` section (`None` without the device).
    fn supply_summary(&self) -> Option<crate::summary::SupplySummary> {
        if self.channels.is_empty() {
            return None;
        }
        let air_g: f64 = self
            .channels
            .iter()
            .map(|c| softleg_units::convert::kg_to_g(c.actuator.ledger().supplied_kg))
            .sum();
        Some(crate::summary::SupplySummary {
            peak_flow_dm3_min: softleg_units::convert::m3_s_to_dm3_min(self.supply.peak_m3_s),
            limited_s: self.supply.limited_s,
            air_supplied_g: air_g,
            air_supplied_sl: air_g / crate::summary::standard_air_g_per_l(),
        })
    }

    /// The `safety` section: every channel with a fault injected or found, each monitor's
    /// peaks, how far each leg joint went past its limits, the air lost through holes (`None`
    /// for a run without the device).
    fn safety_report(&self, series: &Series) -> Option<crate::summary::SafetyReport> {
        let response = self.scenario.file.safety.response;
        let faults: BTreeMap<String, crate::summary::FaultReport> = self
            .channels
            .iter()
            .filter_map(|ch| Some((ch.spec.name.clone(), ch.faults.report(response)?)))
            .collect();
        if self.channels.is_empty() {
            return None;
        }
        let monitor = self
            .channels
            .iter()
            .map(|ch| (ch.spec.name.clone(), ch.faults.monitor.peaks()))
            .collect();
        let range_exceeded_deg = self
            .mechanics
            .joint_names()
            .into_iter()
            .filter_map(|name| {
                let [lo, hi] = self.assets.description.joint(&name)?.limits?;
                let q = series.column(&format!("{name}_q_rad"))?;
                let past = q
                    .iter()
                    .map(|x| (lo - x).max(x - hi).max(0.0))
                    .fold(0.0, f64::max);
                Some((name, past.to_degrees()))
            })
            .collect();
        let leaked_g = self
            .channels
            .iter()
            .map(|ch| {
                (
                    ch.spec.name.clone(),
                    softleg_units::convert::kg_to_g(ch.actuator.hole_leaked_kg()),
                )
            })
            .collect();
        Some(crate::summary::SafetyReport {
            faults,
            monitor,
            range_exceeded_deg,
            leaked_g,
        })
    }
}
