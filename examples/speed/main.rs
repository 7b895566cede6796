//! softleg's side of the side-by-side speed check: times each workload of
//! [`workloads`] and prints one JSON line per workload (its wall-clock seconds per round).
//! `scripts/speed_vs_mujoco.py` runs it between its MuJoCo timings; run it alone with
//!
//! ```sh
//! cargo run --release --example speed -- --rounds 5
//! ```
//!
//! Options: `--rounds N` (timed rounds per workload, after one untimed warm-up; default 5),
//! `--only NAME[,NAME...]` (a subset of the workloads, by name), `--describe` (print the leg
//! workloads' step, count, start posture and every step's torques as one JSON object, and
//! nothing else: the script gives MuJoCo exactly these).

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
    describe: bool,
}

fn options() -> Result<Options> {
    let mut o = Options {
        rounds: 5,
        only: WORKLOADS.iter().map(|w| w.to_string()).collect(),
        describe: false,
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
            "--describe" => o.describe = true,
            _ => bail!(
                "unknown argument '{arg}' (options: --rounds N, --only NAME[,NAME...], --describe)"
            ),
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

/// Steps of the short cross-check of the two engines' physics (0.1 s at 2 ms): long before
/// the undamped chain's first stop, where both should still agree.
const CHECK_STEPS: usize = 50;

/// The leg workloads as data, for the peer: `{"steps", "dt_s", "start_q_rad": {joint: rad},
/// "joints": [...], "torque_nm": [[per joint] per step], "check_steps", "check_q_rad":
/// {"passive": [...], "torque": [...]}}`, the last softleg's joint angles after `check_steps`.
fn describe(leg: &mut LegAlone) -> Result<String> {
    let passive = leg.run_steps(false, CHECK_STEPS)?;
    let torque = leg.run_steps(true, CHECK_STEPS)?;
    let start: Vec<String> = workloads::START_Q_RAD
        .iter()
        .map(|(j, q)| format!("\"{j}\": {q:?}"))
        .collect();
    let joints: Vec<String> = workloads::START_Q_RAD
        .iter()
        .map(|(j, _)| format!("\"{j}\""))
        .collect();
    let torques: Vec<String> = (0..workloads::STEPS)
        .map(|k| {
            let tau = workloads::torque_pattern_nm(k as f64 * workloads::DT_S);
            format!("[{:?}, {:?}, {:?}]", tau[0], tau[1], tau[2])
        })
        .collect();
    Ok(format!(
        "{{\"steps\": {}, \"dt_s\": {:?}, \"start_q_rad\": {{{}}}, \"joints\": [{}], \"torque_nm\": [{}], \"check_steps\": {CHECK_STEPS}, \"check_q_rad\": {{\"passive\": {passive:?}, \"torque\": {torque:?}}}}}",
        workloads::STEPS,
        workloads::DT_S,
        start.join(", "),
        joints.join(", "),
        torques.join(", ")
    ))
}

fn main() -> Result<()> {
    let o = options()?;
    let urdf = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/leg.urdf");
    let mut leg = LegAlone::new(&urdf)?;
    if o.describe {
        println!("{}", describe(&mut leg)?);
        return Ok(());
    }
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
