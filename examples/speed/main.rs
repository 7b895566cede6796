//! softleg's side of the side-by-side speed check: times each workload of
//! [`workloads`] and prints one JSON line per workload (its wall-clock seconds per round).
//! `scripts/speed_vs_mujoco.py` runs it between its MuJoCo timings; run it alone with
//!
//! ```sh
//! cargo run --release --example speed -- --rounds 5
//! ```
//!
//! Options: `--rounds N` (timed rounds per workload, after one untimed warm-up; default 5),
//! `--only NAME[,NAME...]` (a subset of the workloads, by name).

#[path = "workloads.rs"]
mod workloads;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use softleg_scenario::Condition;
use workloads::{LegAlone, WORKLOADS, one_condition, run_condition};

struct Options {
    rounds: usize,
    only: Vec<String>,
}

fn options() -> Result<Options> {
    let mut o = Options {
        rounds: 5,
        only: WORKLOADS.iter().map(|w| w.to_string()).collect(),
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = || args.next().with_context(|| format!("{arg} needs a value"));
        match arg.as_str() {
            "--rounds" => {
                let v = value()?;
                o.rounds =
                    v.parse().ok().filter(|n| *n > 0).with_context(|| {
                        format!("--rounds: '{v}' is not a positive whole number")
                    })?;
            }
            "--only" => {
                o.only = value()?.split(',').map(str::to_string).collect();
                if let Some(w) = o.only.iter().find(|w| !WORKLOADS.contains(&w.as_str())) {
                    bail!(
                        "--only: no workload '{w}' (there are: {})",
                        WORKLOADS.join(", ")
                    );
                }
            }
            _ => bail!("unknown argument '{arg}' (options: --rounds N, --only NAME[,NAME...])"),
        }
    }
    Ok(o)
}

/// One untimed warm-up, then `rounds` timed calls of `work`, s.
fn time_rounds(rounds: usize, mut work: impl FnMut() -> Result<()>) -> Result<Vec<f64>> {
    work()?;
    (0..rounds)
        .map(|_| {
            let t = Instant::now();
            work()?;
            Ok(t.elapsed().as_secs_f64())
        })
        .collect()
}

fn main() -> Result<()> {
    let o = options()?;
    let urdf = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/leg.urdf");
    let mut leg = LegAlone::new(&urdf)?;
    let no_exo = one_condition("squat_to_stand_45kg", Condition::NoExo)?;
    let zero_torque = one_condition("squat_to_stand_45kg", Condition::ZeroTorque)?;
    let assist = one_condition("squat_to_stand_45kg", Condition::Assist)?;
    let knee = one_condition("knee_45kg", Condition::Assist)?;
    for name in WORKLOADS.iter().filter(|w| o.only.iter().any(|x| x == *w)) {
        let seconds = match *name {
            "leg_passive" => time_rounds(o.rounds, || leg.run(false).map(drop))?,
            "leg_torque" => time_rounds(o.rounds, || leg.run(true).map(drop))?,
            "run_no_exo" => time_rounds(o.rounds, || run_condition(&no_exo))?,
            "run_zero_torque" => time_rounds(o.rounds, || run_condition(&zero_torque))?,
            "run_assist" => time_rounds(o.rounds, || run_condition(&assist))?,
            _ => time_rounds(o.rounds, || run_condition(&knee))?,
        };
        let list: Vec<String> = seconds.iter().map(|s| format!("{s:.6}")).collect();
        println!(
            "{{\"workload\": \"{name}\", \"steps\": {}, \"seconds\": [{}]}}",
            workloads::STEPS,
            list.join(", ")
        );
    }
    Ok(())
}
