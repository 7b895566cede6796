//! One control period: every actuator's sensors and estimate first, then every controller.

use softleg_actuator::{ActuatorSignals, ControlContext};
use softleg_units::convert::kg_to_g;

use super::Simulation;
use crate::ScenarioError;
use crate::channel::{Channel, Setpoint, Tick};
use crate::file::{CouplingSource, Feedback};
use crate::summary::Event;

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

impl Simulation<'_> {
    /// One control period's work at time `t`: sensors and estimator, set-points, the controllers,
    /// the valves.
    pub(super) fn control(&mut self, t: f64) -> Result<(), ScenarioError> {
        let leads = Leads::at(t, &self.channels);
        let mut signals = std::mem::take(&mut self.signals);
        for (i, s) in signals.iter_mut().enumerate() {
            *s = self.sense(i, t, &leads)?;
        }
        let period = self.scenario.file.control.period_s.get();
        let ctx = ControlContext::new(t, period, &signals, self.mechanics.statics());
        for (i, ch) in self.channels.iter_mut().enumerate() {
            let s = &signals[i];
            let u = ch
                .controller
                .update(&ctx, i)
                .map_err(|source| ScenarioError::Controller {
                    time_s: t,
                    joint: ch.spec.joint.clone(),
                    controller: ch.controller.kind().to_string(),
                    source: Box::new(source),
                })?;
            if !u.is_finite() {
                return Err(ScenarioError::NonFiniteFlow {
                    time_s: t,
                    joint: ch.spec.joint.clone(),
                    controller: ch.controller.kind().to_string(),
                    flow_m3_s: u,
                });
            }
            let u = u.clamp(s.flow_min_m3_s, s.flow_max_m3_s);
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
            ch.actuator.command_flow(t, u);
        }
        self.signals = signals;
        Ok(())
    }

    /// Channel `i`'s signals at `t`: the true pressure read, the period's mean flow, the
    /// estimator's sample, the set-point, the fed-back angle and the flow it can take; the
    /// events of the nets' top and of evaluations outside the confidence box.
    fn sense(&mut self, i: usize, t: f64, leads: &Leads) -> Result<ActuatorSignals, ScenarioError> {
        let theta = self.mechanics.bending_rad(i, &self.channels[i]);
        let feedback = self.scenario.file.feedback;
        let ch = &mut self.channels[i];
        let (p_true, _) = ch
            .actuator
            .sense(theta)
            .map_err(|source| ScenarioError::Actuator {
                time_s: t,
                joint: ch.spec.joint.clone(),
                part: "plant",
                source: Box::new(source),
            })?;
        let flow_mean = ch.actuator.take_mean_flow_m3_s();
        ch.state.mean_flow_m3_s = flow_mean;
        let est = ch
            .estimator
            .sample(t, flow_mean, p_true)
            .map_err(|source| ScenarioError::Actuator {
                time_s: t,
                joint: ch.spec.joint.clone(),
                part: "estimator",
                source: Box::new(source),
            })?;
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
        // The controller's own limit: past the largest mass its nets were fitted on, its
        // estimate is blind, so no more air goes in (and the run says so once).
        let at_top = est.mass_kg >= ch.spec.mass_limit_kg;
        if at_top && !ch.state.at_mass_limit {
            self.events.push(Event {
                time_s: t,
                joint: ch.spec.joint.clone(),
                what: format!(
                    "estimated air mass at the nets' top ({:.2} g): inflow stopped",
                    kg_to_g(ch.spec.mass_limit_kg)
                ),
            });
        }
        ch.state.at_mass_limit = at_top;
        let outside = ch.actuator.out_of_box().outside + ch.estimator.out_of_box().outside;
        let growing = outside > ch.state.outside_before;
        if growing && !ch.state.outside_active {
            self.events.push(Event {
                time_s: t,
                joint: ch.spec.joint.clone(),
                what: "a net was evaluated outside its confidence box".into(),
            });
        }
        ch.state.outside_active = growing;
        ch.state.outside_before = outside;
        ch.stats.peak_p_pa = ch.stats.peak_p_pa.max(p_true);
        ch.ticks.push(Tick {
            time_s: t,
            theta_rad: theta,
            estimate_rad: est.theta_rad,
            mass_kg: ch.actuator.mass_kg(),
            p_pa: p_true,
        });
        Ok(ActuatorSignals {
            setpoint_rad: setpoint,
            feedback_rad: measured,
            estimate: est,
            flow_min_m3_s: if ch.actuator.is_empty() {
                0.0
            } else {
                f64::NEG_INFINITY
            },
            flow_max_m3_s: if at_top || ch.actuator.is_full() {
                0.0
            } else {
                f64::INFINITY
            },
        })
    }
}
