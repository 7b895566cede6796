//! Sensorless torque assistance under the protocol: no assistance at ratio 0, more with a
//! larger ratio, and one statics evaluation per control period.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use softleg_scenario::file::ControlSpec;
use softleg_scenario::{Condition, Scenario, Summary};
use softleg_units::NonNegative;

fn at_ratio(ratio: f64) -> Summary {
    let mut s = Scenario::shipped("squat_assist_45kg").unwrap();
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
