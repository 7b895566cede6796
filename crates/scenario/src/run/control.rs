//! One control period: every actuator's sensors and estimate first, then every controller.

use softleg_actuator::{ActuatorSignals, ControlContext, DeadTimes, Estimate, ValveHold};
use softleg_units::convert::kg_to_g;

use super::Simulation;
use crate::ScenarioError;
use crate::channel::{Channel, Setpoint, Tick};
use crate::file::{CouplingSource, Feedback};
use crate::summary::{Event, Level};

/// How far under the cap the pressure must be for time at the nets' top to count as the top
/// binding before the cap, Pa.
const NETS_TOP_MARGIN_PA: f64 = 1000.0;

/// What every channel's set-point may draw on this period: each channel's own set-point now,
/// the angle it fed back last period, and the wearer's intent now.
struct Leads {
    own: Vec<Option<f64>>,
    fed_back: Vec<f64>,
    intent: Vec<Option<f64>>,
}

impl Leads {
    fn at(t: f64, channels: &[Channel]) -> Leads {
        Leads {
            own: channels
                .iter()
                .map(|c| match &c.setpoint {
                    Setpoint::Own(cmd) => Some(cmd.setpoint_rad(t, c.spec.start_rad)),
                    Setpoint::Coupled { .. } => None,
                })
                .collect(),
            fed_back: channels.iter().map(|c| c.state.feedback_rad).collect(),
            intent: channels
                .iter()
                .map(|c| {
                    c.intent
                        .as_ref()
                        .map(|cmd| cmd.setpoint_rad(t, c.spec.start_rad))
                })
                .collect(),
        }
    }
}

/// How close to its cap a bag's measured pressure is taken as at it, Pa.
const AT_CAP_PA: f64 = 1_000.0;

impl Simulation<'_> {
    /// One control period's work at time `t`: sensors and estimator, set-points, the controllers,
    /// the valves.
    pub(super) fn control(&mut self, t: f64) -> Result<(), ScenarioError> {
        if self.faulted {
            self.faults_due(t)?;
        }
        for ch in &mut self.channels {
            ch.timing.apply_due(t, ch.actuator.valve_mut());
        }
        let leads = Leads::at(t, &self.channels);
        let mut signals = std::mem::take(&mut self.signals);
        let mut flows = std::mem::take(&mut self.flows_m3_s);
        flows.fill(0.0);
        for (i, s) in signals.iter_mut().enumerate() {
            *s = self.sense(i, t, &leads)?;
        }
        let period = self.scenario.file.control.period_s.get();
        let safety = self.scenario.file.safety;
        let ctx = ControlContext::new(t, period, &signals, self.mechanics.statics());
        for (i, ch) in self.channels.iter_mut().enumerate() {
            let s = &signals[i];
            if ch.faults.is_off(t) {
                continue;
            }
            let max_outflow = ch.actuator.valve().config().min_flow_m3_s.get();
            if let Some(u) = ch.faults.response_flow_m3_s(t, &safety, s, max_outflow) {
                ch.state.torque_command_nm = f64::NAN;
                ch.state.setpoint_rad = s.setpoint_rad;
                flows[i] = u;
                continue;
            }
            let u = ch
                .controller
                .update(&ctx, i)
                .map_err(|source| ScenarioError::Controller {
                    time_s: t,
                    joint: ch.spec.name.clone(),
                    controller: ch.controller.kind().to_string(),
                    source: Box::new(source),
                })?;
            if !u.is_finite() {
                return Err(ScenarioError::NonFiniteFlow {
                    time_s: t,
                    joint: ch.spec.name.clone(),
                    controller: ch.controller.kind().to_string(),
                    flow_m3_s: u,
                });
            }
            if let Some(what) = ch.controller.take_warning() {
                self.events.push(Event {
                    time_s: t,
                    joint: ch.spec.name.clone(),
                    level: Level::Warning,
                    what,
                });
            }
            let u = u.clamp(s.flow_min_m3_s, s.flow_max_m3_s);
            let command_nm = ch.controller.torque_command_nm().unwrap_or(f64::NAN);
            // A pause to read the flow meter's zero holds the valve shut.
            let u = match &mut ch.zero {
                Some(zero) => {
                    let error_nm = ch
                        .controller
                        .torque_command_nm()
                        .map(|c| c - s.estimate.torque_nm);
                    zero.observe(t, s.estimate.angle_deg, error_nm);
                    if zero.valve_shut() { 0.0 } else { u }
                }
                None => u,
            };
            if let Some(tick) = ch.ticks.last_mut() {
                tick.command_nm = command_nm;
            }
            ch.state.torque_command_nm = command_nm;
            ch.state.setpoint_rad = s.setpoint_rad;
            ch.state.intent_rad = match (&ch.setpoint, leads.intent[i]) {
                (_, Some(own_intent)) => own_intent,
                (
                    Setpoint::Coupled {
                        leader, coupling, ..
                    },
                    None,
                ) => leads.intent[*leader].map_or(s.setpoint_rad, |a| coupling.follower_rad(a)),
                (Setpoint::Own(_), None) => s.setpoint_rad,
            };
            flows[i] = u;
        }
        // The valves draw on one supply: it shares what it can pass, then they are commanded.
        self.command_valves(t, &signals, &mut flows, period);
        self.signals = signals;
        self.flows_m3_s = flows;
        Ok(())
    }

    /// This period's flow commands shared by the supply, then issued to the valves (a box that
    /// is off commands nothing); `flows` ends as what each valve took.
    fn command_valves(
        &mut self,
        t: f64,
        signals: &[ActuatorSignals],
        flows: &mut [f64],
        period: f64,
    ) {
        if self.supply.is_limited() {
            let valve_max: Vec<f64> = self
                .channels
                .iter()
                .map(|ch| ch.actuator.valve().config().max_flow_m3_s.get())
                .collect();
            // A bag within 1 kPa of its cap, as measured: what it is sent would vent.
            let at_cap: Vec<bool> = self
                .channels
                .iter()
                .zip(signals)
                .map(|(ch, s)| {
                    s.estimate.p_gauge_pa >= ch.actuator.config().relief_gauge_pa.get() - AT_CAP_PA
                })
                .collect();
            self.supply.share(flows, &valve_max, &at_cap, period);
        }
        for (i, ch) in self.channels.iter_mut().enumerate() {
            if ch.faults.is_off(t) {
                flows[i] = 0.0;
                continue;
            }
            let issued = ch.actuator.command_flow(t, flows[i]);
            ch.faults.monitor.note_command(t, issued);
            ch.timing.note_command(issued, ch.actuator.valve());
            flows[i] = issued;
        }
        self.supply.note_issued(flows);
    }

    /// The faults due at `t` applied to every channel, and a box whose outage ends now
    /// restarted: its estimator back at the start mass, its controller and loop at rest.
    fn faults_due(&mut self, t: f64) -> Result<(), ScenarioError> {
        let f = &self.scenario.file;
        for i in 0..self.channels.len() {
            let ch = &mut self.channels[i];
            self.events.extend(super::faults::apply_due(t, ch));
            if ch.faults.off_until_s.is_some() && !ch.faults.is_off(t) {
                ch.faults.off_until_s = None;
                ch.estimator.restart();
                ch.timing.restart();
                ch.controller = super::setup::fresh_controller(f, self.assets, i)?;
                ch.state = crate::channel::LoopState::at_rest(ch.spec.start_rad);
                ch.faults.monitor.restart(t);
                self.events.push(Event {
                    time_s: t,
                    joint: ch.spec.name.clone(),
                    level: Level::Warning,
                    what: "control box restarted: integrated mass back at the start mass".into(),
                });
            }
        }
        Ok(())
    }

    /// Channel `i`'s signals at `t`: the true pressure read, the period's mean flow, the
    /// estimator's sample, the set-point, the fed-back angle and the flow it can take; the
    /// events of the nets' top and of evaluations outside the confidence box.
    fn sense(&mut self, i: usize, t: f64, leads: &Leads) -> Result<ActuatorSignals, ScenarioError> {
        let theta = self.mechanics.bending_rad(i, &self.channels[i]);
        let feedback = self.scenario.file.feedback;
        let ch = &mut self.channels[i];
        let (p_true, tau_true) = ch.actuator.sense(theta).map_err(failed(ch, t, "plant"))?;
        let flow_mean = ch.actuator.take_mean_flow_m3_s();
        ch.state.mean_flow_m3_s = flow_mean;
        let p_before = ch.estimator.last().map(|e| e.p_gauge_pa);
        let est = estimate(ch, t, flow_mean, p_true)?;
        let period_s = self.scenario.file.control.period_s.get();
        let believed = identify(ch, t, &est, p_before, p_true);
        watch(
            ch,
            &mut self.events,
            (t, period_s),
            p_true,
            &est,
            self.faulted,
        )?;
        let setpoint = match &ch.setpoint {
            Setpoint::Own(_) => leads.own[i].unwrap_or(ch.spec.start_rad),
            Setpoint::Coupled {
                leader,
                source,
                coupling,
            } => {
                let lead = match source {
                    CouplingSource::Command => leads.own[*leader],
                    CouplingSource::Feedback => Some(leads.fed_back[*leader]),
                };
                lead.map_or(ch.spec.start_rad, |a| coupling.follower_rad(a))
            }
        };
        let measured = match feedback {
            Feedback::Measured => theta,
            Feedback::Estimated => est.theta_rad,
        };
        ch.state.feedback_rad = measured;
        ch.state
            .note_estimate(est.theta_rad, period_s, RATE_FILTER_S);
        let to_controller = ch.timing.for_controller(believed);
        let limits = DataLimits::of(ch, &est, (t, period_s), (believed, to_controller))?;
        let (in_flight_kg, at_top) = (limits.in_flight_kg, limits.at_top());
        let told_kg = limits.told_kg;
        if at_top && !ch.state.at_mass_limit {
            self.events
                .push(mass_limit_warning(ch, t, est.mass_kg + in_flight_kg));
        }
        ch.state.at_mass_limit = at_top;
        // The nets' top binds before the cap: the inflow held back while the pressure is still
        // a step's worth (1 kPa) under what the relief valve would let it reach.
        if at_top && p_true < ch.actuator.config().relief_gauge_pa.get() - NETS_TOP_MARGIN_PA {
            ch.stats.at_nets_top_s += period_s;
        }
        note_out_of_box(&mut self.events, ch, t);
        ch.stats.peak_p_pa = ch.stats.peak_p_pa.max(p_true);
        ch.ticks.push(Tick {
            time_s: t,
            theta_rad: theta,
            estimate_rad: est.theta_rad,
            mass_kg: ch.actuator.mass_kg(),
            p_pa: p_true,
            torque_nm: tau_true.max(0.0),
            command_nm: f64::NAN,
            setpoint_rad: setpoint,
        });
        Ok(ActuatorSignals {
            setpoint_rad: setpoint,
            feedback_rad: measured,
            estimate: est,
            in_flight_kg: told_kg,
            dead_time_s: to_controller.of(ch.actuator.valve().last_direction()),
            estimate_rate_rad_s: ch.state.estimate_rate_rad_s,
            flow_min_m3_s: if ch.actuator.is_empty() || limits.at_floor {
                0.0
            } else {
                f64::NEG_INFINITY
            },
            flow_max_m3_s: if ch.actuator.is_full() {
                0.0
            } else if at_top {
                limits.top_flow_m3_s
            } else {
                f64::INFINITY
            },
        })
    }
}

/// How far under the cap the measured pressure must stay, at both ends of a period, for the
/// flow meter's mean over it to show the valve alone (the relief valve vents through the
/// meter), Pa.
const RELIEF_MARGIN_PA: f64 = 2000.0;

/// Channel `ch`'s dead-time identification at `t`: the period's flow reading into the
/// identifier (unless the box is off, or the reading cannot show the valve: the relief valve
/// near, judged from the measured pressure now and `p_before`, the bag at its top or empty),
/// its account against the truth, and what the box now believes the dead times are.
fn identify(
    ch: &mut Channel,
    t: f64,
    est: &Estimate,
    p_before: Option<f64>,
    p_true: f64,
) -> DeadTimes {
    if !ch.faults.is_off(t) {
        let cap = ch.actuator.config().relief_gauge_pa.get();
        let p_high = est.p_gauge_pa.max(p_before.unwrap_or(est.p_gauge_pa));
        let usable =
            p_high < cap - RELIEF_MARGIN_PA && !ch.actuator.is_full() && !ch.actuator.is_empty();
        ch.timing.observe(est.flow_m3_s, usable);
    }
    ch.timing.account(t, ch.actuator.valve(), p_true);
    ch.timing.believed(ch.actuator.valve(), p_true)
}

/// Channel `ch`'s estimate at `t` from the period's mean flow and the pressure now; while its
/// box is off (a restart), nothing is read and the others see its last estimate.
fn estimate(
    ch: &mut Channel,
    t: f64,
    flow_mean_m3_s: f64,
    p_true_pa: f64,
) -> Result<Estimate, ScenarioError> {
    if ch.faults.is_off(t) {
        return Ok(ch.estimator.last().copied().unwrap_or_default());
    }
    let shut = ch
        .zero
        .as_ref()
        .is_some_and(|z| z.state_at(t) == ValveHold::Zeroing);
    match shut {
        true => ch.estimator.sample_shut(t, flow_mean_m3_s, p_true_pa),
        false => ch.estimator.sample(t, flow_mean_m3_s, p_true_pa),
    }
    .map_err(failed(ch, t, "estimator"))
}

/// The run's error for a part of channel `ch`'s actuator (its plant or its estimator) that
/// failed at `t`.
fn failed(
    ch: &Channel,
    t: f64,
    part: &'static str,
) -> impl FnOnce(softleg_actuator::ActuatorError) -> ScenarioError {
    let joint = ch.spec.name.clone();
    move |source| ScenarioError::Actuator {
        time_s: t,
        joint,
        part,
        source: Box::new(source),
    }
}

/// Channel `ch`'s sample at `t` (of `period_s`) for its faults: the simulation's account of
/// what an injected fault changed (when `faulted`), then the box's monitor, whose detection is
/// the run's ERROR event. The monitor watches every run with the device, faulty or not.
fn watch(
    ch: &mut Channel,
    events: &mut Vec<Event>,
    (t, period_s): (f64, f64),
    p_true: f64,
    est: &Estimate,
    faulted: bool,
) -> Result<(), ScenarioError> {
    if faulted {
        let density = ch
            .estimator
            .density_kg_m3(p_true)
            .map_err(failed(ch, t, "estimator"))?;
        let valve_deviation = ch.actuator.take_valve_deviation_m3();
        ch.faults.note_effect(
            t,
            ch.estimator.fault_deviation(),
            ch.actuator.hole_leaked_kg(),
            valve_deviation,
            density,
            period_s,
        );
    }
    if !ch.faults.is_off(t)
        && let Some(event) = ch.faults.observe(&ch.spec.name, est)
    {
        events.push(event);
    }
    Ok(())
}

/// Warns once each time the channel's nets start being evaluated outside their confidence box.
fn note_out_of_box(events: &mut Vec<Event>, ch: &mut Channel, t: f64) {
    let outside = ch.actuator.out_of_box().outside + ch.estimator.out_of_box().outside;
    let growing = outside > ch.state.outside_before;
    if growing && !ch.state.outside_active {
        events.push(Event {
            time_s: t,
            joint: ch.spec.name.clone(),
            level: Level::Warning,
            what: "a net was evaluated outside its confidence box".into(),
        });
    }
    ch.state.outside_active = growing;
    ch.state.outside_before = outside;
}

/// The low-pass time constant of the estimated angle's rate handed to controllers, s.
const RATE_FILTER_S: f64 = 0.1;

/// The limits the nets' data puts on the valve at one control sample: what the estimator has
/// seen is all it can be trusted on.
struct DataLimits {
    /// The air on its way through the valve's delay as the box counts it, as mass at the
    /// measured pressure, kg.
    in_flight_kg: f64,
    /// The same as the controller is told it (none with compensation off), kg.
    told_kg: f64,
    /// The largest inflow that keeps the estimate under the nets' top, m^3/s.
    top_flow_m3_s: f64,
    /// The valve's largest inflow, m^3/s.
    valve_max_m3_s: f64,
    /// Whether the measured pressure is under the data's floor (outflow stops).
    at_floor: bool,
}

impl DataLimits {
    /// The limits of channel `ch` with estimate `est` at `t`.
    ///
    /// Past the largest mass its nets were fitted on, the estimate is blind. The air already on
    /// its way through the valve's delay counts: the inflow allowed now brings the estimated
    /// mass plus that air to the top by the end of this period, no further. It counts that air
    /// as the estimator will: at the highest density it can arrive at (the relief valve's cap)
    /// and read by a flow meter up to its class's gain error high, so that the estimate never
    /// passes the top; recomputed every period, the approach slows near the top instead of
    /// overshooting it. Below the lowest pressure of the data (plus a margin) the valve draws no
    /// more air out.
    fn of(
        ch: &Channel,
        est: &Estimate,
        (t, period_s): (f64, f64),
        (believed, to_controller): (DeadTimes, DeadTimes),
    ) -> Result<DataLimits, ScenarioError> {
        let estimate_error = |source| ScenarioError::Actuator {
            time_s: t,
            joint: ch.spec.name.clone(),
            part: "estimator",
            source: Box::new(source),
        };
        let density = |p_gauge_pa: f64| {
            ch.estimator
                .density_kg_m3(p_gauge_pa)
                .map_err(estimate_error)
        };
        let here = density(est.p_gauge_pa)?;
        let densest = density(ch.actuator.config().relief_gauge_pa.get())?.max(here);
        let gain_bound = ch
            .estimator
            .instruments()
            .map_or(0.0, |line| line.flow.spec().gain_bound.get());
        let per_m3 = densest * (1.0 + gain_bound);
        let valve = ch.actuator.valve();
        let in_flight_m3 = valve.in_flight_m3(t, believed);
        let room_kg = ch.spec.mass_limit_kg - est.mass_kg - in_flight_m3.max(0.0) * per_m3;
        let told_m3 = if to_controller == believed {
            in_flight_m3
        } else {
            valve.in_flight_m3(t, to_controller)
        };
        Ok(DataLimits {
            in_flight_kg: in_flight_m3 * here,
            told_kg: told_m3 * here,
            top_flow_m3_s: (room_kg / (per_m3 * period_s)).max(0.0),
            valve_max_m3_s: valve.config().max_flow_m3_s.get(),
            at_floor: est.p_gauge_pa < ch.spec.pressure_floor_pa,
        })
    }

    /// Whether the top binds: the inflow it allows is less than the valve's largest.
    fn at_top(&self) -> bool {
        self.top_flow_m3_s < self.valve_max_m3_s
    }
}

/// The warning that the inflow is held back at the channel's mass limit (the nets' top or its
/// air budget), with `mass_kg` of air estimated and on its way.
fn mass_limit_warning(ch: &Channel, time_s: f64, mass_kg: f64) -> Event {
    Event {
        time_s,
        joint: ch.spec.name.clone(),
        level: Level::Warning,
        what: format!(
            "estimated air mass and the air on its way ({:.2} g) near {} ({:.2} g): inflow limited",
            kg_to_g(mass_kg),
            ch.spec.mass_limit_from,
            kg_to_g(ch.spec.mass_limit_kg)
        ),
    }
}
