//! A valve whose dead time varies: the box identifies it online, a predictor may use it, the air
//! ledger still balances, and the paper's valve (a fixed 0.2 s) runs as before.
#![allow(clippy::unwrap_used)]

use softleg_scenario::file::{Compensation, ControlSpec};
use softleg_scenario::{Condition, RunOutput, Scenario};

/// A shipped scenario with `change` applied, run.
fn run(name: &str, change: impl FnOnce(&mut softleg_scenario::ScenarioFile)) -> RunOutput {
    let mut s = Scenario::shipped(name).unwrap();
    s.edit(change).unwrap();
    s.run().unwrap()
}

/// The value of `column` at the row nearest `time_s`.
fn at(out: &RunOutput, column: &str, time_s: f64) -> f64 {
    let t = out.series.column("time_s").unwrap();
    let v = out.series.column(column).unwrap();
    let k = t
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - time_s).abs().total_cmp(&(b.1 - time_s).abs()))
        .unwrap()
        .0;
    v[k]
}

#[test]
fn the_identified_dead_time_follows_each_step_of_the_schedule_within_25_ms_in_2_s() {
    // 0.1 s to 13 s, 0.35 s to 25 s, then 0.2 s (the file's schedule), unknown to the box; no
    // practice, the assisted run only.
    let out = run("valve_delay_steps", |f| {
        f.protocol.conditions = vec![Condition::Assist];
        f.protocol.habituation_trials = Some(0);
    });
    for joint in ["knee", "ankle"] {
        // The truth read off the file, not off the run: 2 s after the start and after each
        // step, and just before the next.
        for (from_s, to_s, delay_s) in [(2.0, 12.9, 0.1), (15.0, 24.9, 0.35), (27.0, 39.9, 0.2)] {
            for t in [from_s, 0.5 * (from_s + to_s), to_s] {
                let found = at(&out, &format!("{joint}_identified_delay_s"), t);
                assert!(
                    (found - delay_s).abs() <= 0.025,
                    "{joint} at {t} s: {found:.3} s for {delay_s} s"
                );
            }
        }
        let a = &out.summary.actuators[joint];
        let settled = a.delay_error_max_settled_s.unwrap();
        println!(
            "{joint}: identified {:.4} s at the end, error {:.4} s RMS, {settled:.4} s at most once settled",
            a.identified_delay_s,
            a.delay_error_rms_s.unwrap()
        );
        assert!(settled <= 0.025, "{joint}: {settled} s");
        assert!((a.identified_delay_s - 0.2).abs() <= 0.025);
    }
}

#[test]
fn on_the_papers_valve_the_identifier_only_watches_and_the_known_dead_time_is_the_fixed_one() {
    let plain = run("squat_to_stand_45kg", |f| {
        f.protocol.conditions = vec![Condition::Assist];
        f.protocol.habituation_trials = Some(0);
    });
    // Another identifier window changes only the identifier's own columns; a predictor told
    // the true dead time (0.2 s, the assumed one) changes nothing at all.
    let watched = run("squat_to_stand_45kg", |f| {
        f.protocol.conditions = vec![Condition::Assist];
        f.protocol.habituation_trials = Some(0);
        for a in &mut f.actuators {
            a.identify.window_s = softleg_units::Positive::constant(0.3);
        }
    });
    let known = run("squat_to_stand_45kg", |f| {
        f.protocol.conditions = vec![Condition::Assist];
        f.protocol.habituation_trials = Some(0);
        for a in &mut f.actuators {
            if let Some(ControlSpec::TorqueAssist(t)) = &mut a.control {
                t.compensation = Some(Compensation::Known);
            }
        }
    });
    let own = |c: &str| c.ends_with("identified_delay_s") || c.ends_with("delay_confidence");
    let columns = plain.series.columns().to_vec();
    assert_eq!(columns, watched.series.columns());
    let mut differ = 0;
    for (k, c) in columns.iter().enumerate() {
        let (p, w) = (&plain.series.rows(), &watched.series.rows());
        let same = p
            .iter()
            .zip(w.iter())
            .all(|(x, y)| x[k].to_bits() == y[k].to_bits());
        if own(c) {
            differ += usize::from(!same);
        } else {
            assert!(same, "column {c} moved with the identifier's window");
        }
    }
    assert!(differ > 0, "the window changed nothing: is it read?");
    for (p, k) in plain.series.rows().iter().zip(known.series.rows()) {
        for (x, y) in p.iter().zip(k) {
            assert_eq!(x.to_bits(), y.to_bits());
        }
    }
    // On the paper's valve the identifier finds its 0.2 s.
    for joint in ["knee", "ankle"] {
        let a = &plain.summary.actuators[joint];
        assert!((a.identified_delay_s - 0.2).abs() < 0.005, "{joint}: {a:?}");
    }
}

#[test]
fn the_air_ledger_balances_behind_a_valve_whose_dead_time_varies_and_lags() {
    let out = run("squat_cycles_45kg", |f| {
        f.protocol.conditions = vec![Condition::Assist];
        f.protocol.habituation_trials = Some(0);
        f.duration_s = softleg_units::Positive::constant(14.0);
        for a in &mut f.actuators {
            a.valve.delay_s = softleg_units::NonNegative::constant(0.12);
            a.valve.vent_delay_s = Some(softleg_units::NonNegative::constant(0.3));
            a.valve.delay_per_kpa_s = Some(softleg_units::Finite::constant(0.002));
            a.valve.lag_s = Some(softleg_units::NonNegative::constant(0.05));
            if let Some(ControlSpec::TorqueAssist(t)) = &mut a.control {
                t.compensation = Some(Compensation::Identified);
            }
        }
    });
    for (joint, a) in &out.summary.actuators {
        let balance =
            a.air_initial_g + a.air_supplied_g - a.air_drawn_g - a.air_vented_g - a.air_leaked_g;
        assert!(
            (balance - a.final_mass_g).abs() <= 1e-9 * a.final_mass_g,
            "{joint}: ledger {balance} g, bag {} g",
            a.final_mass_g
        );
        assert!(
            a.air_supplied_g > 0.1 && a.air_drawn_g > 0.1,
            "{joint}: {a:?}"
        );
    }
    // The true dead time the CSV carries moves with the direction and the pressure.
    let truth = out.series.column("knee_dead_time_s").unwrap();
    let (lo, hi) = truth
        .iter()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
    assert!(lo >= 0.12 - 1e-9 && hi > 0.3, "{lo}..{hi}");
}

#[test]
fn a_schedule_whose_times_do_not_rise_is_refused_naming_it() {
    let text = Scenario::shipped("valve_delay_steps")
        .unwrap()
        .file()
        .clone();
    let mut f = text;
    f.actuators[0].valve.delay_schedule = Some(vec![
        [
            softleg_units::NonNegative::constant(13.0),
            softleg_units::NonNegative::constant(0.3),
        ],
        [
            softleg_units::NonNegative::constant(5.0),
            softleg_units::NonNegative::constant(0.2),
        ],
    ]);
    let toml = toml::to_string(&f).unwrap();
    let err = Scenario::from_text(&toml, "bad", None, "bad.toml").unwrap_err();
    let message = softleg_units::toml_file::one_line(&err);
    assert!(
        message.contains("actuators[0].valve.delay_schedule[1]") && message.contains("rise"),
        "{message}"
    );
}
