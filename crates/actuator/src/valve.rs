//! The proportional valve: output saturation and a pure transport delay.

use std::collections::VecDeque;

use softleg_units::convert::dm3_min_to_m3_s;
use softleg_units::{NonNegative, NonPositive, Positive};

use crate::fault::ValveFault;

/// How the valve behaves. Its types hold its rules: a delay at or above zero, an inflow limit
/// above zero, an outflow limit at or below zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValveConfig {
    /// Time from a command to the flow it sets (the paper: 0.2 s).
    pub delay_s: NonNegative,
    /// Largest flow into the actuator, m^3/s.
    pub max_flow_m3_s: Positive,
    /// Largest flow out of it, m^3/s.
    pub min_flow_m3_s: NonPositive,
}

impl Default for ValveConfig {
    /// 0.2 s delay and +-70 dm^3/min.
    fn default() -> Self {
        ValveConfig {
            delay_s: NonNegative::constant(0.2),
            max_flow_m3_s: Positive::constant(dm3_min_to_m3_s(70.0)),
            min_flow_m3_s: NonPositive::constant(dm3_min_to_m3_s(-70.0)),
        }
    }
}

/// Tolerance on time comparisons: commands and physics steps fall on grids that are sums of
/// floating-point periods.
const TIME_EPS_S: f64 = 1e-9;

/// A valve with a transport delay: a command issued at `t` sets the delivered flow from
/// `t + delay` until the next command takes over. Before the first command arrives it is shut.
///
/// A [`ValveFault`] injected into it ([`Valve::inject`]) changes what it delivers, never what
/// its controller believes it commanded: [`Valve::in_flight_m3`] is always the air the issued
/// commands bring under the configured delay, as the controller's model of its valve has it.
#[derive(Debug, Clone)]
pub struct Valve {
    config: ValveConfig,
    /// Pending and current commands: (time they take effect, saturated flow).
    queue: VecDeque<(f64, f64)>,
    /// The commands as issued, kept for the controller's own view of the air in flight:
    /// (time they take effect under the configured delay, saturated flow).
    issued: VecDeque<(f64, f64)>,
    last_command_m3_s: f64,
    fault: Option<ValveFault>,
}

impl Valve {
    /// A shut valve.
    pub fn new(config: ValveConfig) -> Valve {
        Valve {
            config,
            queue: VecDeque::with_capacity(16),
            issued: VecDeque::with_capacity(16),
            last_command_m3_s: 0.0,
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

    /// Issues a command at `time_s`; returns the flow after saturation. Commands must come in
    /// time order.
    pub fn command(&mut self, time_s: f64, flow_m3_s: f64) -> f64 {
        let flow = if flow_m3_s.is_finite() {
            flow_m3_s.clamp(
                self.config.min_flow_m3_s.get(),
                self.config.max_flow_m3_s.get(),
            )
        } else {
            0.0
        };
        self.last_command_m3_s = flow;
        let nominal = time_s + self.config.delay_s.get();
        let arrives = match self.fault {
            // No command overtakes one issued before it.
            Some(ValveFault::DeadTime(delay_s)) => self
                .queue
                .back()
                .map_or(time_s + delay_s, |last| (time_s + delay_s).max(last.0)),
            _ => nominal,
        };
        self.queue.push_back((arrives, flow));
        while self.issued.len() > 1 && self.issued[1].0 <= time_s + TIME_EPS_S {
            self.issued.pop_front();
        }
        self.issued.push_back((nominal, flow));
        flow
    }

    /// The last command after saturation (what the controller asked for, before the delay).
    pub fn commanded_m3_s(&self) -> f64 {
        self.last_command_m3_s
    }

    /// The volume (m^3, at line pressure) the valve will still deliver from `time_s` to
    /// `time_s + delay` under the commands issued so far: the air already on its way, which a
    /// controller must count before it commands more. Negative when the air is on its way out.
    pub fn in_flight_m3(&self, time_s: f64) -> f64 {
        let horizon = time_s + self.config.delay_s.get();
        let mut volume = 0.0;
        for (k, &(start, flow)) in self.issued.iter().enumerate() {
            let end = self
                .issued
                .get(k + 1)
                .map_or(horizon, |next| next.0.min(horizon));
            let from = start.max(time_s);
            if end > from {
                volume += flow * (end - from);
            }
        }
        volume
    }

    /// The flow a healthy valve would deliver at `time_s` under the commands issued (the
    /// configured delay, no fault).
    pub fn healthy_m3_s(&self, time_s: f64) -> f64 {
        self.issued
            .iter()
            .rev()
            .find(|(start, _)| *start <= time_s + TIME_EPS_S)
            .map_or(0.0, |&(_, flow)| flow)
    }

    /// The flow delivered at `time_s` (times must not go backwards between calls).
    pub fn delivered_m3_s(&mut self, time_s: f64) -> f64 {
        while self.queue.len() > 1 && self.queue[1].0 <= time_s + TIME_EPS_S {
            self.queue.pop_front();
        }
        let flow = match self.queue.front() {
            Some(&(start, flow)) if start <= time_s + TIME_EPS_S => flow,
            _ => 0.0,
        };
        match self.fault {
            Some(ValveFault::StuckClosed) => 0.0,
            Some(ValveFault::StuckOpen) => self.config.max_flow_m3_s.get(),
            Some(ValveFault::Supply(max_m3_s)) => flow.min(max_m3_s),
            Some(ValveFault::DeadTime(_)) | None => flow,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_command_arrives_after_the_delay_and_is_saturated() {
        let mut v = Valve::new(ValveConfig {
            delay_s: NonNegative::constant(0.2),
            max_flow_m3_s: Positive::constant(1.0),
            min_flow_m3_s: NonPositive::constant(-0.5),
        });
        assert_eq!(v.command(0.0, 3.0), 1.0);
        assert_eq!(v.command(0.05, -2.0), -0.5);
        assert_eq!(v.delivered_m3_s(0.0), 0.0);
        assert_eq!(v.delivered_m3_s(0.199), 0.0);
        assert_eq!(v.delivered_m3_s(0.2), 1.0);
        assert_eq!(v.delivered_m3_s(0.249), 1.0);
        assert_eq!(v.delivered_m3_s(0.25), -0.5);
        assert_eq!(v.delivered_m3_s(10.0), -0.5);
    }

    #[test]
    fn the_air_in_flight_is_what_the_issued_commands_still_deliver() {
        let mut v = Valve::new(ValveConfig {
            delay_s: NonNegative::constant(0.2),
            max_flow_m3_s: Positive::constant(10.0),
            min_flow_m3_s: NonPositive::constant(-10.0),
        });
        assert_eq!(
            v.in_flight_m3(0.0),
            0.0,
            "a shut valve has nothing on its way"
        );
        // Commands of 1, 2 and 4 m^3/s at 0, 0.05 and 0.1 s: they arrive at 0.2, 0.25, 0.3 s.
        v.command(0.0, 1.0);
        v.command(0.05, 2.0);
        v.command(0.1, 4.0);
        // At 0.1 s the window is 0.1..0.3 s: 1 x 0.05 + 2 x 0.05, and the 4 arrives at 0.3.
        assert!((v.in_flight_m3(0.1) - 0.15).abs() < 1e-12);
        // At 0.25 s (0.25..0.45): 2 x 0.05 + 4 x 0.15, the last command lasting to the horizon.
        let _ = v.delivered_m3_s(0.25);
        assert!((v.in_flight_m3(0.25) - 0.7).abs() < 1e-12);
    }
}
