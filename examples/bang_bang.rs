//! A controller of your own: bang-bang on the loop's angle, beside the paper's PID on the same
//! scenario, movement and seed.
//!
//! ```sh
//! cargo run --release --example bang_bang                  # ankle_45kg, paper's closed-form load
//! cargo run --release --example bang_bang -- knee_45kg multibody
//! ```
//!
//! A controller implements `softleg_actuator::Controller`: once per control period it sees every
//! actuator's signals (sensor readings, estimate, set-point, the angle its loop closes on, the
//! flow it can take now) and returns the flow to command. `Simulation::set_controller` puts it
//! on a joint in place of the one the scenario file selects.

use anyhow::{Context, Result, bail};
use softleg_actuator::{ActuatorError, ControlContext, Controller};
use softleg_pneumatics::units::dm3_min_to_m3_s;
use softleg_scenario::{LoadMode, RunOutput, Scenario, Simulation, Unobserved};

/// Full inflow below the set-point's dead band, full outflow above it, nothing inside it.
struct BangBang {
    flow_m3_s: f64,
    band_rad: f64,
    last_m3_s: f64,
    switches: u32,
}

impl BangBang {
    fn new(flow_dm3_min: f64, band_deg: f64) -> BangBang {
        BangBang {
            flow_m3_s: dm3_min_to_m3_s(flow_dm3_min),
            band_rad: band_deg.to_radians(),
            last_m3_s: 0.0,
            switches: 0,
        }
    }
}

impl Controller for BangBang {
    fn kind(&self) -> &str {
        "bang-bang"
    }

    fn update(&mut self, ctx: &ControlContext, index: usize) -> Result<f64, ActuatorError> {
        let a = ctx.signals(index)?;
        let error = a.setpoint_rad - a.feedback_rad;
        let flow = if error > self.band_rad {
            self.flow_m3_s
        } else if error < -self.band_rad {
            -self.flow_m3_s
        } else {
            0.0
        };
        if flow != self.last_m3_s {
            self.switches += 1;
            self.last_m3_s = flow;
        }
        Ok(flow)
    }

    fn summary(&self) -> Vec<(String, f64)> {
        vec![("switches".into(), f64::from(self.switches))]
    }
}

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "ankle_45kg".into());
    let mut scenario = Scenario::shipped(&name)?;
    let load = match args.next().as_deref() {
        None | Some("closed-form") => LoadMode::ClosedForm,
        Some("multibody") => LoadMode::Multibody,
        Some(other) => bail!("load mode '{other}': say closed-form or multibody"),
    };
    scenario.edit(|f| f.load = load)?;
    let assets = scenario.assets()?;
    let pid = Simulation::new(&scenario, &assets)?.run(&mut Unobserved)?;
    let mut sim = Simulation::new(&scenario, &assets)?;
    let joints: Vec<String> = sim.actuated().iter().map(|j| j.to_string()).collect();
    for joint in &joints {
        sim.set_controller(joint, Box::new(BangBang::new(20.0, 1.0)))?;
    }
    let bang = sim.run(&mut Unobserved).context("the bang-bang run")?;
    println!(
        "{name}, {:?} load, same movement and seed:",
        scenario.file().load
    );
    println!(
        "{:<8} {:<10} {:>9} {:>10} {:>9} {:>12} {:>9}",
        "joint", "control", "final deg", "target deg", "peak kPa", "est. RMS deg", "switches"
    );
    for joint in &joints {
        for (label, out) in [("pid", &pid), ("bang-bang", &bang)] {
            print_row(joint, label, out)?;
        }
    }
    Ok(())
}

fn print_row(joint: &str, label: &str, out: &RunOutput) -> Result<()> {
    let a = out
        .summary
        .actuators
        .get(joint)
        .with_context(|| format!("no summary for {joint}"))?;
    let switches = a
        .controller
        .get("switches")
        .map_or("-".to_string(), |n| format!("{n:.0}"));
    println!(
        "{joint:<8} {label:<10} {:>9.2} {:>10.2} {:>9.2} {:>12.2} {:>9}",
        a.final_angle_deg, a.target_deg, a.peak_pressure_kpa, a.rms_estimate_error_deg, switches
    );
    Ok(())
}
