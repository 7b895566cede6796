//! Attach the soft actuator to a named joint of your own URDF and run it for a few seconds.
//!
//! ```sh
//! cargo run --release --example attach_actuator -- assets/leg.urdf knee
//! ```
//!
//! The actuator is a `JointTorque` plugin: the leg asks it for a torque every physics step, and
//! it answers from its air mass, the joint's bending angle and its plant (here the shipped
//! Net_A and Net_B). A PID on the joint's true angle commands the valve every 50 ms. The other
//! joints are held where they start by implicit joint springs with gravity compensation. The
//! actuator starts in its free state, so the knee first sinks under the load until the PID,
//! behind the valve's 0.2 s delay, has inflated it; then it opens to the target, 5 deg above the
//! start. The start posture names the shipped leg's `ankle` and `hip`; for another URDF, change
//! `initial_q` (an unknown joint name is refused with the names the file has).

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result};
use softleg_actuator::{
    Pid, PidGains, Plant, PlantModel, Prediction, SoftActuator, SoftActuatorConfig,
};
use softleg_bench::GasConditions;
use softleg_leg::{JointTorque, Leg, LegConfig, ThetaMap};
use softleg_nets::{NetFile, OutsidePolicy};
use softleg_units::convert::{dm3_min_to_m3_s, g_to_kg, kg_to_g, pa_to_kpa};
use softleg_units::{NonNegative, NonPositive, Positive};

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let urdf = PathBuf::from(args.next().unwrap_or_else(|| "assets/leg.urdf".into()));
    let joint_name = args.next().unwrap_or_else(|| "knee".into());

    // The leg with a 1 kg payload, the knee at q = -80 deg (100 deg of bending), the tibia tipped
    // 19 deg forward and the trunk upright.
    let start_q = (-80.0f64).to_radians();
    let config = LegConfig {
        initial_q: vec![
            (joint_name.clone(), start_q),
            ("ankle".into(), 19f64.to_radians()),
            ("hip".into(), 61f64.to_radians()),
        ],
        dt_s: Positive::constant(0.002),
        payload_kg: Some(Positive::constant(1.0)),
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
    let net_a = net("net_a.json")?;
    let net_a_max_mass_g = net_a.inputs()[0].max;
    let model = PlantModel::Nets {
        net_a,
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
    let initial_mass_kg = Positive::new(plant.free_mass_kg(map.theta(start_q))?)?;
    let mut config = SoftActuatorConfig::new(map, initial_mass_kg);
    // The nets know nothing past their largest training mass: call the bag full there.
    config.max_mass_kg = Some(Positive::new(g_to_kg(net_a_max_mass_g))?);
    let mut actuator = SoftActuator::new(config, plant);

    // A PID from angle error (rad) to flow (m^3/s), within the valve's +-70 dm^3/min.
    let max_flow = dm3_min_to_m3_s(70.0);
    let mut pid = Pid::new(PidGains {
        kp: NonNegative::constant(1e-3),
        ki: NonNegative::constant(2e-4),
        kd: NonNegative::ZERO,
        derivative_filter_s: NonNegative::constant(0.1),
        out_min: NonPositive::new(-max_flow)?,
        out_max: Positive::new(max_flow)?,
    });
    let target = map.theta(start_q) + 5f64.to_radians();
    let others: Vec<_> = leg
        .joint_names()
        .iter()
        .filter(|n| **n != joint_name)
        .map(|n| leg.joint(n))
        .collect::<Result<_, _>>()?;
    // The other joints hold still: an implicit spring and damper each (Rapier integrates them
    // with the multibody, stable at this step), plus gravity compensation as a torque.
    for j in &others {
        let hold = leg.q(*j);
        leg.set_joint_spring(*j, 1000.0, hold);
        leg.set_joint_damping(*j, 200.0);
    }

    // The wearer's muscles damp the actuated joint too: on its own, a push-only actuator behind
    // a 0.2 s valve cannot steady a loaded joint (see the README's Scenarios section).
    leg.set_joint_damping(joint, 300.0);

    let mut applied = Vec::with_capacity(1);
    for tick in 0..200 {
        let t = tick as f64 * 0.05;
        let theta = map.theta(leg.q(joint));
        let flow = pid.update(target, theta, 0.05);
        actuator.command_flow(t, flow);
        for step in 0..25 {
            let time_s = t + step as f64 * 0.002;
            let hold: Vec<_> = others
                .iter()
                .map(|j| (*j, -leg.gravity_torque_nm(*j)))
                .collect();
            // The leg asks the plugin for its torque at the joint's state, then steps.
            let plugins: [(_, &mut dyn JointTorque); 1] = [(joint, &mut actuator)];
            leg.step_with_plugins(time_s, plugins, &hold, &mut applied);
        }
        if tick % 20 == 0 {
            println!(
                "t {t:.1}: {:.1} deg, {:.2} g",
                map.theta(leg.q(joint)).to_degrees(),
                kg_to_g(actuator.mass_kg())
            );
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
        kg_to_g(r.mass_kg),
        pa_to_kpa(r.p_gauge_pa),
        r.torque_nm
    );
    Ok(())
}
