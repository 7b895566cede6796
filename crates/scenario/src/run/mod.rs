//! Running a scenario: the control loop around the actuators and their mechanics.
//!
//! [`Simulation`] owns one run. Each control period it reads every actuator's sensors and
//! estimator, asks each actuator's [`Controller`] for a flow (with every actuator's signals and
//! a statics model of the leg in the [`softleg_actuator::ControlContext`]), and commands the
//! valves; then it takes the period's physics steps, in each of which the mechanics ask the
//! actuators for their torques through the joint-torque plugin interface. See ARCHITECTURE.md
//! for who calls whom.

mod control;
mod faults;
mod finish;
mod sensors;
mod setup;
mod supply;

use std::time::Instant;

use softleg_actuator::{ActuatorSignals, Controller, LineInstruments, TorqueSign};
use softleg_bench::sensors::Gains;
use softleg_units::convert::{kg_to_g, m3_s_to_dm3_min, pa_to_kpa};
use softleg_wearer::Adaptation;

use crate::ScenarioError;
use crate::assets::Assets;
use crate::channel::Channel;
use crate::file::{Condition, Device, LoadMode, ScenarioFile};
use crate::mechanics::{ClosedForm, Mechanics, Multibody};
use crate::observe::{ActuatorFrame, Frame, Observer, Start, Unobserved};
use crate::scenario::Scenario;
use crate::series::{self, Series};
use crate::summary::{Event, Level, Summary};

/// One trial of a protocol's condition: the person as practice has left them, and the sensor
/// noise it draws.
#[derive(Debug, Clone)]
pub struct Trial {
    /// The condition.
    pub condition: Condition,
    /// What the human wearer has learned of this movement in this condition (`None`: naive).
    pub learned: Option<Adaptation>,
    /// The seed of the trial's sensor noise (the scenario's `seed` for a recorded trial).
    pub seed: u64,
    /// Whether the file's `[[faults]]` strike this trial (a recorded trial with the device
    /// assisting; never a practice trial).
    pub with_faults: bool,
}

/// What a run produces.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The time series, one row per control period.
    pub series: Series,
    /// The summary.
    pub summary: Summary,
    /// What a human wearer knows after this trial, for the next trial of the same movement
    /// (`None` for a wearer that does not learn).
    pub learned: Option<Adaptation>,
}

/// One run of a scenario, built and ready: its channels (one per actuator), its mechanics, its
/// events. [`Scenario::run`] builds one and runs it; build one yourself to replace a
/// controller ([`Simulation::set_controller`]) before [`Simulation::run`].
pub struct Simulation<'a> {
    scenario: &'a Scenario,
    assets: &'a Assets,
    channels: Vec<Channel>,
    mechanics: Mechanics,
    dt_s: f64,
    substeps: usize,
    wearer_work_j: f64,
    events: Vec<Event>,
    shortfall_active: bool,
    /// Events handed to the observer so far: the run's own, and each actuator's.
    emitted: usize,
    emitted_per_channel: Vec<usize>,
    /// This period's signals of every actuator (kept to spare an allocation per period).
    signals: Vec<ActuatorSignals>,
    /// Whether faults are injected into this run (its CSV then has their columns).
    faulted: bool,
    /// The air supply the valves share, and this period's flow commands before it shares them.
    supply: supply::SharedSupply,
    flows_m3_s: Vec<f64>,
}

impl std::fmt::Debug for Simulation<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("scenario", &self.scenario.name)
            .field("actuated", &self.actuated())
            .finish_non_exhaustive()
    }
}

/// An observer's failure at `time_s` as the run's error, its own error kept as the cause.
fn observed<E: std::error::Error + Send + Sync + 'static>(
    time_s: f64,
) -> impl FnOnce(E) -> ScenarioError {
    move |e| ScenarioError::Observer {
        time_s,
        source: Box::new(e),
    }
}

/// A warning at the start for each actuator whose `[actuators.closed_form]` sets one of the
/// paper-mode readings: on the leg they do not apply, and the run says so rather than ignore
/// them unseen.
fn ignored_paper_options(f: &ScenarioFile) -> Vec<Event> {
    f.actuators
        .iter()
        .filter(|a| a.worn)
        .filter_map(|a| {
            let spec = &a.closed_form;
            let set: Vec<&str> = [
                ("upper_stop_deg", spec.upper_stop_deg.is_some()),
                ("load_range_deg", spec.load_range_deg.is_some()),
                ("torque", spec.torque != TorqueSign::PushOnly),
            ]
            .into_iter()
            .filter_map(|(name, given)| given.then_some(name))
            .collect();
            (!set.is_empty()).then(|| Event {
                time_s: 0.0,
                joint: a.name().to_string(),
                level: Level::Warning,
                what: format!(
                    "closed_form.{} is read in closed-form mode only; this run on the leg ignores it (the bag pushes only)",
                    set.join(", closed_form.")
                ),
            })
        })
        .collect()
}

impl<'a> Simulation<'a> {
    /// Builds the run: channels, controllers as the file selects them, mechanics, wearer.
    pub fn new(
        scenario: &'a Scenario,
        assets: &'a Assets,
    ) -> Result<Simulation<'a>, ScenarioError> {
        Simulation::for_condition(scenario, assets, Condition::Assist)
    }

    /// Builds the run of one of the protocol's conditions: with the device assisting (what
    /// [`Simulation::new`] builds), worn and vented, or taken off. The wearer's intended
    /// movement and the seed are the same in each.
    pub fn for_condition(
        scenario: &'a Scenario,
        assets: &'a Assets,
        condition: Condition,
    ) -> Result<Simulation<'a>, ScenarioError> {
        Simulation::trial(
            scenario,
            assets,
            Trial {
                condition,
                learned: None,
                seed: scenario.file.seed,
                with_faults: true,
            },
        )
    }

    /// Builds one trial of a condition: the person as earlier trials of the same movement
    /// left them, and the trial's own sensor seed. The run's output carries what the person
    /// knows after it ([`RunOutput::learned`]).
    pub fn trial(
        scenario: &'a Scenario,
        assets: &'a Assets,
        trial: Trial,
    ) -> Result<Simulation<'a>, ScenarioError> {
        // A `Scenario` holds a checked file: nothing to check again here.
        let f = &scenario.file;
        let Trial {
            condition,
            learned,
            seed,
            with_faults,
        } = trial;
        let mut channels = match condition.device() {
            Device::Assisting => setup::channels(f, assets, seed)?,
            Device::Absent | Device::Vented => Vec::new(),
        };
        let faulted = with_faults && !channels.is_empty() && !f.faults.is_empty();
        if faulted {
            let movement = crate::mechanics::movement(f)
                .ok()
                .map(|m| (m.start_s(), m.end_s()));
            let onsets = faults::onsets(f, movement)?;
            faults::inject(f, &onsets, &mut channels);
        }
        let mechanics = match f.load {
            LoadMode::ClosedForm => Mechanics::ClosedForm(ClosedForm::new(f, &channels)?),
            LoadMode::Multibody => Mechanics::Multibody(Box::new(Multibody::new(
                f,
                assets,
                &mut channels,
                condition,
                learned,
            )?)),
        };
        let n = channels.len();
        // What the file's reader was told before the run stays in its summary.
        let mut events: Vec<Event> = f
            .cautions()
            .into_iter()
            .map(|what| Event {
                time_s: 0.0,
                joint: String::new(),
                level: Level::Warning,
                what,
            })
            .collect();
        if (f.load, condition.device()) == (LoadMode::Multibody, Device::Assisting) {
            events.extend(ignored_paper_options(f));
        }
        let bags: Vec<(&str, &str)> = channels
            .iter()
            .map(|c| (c.spec.name.as_str(), c.spec.joint.as_str()))
            .collect();
        let supply = supply::SharedSupply::new(&f.supply, &bags);
        Ok(Simulation {
            scenario,
            assets,
            channels,
            mechanics,
            dt_s: f.physics.dt_s.get(),
            substeps: (f.control.period_s.get() / f.physics.dt_s.get()).round() as usize,
            wearer_work_j: 0.0,
            events,
            shortfall_active: false,
            emitted: 0,
            emitted_per_channel: vec![0; n],
            signals: vec![ActuatorSignals::default(); n],
            faulted,
            supply,
            flows_m3_s: vec![0.0; n],
        })
    }

    /// The actuated joints, in the run's order.
    pub fn actuated(&self) -> Vec<&str> {
        self.channels.iter().map(|c| c.spec.name.as_str()).collect()
    }

    /// Replaces the controller of the actuator on `joint`.
    pub fn set_controller(
        &mut self,
        joint: &str,
        controller: Box<dyn Controller>,
    ) -> Result<(), ScenarioError> {
        let known = self.actuated().join(", ");
        let ch = self
            .channels
            .iter_mut()
            .find(|c| c.spec.name == joint)
            .ok_or_else(|| ScenarioError::Invalid {
                field: "actuators".into(),
                message: format!("no actuator on joint '{joint}' (there are: {known})"),
            })?;
        ch.controller = controller;
        Ok(())
    }

    /// Runs to the end with an observer watching.
    pub fn run<O: Observer + ?Sized>(
        mut self,
        observer: &mut O,
    ) -> Result<RunOutput, ScenarioError> {
        let clock = Instant::now();
        let f = &self.scenario.file;
        let period = f.control.period_s.get();
        let ticks = (f.duration_s.get() / period).round() as usize;
        let actuated: Vec<String> = self.channels.iter().map(|c| c.spec.name.clone()).collect();
        let wearer_joints = self.mechanics.wearer_only_names();
        let leg_joints = self.mechanics.joint_names();
        let mut columns = series::columns(&actuated, &leg_joints);
        if self.faulted {
            columns.extend(faults::columns(&actuated));
        }
        let mut series = Series::new(columns);
        let mut row = Vec::with_capacity(series.columns().len());
        let mut steps: u64 = 0;
        let provenance = self.provenance();
        observer
            .start(&Start {
                name: &self.scenario.name,
                scenario: f,
                provenance: &provenance,
                description: &self.assets.description,
                actuated,
                actuated_joints: self.channels.iter().map(|c| c.spec.joint.clone()).collect(),
                wearer_joints,
            })
            .map_err(observed(0.0))?;
        let frame_period = observer.period_s();
        let mut next_frame_s = 0.0;
        let mut frames = vec![ActuatorFrame::default(); self.channels.len()];
        let mut wearer = Vec::new();
        let mut leg_row = Vec::new();
        for k in 0..=ticks {
            let t = k as f64 * period;
            self.control(t)?;
            self.frames(&mut frames, &mut wearer);
            self.mechanics.joint_row(&mut leg_row);
            series::row(t, &frames, &leg_row, &mut row);
            if self.faulted {
                faults::row(t, &self.channels, &mut row);
            }
            series.push(&row).map_err(|len| ScenarioError::Diverged {
                time_s: t,
                message: format!(
                    "a row of {len} values for {} columns",
                    series.columns().len()
                ),
            })?;
            self.emit_events(observer)?;
            for s in 0..=self.substeps {
                let ts = t + s as f64 * self.dt_s;
                if ts >= next_frame_s - 1e-9 && (s < self.substeps || k == ticks) {
                    if s > 0 {
                        self.frames(&mut frames, &mut wearer);
                    }
                    observer
                        .frame(&Frame {
                            time_s: ts,
                            step: steps,
                            actuators: &frames,
                            wearer_torques_nm: &wearer,
                            leg: self.mechanics.leg(),
                        })
                        .map_err(observed(ts))?;
                    next_frame_s += frame_period;
                }
                if k == ticks || s == self.substeps {
                    break;
                }
                self.physics_step(ts)?;
                steps += 1;
            }
        }
        let wall_s = clock.elapsed().as_secs_f64();
        if self.faulted {
            self.note_missed(ticks as f64 * period);
        }
        let summary = self.summarize(steps, wall_s, &series);
        self.emit_events(observer)?;
        // The completion is known only now.
        let end_s = ticks as f64 * period;
        if let Some(t) = summary.completed_at_s {
            observer
                .event(&Event::completion(t, f.completion.hold_s.get()))
                .map_err(observed(t))?;
        }
        observer.finish(&summary).map_err(observed(end_s))?;
        let learned = match &self.mechanics {
            Mechanics::Multibody(m) => m.wearer.learned(),
            Mechanics::ClosedForm(_) => None,
        };
        Ok(RunOutput {
            series,
            summary,
            learned,
        })
    }

    /// An ERROR event at the end for each fault that changed the device and that its box never
    /// found: a missed fault is reported from the plant's side, never hidden.
    fn note_missed(&mut self, end_s: f64) {
        let response = self.scenario.file.safety.response;
        for ch in &self.channels {
            if let Some(r) = ch.faults.report(response)
                && r.missed
            {
                self.events.push(Event {
                    time_s: end_s,
                    joint: ch.spec.name.clone(),
                    level: Level::Error,
                    what: format!(
                        "fault missed: {} changed the device from {:.2} s and the control box never found it",
                        r.kind.unwrap_or_default(),
                        r.effective_s.unwrap_or(f64::NAN)
                    ),
                });
            }
        }
    }

    /// The state now: one frame per actuator, and the wearer's torques on its other joints.
    fn frames(&self, frames: &mut [ActuatorFrame], wearer: &mut Vec<f64>) {
        for (i, (ch, fr)) in self.channels.iter().zip(frames.iter_mut()).enumerate() {
            let theta = self.mechanics.bending_rad(i, ch);
            let (p, tau) = ch.actuator.peek(theta);
            let est = ch.estimator.last().copied().unwrap_or_default();
            *fr = ActuatorFrame {
                command_deg: ch.state.setpoint_rad.to_degrees(),
                angle_deg: theta.to_degrees(),
                estimate_deg: est.theta_rad.to_degrees(),
                mass_g: kg_to_g(ch.actuator.mass_kg()),
                mass_estimate_g: kg_to_g(est.mass_kg),
                pressure_kpa: pa_to_kpa(p),
                pressure_measured_kpa: pa_to_kpa(est.p_gauge_pa),
                torque_nm: tau.max(0.0),
                torque_estimate_nm: est.torque_nm,
                torque_command_nm: ch.state.torque_command_nm,
                flow_command_dm3_min: m3_s_to_dm3_min(ch.actuator.valve().commanded_m3_s()),
                flow_mean_dm3_min: m3_s_to_dm3_min(ch.state.mean_flow_m3_s),
                flow_delivered_dm3_min: m3_s_to_dm3_min(ch.actuator.readout().flow_m3_s),
                load_nm: self.mechanics.load_nm(i, ch),
                wearer_torque_nm: self.mechanics.wearer_torque_nm(ch),
                dead_time_s: ch.timing.last().0,
                identified_delay_s: ch.timing.last().1,
                delay_confidence: ch.timing.confidence(ch.actuator.valve()),
            };
        }
        self.mechanics.wearer_only_torques(wearer);
    }

    /// One physics step from `t`: the mechanics step with the actuators as plugins; then each
    /// actuator's statistics, its faults, the wearer's shortfalls and divergence are checked.
    fn physics_step(&mut self, t: f64) -> Result<(), ScenarioError> {
        self.mechanics
            .step(t, self.dt_s, &mut self.channels, &mut self.wearer_work_j);
        for ch in &mut self.channels {
            if let Some(source) = ch.actuator.take_fault() {
                return Err(ScenarioError::Actuator {
                    time_s: t,
                    joint: ch.spec.name.clone(),
                    part: "plant",
                    source: Box::new(source),
                });
            }
            ch.note_step();
        }
        if let Mechanics::Multibody(m) = &self.mechanics {
            let shortfall = m.shortfall();
            if shortfall.is_some() != self.shortfall_active {
                self.shortfall_active = shortfall.is_some();
                self.events.push(Event {
                    time_s: t,
                    joint: "hip".into(),
                    level: if shortfall.is_some() {
                        Level::Warning
                    } else {
                        Level::Info
                    },
                    what: match shortfall {
                        Some(why) => format!("balance out of reach: {why}"),
                        None => "balance restored".into(),
                    },
                });
            }
            if m.diverged() {
                return Err(ScenarioError::Diverged {
                    time_s: t,
                    message: "the multibody diverged (non-finite joint angle)".into(),
                });
            }
        }
        Ok(())
    }
}

impl Scenario {
    /// The flow meter and gauge each worn actuator's estimator reads through in a run of seed
    /// `seed`, by actuator name, and where their gains come from (`[sensors] gains`): the unit
    /// a calibration session (`softleg calibrate --scenario`) measures.
    pub fn unit_instruments(
        &self,
        assets: &Assets,
        seed: u64,
    ) -> Result<(Vec<(String, LineInstruments)>, Gains), ScenarioError> {
        sensors::unit_instruments(self.file(), assets, seed)
    }

    /// Runs the scenario once: one trial of its main condition (the device assisting, if it
    /// has actuators), by a person with no practice. [`Scenario::run_protocol`] runs the
    /// protocol's conditions, each after its practice.
    pub fn run(&self) -> Result<RunOutput, ScenarioError> {
        self.run_observed(&mut Unobserved)
    }

    /// Runs the scenario with an observer (a recorder) watching.
    pub fn run_observed<O: Observer + ?Sized>(
        &self,
        observer: &mut O,
    ) -> Result<RunOutput, ScenarioError> {
        let assets = self.assets()?;
        Simulation::new(self, &assets)?.run(observer)
    }
}
