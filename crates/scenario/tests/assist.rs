//! Sensorless torque assistance under the protocol: no assistance at ratio 0, more with a
//! larger ratio, and one statics evaluation per control period.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use softleg_scenario::file::ControlSpec;
use softleg_scenario::{Condition, Scenario, Summary};
use softleg_units::NonNegative;

fn at_ratio(ratio: f64) -> Summary {
    let mut s = Scenario::shipped("squat_to_stand_45kg").unwrap();
    s.edit(|f| {
        f.protocol.conditions = vec![Condition::NoExo, Condition::Assist];
        for a in &mut f.actuators {
            if let Some(ControlSpec::TorqueAssist(spec)) = &mut a.control {
                spec.assist_ratio = NonNegative::new(ratio).unwrap();
            }
        }
    })
    .unwrap();
    let out = s.run_protocol(&mut softleg_scenario::Unobserved).unwrap();
    out.main().summary.clone()
}

#[test]
fn the_reductions_are_about_zero_at_ratio_zero_and_grow_with_the_ratio() {
    let runs: Vec<(f64, Summary)> = [0.0, 0.4, 0.8].iter().map(|r| (*r, at_ratio(*r))).collect();
    let reduction = |s: &Summary, joint: &str| s.reductions[joint].peak_extension_pct.unwrap();
    for (ratio, s) in &runs {
        println!(
            "ratio {ratio}: knee peak {:.1} %, ankle peak {:.1} %, knee work {:.1} %",
            reduction(s, "knee"),
            reduction(s, "ankle"),
            s.reductions["knee"].positive_work_pct.unwrap()
        );
    }
    let zero = &runs[0].1;
    for joint in ["knee", "ankle"] {
        assert!(
            reduction(zero, joint).abs() < 5.0,
            "{joint}: {}",
            reduction(zero, joint)
        );
        assert!(
            reduction(&runs[1].1, joint) > reduction(zero, joint) + 10.0,
            "{joint}"
        );
        assert!(
            reduction(&runs[2].1, joint) > reduction(&runs[1].1, joint),
            "{joint}"
        );
    }
    // The controller carried its command: at ratio 0.8 its peak command is most of the load.
    let knee = &runs[2].1.actuators["knee"].controller;
    assert!(knee["peak_command_nm"] > 30.0, "{knee:?}");
}

#[test]
fn a_relief_cap_under_the_pre_load_is_reported_and_the_reduction_falls() {
    let run = |relief_kpa: f64| {
        let mut s = Scenario::shipped("squat_to_stand_45kg").unwrap();
        s.edit(|f| {
            f.protocol.conditions = vec![Condition::NoExo, Condition::Assist];
            for a in &mut f.actuators {
                a.set_cap_kpa(softleg_units::Positive::new(relief_kpa).unwrap());
            }
        })
        .unwrap();
        let out = s.run_protocol(&mut softleg_scenario::Unobserved).unwrap();
        out.main().summary.clone()
    };
    let (open, capped) = (run(72.0), run(10.0));
    let knee = |s: &Summary| {
        (
            s.reductions["knee"].peak_extension_pct.unwrap(),
            s.actuators["knee"].controller["command_out_of_reach_s"],
            s.actuators["knee"].peak_pressure_kpa,
        )
    };
    let ((r72, out72, p72), (r10, out10, p10)) = (knee(&open), knee(&capped));
    println!(
        "cap 72 kPa: reduction {r72:.1} %, out of reach {out72:.2} s, peak {p72:.1} kPa; \
         cap 10 kPa: {r10:.1} %, {out10:.2} s, {p10:.1} kPa"
    );
    assert!(p10 < 11.0, "the cap holds the pressure: {p10} kPa");
    assert!(
        out10 > 2.0 && out10 > out72 + 2.0,
        "reported: {out10} s against {out72} s"
    );
    assert!(
        r10 < r72 - 20.0,
        "the reduction falls: {r10} % against {r72} %"
    );
    // The largest ratio the bag could carry all along falls with the cap to what 10 kPa gives
    // (about 0.1 of the load); with the open cap the bag falls short only where the standing
    // knee runs past the nets' top angle (about 0.7 at 159.6 deg, for 0.05 s). Each run warns
    // once, naming the ratio.
    let holdable = |s: &Summary| s.actuators["knee"].controller["holdable_assist_ratio"];
    println!(
        "holdable: capped {}, open {}",
        holdable(&capped),
        holdable(&open)
    );
    assert!(holdable(&capped) < 0.2 && holdable(&open) > 0.6);
    assert!(out72 < 0.2, "open cap out of reach {out72} s");
    let warned = |s: &Summary| {
        s.events
            .iter()
            .filter(|e| e.joint == "knee" && e.what.starts_with("assist_ratio 0.8 asks"))
            .inspect(|e| assert_eq!(e.level, softleg_scenario::Level::Warning))
            .count()
    };
    assert_eq!(warned(&capped), 1);
    assert!(warned(&open) <= 1);
}

/// The number after `key` in `text` (`asks 11.7 N m`: 11.7).
fn number_after(text: &str, key: &str) -> f64 {
    let rest = &text[text
        .find(key)
        .unwrap_or_else(|| panic!("'{key}' in: {text}"))
        + key.len()..];
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

/// The warning before the run that a bag cannot give its share at the movement's end: with a
/// 20 kPa cap and a ratio of 1.2 the ankle's bag falls short at standing (82 deg), and the most
/// it gives there, by its nets, agrees with the calibrated surrogate the nets were fitted to
/// (an independent model of the same bag) within the nets' error. The knee, whose holding
/// torque at standing is about zero, is not warned of.
#[test]
fn the_pre_run_reach_warning_names_the_bag_that_falls_short_at_standing() {
    let mut s = Scenario::shipped("squat_to_stand_45kg").unwrap();
    s.edit(|f| {
        for a in &mut f.actuators {
            a.set_cap_kpa(softleg_units::Positive::constant(20.0));
            if let Some(ControlSpec::TorqueAssist(spec)) = &mut a.control {
                spec.assist_ratio = NonNegative::constant(1.2);
            }
        }
    })
    .unwrap();
    let before = s.preflight().unwrap();
    let ankle = before
        .iter()
        .find(|w| w.starts_with("actuators[1] (ankle): assist_ratio asks"))
        .unwrap_or_else(|| panic!("no reach warning for the ankle in {before:?}"));
    assert!(
        !before.iter().any(|w| w.contains("(knee): assist_ratio")),
        "{before:?}"
    );
    let (asked, reach) = (
        number_after(ankle, "asks "),
        number_after(ankle, "at most "),
    );
    assert!(asked > reach, "{ankle}");
    let theta = number_after(ankle, "end (").to_radians();
    let gas = softleg_bench::GasConditions {
        temp_k: 298.15,
        p_atm_pa: 101_325.0,
    };
    let bag = softleg_bench::Actuator::default_calibrated();
    let surrogate = bag
        .state(bag.mass_kg(theta, 20_000.0, gas), theta, gas)
        .unwrap()
        .torque_nm;
    assert!(
        (reach - surrogate).abs() < 0.15 * surrogate,
        "the nets' {reach} N m against the surrogate's {surrogate} N m at 20 kPa"
    );
    // Before the run and in its summary, counted.
    let out = s.run_protocol(&mut softleg_scenario::Unobserved).unwrap();
    let summary = &out.main().summary;
    assert!(summary.events.iter().any(|e| e.what == *ankle));
    let warnings = summary
        .events
        .iter()
        .filter(|e| e.level == softleg_scenario::Level::Warning)
        .count();
    assert_eq!(summary.warnings, warnings);
}
