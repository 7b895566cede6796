//! The proportional valve: output saturation, a dead time that may vary ([`DeadTimeModel`]),
//! and an optional first-order lag on the flow it delivers.

use std::collections::VecDeque;

use softleg_units::convert::dm3_min_to_m3_s;
use softleg_units::{NonNegative, NonPositive, Positive};

use crate::fault::ValveFault;

mod dead_time;

pub use dead_time::{DeadTimeModel, DeadTimes, FlowDirection, MAX_DEAD_TIME_S, no_overtaking};

/// How the valve behaves. Its types hold its rules: dead times and a lag at or above zero, an
/// inflow limit above zero, an outflow limit at or below zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValveConfig {
    /// Time from a command to the flow it sets (the paper: a fixed 0.2 s).
    pub dead_time: DeadTimeModel,
    /// Time constant of a first-order lag on the delivered flow, after the dead time, s (0:
    /// none, the paper's valve). Kept apart from the dead time in every name and report.
    pub lag_s: NonNegative,
    /// Largest flow into the actuator, m^3/s.
    pub max_flow_m3_s: Positive,
    /// Largest flow out of it, m^3/s.
    pub min_flow_m3_s: NonPositive,
}

impl Default for ValveConfig {
    /// A fixed 0.2 s dead time, no lag, and +-70 dm^3/min.
    fn default() -> Self {
        ValveConfig {
            dead_time: DeadTimeModel::default(),
            lag_s: NonNegative::ZERO,
            max_flow_m3_s: Positive::constant(dm3_min_to_m3_s(70.0)),
            min_flow_m3_s: NonPositive::constant(dm3_min_to_m3_s(-70.0)),
        }
    }
}

/// Tolerance on time comparisons: commands and physics steps fall on grids that are sums of
/// floating-point periods.
const TIME_EPS_S: f64 = 1e-9;

/// A command as the box issued it.
#[derive(Debug, Clone, Copy)]
struct Issued {
    /// When it was issued, s.
    time_s: f64,
    /// When a healthy valve puts it into effect (the dead-time model, no fault), s.
    healthy_s: f64,
    /// Its direction.
    direction: FlowDirection,
    /// Its flow after saturation, m^3/s.
    flow_m3_s: f64,
}

/// A valve with a dead time: a command issued at `t` sets the delivered flow from `t + d` until
/// the next command takes over, `d` given by its [`DeadTimeModel`] for the command's direction
/// and the pressure last read, and no command taking effect before an earlier one. Before the
/// first command arrives it is shut. With a lag, the delivered flow approaches the command in
/// force with that time constant.
///
/// A [`ValveFault`] injected into it ([`Valve::inject`]) changes what it delivers, never what
/// its controller believes it commanded: [`Valve::in_flight_m3`] is the air the issued commands
/// bring under the dead times the controller believes.
#[derive(Debug, Clone)]
pub struct Valve {
    config: ValveConfig,
    /// The dead-time model in force (its base moved by [`Valve::set_base_delay_s`]).
    model: DeadTimeModel,
    /// Pending and current commands: (time they take effect, saturated flow).
    queue: VecDeque<(f64, f64)>,
    /// The commands as issued, kept for the controller's own view of the air in flight.
    issued: VecDeque<Issued>,
    last_command_m3_s: f64,
    last_direction: FlowDirection,
    /// The last command's dead time as it took effect (with a fault and the queue), s.
    last_dead_time_s: Option<f64>,
    /// The lag's output at the end of the last step, m^3/s.
    lagged_m3_s: f64,
    fault: Option<ValveFault>,
}

impl Valve {
    /// A shut valve.
    pub fn new(config: ValveConfig) -> Valve {
        Valve {
            config,
            model: config.dead_time,
            queue: VecDeque::with_capacity(16),
            issued: VecDeque::with_capacity(48),
            last_command_m3_s: 0.0,
            last_direction: FlowDirection::Inflate,
            last_dead_time_s: None,
            lagged_m3_s: 0.0,
            fault: None,
        }
    }

    /// Injects a fault from now on (replacing any earlier one).
    pub fn inject(&mut self, fault: ValveFault) {
        self.fault = Some(fault);
    }

    /// The fault acting on it, if any.
    pub fn fault(&self) -> Option<ValveFault> {
        self.fault
    }

    /// Moves the dead time's base (inflating, at zero gauge pressure) to `delay_s` from now on:
    /// a schedule's step. Venting keeps its difference from inflating; commands issued before
    /// keep the dead time they were issued with.
    pub fn set_base_delay_s(&mut self, delay_s: NonNegative) {
        self.model = self.model.with_base(delay_s);
    }

    /// The dead-time model in force.
    pub fn dead_time_model(&self) -> &DeadTimeModel {
        &self.model
    }

    /// The dead time a command issued now would get in each direction with the bag at
    /// `p_gauge_pa` (an injected dead-time fault's, if any), before the queue's
    /// no-overtaking: the truth an identifier is judged against, s.
    pub fn dead_times_s(&self, p_gauge_pa: f64) -> DeadTimes {
        match self.fault {
            Some(ValveFault::DeadTime(delay_s)) => DeadTimes::both(delay_s),
            _ => self.model.dead_times(p_gauge_pa),
        }
    }

    /// The last command's dead time as it takes effect (its fault's, and no earlier than the
    /// command before it), s; `None` before the first command.
    pub fn last_dead_time_s(&self) -> Option<f64> {
        self.last_dead_time_s
    }

    /// Drops every command not yet delivered and shuts the valve: a control box that loses its
    /// power closes its (normally closed) valve, and the commands it had queued are gone.
    pub fn shut(&mut self) {
        self.queue.clear();
        self.issued.clear();
        self.last_command_m3_s = 0.0;
    }

    /// Its configuration.
    pub fn config(&self) -> &ValveConfig {
        &self.config
    }

    /// Issues a command at `time_s` with the bag at `p_gauge_pa` (for a dead time that depends
    /// on it); returns the flow after saturation. Commands must come in time order.
    pub fn command(&mut self, time_s: f64, flow_m3_s: f64, p_gauge_pa: f64) -> f64 {
        let flow = if flow_m3_s.is_finite() {
            flow_m3_s.clamp(
                self.config.min_flow_m3_s.get(),
                self.config.max_flow_m3_s.get(),
            )
        } else {
            0.0
        };
        self.last_command_m3_s = flow;
        let direction = FlowDirection::of(flow, self.last_direction);
        self.last_direction = direction;
        let delay_s = self.model.dead_time_s(direction, p_gauge_pa);
        let healthy_s = no_overtaking(time_s, delay_s, self.issued.back().map(|c| c.healthy_s));
        let arrives = match self.fault {
            Some(ValveFault::DeadTime(delay_s)) => {
                no_overtaking(time_s, delay_s, self.queue.back().map(|c| c.0))
            }
            _ => healthy_s,
        };
        self.last_dead_time_s = Some(arrives - time_s);
        self.queue.push_back((arrives, flow));
        // A command stays while a later one may not yet be in effect under any dead time
        // a controller may believe (up to the model's longest).
        while self.issued.len() > 1
            && self.issued[1].time_s + MAX_DEAD_TIME_S <= time_s + TIME_EPS_S
        {
            self.issued.pop_front();
        }
        self.issued.push_back(Issued {
            time_s,
            healthy_s,
            direction,
            flow_m3_s: flow,
        });
        flow
    }

    /// The direction of the last command (a shut one has the direction of the flow it
    /// stopped; inflating before any command).
    pub fn last_direction(&self) -> FlowDirection {
        self.last_direction
    }

    /// The last command after saturation (what the controller asked for, before the delay).
    pub fn commanded_m3_s(&self) -> f64 {
        self.last_command_m3_s
    }

    /// Whether a flow is at one of the valve's limits (a command it saturated, or one just
    /// there).
    pub fn is_saturated(&self, flow_m3_s: f64) -> bool {
        flow_m3_s >= self.config.max_flow_m3_s.get() || flow_m3_s <= self.config.min_flow_m3_s.get()
    }

    /// The volume (m^3, at line pressure) the valve will still deliver from `time_s` until a
    /// command issued now takes over, under the commands issued so far and the dead times
    /// `believed` (the controller's: assumed, identified or known): the air already on its
    /// way, which a controller must count before it commands more. Negative when the air is
    /// on its way out. No lag is counted.
    pub fn in_flight_m3(&self, time_s: f64, believed: DeadTimes) -> f64 {
        let horizon = time_s + believed.of(self.last_direction);
        let start_of = |c: &Issued, previous: Option<f64>| {
            no_overtaking(c.time_s, believed.of(c.direction), previous)
        };
        let mut volume = 0.0;
        let mut start = self.issued.front().map(|c| start_of(c, None));
        for (k, c) in self.issued.iter().enumerate() {
            let Some(this) = start else { break };
            let next = self.issued.get(k + 1).map(|n| start_of(n, Some(this)));
            let end = next.map_or(horizon, |n| n.min(horizon));
            let from = this.max(time_s);
            if end > from {
                volume += c.flow_m3_s * (end - from);
            }
            start = next;
        }
        volume
    }

    /// The flow a healthy valve would deliver at `time_s` under the commands issued (the
    /// dead-time model, no fault, no lag).
    pub fn healthy_m3_s(&self, time_s: f64) -> f64 {
        self.issued
            .iter()
            .rev()
            .find(|c| c.healthy_s <= time_s + TIME_EPS_S)
            .map_or(0.0, |c| c.flow_m3_s)
    }

    /// The flow delivered over the step of `dt_s` from `time_s` (times must not go backwards
    /// between calls): the command in force, or with a lag its exact mean over the step.
    pub fn delivered_m3_s(&mut self, time_s: f64, dt_s: f64) -> f64 {
        while self.queue.len() > 1 && self.queue[1].0 <= time_s + TIME_EPS_S {
            self.queue.pop_front();
        }
        let flow = match self.queue.front() {
            Some(&(start, flow)) if start <= time_s + TIME_EPS_S => flow,
            _ => 0.0,
        };
        let flow = match self.fault {
            Some(ValveFault::StuckClosed) => 0.0,
            Some(ValveFault::StuckOpen) => self.config.max_flow_m3_s.get(),
            Some(ValveFault::Supply(max_m3_s)) => flow.min(max_m3_s),
            Some(ValveFault::DeadTime(_)) | None => flow,
        };
        let lag_s = self.config.lag_s.get();
        if lag_s == 0.0 || dt_s <= 0.0 {
            self.lagged_m3_s = flow;
            return flow;
        }
        // q(t) = flow + (q0 - flow) e^(-t/lag): its mean over the step and its end value.
        let decay = (-dt_s / lag_s).exp();
        let gap = self.lagged_m3_s - flow;
        let mean = flow + gap * lag_s / dt_s * (1.0 - decay);
        self.lagged_m3_s = flow + gap * decay;
        mean
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn valve(delay_s: f64, max: f64, min: f64) -> Valve {
        Valve::new(ValveConfig {
            dead_time: DeadTimeModel::fixed(NonNegative::constant(delay_s)),
            lag_s: NonNegative::ZERO,
            max_flow_m3_s: Positive::constant(max),
            min_flow_m3_s: NonPositive::constant(min),
        })
    }

    #[test]
    fn a_command_arrives_after_the_delay_and_is_saturated() {
        let mut v = valve(0.2, 1.0, -0.5);
        assert_eq!(v.command(0.0, 3.0, 0.0), 1.0);
        assert_eq!(v.command(0.05, -2.0, 0.0), -0.5);
        assert_eq!(v.delivered_m3_s(0.0, 0.001), 0.0);
        assert_eq!(v.delivered_m3_s(0.199, 0.001), 0.0);
        assert_eq!(v.delivered_m3_s(0.2, 0.001), 1.0);
        assert_eq!(v.delivered_m3_s(0.249, 0.001), 1.0);
        assert_eq!(v.delivered_m3_s(0.25, 0.001), -0.5);
        assert_eq!(v.delivered_m3_s(10.0, 0.001), -0.5);
        assert!(v.is_saturated(-0.5) && !v.is_saturated(0.2));
    }

    #[test]
    fn the_air_in_flight_is_what_the_issued_commands_still_deliver() {
        let mut v = valve(0.2, 10.0, -10.0);
        let believed = DeadTimes::both(0.2);
        assert_eq!(
            v.in_flight_m3(0.0, believed),
            0.0,
            "a shut valve has nothing on its way"
        );
        // Commands of 1, 2 and 4 m^3/s at 0, 0.05 and 0.1 s: they arrive at 0.2, 0.25, 0.3 s.
        v.command(0.0, 1.0, 0.0);
        v.command(0.05, 2.0, 0.0);
        v.command(0.1, 4.0, 0.0);
        // At 0.1 s the window is 0.1..0.3 s: 1 x 0.05 + 2 x 0.05, and the 4 arrives at 0.3.
        assert!((v.in_flight_m3(0.1, believed) - 0.15).abs() < 1e-12);
        // At 0.25 s (0.25..0.45): 2 x 0.05 + 4 x 0.15, the last command lasting to the horizon.
        let _ = v.delivered_m3_s(0.25, 0.001);
        assert!((v.in_flight_m3(0.25, believed) - 0.7).abs() < 1e-12);
        // A controller that believes 0.1 s sees at 0.1 s only the 1 (0.1..0.15) and the 2
        // (0.15..0.2) still to come; the 4 would arrive at the horizon.
        assert!((v.in_flight_m3(0.1, DeadTimes::both(0.1)) - 0.15).abs() < 1e-12);
        // One that believes no dead time sees nothing in flight.
        assert_eq!(v.in_flight_m3(0.1, DeadTimes::both(0.0)), 0.0);
        // One that believes 0.4 s sees at 0.1 s the window 0.1..0.5: the 1 from 0.4 and the 2
        // from 0.45, the 4 arriving at the horizon.
        assert!((v.in_flight_m3(0.1, DeadTimes::both(0.4)) - 0.15).abs() < 1e-12);
    }

    #[test]
    fn a_shrinking_dead_time_never_lets_a_command_overtake_the_one_before() {
        let mut v = valve(0.35, 10.0, -10.0);
        v.command(0.0, 1.0, 0.0); // takes effect at 0.35
        v.set_base_delay_s(NonNegative::constant(0.1));
        v.command(0.05, 2.0, 0.0); // 0.15 would overtake: held to 0.35
        v.command(0.3, 3.0, 0.0); // 0.4
        assert!((v.last_dead_time_s().unwrap_or(0.0) - 0.1).abs() < 1e-12);
        assert_eq!(v.delivered_m3_s(0.34, 0.001), 0.0);
        // The first command lasts no time: the second replaces it as it arrives.
        assert_eq!(v.delivered_m3_s(0.35, 0.001), 2.0);
        assert!((v.delivered_m3_s(0.4, 0.001) - 3.0).abs() < 1e-15);
        assert_eq!(v.dead_times_s(0.0), DeadTimes::both(0.1));
    }

    #[test]
    fn venting_and_inflating_take_their_own_dead_times_and_a_shut_command_its_flows() {
        let mut v = Valve::new(ValveConfig {
            dead_time: DeadTimeModel {
                inflate_s: NonNegative::constant(0.1),
                vent_s: Some(NonNegative::constant(0.3)),
                per_kpa_s: 0.0,
            },
            ..ValveConfig::default()
        });
        v.command(0.0, 1e-4, 0.0);
        assert_eq!(v.last_dead_time_s(), Some(0.1));
        v.command(0.5, -1e-4, 0.0);
        assert!((v.last_dead_time_s().unwrap_or(0.0) - 0.3).abs() < 1e-12);
        // Shutting a venting valve takes venting's dead time.
        v.command(1.0, 0.0, 0.0);
        assert!((v.last_dead_time_s().unwrap_or(0.0) - 0.3).abs() < 1e-12);
        assert_eq!(v.delivered_m3_s(0.79, 0.001), 1e-4);
        assert_eq!(v.delivered_m3_s(0.8, 0.001), -1e-4);
        assert_eq!(v.delivered_m3_s(1.3, 0.001), 0.0);
    }

    #[test]
    fn a_lag_delivers_the_first_order_step_response_exactly() {
        let tau = 0.05;
        let mut v = Valve::new(ValveConfig {
            lag_s: NonNegative::constant(tau),
            ..ValveConfig::default()
        });
        let q = 1e-4;
        v.command(0.0, q, 0.0);
        let dt = 0.002;
        let mut volume = 0.0;
        let steps = 500;
        for k in 0..steps {
            volume += v.delivered_m3_s(k as f64 * dt, dt) * dt;
        }
        // From 0.2 s to 1.0 s: q (t - tau (1 - e^(-t/tau))) with t = 0.8 s.
        let t = steps as f64 * dt - 0.2;
        let exact = q * (t - tau * (1.0 - (-t / tau).exp()));
        assert!((volume - exact).abs() < 1e-12 * q, "{volume} vs {exact}");
    }
}
