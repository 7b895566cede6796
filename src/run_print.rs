//! What `softleg run` prints: the device's table, the person's table per condition in the
//! order run, the reductions against no-exo, a verdict line, and the warnings (on stderr).
//! Each table has a legend line, so the output reads without the guide.

use std::collections::BTreeMap;

use anyhow::Result;
use softleg_scenario::{Condition, ConditionSummary, Level, ProtocolOutput, Scenario, Summary};
use softleg_units::convert::s_to_ms;

/// The most warning lines printed; the rest are counted (all are in the summary).
const MAX_WARNING_LINES: usize = 8;

/// The run's load, feedback and plant as the scenario file spells them.
pub fn mode_names(s: &Summary) -> Result<[String; 3]> {
    let name = |v: serde_json::Value| v.as_str().unwrap_or("?").to_string();
    Ok([
        name(serde_json::to_value(s.load)?),
        name(serde_json::to_value(s.feedback)?),
        name(serde_json::to_value(s.plant)?),
    ])
}

/// One run's printed report.
pub struct Report<'a> {
    /// The scenario as run (after the flags).
    pub scenario: &'a Scenario,
    /// Its conditions' runs.
    pub protocol: &'a ProtocolOutput,
    /// Print the legend lines.
    pub legends: bool,
}

impl Report<'_> {
    /// Prints the report on stdout.
    pub fn print(&self) -> Result<()> {
        let s = &self.protocol.main().summary;
        let [load, feedback, plant] = mode_names(s)?;
        outln!(
            "{}: payload {} kg, {load} load, {feedback} feedback, {plant} plant; {} steps of {} ms in {:.1} ms",
            s.name,
            s.payload_kg,
            s.steps,
            s_to_ms(s.physics_dt_s),
            s_to_ms(s.wall_s),
        )?;
        if self.protocol.runs.len() == 1 {
            outln!("completed: {}", self.completion(s))?;
        }
        if !s.actuators.is_empty() {
            self.print_device(s)?;
        }
        // The person's table: with a person (the cooperative wearer is servos holding the leg
        // to the command, its torques no one's effort), or with conditions to compare.
        let person = self.scenario.file().wearer.kind == softleg_scenario::file::WearerKind::Human;
        if !s.conditions.is_empty() && (person || self.protocol.runs.len() > 1) {
            self.print_conditions(s)?;
            self.print_reductions(s)?;
            outln!("{}", verdict(s, &self.order()))?;
        }
        self.print_dead_times(s)?;
        print_faults(s)
    }

    /// The valve's dead time as each box identified it, for a run whose valve is not the
    /// paper's fixed 0.2 s or whose predictor identifies or is told it.
    fn print_dead_times(&self, s: &Summary) -> Result<()> {
        use softleg_scenario::file::Compensation;
        let varies = self.scenario.file().actuators.iter().any(|a| {
            let v = &a.valve;
            let paper = v.delay_s.get() == 0.2
                && v.vent_delay_s.is_none()
                && v.delay_per_kpa_s.is_none()
                && v.delay_schedule.is_none()
                && v.lag_s.is_none();
            !paper
                || matches!(
                    a.compensation().0,
                    Compensation::Identified | Compensation::Known
                )
        });
        if !varies {
            return Ok(());
        }
        for (joint, a) in &s.actuators {
            let vent = a
                .identified_vent_delay_s
                .map_or(String::new(), |v| format!(", venting {v:.3} s"));
            let rms = a
                .delay_error_rms_s
                .map_or("-".to_string(), |e| format!("{:.1} ms", e * 1e3));
            let settled = a
                .delay_error_max_settled_s
                .map_or("-".to_string(), |e| format!("{:.1} ms", e * 1e3));
            outln!(
                "valve dead time {joint}: identified {:.3} s{vent} at the end; against the truth {rms} RMS while moving air, at most {settled} from 2 s after each change",
                a.identified_delay_s
            )?;
        }
        Ok(())
    }

    /// The conditions in the order they ran.
    fn order(&self) -> Vec<Condition> {
        self.protocol.runs.iter().map(|(c, _)| *c).collect()
    }

    /// Whether a run without the protocol completed, and why (or why not), from the actuators'
    /// final angles and the file's completion rule.
    fn completion(&self, s: &Summary) -> String {
        let rule = &self.scenario.file().completion;
        let tol = rule.tolerance_deg.get();
        let off: Vec<String> = s
            .actuators
            .iter()
            .filter(|(_, a)| (a.final_angle_deg - a.target_deg).abs() > tol)
            .map(|(j, a)| {
                format!(
                    "{j} ended at {:.1} deg, {:+.1} deg from its {:.1} deg target",
                    a.final_angle_deg,
                    a.final_angle_deg - a.target_deg,
                    a.target_deg
                )
            })
            .collect();
        match (s.completed_at_s, off.is_empty()) {
            (Some(t), true) => format!(
                "yes, at {t:.2} s (every bag within {tol} deg of its target for {} s)",
                rule.hold_s.get()
            ),
            (Some(t), false) => format!(
                "yes, at {t:.2} s, on the extension stop: {}; [completion] extension_stop_counts accepts a joint past its target at its stop",
                off.join("; ")
            ),
            (None, true) => format!(
                "no: no bag held within {tol} deg of its target for {} s without a break",
                rule.hold_s.get()
            ),
            (None, false) => format!("no: {}", off.join("; ")),
        }
    }

    /// The device: one line per bag.
    fn print_device(&self, s: &Summary) -> Result<()> {
        if self.legends {
            outln!(
                "the device, per bag: bending angles deg (t95: s to 95 % of the way; overshoot: past the"
            )?;
            outln!("target); gauge pressure kPa; air at the end g; valve flow dm^3/min")?;
        }
        outln!(
            "{:<6} {:>8} {:>8} {:>8} {:>8} {:>9} {:>8} {:>8} {:>8} {:>9} {:>9}",
            "bag",
            "start",
            "target",
            "final",
            "t95 s",
            "overshoot",
            "peak kPa",
            "end kPa",
            "end g",
            "flow max",
            "flow min"
        )?;
        for (joint, a) in &s.actuators {
            outln!(
                "{:<6} {:>8.2} {:>8.2} {:>8.2} {:>8} {:>9.2} {:>8.2} {:>8.2} {:>8.3} {:>9.1} {:>9.1}",
                joint,
                a.start_deg,
                a.target_deg,
                a.final_angle_deg,
                a.time_to_95_s.map_or("-".into(), |t| format!("{t:.2}")),
                a.overshoot_deg,
                a.peak_pressure_kpa,
                a.final_pressure_kpa,
                a.final_mass_g,
                a.max_flow_dm3_min,
                a.min_flow_dm3_min
            )?;
        }
        Ok(())
    }

    /// The person, per condition in the order run: one `completed` line, then per joint.
    fn print_conditions(&self, s: &Summary) -> Result<()> {
        if let Some(h) = &s.habituation {
            let naive = if s.conditions.contains_key(Condition::AssistNaive.key()) {
                " (assist-naive is the first assisted trial)"
            } else {
                ""
            };
            outln!(
                "practice: {} trials in each condition before its recorded one{naive}",
                h.trials
            )?;
        }
        if self.legends {
            outln!(
                "the person, per condition as run: own moments N m, work J; margin: strength / torque wanted"
            )?;
            outln!(
                "(under 1: at their strength); saturated: time at it; osc: torque RMS above 2 Hz; rms err: tracking"
            )?;
        }
        outln!(
            "{:<12} {:<6} {:>10} {:>9} {:>9} {:>7} {:>9} {:>8} {:>9}",
            "condition",
            "joint",
            "peak ext",
            "peak flex",
            "pos work",
            "margin",
            "saturated",
            "osc",
            "rms err"
        )?;
        for c in self.order() {
            let Some(cs) = s.conditions.get(c.key()) else {
                continue;
            };
            outln!("{:<12} completed: {}", c.name(), outcome(cs))?;
            for (j, e) in &cs.joints {
                let err = cs.rms_tracking_error_deg.get(j).copied().flatten();
                outln!(
                    "{:<12} {:<6} {:>8.1}Nm {:>7.1}Nm {:>8.1}J {:>7} {:>8.2}s {:>6}Nm {:>6}deg",
                    "",
                    j,
                    e.peak_extension_nm,
                    e.peak_flexion_nm,
                    e.positive_work_j,
                    e.strength_margin.map_or("-".into(), |m| format!("{m:.2}")),
                    e.saturated_s,
                    e.oscillation_rms_nm
                        .map_or("-".into(), |v| format!("{v:.1}")),
                    err.map_or("-".into(), |v| format!("{v:.2}"))
                )?;
            }
        }
        Ok(())
    }

    /// The reductions against no-exo, one line per condition with the device.
    fn print_reductions(&self, s: &Summary) -> Result<()> {
        let rows: Vec<(&str, &BTreeMap<String, softleg_scenario::Reduction>)> = [
            (Condition::Assist.name(), &s.reductions),
            (Condition::AssistNaive.name(), &s.reductions_naive),
        ]
        .into_iter()
        .filter(|(_, r)| !r.is_empty())
        .collect();
        let Some((_, first)) = rows.first() else {
            return Ok(());
        };
        let joints: Vec<&String> = first.keys().collect();
        if self.legends {
            outln!(
                "% less effort than in no-exo: peak extension moment / positive work (negative: more)"
            )?;
        }
        let pct = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.1}"));
        let mut header = format!("{:<12}", "reduction");
        for j in &joints {
            header.push_str(&format!(" {:>16}", format!("{j} %")));
        }
        outln!("{header}")?;
        for (name, r) in rows {
            let mut line = format!("{name:<12}");
            for j in &joints {
                let cell = r.get(*j).map_or("-".into(), |r| {
                    format!(
                        "{} / {}",
                        pct(r.peak_extension_pct),
                        pct(r.positive_work_pct)
                    )
                });
                line.push_str(&format!(" {cell:>16}"));
            }
            outln!("{line}")?;
        }
        Ok(())
    }
}

/// A condition's `completed` cell: yes with when, or no with the reason.
fn outcome(cs: &ConditionSummary) -> String {
    let limiting = cs
        .limiting_joint
        .as_deref()
        .map_or(String::new(), |j| format!("; limiting joint {j}"));
    match (&cs.failure, cs.completed_at_s) {
        (None, Some(t)) if cs.completed => format!("yes, standing from {t:.2} s{limiting}"),
        (Some(f), _) => format!("no: {} at {:.2} s: {}{limiting}", f.joint, f.time_s, f.what),
        _ => format!("no: not standing at the end{limiting}"),
    }
}

/// One sentence: what the device did for the person, and who completed.
fn verdict(s: &Summary, order: &[Condition]) -> String {
    let done: Vec<&str> = order
        .iter()
        .filter(|c| s.conditions.get(c.key()).is_some_and(|cs| cs.completed))
        .map(|c| c.name())
        .collect();
    let failed: Vec<&str> = order
        .iter()
        .filter(|c| s.conditions.get(c.key()).is_some_and(|cs| !cs.completed))
        .map(|c| c.name())
        .collect();
    let who = match (done.is_empty(), failed.is_empty()) {
        (_, true) => "the person stood up in every condition".to_string(),
        (true, _) => "the person stood up in no condition".to_string(),
        _ => format!(
            "the person stood up in {} but not in {}",
            done.join(", "),
            failed.join(", ")
        ),
    };
    let cuts: Vec<String> = s
        .reductions
        .iter()
        .filter_map(|(j, r)| Some(format!("{j} {:+.0} %", -r.peak_extension_pct?)))
        .collect();
    if cuts.is_empty() {
        format!("in short: {who}")
    } else {
        format!(
            "in short: {who}; assisted, their peak moments changed by {} against no-exo",
            cuts.join(", ")
        )
    }
}

/// The faults injected and found, one line each, and every ERROR event (a fault found, a fault
/// missed) to standard error as well.
fn print_faults(s: &Summary) -> Result<()> {
    for e in &s.events {
        if e.level == Level::Error {
            eprintln!("error: {} at {:.2} s: {}", e.joint, e.time_s, e.what);
        }
    }
    let Some(safety) = &s.safety else {
        return Ok(());
    };
    let time = |t: Option<f64>| t.map_or("never".to_string(), |t| format!("{t:.2} s"));
    for (joint, f) in &safety.faults {
        let injected = match (&f.kind, f.onset_s) {
            (Some(kind), Some(onset)) => format!(
                "{kind} injected at {onset:.2} s, changed the device from {}",
                time(f.effective_s)
            ),
            _ => "no fault injected".to_string(),
        };
        let found = match (f.detected_s, &f.kind_guess) {
            (Some(d), Some(guess)) => format!(
                "found at {d:.2} s{} as {guess}{}",
                f.latency_s
                    .map_or(String::new(), |l| format!(" ({l:.2} s after onset)")),
                match f.guessed_right {
                    Some(true) => " (right)",
                    Some(false) => " (wrong kind)",
                    None => "",
                }
            ),
            _ if f.missed => "MISSED by the control box".to_string(),
            _ => "not found (it changed nothing)".to_string(),
        };
        let alarm = if f.false_alarm { " FALSE ALARM;" } else { "" };
        outln!(
            "fault {joint}: {injected}; {found};{alarm} response {}",
            f.response
        )?;
    }
    if !safety.faults.is_empty() {
        let exceeded = safety
            .range_exceeded_deg
            .iter()
            .map(|(j, d)| format!("{j} {d:.2} deg"))
            .collect::<Vec<_>>()
            .join(", ");
        let leaked: f64 = safety.leaked_g.values().sum();
        outln!("past the joints' limits: {exceeded}; air leaked {leaked:.3} g")?;
    }
    Ok(())
}

/// A warning's kind: its text with the numbers taken out (`inflow limited (3.85 g)` and
/// `(3.92 g)` are one kind).
fn kind_of(what: &str) -> String {
    what.chars()
        .filter(|c| !c.is_ascii_digit() && *c != '.')
        .collect()
}

/// What the warnings count: the main run's (its summary's `warnings`) and the other
/// conditions' (their events are not saved).
pub struct WarningCount {
    /// The main run's, as its summary counts them.
    pub main: usize,
    /// The other conditions' runs', the cautions before the run left out.
    pub others: usize,
}

/// The run's warnings on stderr, each kind once (per condition and joint) with how often and
/// when first, the cautions printed before the run left out.
pub fn print_warnings(s: &Summary, protocol: &ProtocolOutput, cautions: &[String]) -> WarningCount {
    let mut distinct: Vec<(String, String, String, f64, usize)> = Vec::new();
    let mut others = 0;
    for (k, (c, run)) in protocol.runs.iter().enumerate() {
        for e in &run.summary.events {
            if e.level != Level::Warning || cautions.contains(&e.what) {
                continue;
            }
            if k != protocol.main {
                others += 1;
            }
            let label = if protocol.runs.len() > 1 {
                format!("{} {}", c.name(), e.joint)
            } else {
                e.joint.clone()
            };
            let kind = kind_of(&e.what);
            match distinct
                .iter_mut()
                .find(|(l, w, _, _, _)| *l == label && *w == kind)
            {
                Some(d) => d.4 += 1,
                None => distinct.push((label, kind, e.what.clone(), e.time_s, 1)),
            }
        }
    }
    for (label, _, what, t, n) in distinct.iter().take(MAX_WARNING_LINES) {
        let times = if *n > 1 {
            format!(" ({n} times, the first at {t:.2} s)")
        } else {
            format!(" (at {t:.2} s)")
        };
        eprintln!("warning: {}: {what}{times}", label.trim());
    }
    if distinct.len() > MAX_WARNING_LINES {
        eprintln!(
            "warning: ... and {} more kinds; every event is in {}.summary.json",
            distinct.len() - MAX_WARNING_LINES,
            s.name
        );
    }
    WarningCount {
        main: s.warnings,
        others,
    }
}
