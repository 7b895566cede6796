//! The rules no single field can check: consistency between fields. Each refusal names the
//! dotted path of the field. A value's own rule (a sign, a range) is its type's
//! (`softleg_units`), checked by the parser.

use super::{ActuatorSpec, CommandSpec, Condition, LoadMode, ScenarioFile, WearerKind};
use crate::ScenarioError;

fn bad(field: String, message: String) -> Result<(), ScenarioError> {
    Err(ScenarioError::Invalid { field, message })
}

impl ScenarioFile {
    /// Checks the rules between fields: the control period a whole number of physics steps,
    /// a name of its own for each actuator (a second bag on a joint needs one), a coupled command
    /// following the other of knee and ankle, a controller given in one form only, and what the
    /// supply's priority names.
    pub(crate) fn check_consistency(&self) -> Result<(), ScenarioError> {
        self.check_ranges()?;
        let (period_s, dt_s) = (self.control.period_s.get(), self.physics.dt_s.get());
        let steps = period_s / dt_s;
        if steps < 1.0 || (steps - steps.round()).abs() > 1e-6 * steps {
            return bad(
                "control.period_s".into(),
                format!("{period_s} s is not a whole number of physics steps of {dt_s} s"),
            );
        }
        if let Some(Err(e)) = self.control.tracker.map(|t| t.tracker()) {
            let key = match e {
                softleg_actuator::TrackerError::Alpha(_) => "control.tracker.alpha",
                softleg_actuator::TrackerError::Beta(_) => "control.tracker.beta",
            };
            return bad(key.into(), e.to_string());
        }
        for (i, a) in self.actuators.iter().enumerate() {
            let field = |name: &str| format!("actuators[{i}].{name}");
            check_name(self, i, a, &field)?;
            if let CommandSpec::Coupled { to, .. } = &a.command
                && self.leader(a).is_none()
            {
                return bad(
                    field("command.to"),
                    format!(
                        "a coupled '{}' must follow the other of knee and ankle, which needs an actuator with a command of its own; got '{to}'",
                        a.joint
                    ),
                );
            }
            if a.cap_kpa.is_some() && a.relief_kpa.is_some() {
                return bad(
                    field("relief_kpa"),
                    "relief_kpa is the older name of cap_kpa: give one of them".into(),
                );
            }
            check_control_given_once(a, &field)?;
            check_closed_form(a, &field)?;
            check_delay_schedule(a, &field)?;
        }
        self.check_learning()?;
        self.check_faults()?;
        self.check_supply()?;
        self.check_protocol()
    }

    /// What a run of this file should be told before it starts: older keys still read, and
    /// values that are legal but that the device or its nets cannot honour.
    pub fn cautions(&self) -> Vec<String> {
        let mut notes = Vec::new();
        // A run that ends before the person can have stood and held still.
        if self.wearer.kind == WearerKind::Human
            && let Ok(m) = crate::mechanics::movement(self)
        {
            let needed_s = m.end_s() + self.completion.hold_s.get();
            if self.duration_s.get() < needed_s {
                notes.push(format!(
                    "duration_s {} s ends before the movement does (at {} s) and the {} s hold that completes it: no condition can complete",
                    super::shown(self.duration_s.get()),
                    super::shown(m.end_s()),
                    super::shown(self.completion.hold_s.get())
                ));
            }
        }
        for (i, a) in self.actuators.iter().enumerate() {
            if a.relief_kpa.is_some() {
                notes.push(format!(
                    "actuators[{i}].relief_kpa is the older name of cap_kpa; it is still read, but rename it"
                ));
            }
            let cap = a.cap_kpa().get();
            if cap > super::actuator::DEFAULT_CAP_KPA {
                notes.push(format!(
                    "actuators[{i}].cap_kpa {} kPa is above {} kPa, the top of the pressures the paper's nets were fitted on: the bag may be asked for pressures the nets do not know",
                    super::shown(cap),
                    super::actuator::DEFAULT_CAP_KPA
                ));
            }
        }
        notes
    }

    /// Each fault on a joint with an actuator, with one onset inside the run, and only its own
    /// kind's sizes.
    fn check_faults(&self) -> Result<(), ScenarioError> {
        for (i, fault) in self.faults.iter().enumerate() {
            let field = |name: &str| format!("faults[{i}].{name}");
            if !self
                .actuators
                .iter()
                .any(|a| a.worn && a.name() == fault.joint)
            {
                let known: Vec<&str> = self
                    .actuators
                    .iter()
                    .filter(|a| a.worn)
                    .map(|a| a.name())
                    .collect();
                return bad(
                    field("joint"),
                    format!(
                        "no actuator on joint '{}' (there are: {})",
                        fault.joint,
                        if known.is_empty() {
                            "none".to_string()
                        } else {
                            known.join(", ")
                        }
                    ),
                );
            }
            if self.faults[..i].iter().any(|g| g.joint == fault.joint) {
                return bad(
                    field("joint"),
                    format!(
                        "joint '{}' has a fault already: one fault per actuator (run another as its own scenario or sweep point)",
                        fault.joint
                    ),
                );
            }
            match (fault.onset_s, fault.onset) {
                (Some(_), Some(_)) => {
                    return bad(field("onset"), "give onset_s or onset, not both".into());
                }
                (None, None) => {
                    return bad(
                        field("onset_s"),
                        "a fault needs onset_s (s) or onset (hold, mid-rise, standing)".into(),
                    );
                }
                (Some(t), None) if t.get() >= self.duration_s.get() => {
                    return bad(
                        field("onset_s"),
                        format!(
                            "{} s is not before the run's end ({} s)",
                            t.get(),
                            self.duration_s.get()
                        ),
                    );
                }
                _ => {}
            }
            check_fault_sizes(fault, &field, self.control.period_s.get())?;
        }
        Ok(())
    }

    /// The learning model's retentions are fractions kept per trial, so at most 1, and the
    /// compressed slow process keeps a retention of at least 0.
    fn check_learning(&self) -> Result<(), ScenarioError> {
        let l = &self.wearer.human.learning;
        let field = |name: &str| format!("wearer.human.learning.{name}");
        for (name, value) in [
            ("fast_retention", l.fast_retention.get()),
            ("slow_retention", l.slow_retention.get()),
        ] {
            if value > 1.0 {
                return bad(
                    field(name),
                    format!(
                        "a retention is the part kept from one trial to the next, at most 1; got {value}"
                    ),
                );
            }
        }
        let p = &self.wearer.human.pacing;
        if p.stop_lag_deg.get() <= p.slow_lag_deg.get() {
            return bad(
                "wearer.human.pacing.stop_lag_deg".into(),
                format!(
                    "the lag at which the person stops ({} deg) must exceed the one at which they start to slow ({} deg)",
                    p.stop_lag_deg.get(),
                    p.slow_lag_deg.get()
                ),
            );
        }
        let kept = 1.0 - l.compression.get() * (1.0 - l.slow_retention.get());
        if kept < 0.0 {
            return bad(
                field("compression"),
                format!(
                    "{} times the slow process's forgetting ({:.3} per trial) leaves a retention of {kept:.3}; it must stay at least 0",
                    l.compression.get(),
                    1.0 - l.slow_retention.get()
                ),
            );
        }
        Ok(())
    }

    /// The protocol's conditions: at least one, none twice; without the device (no-exo,
    /// zero-torque) only on the leg with the human wearer, who moves by itself.
    fn check_protocol(&self) -> Result<(), ScenarioError> {
        let c = &self.protocol.conditions;
        if c.is_empty() {
            return bad(
                "protocol.conditions".into(),
                "no condition to run (give some of \"no-exo\", \"zero-torque\", \"assist-naive\", \"assist\")".into(),
            );
        }
        if let Some(k) = (1..c.len()).find(|&k| c[..k].contains(&c[k])) {
            return bad(
                format!("protocol.conditions[{k}]"),
                format!("\"{}\" is listed twice", c[k].name()),
            );
        }
        let passive = c.iter().any(|c| *c != Condition::Assist);
        if (c.contains(&Condition::AssistNaive)
            || self.protocol.habituation_trials.is_some_and(|n| n > 0))
            && self.wearer.kind != WearerKind::Human
        {
            return bad(
                "protocol.habituation_trials".into(),
                "practice and a naive trial need a wearer who learns ([wearer] kind = \"human\")"
                    .into(),
            );
        }
        if passive && (self.wearer.kind != WearerKind::Human || self.load != LoadMode::Multibody) {
            return bad(
                "protocol.conditions".into(),
                "no-exo and zero-torque need the leg (load = \"multibody\") and a wearer who \
                 moves by itself ([wearer] kind = \"human\")"
                    .into(),
            );
        }
        if self.wearer.kind == WearerKind::Human && self.load != LoadMode::Multibody {
            return bad(
                "wearer.kind".into(),
                "the human wearer needs the leg (load = \"multibody\")".into(),
            );
        }
        Ok(())
    }

    /// Every bag the supply's priority names is worn (by its name or its joint).
    fn check_supply(&self) -> Result<(), ScenarioError> {
        for (k, named) in self.supply.priority.iter().enumerate() {
            let worn = self
                .actuators
                .iter()
                .any(|a| a.worn && (a.name() == named || &a.joint == named));
            if !worn {
                return bad(
                    format!("supply.priority[{k}]"),
                    format!("'{named}' is no worn bag's name or joint"),
                );
            }
        }
        Ok(())
    }

    /// The index of the actuator a coupled command follows: the other of knee and ankle, with a
    /// command of its own. `None` for a command of its own, or a coupling that breaks that rule.
    pub fn leader(&self, a: &ActuatorSpec) -> Option<usize> {
        let CommandSpec::Coupled { to, .. } = &a.command else {
            return None;
        };
        let pair = softleg_leg::paper::Coupling::between(&a.joint, to).is_some();
        let index = self.actuators.iter().position(|b| &b.joint == to)?;
        let own = self.actuators[index].command.own_target().is_some();
        (pair && own).then_some(index)
    }
}

/// An actuator's name: its own among the file's (a second bag on a joint needs a `name`), and
/// one an output column can carry (lower-case letters, digits and `_`, starting with a letter).
fn check_name(
    f: &ScenarioFile,
    i: usize,
    a: &ActuatorSpec,
    field: &dyn Fn(&str) -> String,
) -> Result<(), ScenarioError> {
    let name = a.name();
    let well_formed = name.starts_with(|c: char| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if !well_formed {
        return bad(
            field("name"),
            format!(
                "'{name}': a name is lower-case letters, digits and '_', starting with a letter"
            ),
        );
    }
    if f.load == LoadMode::ClosedForm
        && a.worn
        && f.actuators[..i]
            .iter()
            .any(|b| b.worn && b.joint == a.joint)
    {
        return bad(
            field("joint"),
            format!(
                "closed-form mode has one paper joint per actuator: two bags on '{}' need the multibody leg",
                a.joint
            ),
        );
    }
    if a.worn && a.joint == "hip" && f.wearer.kind != WearerKind::Human {
        return bad(
            field("joint"),
            "a hip bag needs the human wearer (the cooperative one servos the hip to its balance)"
                .into(),
        );
    }
    if let Some(b) = f.actuators[..i].iter().find(|b| b.name() == name) {
        return bad(
            if a.name.is_some() {
                field("name")
            } else {
                field("joint")
            },
            if b.joint == a.joint && a.name.is_none() {
                format!(
                    "joint '{}' has an actuator already: give a second (stacked) bag a name of its own",
                    a.joint
                )
            } else {
                format!("two actuators are named '{name}'")
            },
        );
    }
    Ok(())
}

/// A fault's sizes: only its own kind's, each within what a real part can show, spikes no
/// closer than the control period.
fn check_fault_sizes(
    fault: &super::FaultSpec,
    field: &dyn Fn(&str) -> String,
    period_s: f64,
) -> Result<(), ScenarioError> {
    let allowed = fault.kind.sizes();
    if let Some(extra) = fault
        .given_sizes()
        .into_iter()
        .find(|n| !allowed.contains(n))
    {
        return bad(
            field(extra),
            format!(
                "kind '{}' takes {}",
                fault.kind.name(),
                if allowed.is_empty() {
                    "no size".to_string()
                } else {
                    allowed.join(", ")
                }
            ),
        );
    }
    // Sizes a real part can show: a gauge within its range, a meter within a few
    // times the valve's flow, a gain that keeps the reading's sign, a hole the bag can
    // have, a dead time a line can have.
    let bounds: [(&str, Option<f64>, f64, f64); 7] = [
        (
            "offset_kpa",
            fault.offset_kpa.map(|x| x.get()),
            -100.0,
            100.0,
        ),
        ("spike_kpa", fault.spike_kpa.map(|x| x.get()), -100.0, 100.0),
        (
            "offset_dm3_min",
            fault.offset_dm3_min.map(|x| x.get()),
            -1000.0,
            1000.0,
        ),
        (
            "spike_dm3_min",
            fault.spike_dm3_min.map(|x| x.get()),
            -1000.0,
            1000.0,
        ),
        ("gain", fault.gain.map(|x| x.get()), -0.99, 10.0),
        ("area_mm2", fault.area_mm2.map(|x| x.get()), 0.0, 1000.0),
        ("delay_s", fault.delay_s.map(|x| x.get()), 0.0, 10.0),
    ];
    for (name, value, lo, hi) in bounds {
        if let Some(v) = value
            && !(lo..=hi).contains(&v)
        {
            let shown = if v.abs() < 1e6 {
                v.to_string()
            } else {
                format!("{v:e}")
            };
            return bad(field(name), format!("{shown} is outside {lo}..={hi}"));
        }
    }
    if let Some(every) = fault.every_s
        && every.get() < period_s
    {
        return bad(
            field("every_s"),
            format!(
                "spikes {} s apart are closer than the control period ({} s): the box reads once a period",
                every.get(),
                period_s
            ),
        );
    }
    if let Some(f) = fault.inflow_fraction
        && f.get() > 1.0
    {
        return bad(
            field("inflow_fraction"),
            format!("a part of the valve's inflow, at most 1; got {}", f.get()),
        );
    }
    Ok(())
}

/// The closed-form joint's ranges: the upper stop above the start angle and the lower stop
/// (the start angle unless `stop_deg` is given), and a load range that is one.
fn check_closed_form(
    a: &ActuatorSpec,
    field: &dyn Fn(&str) -> String,
) -> Result<(), ScenarioError> {
    let spec = &a.closed_form;
    let lower_deg = spec
        .stop_deg
        .map_or(a.start_deg.get(), |d| d.get().max(a.start_deg.get()));
    if let Some(upper) = spec.upper_stop_deg
        && upper.get() <= lower_deg
    {
        return bad(
            field("closed_form.upper_stop_deg"),
            format!(
                "{} deg is not above the start angle and the lower stop ({lower_deg} deg)",
                upper.get()
            ),
        );
    }
    if let Some([low, high]) = spec.load_range_deg
        && low.get() >= high.get()
    {
        return bad(
            field("closed_form.load_range_deg"),
            format!(
                "[{}, {}] deg is not a range: the first angle must be below the second",
                low.get(),
                high.get()
            ),
        );
    }
    Ok(())
}

/// A dead-time schedule's times rise strictly; an identifier's confidence is at most 1.
fn check_delay_schedule(
    a: &ActuatorSpec,
    field: &dyn Fn(&str) -> String,
) -> Result<(), ScenarioError> {
    let confidence = a.identify.min_confidence.get();
    if confidence > 1.0 {
        return bad(
            field("identify.min_confidence"),
            format!("{confidence} is above 1, the most a confidence can be"),
        );
    }
    let Some(schedule) = &a.valve.delay_schedule else {
        return Ok(());
    };
    if schedule.is_empty() {
        return bad(
            field("valve.delay_schedule"),
            "an empty schedule: give [[time_s, delay_s], ...] or leave it out".into(),
        );
    }
    for (k, pair) in schedule.windows(2).enumerate() {
        if pair[1][0].get() <= pair[0][0].get() {
            return bad(
                field(&format!("valve.delay_schedule[{}]", k + 1)),
                format!(
                    "time {} s is not after the one before ({} s): the times must rise",
                    pair[1][0].get(),
                    pair[0][0].get()
                ),
            );
        }
    }
    Ok(())
}

/// The controller given once: the `control` table, or the older `pid`/`pid_multibody` keys.
fn check_control_given_once(
    a: &ActuatorSpec,
    field: &dyn Fn(&str) -> String,
) -> Result<(), ScenarioError> {
    if a.control.is_none() {
        return Ok(());
    }
    for (name, given, new) in [
        (
            "pid",
            a.pid.is_some(),
            "control.kp_dm3_min_per_deg (and the other gains)",
        ),
        (
            "pid_multibody",
            a.pid_multibody.is_some(),
            "control.multibody",
        ),
    ] {
        if given {
            return bad(
                field(name),
                format!(
                    "this actuator has an [actuators.control] table, so its gains go there: set {new} instead of {name}"
                ),
            );
        }
    }
    Ok(())
}
