//! Where the bags go: a bag at the hip pushes the way the hip extends, takes the hip's load off
//! the person where no knee or ankle bag does, and starts where the person's balance puts the
//! hip (refused where the nets' angles cannot serve it); stacked bags add their torques, each
//! with its own valve; a bag left unworn runs nothing; one supply limit holds, its rule shares it,
//! and the air ledger balances over the whole device.
#![allow(clippy::unwrap_used)]

use softleg_scenario::file::{Supply, SupplyRule};
use softleg_scenario::{Condition, Scenario, ScenarioError, Summary};
use softleg_units::Positive;
use softleg_wearer::strength::BodyJoint;

/// The shipped three-bag squat with `change` applied, its protocol run.
fn protocol(change: impl FnOnce(&mut softleg_scenario::ScenarioFile)) -> Summary {
    let mut s = Scenario::shipped("squat_to_stand_hip_45kg").unwrap();
    s.edit(|f| {
        f.protocol.conditions = vec![Condition::NoExo, Condition::Assist];
        change(f);
    })
    .unwrap();
    let out = s.run_protocol(&mut softleg_scenario::Unobserved).unwrap();
    out.main().summary.clone()
}

fn peak_reduction_pct(s: &Summary, joint: &str) -> f64 {
    s.reductions[joint].peak_extension_pct.unwrap()
}

#[test]
fn every_bag_pushes_its_joint_the_way_the_person_extends_it() {
    // The wearer's strength model says which way each joint extends; a bag's opening torque
    // reaches the joint with its map's sign.
    for joint in ["knee", "ankle", "hip"] {
        let map = softleg_scenario::theta_map(joint).unwrap();
        let extends = BodyJoint::from_name(joint).unwrap().extension_sign();
        assert_eq!(map.joint_torque(10.0).signum(), extends, "{joint}");
    }
}

#[test]
fn a_hip_bag_takes_the_hips_load_off_where_knee_and_ankle_bags_do_not() {
    let with_hip = protocol(|_| {});
    let without = protocol(|f| f.actuators.retain(|a| a.joint != "hip"));
    let (hip, hip_without) = (
        peak_reduction_pct(&with_hip, "hip"),
        peak_reduction_pct(&without, "hip"),
    );
    println!(
        "hip peak moment: {hip:.1} % down with a hip bag, {hip_without:.1} % without; knee {:.1} / {:.1} %, ankle {:.1} / {:.1} %",
        peak_reduction_pct(&with_hip, "knee"),
        peak_reduction_pct(&without, "knee"),
        peak_reduction_pct(&with_hip, "ankle"),
        peak_reduction_pct(&without, "ankle"),
    );
    // Knee and ankle bags alone get the person up and hold standing (at every run seed 0-19).
    // With the third bag the person rises too, but holding standing within 2 deg of the target
    // is not sure: the knee settles past it at 3 of seeds 0-19 with the file's gentler loops (8
    // at the default gain), on the surrogate as on the nets. So the claim here is the rise's.
    assert!(
        without.completed,
        "{:?}",
        without.conditions["assist"].failure
    );
    if let Some(f) = &with_hip.conditions["assist"].failure {
        assert!(f.what.starts_with("did not hold standing"), "{f:?}");
    }
    // Without it the hip is no better off than unaided (within 5 %); with it at least 30 %.
    assert!(hip_without.abs() < 5.0, "{hip_without}");
    assert!(hip > 30.0, "{hip}");
}

#[test]
fn a_hip_bag_starts_where_balance_puts_the_hip_and_is_refused_where_the_nets_cannot_serve() {
    // A start_deg off the balance is told, and the bag starts where the hip is.
    let mut s = Scenario::shipped("squat_to_stand_hip_45kg").unwrap();
    s.edit(|f| {
        f.protocol.conditions = vec![Condition::Assist];
        f.protocol.habituation_trials = Some(0);
        let hip = f.actuators.iter_mut().find(|a| a.joint == "hip").unwrap();
        hip.start_deg = softleg_units::BendingDeg::new(100.0).unwrap();
    })
    .unwrap();
    let told = s.preflight().unwrap();
    assert!(
        told.iter()
            .any(|n| n.contains("actuators[2].start_deg") && n.contains("29.3 deg")),
        "{told:?}"
    );
    let out = s.run().unwrap();
    let start = out.series.column("hip_angle_deg").unwrap()[0];
    assert!((start - 29.3).abs() < 0.1, "{start}");
    // At 5 kg balance puts the hip at 5.8 deg, below the nets' data (19.1 deg) by more than
    // the 2 deg allowed: refused, naming the joint.
    s.edit(|f| f.payload_kg = softleg_units::NonNegative::constant(5.0))
        .unwrap();
    let e = s.run().unwrap_err();
    assert!(
        matches!(&e, ScenarioError::Invalid { field, .. } if field == "actuators[2].joint"),
        "{e}"
    );
    assert!(
        e.to_string().contains("outside the nets' angle range"),
        "{e}"
    );
}

#[test]
fn stacked_bags_add_their_torques_each_with_its_own_valve_and_an_unworn_bag_runs_nothing() {
    let mut s = Scenario::shipped("squat_to_stand_hip_45kg").unwrap();
    s.edit(|f| {
        f.protocol.conditions = vec![Condition::Assist];
        f.protocol.habituation_trials = Some(0);
        // Knee twice at half the ratio; the ankle and the hip left off (the ankle's command
        // follows the knee's, the knee's sets the person's movement).
        let mut second = f.actuators[0].clone();
        second.name = Some("knee_2".into());
        f.actuators.push(second);
        for a in &mut f.actuators {
            a.worn = a.joint == "knee";
            if let Some(softleg_scenario::file::ControlSpec::TorqueAssist(t)) = &mut a.control {
                t.assist_ratio = softleg_units::NonNegative::new(0.4).unwrap();
            }
        }
    })
    .unwrap();
    let out = s.run().unwrap();
    let names: Vec<&String> = out.summary.actuators.keys().collect();
    assert_eq!(names, ["knee", "knee_2"]);
    assert!(out.series.column("ankle_angle_deg").is_none());
    // Each bag its own valve and air; the knee's device torque is the two bags' sum.
    let (a, b) = (
        &out.summary.actuators["knee"],
        &out.summary.actuators["knee_2"],
    );
    assert!(
        a.air_supplied_g > 1.0 && b.air_supplied_g > 1.0,
        "{a:?} {b:?}"
    );
    let col = |c: &str| out.series.column(c).unwrap();
    let (t1, t2, joint) = (
        col("knee_torque_nm"),
        col("knee_2_torque_nm"),
        col("knee_device_torque_nm"),
    );
    let worst = (0..joint.len())
        .map(|k| (t1[k] + t2[k] - joint[k]).abs())
        .fold(0.0, f64::max);
    let largest = joint.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    // The CSV's bag torque is the plant's after the step, the joint's the one applied over it:
    // one bag's lags by up to 0.2 N m (the knee-only run); were one of the two bags missing
    // from the joint, the gap would be half the torque.
    assert!(
        largest > 20.0 && worst <= 0.02 * largest,
        "worst {worst} of {largest} N m"
    );
    // The ankle and hip carry nothing: no device torque there.
    for joint in ["ankle", "hip"] {
        let device = col(&format!("{joint}_device_torque_nm"));
        assert!(device.iter().all(|x| *x == 0.0), "{joint}");
    }
}

#[test]
fn a_supply_limit_holds_is_shared_by_its_rule_and_the_device_ledger_balances() {
    let limit_dm3_min = 105.0; // half of what the three valves pass together (3 x 70)
    for rule in [SupplyRule::Proportional, SupplyRule::Priority] {
        let s = protocol(|f| {
            f.protocol.conditions = vec![Condition::Assist];
            f.protocol.habituation_trials = Some(0);
            f.supply = Supply {
                flow_limit_dm3_min: Positive::new(limit_dm3_min).ok(),
                rule,
                priority: vec!["knee".into()],
                ..Supply::default()
            };
        });
        let supply = s.supply.unwrap();
        println!("{rule:?}: {supply:?}");
        assert!(
            supply.peak_flow_dm3_min <= limit_dm3_min * (1.0 + 1e-9),
            "{supply:?}"
        );
        assert!(supply.limited_s > 0.0);
        let mut supplied_g = 0.0;
        for (joint, a) in &s.actuators {
            let balance = a.air_initial_g + a.air_supplied_g
                - a.air_drawn_g
                - a.air_vented_g
                - a.air_leaked_g;
            assert!(
                (balance - a.final_mass_g).abs() <= 1e-9 * a.final_mass_g,
                "{joint}: ledger {balance} g, bag {} g",
                a.final_mass_g
            );
            supplied_g += a.air_supplied_g;
        }
        assert!((supply.air_supplied_g - supplied_g).abs() <= 1e-9 * supplied_g);
        // Standard litres from the ideal gas at 0 degC and 101.325 kPa: 1.294 g per litre.
        assert!((supply.air_supplied_g / supply.air_supplied_sl - 1.2939).abs() < 1e-3);
    }
    // Unlimited, the three valves together never pass more than their own largest flows.
    let free = protocol(|f| {
        f.protocol.conditions = vec![Condition::Assist];
        f.protocol.habituation_trials = Some(0);
    })
    .supply
    .unwrap();
    assert!(
        free.peak_flow_dm3_min <= 210.0 + 1e-9 && free.limited_s == 0.0,
        "{free:?}"
    );
    assert!(free.peak_flow_dm3_min > limit_dm3_min, "{free:?}");
}

#[test]
fn what_a_layout_cannot_do_is_refused_naming_the_field() {
    let refused = |change: &dyn Fn(&mut softleg_scenario::ScenarioFile)| {
        let mut s = Scenario::shipped("squat_to_stand_hip_45kg").unwrap();
        match s.edit(|f| change(f)) {
            Err(ScenarioError::Invalid { field, message }) => format!("{field}: {message}"),
            other => panic!("not refused: {other:?}"),
        }
    };
    let e = refused(&|f| f.supply.priority = vec!["shoulder".into()]);
    assert!(e.starts_with("supply.priority[0]:"), "{e}");
    let e = refused(&|f| {
        let mut second = f.actuators[0].clone();
        second.name = Some("knee_2".into());
        f.actuators.push(second);
        f.actuators.retain(|a| a.joint != "hip");
        f.wearer.kind = softleg_scenario::file::WearerKind::Cooperative;
        f.load = softleg_scenario::LoadMode::ClosedForm;
    });
    assert!(
        e.starts_with("actuators[2].joint:") && e.contains("closed-form"),
        "{e}"
    );
    let e = refused(&|f| f.wearer.kind = softleg_scenario::file::WearerKind::Cooperative);
    assert!(
        e.starts_with("actuators[2].joint:") && e.contains("human wearer"),
        "{e}"
    );
    let e = refused(&|f| {
        let second = f.actuators[0].clone();
        f.actuators.push(second);
    });
    assert!(e.contains("give a second (stacked) bag a name"), "{e}");
    let e = refused(&|f| f.actuators[0].name = Some("Knee 2".into()));
    assert!(e.starts_with("actuators[0].name:"), "{e}");
}
