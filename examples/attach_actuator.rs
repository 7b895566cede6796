//! Attach the soft actuator to a named joint of your own URDF and run it for a few seconds.
//!
//! ```sh
//! cargo run --release --example attach_actuator -- assets/leg.urdf knee
//! ```
//!
//! The actuator is a `JointTorque` plugin: the leg asks it for a torque every physics step, and
//! it answers from its air mass, the joint's bending angle and its plant (here the shipped
//! Net_A and Net_B). A PID on the joint's true angle commands the valve every 50 ms. The other
//! joints are held by PD servos with gravity compensation at their zero angles. It shows the
//! API, not good control: the actuator starts in its free state, so the knee sinks under the
//! load until the PID, behind the valve's 0.2 s delay, has inflated it.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result};
use softleg_actuator::{
    Pid, PidGains, Plant, PlantModel, Prediction, SoftActuator, SoftActuatorConfig,
};
use softleg_bench::GasConditions;
use softleg_leg::wearer::Servo;
use softleg_leg::{JointTorque, Leg, LegConfig, ThetaMap};
use softleg_nets::{NetFile, OutsidePolicy};

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let urdf = PathBuf::from(args.next().unwrap_or_else(|| "assets/leg.urdf".into()));
    let joint_name = args.next().unwrap_or_else(|| "knee".into());

    // The leg with a 5 kg payload, starting with the actuated joint at q = -40 deg (140 deg of
    // bending).
    let start_q = (-40.0f64).to_radians();
    let config = LegConfig {
        initial_q: vec![(joint_name.clone(), start_q)],
        dt_s: 0.002,
        payload_kg: Some(5.0),
        ..LegConfig::default()
    };
    let mut leg = Leg::from_urdf_file(&urdf, &config).context("loading the leg")?;
    let joint = leg.joint(&joint_name)?;

    // The plant: the shipped nets.
    let net = |f: &str| -> Result<Arc<softleg_nets::Net>> {
        Ok(Arc::new(
            NetFile::load(&PathBuf::from("assets/nets").join(f))?.1,
        ))
    };
    let model = PlantModel::Nets {
        net_a: net("net_a.json")?,
        net_b: net("net_b.json")?,
    };
    let plant = Plant::new(
        model,
        GasConditions::default(),
        OutsidePolicy::Clamp,
        Prediction::Direct,
    )?;
    // The bending angle is the interior knee angle: 180 deg + q.
    let map = ThetaMap::KNEE;
    let initial_mass_kg = plant.free_mass_kg(map.theta(start_q))?;
    let mut actuator = SoftActuator::new(SoftActuatorConfig::new(map, initial_mass_kg), plant)?;

    // A PID from angle error (rad) to flow (m^3/s), within the valve's +-70 dm^3/min.
    let max_flow = softleg_actuator::dm3_min_to_m3_s(70.0);
    let mut pid = Pid::new(PidGains {
        kp: 1e-3,
        ki: 2e-4,
        kd: 0.0,
        derivative_filter_s: 0.1,
        out_min: -max_flow,
        out_max: max_flow,
    })?;
    let target = map.theta(start_q) + 5f64.to_radians();
    let others: Vec<_> = leg
        .joint_names()
        .iter()
        .filter(|n| **n != joint_name)
        .map(|n| leg.joint(n))
        .collect::<Result<_, _>>()?;
    let holds: Vec<f64> = others.iter().map(|j| leg.q(*j)).collect();
    let servo = Servo {
        kp: 1000.0,
        kd: 200.0,
        effort_limit_nm: 500.0,
    };

    for tick in 0..150 {
        let t = tick as f64 * 0.05;
        let theta = map.theta(leg.q(joint));
        let flow = pid.update(target, theta, 0.05);
        actuator.command_flow(t, flow);
        for _ in 0..25 {
            let mut torques: Vec<_> = others
                .iter()
                .zip(&holds)
                .map(|(j, q)| {
                    (
                        *j,
                        servo.torque(leg.q(*j), leg.qdot(*j), *q, 0.0, -leg.gravity_torque_nm(*j)),
                    )
                })
                .collect();
            torques.push((joint, actuator.torque(&leg.joint_state(joint))));
            leg.step(&torques);
        }
        if let Some(e) = actuator.fault() {
            anyhow::bail!("the actuator failed: {e}");
        }
    }
    let r = actuator.readout();
    println!(
        "after {:.1} s: {joint_name} at {:.1} deg of bending (target {:.1}), {:.3} g of air at {:.1} kPa, pushing {:.1} N m",
        leg.time_s(),
        map.theta(leg.q(joint)).to_degrees(),
        target.to_degrees(),
        r.mass_kg * 1e3,
        r.p_gauge_pa * 1e-3,
        r.torque_nm
    );
    Ok(())
}
